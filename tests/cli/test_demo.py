"""`lfd demo` runs the whole pipeline that exists and leaves its outputs where it says."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from lfd.cli.main import main
from tests.conftest import venv_tool


def _demo_run(tmp_path, capsys, no_network) -> tuple[Path, str | None]:
    """The output folder of `lfd demo` and what it printed.  CI runs the README's `lfd demo` just
    before the suite and names its output in LFD_DEMO_OUT (.ci/run): that run's folder is checked
    instead of a second, shorter run (about a minute of the suite); its printout is the CI log's."""
    given = os.environ.get("LFD_DEMO_OUT")
    if given:
        from lfd.cli.demo import MARKER

        assert (Path(given) / MARKER).is_file(), f"LFD_DEMO_OUT={given}: not a folder written by `lfd demo`"
        return Path(given), None
    out = tmp_path / "demo_out"
    assert main(["demo", "--out", str(out), "--duration", "2"]) == 0          # the shortest it takes
    assert no_network == []                         # every lerobot call stays local
    return out, capsys.readouterr().out


@pytest.mark.slow
def test_demo_end_to_end(tmp_path, capsys, no_network):
    out, printed = _demo_run(tmp_path, capsys, no_network)
    assert (out / "demo" / "rgb.mp4").is_file() and (out / "dataset" / "meta" / "info.json").is_file()
    verify = subprocess.run([venv_tool("rerun"), "rrd", "verify", str(out / "episode_0.rrd")], capture_output=True)
    assert verify.returncode == 0
    picks = list((out / "pick").glob("pick_*pen_*.rrd"))
    assert len(picks) == 1 and (out / "pick" / "pick.md").is_file()
    assert subprocess.run([venv_tool("rerun"), "rrd", "verify", str(picks[0])], capture_output=True).returncode == 0
    policy = out / "policy"                          # the loop in miniature: rollouts -> lerobot-train -> a trial
    assert (policy / "train" / "loss.png").is_file() and (policy / "rollouts" / "meta" / "lfd_rollouts.json").is_file()
    trial, = policy.glob("pour_lerobot_*.rrd")
    assert subprocess.run([venv_tool("rerun"), "rrd", "verify", str(trial)], capture_output=True).returncode == 0
    if printed is not None:
        assert str(out / "episode_0.rrd") in printed and "picking the pen" in printed
        assert "[6/6] learning from the demo" in printed


def test_demo_replaces_its_own_earlier_output(tmp_path):
    from lfd.cli.demo import MARKER, _prepare

    out = tmp_path / "demo_out"
    _prepare(out)
    (out / "dataset").mkdir()
    (out / "dataset" / "old.parquet").write_text("from an earlier run")
    _prepare(out)                                   # made by lfd demo: replaced, marker kept
    assert sorted(p.name for p in out.iterdir()) == [MARKER]


def test_demo_refuses_a_foreign_folder(tmp_path, capsys):
    (tmp_path / "mine.txt").write_text("keep")
    assert main(["demo", "--out", str(tmp_path)]) == 2
    assert "not made by `lfd demo`" in capsys.readouterr().err
    assert (tmp_path / "mine.txt").read_text() == "keep"


def test_demo_bad_names_fail_before_writing(tmp_path, capsys):
    out = tmp_path / "d"
    assert main(["demo", "--out", str(out), "--source", "teapot"]) == 2
    assert "unknown container 'teapot'" in capsys.readouterr().err and not out.exists()


def test_demo_without_the_robot_model_fails_before_writing(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MENAGERIE_ROOT", str(tmp_path / "empty"))
    out = tmp_path / "d"
    assert main(["demo", "--out", str(out)]) == 2
    assert "MENAGERIE_ROOT" in capsys.readouterr().err and not out.exists()


def test_demo_without_the_hand_model_fails_before_writing(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("LFD_HAND_MODEL", str(tmp_path / "none.task"))
    out = tmp_path / "d"
    assert main(["demo", "--out", str(out)]) == 2
    assert "lfd models fetch hands" in capsys.readouterr().err and not out.exists()


def test_a_failed_demo_leaves_no_empty_folder(tmp_path, capsys, monkeypatch):
    import lfd.sim.record
    from lfd.errors import LfdUserError

    def fail(*a, **k):
        raise LfdUserError("disk full (simulated)")

    monkeypatch.setattr(lfd.sim.record, "record_demo", fail)
    out = tmp_path / "d"
    assert main(["demo", "--out", str(out)]) == 2
    assert "disk full" in capsys.readouterr().err and not out.exists()
