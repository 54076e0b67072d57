"""The mobile controller's percepts from rendered RGB-D frames of the testbed, against its layout."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfd.policies.mobile_percepts import block_depth, tags_seen, wall_ahead
from lfd.sim.arena import HALF, make_arena
from lfd.sim.arena import testbed_zones as zones   # not a name pytest collects as a test
from lfd.sim.mobile_robot import ROBOT, camera_up
from lfd.sim.render import CameraRenderer

REPOSITORY_Y = zones()["repository"].centre[1]      # its tag hangs on the +x wall there


def _frame(start, noise: bool):
    import mujoco

    from lfd.sim.depth_noise import load_depth_noise

    arena = make_arena(4, start=start)
    model = arena.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with CameraRenderer(model, "robot/head", ROBOT.camera_size, ROBOT.camera_size) as r:
        rgb, depth = r.rgb(data), r.depth(data)
    if noise:
        depth = load_depth_noise("default").apply(depth, rgb, fx=ROBOT.K[0, 0], rng=np.random.default_rng(0))
    return arena, data, rgb, depth


@pytest.mark.parametrize("noise", [False, True])
@pytest.mark.parametrize("gap", [0.4, 1.0])
def test_the_wall_ahead_is_measured_along_the_floor(gap, noise):
    """Facing the tag-free +y wall from `gap` metres (camera to wall)."""
    y = HALF[1] - gap - ROBOT.camera_pos[0]
    _, _, _, depth = _frame((0.0, y, math.pi / 2), noise)
    seen = wall_ahead(depth, ROBOT.K, camera_up())
    assert seen == pytest.approx(gap, abs=0.01 + 0.01 * gap)


def test_blocks_on_the_floor_are_not_a_wall():
    """Facing the repository from 1.2 m: its blocks lie below the band, the wall behind them counts."""
    x = HALF[0] - 1.2 - ROBOT.camera_pos[0]
    _, _, _, depth = _frame((x, REPOSITORY_Y, 0.0), False)
    assert wall_ahead(depth, ROBOT.K, camera_up()) == pytest.approx(1.2, abs=0.02)


def test_tags_seen_give_the_seeds_d_and_the_side():
    x = HALF[0] - 1.5 - ROBOT.camera_pos[0]
    _, _, rgb, _ = _frame((x, REPOSITORY_Y + 0.2, 0.0), False)      # the repository's tag 0.2 m to the right
    tags = tags_seen(rgb, ROBOT.K, camera_up())
    assert set(tags) == {0}
    assert tags[0].forward == pytest.approx(1.5, abs=0.03) and tags[0].lateral == pytest.approx(0.2, abs=0.03)


def test_block_depth_reads_the_near_face_not_the_floor_behind():
    depth = np.full((100, 100), 2.0, np.float32)
    depth[40:60, 45:55] = 0.8
    depth[50, 50] = 0.0                                          # a hole
    assert block_depth(depth, (45, 40, 55, 60)) == pytest.approx(0.8)
    assert block_depth(np.zeros((10, 10), np.float32), (2, 2, 8, 8)) is None
