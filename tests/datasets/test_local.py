"""A damaged local dataset is named and refused, never fetched from the Hub (sockets blocked)."""

from __future__ import annotations

import shutil

import pytest

from lfd.errors import LfdUserError


@pytest.mark.parametrize("damage", ["meta/episodes", "data", "videos/observation.images.front", "meta/tasks.parquet"])
def test_damage_is_named_without_a_network_call(pour_dataset, tmp_path, damage, no_network, capsys):
    from lfd.cli.main import main
    from lfd.datasets.local import damage as damage_of, open_dataset

    root = tmp_path / "ds"
    shutil.copytree(pour_dataset, root)
    assert damage_of(root) == []
    target = root / damage
    shutil.rmtree(target) if target.is_dir() else target.unlink()
    assert damage_of(root)
    with pytest.raises(LfdUserError, match="damaged"):
        open_dataset(root)
    assert main(["dataset", "validate", str(root)]) == 1                 # findings, exit 1
    assert "missing" in capsys.readouterr().out
    for argv in (["dataset", "info", str(root)], ["viz", str(root), "--episode", "0", "--save", str(tmp_path / "x.rrd")],
                 ["eval", "run", "--task", "pour", "--policy", "replay", "--dataset", str(root), "--out", str(tmp_path / "r")],
                 ["eval", "pour", "--dataset", str(root), "--suite", "own", "--out-dir", str(tmp_path / "o")]):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert "damaged" in err and len(err.splitlines()) == 1, err
    assert no_network == []


def test_a_crashed_viz_save_leaves_no_rrd_and_the_next_run_clears_its_partial(pour_dataset, tmp_path, monkeypatch,
                                                                               capsys):
    import lfd.viz.episode as V
    from lfd.cli.main import main

    rrd = tmp_path / "ep.rrd"
    calls = []

    def crash(*a, **k):
        calls.append(1)
        if len(calls) == 20:
            raise RuntimeError("killed mid-episode")

    monkeypatch.setattr(V, "_log_hands", crash)
    with pytest.raises(RuntimeError):
        V.log_episode(pour_dataset, 0, save=rrd)
    assert not rrd.exists() and (tmp_path / ".ep.rrd.partial").exists()
    monkeypatch.undo()
    assert main(["viz", str(pour_dataset), "--save", str(rrd)]) == 0
    assert "left by an interrupted run" in capsys.readouterr().err
    assert rrd.stat().st_size > 0 and not (tmp_path / ".ep.rrd.partial").exists()


@pytest.mark.parametrize("tear", ["video", "parquet", "info", "stats"])
def test_torn_files_are_findings_not_tracebacks(pour_dataset, tmp_path, tear, no_network, capsys):
    """A truncated video or parquet, an info.json or stats.json that does not parse: validate lists
    it (exit 1), info refuses with one line (exit 2)."""
    from lfd.cli.main import main

    root = tmp_path / "ds"
    shutil.copytree(pour_dataset, root)
    target = {"video": next((root / "videos").rglob("*.mp4")), "parquet": next((root / "data").rglob("*.parquet")),
              "info": root / "meta" / "info.json", "stats": root / "meta" / "stats.json"}[tear]
    with open(target, "r+b") as f:
        f.truncate(max(1, target.stat().st_size // 3))
    assert main(["dataset", "validate", str(root)]) == 1
    out = capsys.readouterr().out
    assert str(target.relative_to(root)) in out and "Traceback" not in out
    assert main(["dataset", "info", str(root)]) == 2
    err = capsys.readouterr().err.strip()
    assert "damaged" in err and len(err.splitlines()) == 1, err
    assert no_network == []


def test_a_folder_whose_name_is_no_repo_id_still_validates(pour_dataset, tmp_path, capsys):
    from lfd.cli.main import main

    root = tmp_path / "not a repo id!"
    shutil.copytree(pour_dataset, root)
    (root / "meta" / "lfd_build.json").unlink()       # the repo id then comes from the folder's name
    assert main(["dataset", "validate", str(root)]) == 0
    assert "valid" in capsys.readouterr().out
