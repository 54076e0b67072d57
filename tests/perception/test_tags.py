"""AprilTag poses from the mobile robot's camera against the arena's truth, 1-3 m away."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from lfd.perception.tags import detect_tags
from lfd.sim.arena import HALF, TAG_SIZE, make_arena
from lfd.sim.mobile_robot import ROBOT, camera_up
from lfd.sim.render import CameraRenderer

ROBOT_832 = replace(ROBOT, camera_size=832)     # the head camera's native size (the detector gets 416)
# (distance of the camera from the repository tag's wall, sideways offset, heading): in view, inside the arena
VIEWS = [(d, off, yaw) for d in (1.0, 2.0, 3.0) for off, yaw in ((0.0, 0.0), (-0.2, 0.05))]


def _view(dist: float, off: float, yaw: float):
    import mujoco

    arena = make_arena(0, robot=ROBOT_832, start=(HALF[0] - dist - ROBOT.camera_pos[0], 1.15 + off, yaw))
    model = arena.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with CameraRenderer(model, "robot/head", 832, 832) as r:
        rgb = r.rgb(data)
        truth = np.linalg.inv(r.world_from_camera(model, data)) @ arena.tags[0].world_from_tag
    return rgb, truth


@pytest.mark.parametrize("dist, off, yaw", VIEWS)
def test_a_tag_1_to_3_m_away_is_placed_within_2_cm(dist, off, yaw):
    rgb, truth = _view(dist, off, yaw)
    found = detect_tags(rgb, ROBOT_832.K, TAG_SIZE, up=camera_up(ROBOT_832))
    assert [t.id for t in found] == [0]                       # the repository's tag, and only it
    T = found[0].camera_from_tag
    assert np.linalg.norm(T[:3, 3] - truth[:3, 3]) < 0.02
    R = T[:3, :3].T @ truth[:3, :3]
    angle = math.degrees(math.acos(np.clip((np.trace(R) - 1) / 2, -1, 1)))
    assert angle < 3.0, angle   # the upright prior: without it a tag seen near head-on far off can flip its heading
    assert found[0].reprojection_px < 0.5


def test_upright_solves_beat_free_ones_head_on():
    """Head-on the tilt is nearly unobservable: without the gravity prior it is off by degrees."""
    rgb, truth = _view(1.5, 0.0, 0.0)

    def angle(found):
        R = found[0].camera_from_tag[:3, :3].T @ truth[:3, :3]
        return math.degrees(math.acos(np.clip((np.trace(R) - 1) / 2, -1, 1)))

    free = angle(detect_tags(rgb, ROBOT_832.K, TAG_SIZE))
    upright = angle(detect_tags(rgb, ROBOT_832.K, TAG_SIZE, up=camera_up(ROBOT_832)))
    assert upright < 1.0 and upright < free
