"""The mobile controller's glue: the task's class, wheel speeds, arm ramps, and where depth puts a block."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfd.policies.mobile import BLOCK_HALF_DEPTH, expand, target_class, wheel_speeds
from lfd.policies.mobile_arm import Waypoint
from lfd.sim.mobile_robot import ROBOT


def test_the_class_comes_from_the_task_text():
    assert target_class("move the red cube from the material repository to the deposition zone") == "red_cube"
    assert target_class("Move the GREEN CYLINDER over there") == "green_cylinder"
    with pytest.raises(ValueError, match="names 0 of the block classes"):
        target_class("move the blue cube")


def test_wheel_speeds_of_a_differential_drive():
    left, right = wheel_speeds(0.2, 0.0)
    assert left == right == pytest.approx(0.2 / ROBOT.wheel_radius)
    left, right = wheel_speeds(0.0, 1.0)
    assert right == -left == pytest.approx(ROBOT.track / 2 / ROBOT.wheel_radius)


def test_arm_targets_ramp_to_each_waypoint_then_hold():
    plan = expand([Waypoint((0.1, 0.2, 0.3), 0.035, 1.0), Waypoint((0.5, 0.2, 0.3), 0.0, 0.4)], (0.0, 0.0, 0.0, 0.0))
    assert len(plan) == 14 and plan[0][1] == pytest.approx(0.02) and plan[4][1:4] == pytest.approx((0.1, 0.2, 0.3))
    assert plan[9] == pytest.approx((0.0, 0.1, 0.2, 0.3, 0.035))       # held to the end of its second
    assert plan[-1] == pytest.approx((0.0, 0.5, 0.2, 0.3, 0.0))


@pytest.mark.parametrize("block, ahead", [("red_cube", 0.35), ("red_sphere", 0.36), ("green_cylinder", 0.40)])
def test_depth_puts_a_block_where_it_is(block, ahead):
    """The head camera's depth frame (sensor noise on) of a block straight ahead: its centre in the
    base frame from `block_centre` (the near face and the class's size) within 1 cm of the truth;
    and from the box alone, where its bottom meets the floor (`block_centre_on_floor`, the
    monocular grasp point), within 1 cm too; and the monocular approach's range to it (the near
    face's depth, from that contact) within 1 cm."""
    import lfd.envs
    from lfd.envs import spec as S
    from lfd.models.depth import load_depth_model
    from lfd.policies.mobile import EMBEDDED_DEPTH, MobileFSMPolicy
    from lfd.policies.mobile_percepts import block_centre, block_centre_on_floor
    from lfd.sim.arena_views import _boxes

    env = lfd.envs.make("mobile", n_blocks=1, block=block)
    try:
        obs, info = env.reset(seed=5)
        xyz = np.array(info["blocks"]["block_0"]["xyz"])
        yaw = 0.0                                  # facing +x; a bar from the aisle's mouth, along it
        if block.endswith("cylinder"):
            from lfd.sim.arena import AISLE, HALF

            yaw = math.atan2(xyz[1] - 1.15, xyz[0] - (HALF[0] - AISLE))
        xyz[2] = 0.0
        start = (xyz[0] - ahead * math.cos(yaw), xyz[1] - ahead * math.sin(yaw), yaw)
        obs, info = env.reset(seed=5, options={"start": start})
        u = env.unwrapped
        (_, box), = _boxes(u._model, u._arena.blocks, u._renderer.segmentation(u._data), 12)
        cam = obs[S.CAMERA]["head"]
        got = block_centre(obs[S.DEPTH]["head"], box, cam["K"], cam["base_from_camera"], BLOCK_HALF_DEPTH[block])
        x, y, yaw_true = info["robot_xy_yaw"]
        b = np.array(info["blocks"]["block_0"]["xyz"]) - (x, y, 0.0)
        truth = (b[0] * math.cos(yaw_true) + b[1] * math.sin(yaw_true), -b[0] * math.sin(yaw_true) + b[1] * math.cos(yaw_true))
        assert got is not None and np.hypot(got[0] - truth[0], got[1] - truth[1]) < 0.01, (got, truth)
        flat = block_centre_on_floor(box, cam["K"], cam["base_from_camera"], BLOCK_HALF_DEPTH[block],
                                     BLOCK_HALF_DEPTH[block] if block.endswith("sphere") else None,
                                     obs[S.DEPTH]["head"].shape)
        assert flat is not None and np.hypot(flat[0] - truth[0], flat[1] - truth[1]) < 0.01, (flat, truth)
        # the monocular approach's range from the same contact: the near face's depth along the axis
        pol = MobileFSMPolicy(None, depth="mono", depth_model=load_depth_model(EMBEDDED_DEPTH))
        pol.reset(obs, f"move the {block.replace('_', ' ')} to the deposition zone")
        near = (truth[0] - ROBOT.camera_pos[0] - BLOCK_HALF_DEPTH[block]) * math.cos(math.radians(ROBOT.camera_pitch_deg))
        assert pol._range(box, obs[S.DEPTH]["head"], block) == (pytest.approx(near, abs=0.01), False)
    finally:
        env.close()


def test_a_block_seen_before_the_base_moved_is_carried_by_its_odometry():
    from lfd.policies.mobile import carried

    assert carried((0.4, 0.0), (0.0, 0.0, 0.0), (0.1, 0.0, 0.0)) == pytest.approx((0.3, 0.0))
    assert carried((0.4, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, math.pi / 2)) == pytest.approx((0.0, -0.4), abs=1e-12)
    assert carried((0.3, 0.1), (1.0, 2.0, math.pi), (0.9, 2.0, math.pi)) == pytest.approx((0.2, 0.1))
    assert carried((0.4, 0.0), (0.0, 0.0, 0.0), (0.5, 0.0, 0.0)) is None       # beyond the dead reckoning's reach
