"""A damaged local dataset is named and refused, never fetched from the Hub (sockets blocked)."""

from __future__ import annotations

import shutil
import socket

import pytest

from lfd.errors import LfdUserError


@pytest.fixture
def no_network(monkeypatch):
    def refuse(*a, **k):
        raise AssertionError("a network connection was attempted")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)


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
                 ["eval", "run", "--task", "pour", "--policy", "replay", "--dataset", str(root), "--out", str(tmp_path / "r")]):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert "damaged" in err and len(err.splitlines()) == 1, err
