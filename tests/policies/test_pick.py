"""Pick policy geometry: pixels to the table plane, crops as lfd augment cuts them, gripper frames."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfd.policies.pick import (PickConfig, crop_to_image, crop_window, grasp_tips_px, pixels_to_plane, square_crop,
                               top_down_rot)


def test_pixels_to_plane_inverts_the_camera_projection():
    from lfd.sim.scenes import TABLE_HEIGHT
    from lfd.sim.workspace import project_px, top_camera

    cam = top_camera()
    rng = np.random.default_rng(0)
    world = np.c_[rng.uniform(0.26, 0.64, 20), rng.uniform(-0.14, 0.14, 20), np.full(20, TABLE_HEIGHT + 0.01)]
    back = pixels_to_plane(project_px(cam, world), cam.K, np.zeros(5), cam.world_from_camera, TABLE_HEIGHT + 0.01)
    np.testing.assert_allclose(back, world, atol=1e-9)   # exact up to float rounding: same pinhole both ways


def test_crops_match_lfd_augment_and_map_back_to_the_image():
    from lfd.augment import writers as W

    rng = np.random.default_rng(1)
    rgb = rng.integers(0, 255, (480, 640, 3), dtype=np.uint8)
    box = (600, 10, 660, 70)                              # leaves the image: zero padding on both sides
    win = crop_window(np.array(box, float))
    assert win == W.crop_window(box, 0.15)
    np.testing.assert_array_equal(square_crop(rgb, win), W.square_crop(rgb, win, 128))
    pts = np.array([[610.0, 20.0], [640.0, 65.0]])
    c = W.to_crop(pts, win, 128)
    g_crop = np.array([*(c.mean(0)), np.linalg.norm(c[1] - c[0]), math.atan2(*(c[1] - c[0])[::-1])])
    g_img = crop_to_image(g_crop, win)
    np.testing.assert_allclose(grasp_tips_px(g_img), pts, atol=1e-9)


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
