"""Bad input to `lfd dataset build`: a clear error naming the file and field, exit 2, nothing written."""

from __future__ import annotations

import json
import shutil

import pytest

from lfd.cli.main import main


def _build(capsys, *args) -> tuple[int, str]:
    code = main(["dataset", "build", *map(str, args), "--no-hands"])
    return code, capsys.readouterr().err.strip()


def _nothing_written(out):
    assert not out.exists()
    assert not list(out.parent.glob(f".{out.name}*")) and not list(out.parent.glob(f"{out.name}.lfd-build"))


def _copy(src, tmp_path):
    dst = tmp_path / "demo"
    shutil.copytree(src, dst)
    return dst


def test_missing_video(sim_demo, tmp_path, capsys):
    demo = _copy(sim_demo, tmp_path)
    (demo / "rgb.mp4").unlink()
    code, err = _build(capsys, demo, "--out", tmp_path / "ds", "--repo-id", "t/x")
    assert code == 2 and "rgb.mp4" in err and len(err.splitlines()) == 1
    _nothing_written(tmp_path / "ds")


def test_corrupt_video(sim_demo, tmp_path, capsys):
    demo = _copy(sim_demo, tmp_path)
    (demo / "rgb.mp4").write_bytes(b"\x00not a video" * 100)
    code, err = _build(capsys, demo, "--out", tmp_path / "ds", "--repo-id", "t/x")
    assert code == 2 and "rgb.mp4" in err and "decode" in err
    _nothing_written(tmp_path / "ds")


def test_depth_with_fewer_frames(sim_demo, tmp_path, capsys):
    demo = _copy(sim_demo, tmp_path)
    sorted((demo / "depth").glob("*.png"))[-1].unlink()
    code, err = _build(capsys, demo, "--out", tmp_path / "ds", "--repo-id", "t/x")
    assert code == 2 and "depth" in err and "frames" in err
    _nothing_written(tmp_path / "ds")


def test_camera_json_without_K(sim_demo, tmp_path, capsys):
    demo = _copy(sim_demo, tmp_path)
    cam = json.loads((demo / "camera.json").read_text())
    del cam["K"]
    (demo / "camera.json").write_text(json.dumps(cam))
    code, err = _build(capsys, demo, "--out", tmp_path / "ds", "--repo-id", "t/x")
    assert code == 2 and "camera.json" in err and "'K'" in err
    _nothing_written(tmp_path / "ds")


@pytest.mark.slow
def test_out_holds_a_different_dataset(short_video, tmp_path, capsys):
    out = tmp_path / "ds"
    assert main(["dataset", "build", str(short_video), "--out", str(out), "--repo-id", "t/a", "--no-hands"]) == 0
    before = sorted(p.relative_to(out) for p in out.rglob("*"))
    code, err = _build(capsys, short_video, "--out", out, "--repo-id", "t/b")
    assert code == 2 and "different dataset" in err
    assert sorted(p.relative_to(out) for p in out.rglob("*")) == before


def test_unknown_video_codec(sim_demo, tmp_path):
    from lfd.datasets.build import build_dataset
    from lfd.errors import LfdUserError

    with pytest.raises(LfdUserError, match="--video-codec vp9: choose one of copy, av1, h264"):
        build_dataset([sim_demo], tmp_path / "ds", "t/x", video_codec="vp9")
    _nothing_written(tmp_path / "ds")
