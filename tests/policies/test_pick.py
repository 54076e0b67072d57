"""Pick policy geometry: pixels to the table plane, gripper frames (crops: tests/geometry/test_crop.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfd.policies.pick import PickConfig, grasp_tips_px, pixels_to_plane, top_down_rot


def test_pixels_to_plane_inverts_the_camera_projection():
    from lfd.sim.scenes import TABLE_HEIGHT
    from lfd.sim.scenes.workspace import project_px, top_camera

    cam = top_camera()
    rng = np.random.default_rng(0)
    world = np.c_[rng.uniform(0.26, 0.64, 20), rng.uniform(-0.14, 0.14, 20), np.full(20, TABLE_HEIGHT + 0.01)]
    back = pixels_to_plane(project_px(cam, world), cam.K, np.zeros(5), cam.world_from_camera, TABLE_HEIGHT + 0.01)
    np.testing.assert_allclose(back, world, atol=1e-9)   # exact up to float rounding: same pinhole both ways


def test_grasp_tips_are_the_ends_of_the_grasp_segment():
    g = np.array([610.0, 40.0, 54.0, 2.2])                # X, Y, M, A in image px
    thumb, index = grasp_tips_px(g)
    np.testing.assert_allclose((thumb + index) / 2, g[:2], atol=1e-12)
    assert np.linalg.norm(index - thumb) == pytest.approx(g[2])
    assert math.atan2(*(index - thumb)[::-1]) == pytest.approx(g[3])


@pytest.mark.parametrize("angle", [0.0, 0.7, math.pi / 2, 2.5, -2.0])
def test_top_down_rot_points_down_and_closes_along_the_grasp(angle):
    d = np.array([math.cos(angle), math.sin(angle)])
    R = top_down_rot(d)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R[:, 2], [0, 0, -1])
    assert abs(R[:2, 1] @ d) == pytest.approx(1.0)        # fingers close along the grasp, either sign
    assert R[0, 1] >= 0                                    # the half turn that keeps the wrist near home


def test_config_rejects_heights_out_of_order():
    with pytest.raises(ValueError, match="must increase"):
        PickConfig(grasp_height=0.1, approach_height=0.05)
    with pytest.raises(ValueError, match="max_spread_px"):
        PickConfig(max_spread_px=0)
