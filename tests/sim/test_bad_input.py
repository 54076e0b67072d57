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


def test_camera_config_sets_size_and_rate_and_flags_override_it(tmp_path, capsys):
    """The YAML's width, height and fps are used (the flags' defaults used to override them); a
    leftover `.NAME.partial*` of a killed run is named and removed."""
    import json

    cam = tmp_path / "cam.yaml"
    cam.write_text("width: 96\nheight: 64\nfps: 10\n")
    (tmp_path / ".demo.partial-k9").mkdir()
    out = tmp_path / "demo"
    assert main(["sim", "record-demo", "--out", str(out), "--duration", "0.3", "--camera-config", str(cam),
                 "--seed", "1"]) == 0
    assert "removing" in capsys.readouterr().err and not (tmp_path / ".demo.partial-k9").exists()
    c = json.loads((out / "camera.json").read_text())
    assert (c["width"], c["height"], c["fps"]) == (96, 64, 10)
    out2 = tmp_path / "demo2"
    assert main(["sim", "record-demo", "--out", str(out2), "--duration", "0.3", "--camera-config", str(cam),
                 "--width", "80", "--seed", "1"]) == 0
    c2 = json.loads((out2 / "camera.json").read_text())
    assert (c2["width"], c2["height"], c2["fps"]) == (80, 64, 10)


def test_no_robot_model_means_no_download_at_run_time(tmp_path, monkeypatch, no_network):
    from lfd.errors import LfdUserError
    from lfd.sim.robots import panda_xml_path

    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    monkeypatch.setenv("MENAGERIE_CACHE_DIR", str(tmp_path / "empty-cache"))
    with pytest.raises(LfdUserError, match="lfd models fetch panda"):
        panda_xml_path()
    assert no_network == []
