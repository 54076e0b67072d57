"""The scripted demo is a good demonstration, deterministic, and its files are what they claim."""

from __future__ import annotations

import hashlib
import json

import cv2
import numpy as np
import pytest

from lfd.sim.outcome import material_counts
from lfd.sim.record import prepare_demo, record_demo, simulate


def _final_counts(seed: int, **kw) -> tuple[dict, int]:
    sc, model, data, script, n, sub = prepare_demo("pour", seed, **kw)
    simulate(model, data, script, range(n), sub, lambda k: None)
    return material_counts(model, data, sc), sc.config.n_material


@pytest.mark.slow
def test_nine_of_ten_seeds_pour_ninety_percent():
    """Physics only (no rendering: rendering does not change the physics, see the next test)."""
    good = []
    for seed in range(10):
        counts, n = _final_counts(seed)
        assert sum(counts.values()) == n
        good.append(counts["target"] >= 0.9 * n)
    assert sum(good) >= 9, good


def test_recorded_counts_equal_physics_only_run(short_demo):
    gt = json.loads((short_demo / "groundtruth.json").read_text())
    meta = json.loads((short_demo / "meta.json").read_text())
    counts, _ = _final_counts(meta["seed"], duration=meta["duration"])
    sc, model, data, script, n, sub = prepare_demo("pour", meta["seed"], duration=meta["duration"])
    assert n == gt["n_frames"]
    # the recorder stores the counts seen at each frame, before that frame's physics steps
    last = {}
    simulate(model, data, script, range(n), sub, lambda k: last.update(material_counts(model, data, sc)))
    assert {k: v[-1] for k, v in gt["counts"].items()} == last


def test_demo_folder_contents(short_demo):
    cam = json.loads((short_demo / "camera.json").read_text())
    gt = json.loads((short_demo / "groundtruth.json").read_text())
    n = gt["n_frames"]
    assert n == int(1.5 * cam["fps"])
    depths = sorted((short_demo / "depth").glob("*.png"))
    assert len(depths) == n
    d0 = cv2.imread(str(depths[0]), cv2.IMREAD_UNCHANGED)
    assert d0.dtype == np.uint16 and d0.shape == (cam["height"], cam["width"])
    metres = d0[d0 > 0] * cam["depth_scale"]
    dist = np.linalg.norm(np.array(cam["world_from_camera"])[:3, 3] - np.array(gt["poses"]["target"]["pos"][0]))
    assert metres.min() < dist < metres.max() <= cam["depth_max"]
    import av

    with av.open(str(short_demo / "rgb.mp4")) as c:
        frames = sum(1 for _ in c.decode(video=0))
    assert frames == n
    for role in ("source", "target"):
        assert len(gt["poses"][role]["pos"]) == n and len(gt["poses"][role]["quat_wxyz"]) == n
    total = {sum(vals) for vals in zip(*gt["counts"].values())}
    assert total == {gt["material"]["count"]}


def _digest(folder) -> str:
    h = hashlib.sha256()
    for p in sorted(folder.rglob("*")):
        if p.is_file():
            h.update(p.relative_to(folder).as_posix().encode())
            h.update(p.read_bytes())
    return h.hexdigest()


def test_same_seed_same_bytes(short_demo, tmp_path):
    again = tmp_path / "again"
    record_demo(again, seed=2, duration=1.5)
    assert _digest(again) == _digest(short_demo)
