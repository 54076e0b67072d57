"""Bad input to `lfd sim record-demo`: one line naming the problem and the fix, exit 2, nothing written."""

from __future__ import annotations

import subprocess
import sys

import pytest

from lfd.cli.main import main


@pytest.mark.parametrize("args, needle", [
    (["--scene", "pur"], "unknown scene 'pur'"),
    (["--scene", "workspace"], "no scripted pour"),
    (["--source", "mug"], "unknown container 'mug'"),
    (["--material", "sand"], "unknown material 'sand'"),
    (["--width", "0"], "argument --width: 0: must be >= 16"),
    (["--duration", "-1"], "--duration"),
])
def test_bad_flags(tmp_path, capsys, args, needle):
    out = tmp_path / "demo"
    assert main(["sim", "record-demo", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_existing_nonempty_out(tmp_path, capsys):
    (tmp_path / "keep.txt").write_text("x")
    assert main(["sim", "record-demo", "--out", str(tmp_path)]) == 2
    assert "not empty" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["keep.txt"]


def test_missing_robot_model_no_traceback(tmp_path):
    out = tmp_path / "demo"
    env = {"MENAGERIE_ROOT": str(tmp_path / "nowhere"), "MUJOCO_GL": "egl", "PATH": "/usr/bin:/bin"}
    proc = subprocess.run([sys.executable, "-m", "lfd.cli.main", "sim", "record-demo", "--scene", "panda_pour",
                           "--duration", "0.2", "--out", str(out)], capture_output=True, text=True, env=env)
    assert proc.returncode == 2, proc.stderr
    assert "MENAGERIE_ROOT" in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not out.exists() and [p.name for p in tmp_path.iterdir()] == []
