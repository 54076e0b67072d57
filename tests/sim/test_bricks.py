"""The brick-sorting scene: Duplo bricks laid out at the three clutter levels of seed 004's
Table I, physically settled, deterministic, and the truth's region states what the levels mean."""

from __future__ import annotations

import numpy as np
import pytest

from lfd.sim.bricks import HEIGHT, LENGTHS, LEVELS, TABLE_HEIGHT, WIDTH, brick_truth, layout, make_sort_scene

pytest.importorskip("mujoco")


def _density(bricks) -> float:
    """Bricks per m^2 of the bricks' axis-aligned bounding box (the seed's occupancy density)."""
    import cv2

    pts = np.concatenate([_corners(b) for b in bricks]).astype(np.float32)
    (_, _), (w, h), _ = cv2.minAreaRect(pts)
    return len(bricks) / (w * h)


def _corners(b):
    from lfd.sim.bricks import brick_corners

    return brick_corners(b.xy, b.yaw, b.length)


@pytest.mark.parametrize("level", list(LEVELS))
def test_layouts_have_the_seeds_area_and_the_duplo_mix(level):
    bricks = layout(level, seed=5)
    assert len(bricks) == 24 and {b.studs for b in bricks} == {2, 4, 6} and len({b.colour for b in bricks}) >= 3
    w, h = LEVELS[level]
    pts = np.concatenate([_corners(b) for b in bricks])
    span = pts.max(axis=0) - pts.min(axis=0)
    assert span[0] <= w + 0.03 and span[1] <= h + 0.03        # within the level's area (dropped ones may lean out)
    assert LENGTHS[2] == pytest.approx(0.0318) and WIDTH == pytest.approx(0.0318) and HEIGHT == pytest.approx(0.0192)


def test_settled_scenes_mean_their_level():
    seen = {}
    for level in LEVELS:
        scene = make_sort_scene(level, seed=1)
        truth = brick_truth(scene)
        z = np.array([b["centre"][2] for b in truth["bricks"]]) - TABLE_HEIGHT
        assert not any(b["fallen"] for b in truth["bricks"]) and scene.settle_s < 3.0
        assert (z > 0).all() and np.abs(z[[b["on_table"] for b in truth["bricks"]]] - HEIGHT / 2).max() < 0.002
        seen[level] = (set(truth["region_states"]), max(b["neighbours"] for b in truth["bricks"]),
                       sum(not b["on_table"] for b in truth["bricks"]))
    assert seen["uncluttered"] == ({"uncluttered"}, 0, 0)        # no brick within 5 mm of another
    assert seen["cluttered"][0] == {"cluttered"} and seen["cluttered"][1] >= 3 and seen["cluttered"][2] == 0
    assert "piled" in seen["piled"][0] and seen["piled"][2] >= 4
    dens = {lv: _density(layout(lv, seed=1)) for lv in LEVELS}
    assert dens["uncluttered"] < dens["cluttered"] < dens["piled"]


def test_same_seed_same_settled_scene():
    a, b = (make_sort_scene("piled", seed=2, with_robot=False) for _ in range(2))
    assert np.array_equal(a.data.qpos, b.data.qpos) and a.settle_s == b.settle_s
