"""`lfd hands` and `lfd models` end to end: outputs, JSON schema, overlays, and one-line user errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lfd.cli.main import main
from lfd.perception.grasp import tips_to_grasp
from lfd.perception.hand_model import WHEEL_MEMBERS, write_task
from lfd.perception.hands import KEYPOINT_NAMES
from tests.conftest import REPO, real_data
from tests.perception.test_hands import hand_model_file  # noqa: F401  (session fixture)


def _photo() -> Path:
    return sorted(real_data("hand_photos").glob("four_*.jpg"))[0]


def _video() -> Path:
    return real_data("hand_video") / "human_hand_video.mp4"


def _lfd(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lfd.cli.main", *args], capture_output=True, text=True,
                          cwd=REPO, env={**os.environ, **(env or {})}, timeout=120)


def _check_hand_json(h: dict) -> None:
    kp = np.array(h["keypoints_px"])
    assert kp.shape == (21, 2) and np.array(h["keypoints_world"]).shape == (21, 3)
    assert h["handedness"] in ("Left", "Right") and 0.0 <= h["score"] <= 1.0
    expect = tips_to_grasp(kp[4], kp[8])
    assert np.allclose(h["grasp"][:3], expect[:3], atol=2e-3)          # keypoints are rounded to 1e-3 px
    assert abs(np.angle(np.exp(1j * (h["grasp"][3] - expect[3])))) < 1e-3


def test_image_json_schema_and_overlay(hand_model_file, tmp_path):  # noqa: F811
    import cv2

    out, ov = tmp_path / "h.json", tmp_path / "h.png"
    assert main(["hands", str(_photo()), "--out", str(out), "--overlay", str(ov), "--quiet"]) == 0
    doc = json.loads(out.read_text())
    assert doc["format"] == "lfd.hands" and doc["kind"] == "image" and doc["num_frames"] == 1
    assert doc["keypoint_names"] == list(KEYPOINT_NAMES) and len(doc["frames"][0]["hands"]) == doc["num_hands"]
    hands = doc["frames"][0]["hands"]
    assert [h["id"] for h in hands] == list(range(doc["num_hands"]))
    present = [h for h in hands if h["present"]]
    assert present, "the test photo shows a hand"
    for h in present:
        _check_hand_json(h)
    for h in hands:
        if not h["present"]:
            assert h["keypoints_px"] is None and h["grasp"] is None
    # the overlay differs from the photo exactly where the hand was drawn
    img, drawn = cv2.imread(str(_photo())), cv2.imread(str(ov))
    assert drawn.shape == img.shape
    changed = np.abs(drawn.astype(int) - img.astype(int)).sum(-1) > 60
    kp = np.round(present[0]["keypoints_px"]).astype(int)
    kp = kp[(kp[:, 0] >= 0) & (kp[:, 0] < img.shape[1]) & (kp[:, 1] >= 0) & (kp[:, 1] < img.shape[0])]
    assert changed[kp[:, 1], kp[:, 0]].mean() > 0.8
    assert changed.mean() < 0.2


def test_video_json_overlay_and_same_bytes_twice(hand_model_file, tmp_path):  # noqa: F811
    import cv2

    a, b, ov = tmp_path / "a.json", tmp_path / "b.json", tmp_path / "v.mp4"
    args = ["hands", str(_video()), "--max-frames", "30", "--quiet"]
    assert main([*args, "--out", str(a), "--overlay", str(ov)]) == 0
    assert main([*args, "--out", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()
    doc = json.loads(a.read_text())
    assert doc["kind"] == "video" and doc["num_frames"] == 30 and doc["fps"] == pytest.approx(30.0)
    assert [f["index"] for f in doc["frames"]] == list(range(30))
    for f in doc["frames"]:
        for h in f["hands"]:
            if h["present"]:
                _check_hand_json(h)
    cap = cv2.VideoCapture(str(ov))
    assert int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == 30
    assert (int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))) == (1280, 720)
    cap.release()
    assert not list(tmp_path.glob(".*part*"))


def _bad_inputs(tmp_path: Path) -> dict[str, tuple[list[str], dict]]:
    text = tmp_path / "notes.jpg"
    text.write_text("this is not a JPEG")
    empty = tmp_path / "empty.mp4"
    empty.write_bytes(b"")
    corrupt = tmp_path / "corrupt.mp4"
    corrupt.write_bytes(np.random.default_rng(0).bytes(50_000))
    broken = tmp_path / "broken.task"       # a zip with the right names but no real models inside
    write_task({name: b"\x1c\x00\x00\x00TFL3" + bytes(64) for name in WHEEL_MEMBERS}, broken)
    out = str(tmp_path / "o.json")
    no_model = {"LFD_HAND_MODEL": str(tmp_path / "missing.task")}
    return {
        "notes.jpg": (["hands", str(text), "--out", out], {}),
        "empty.mp4": (["hands", str(empty), "--out", out], {}),
        "corrupt.mp4": (["hands", str(corrupt), "--out", out], {}),
        "missing.task": (["hands", str(_photo()), "--out", out], no_model),
        "broken.task": (["hands", str(_photo()), "--out", out, "--model", str(broken)], {}),
        "nothere.png": (["hands", str(tmp_path / "nothere.png"), "--out", out], {}),
        "clip.xyz": (["hands", str(tmp_path / "clip.xyz"), "--out", out], {}),
    }


def test_bad_input_returns_2_with_a_message_naming_the_file(tmp_path, capsys, monkeypatch):
    for name, (args, env) in _bad_inputs(tmp_path).items():
        with monkeypatch.context() as m:
            for k, v in env.items():
                m.setenv(k, v)
            assert main(args) == 2, name
        err = capsys.readouterr().err.strip()
        assert name in err and err.startswith("lfd: error:"), err
    assert not (tmp_path / "o.json").exists()


def test_bad_input_via_subprocess_is_one_line_without_traceback(tmp_path):
    for name, (args, env) in _bad_inputs(tmp_path).items():
        proc = _lfd(*args, env=env)
        lines = proc.stderr.strip().splitlines()
        assert proc.returncode == 2, (name, proc.stderr)
        assert len(lines) == 1 and name in lines[0] and "Traceback" not in proc.stderr, proc.stderr


def test_missing_model_message_names_the_fetch_command(tmp_path):
    proc = _lfd("hands", str(_photo()), "--out", str(tmp_path / "o.json"),
                env={"LFD_HAND_MODEL": str(tmp_path / "missing.task")})
    assert proc.returncode == 2 and "lfd models fetch hands" in proc.stderr


def test_help_texts_explain():
    for args, words in ((["hands", "--help"], ["--overlay", "grasp", "IMAGE_OR_VIDEO"]),
                        (["models", "fetch", "--help"], ["mediapipe==0.10.21", "--from-wheel"])):
        proc = _lfd(*args)
        assert proc.returncode == 0 and all(w in proc.stdout for w in words), proc.stdout


def test_models_list_and_path_follow_the_environment(tmp_path):
    env = {"LFD_HAND_MODEL": str(tmp_path / "x.task")}
    path = _lfd("models", "path", "hands", env=env)
    assert path.returncode == 0 and path.stdout.strip() == str(tmp_path / "x.task")
    listing = _lfd("models", "list", env=env)
    assert listing.returncode == 0 and "hands" in listing.stdout and "missing" in listing.stdout
    unknown = _lfd("models", "path", "handz")
    assert unknown.returncode == 2 and "did you mean 'hands'" in unknown.stderr
