"""`lfd perceive` end to end on a small ray-cast demo folder; tracks files; bad input exits 2."""

import json

import numpy as np
import pytest

from lfd.cli.main import main
from lfd.perception.tracks_io import read_tracks
from tests.perception.conftest import TABLE_Z, Cyl, Scene, look_at_camera, render, write_demo


@pytest.fixture(scope="module")
def small_demo(tmp_path_factory):
    """8 frames at 320x240: a cup sliding +x at 0.15 m/s past a still one."""
    cam = look_at_camera(width=320, height=240)
    frames = []
    for k in range(8):
        scene = Scene([Cyl((0.40 + 0.005 * k, 0.05, TABLE_Z)),
                       Cyl((0.62, 0.0, TABLE_Z), radius=0.058, height=0.12, rgb=(40, 80, 220))])
        f = render(scene, cam)
        f.index = k
        frames.append(f)
    return write_demo(tmp_path_factory.mktemp("demo") / "synthetic", frames, cam), cam


@pytest.mark.parametrize("suffix", [".parquet", ".json"])
def test_perceive_writes_inspectable_tracks(small_demo, tmp_path, capsys, suffix):
    demo, _ = small_demo
    out = tmp_path / f"tracks{suffix}"
    assert main(["perceive", "--demo", str(demo), "--out", str(out), "--quiet"]) == 0
    df, meta = read_tracks(out)
    assert meta["format"] == "lfd.tracks" and meta["frame"] == "world" and meta["n_frames"] == 8
    assert len(df) == 16 and set(df.role) == {"source", "target"} and df.valid.all()
    src = df[df.role == "source"].sort_values("frame")
    assert np.allclose(src.radius, 0.045, rtol=0.02)
    # 5 mm per frame at 30 fps = 0.15 m/s along +x (last frame has no t -> t+1)
    assert np.allclose(src.velocity_x.iloc[:-1], 0.15, atol=0.01)
    assert np.isnan(src.velocity_x.iloc[-1]) or src.velocity_x.iloc[-1] is None
    tgt = df[df.role == "target"]
    assert np.allclose(tgt.center_z, TABLE_Z + 0.06, atol=2e-3) and np.allclose(tgt.axis_z, 1.0, atol=1e-3)
    for col in ("enclosing_radius", "surface_residual", "reason", "tilt", "angular_velocity_x"):
        assert col in df.columns


def test_missing_and_broken_demos_exit_2_naming_the_file(tmp_path, small_demo, capsys):
    assert main(["perceive", "--demo", str(tmp_path / "none"), "--out", str(tmp_path / "t.json")]) == 2
    assert "camera.json: not found" in capsys.readouterr().err
    demo, cam = small_demo
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "camera.json").write_text(json.dumps({"width": 320, "height": 240, "fps": 30}))
    assert main(["perceive", "--demo", str(bad), "--out", str(tmp_path / "t.json")]) == 2
    assert "missing field 'K'" in capsys.readouterr().err
    assert main(["perceive", "--demo", str(demo), "--out", str(tmp_path / "t.csv")]) == 2
    assert ".parquet or .json" in capsys.readouterr().err
    assert main(["perceive", "--demo", str(demo), "--out", str(tmp_path / "t.json"), "--segmenter", "sam"]) == 2
    assert "unknown segmenter 'sam'" in capsys.readouterr().err


def test_all_zero_depth_is_an_error_naming_the_png(tmp_path):
    import shutil

    import cv2

    cam = look_at_camera(width=64, height=48)
    frames = [render(Scene([Cyl((0.5, 0.0, TABLE_Z))]), cam)]
    demo = write_demo(tmp_path / "zero", frames, cam)
    cv2.imwrite(str(demo / "depth" / "000000.png"), np.zeros((48, 64), np.uint16))
    from lfd.errors import LfdUserError
    from lfd.perception.pipeline import perceive_demo

    with pytest.raises(LfdUserError, match=r"depth/000000.png: no valid depth"):
        perceive_demo(demo)
    shutil.rmtree(demo / "depth")
    with pytest.raises(LfdUserError, match="depth: not found"):
        perceive_demo(demo)


def test_rgb_and_depth_of_different_sizes_name_the_video(tmp_path):
    cam = look_at_camera(width=64, height=48)
    demo = write_demo(tmp_path / "sizes", [render(Scene([Cyl((0.5, 0.0, TABLE_Z))]), cam)], cam)
    meta = json.loads((demo / "camera.json").read_text())
    meta["width"] = 80
    (demo / "camera.json").write_text(json.dumps(meta))
    from lfd.errors import LfdUserError
    from lfd.perception.pipeline import perceive_demo

    with pytest.raises(LfdUserError, match=r"rgb.mp4: frames are 64x48 but camera.json says 80x48"):
        perceive_demo(demo)
