"""Back-projection (seed §4.5), projection, transforms and depth normals."""

import numpy as np
import pytest

from lfd.geometry.camera import (
    backproject,
    check_rigid,
    depth_normals,
    project,
    transform_directions,
    transform_points,
    valid_depth,
)

K = np.array([[500.0, 0.0, 319.5], [0.0, 510.0, 239.5], [0.0, 0.0, 1.0]])


def test_backproject_inverts_projection_pixel_for_pixel():
    rng = np.random.default_rng(0)
    depth = rng.uniform(0.4, 2.0, (48, 64)).astype(np.float32)
    pts, (v, u) = backproject(depth, K)
    assert pts.shape == (48 * 64, 3)
    uv = project(K, pts)
    # float32 depth feeds float64 maths: the round trip is exact to ~1e-9 px
    np.testing.assert_allclose(uv, np.c_[u, v], atol=1e-6)
    np.testing.assert_allclose(pts[:, 2], depth[v, u])


def test_principal_point_backprojects_onto_the_optical_axis():
    depth = np.zeros((480, 640), np.float32)
    depth[239, 319] = 0.8                       # K's cx = 319.5: pixel 319 is half a pixel left
    pts, _ = backproject(depth, K)
    np.testing.assert_allclose(pts[0], [-0.5 * 0.8 / 500.0, -0.5 * 0.8 / 510.0, 0.8])


@pytest.mark.parametrize("bad", [0.0, np.nan, np.inf, -1.0, 9.0])
def test_invalid_depth_is_dropped(bad):
    depth = np.full((4, 5), 1.0, np.float32)
    depth[2, 3] = bad
    pts, (v, u) = backproject(depth, K, depth_max=5.0)
    assert len(pts) == 19 and not ((v == 2) & (u == 3)).any()
    assert np.all(np.isfinite(pts))


def test_mask_and_crop_offset_give_the_full_image_points():
    rng = np.random.default_rng(1)
    depth = rng.uniform(0.5, 1.5, (60, 80)).astype(np.float32)
    mask = rng.random((60, 80)) > 0.5
    full, (v, u) = backproject(depth, K, mask)
    crop, (vc, uc) = backproject(depth[10:50, 20:70], K, mask[10:50, 20:70], offset=(10, 20))
    keep = (v >= 10) & (v < 50) & (u >= 20) & (u < 70)
    np.testing.assert_allclose(crop, full[keep])
    assert np.array_equal(vc, v[keep]) and np.array_equal(uc, u[keep])


def test_mask_of_another_shape_is_refused():
    with pytest.raises(ValueError, match="mask shape"):
        backproject(np.ones((4, 4), np.float32), K, np.ones((4, 5), bool))


def test_transforms_round_trip_and_reject_non_rigid():
    c, s = np.cos(0.3), np.sin(0.3)
    T = np.eye(4)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = [0.1, -0.2, 0.7]
    check_rigid(T)
    p = np.array([[0.3, 0.1, 0.9]])
    Tinv = np.linalg.inv(T)
    np.testing.assert_allclose(transform_points(Tinv, transform_points(T, p)), p, atol=1e-12)
    np.testing.assert_allclose(transform_directions(T, [1.0, 0, 0]), [c, s, 0])
    bad = T.copy()
    bad[0, 0] = 2.0
    with pytest.raises(ValueError, match="orthonormal"):
        check_rigid(bad)


def test_normals_of_a_tilted_plane_face_the_camera():
    # plane z = 1 + 0.5 y (camera frame): normal ~ (0, 0.5, -1) normalised, towards the camera
    v, u = np.mgrid[0:40, 0:50]
    ry = (v - K[1, 2]) / K[1, 1]
    z = 1.0 / (1.0 - 0.5 * ry)                  # ray z*(rx, ry, 1) on z = 1 + 0.5 y
    n = depth_normals(z.astype(np.float64), K, step=2, max_jump=0.1)
    expect = np.array([0.0, 0.5, -1.0]) / np.linalg.norm([0.0, 0.5, -1.0])
    inner = n[2:-2, 2:-2].reshape(-1, 3)
    assert np.all(np.isnan(n[:2]))              # the stencil's margin has no normal
    np.testing.assert_allclose(inner, np.broadcast_to(expect, inner.shape), atol=1e-6)


def test_normals_are_nan_across_depth_jumps_and_holes():
    depth = np.full((30, 30), 1.0)
    depth[:, 15:] = 1.2                          # a 20 cm step
    depth[5, 5] = 0.0                            # a hole
    n = depth_normals(depth, K, step=2, max_jump=0.05)
    assert np.all(np.isnan(n[10, 13:17]))        # stencils (u +- 2) straddling the step at u = 15
    for v, u in [(5, 5), (5, 3), (5, 7), (3, 5), (7, 5)]:   # the hole and the stencils using it
        assert np.isnan(n[v, u]).all()
    assert np.isfinite(n[5, 4]).all() and np.isfinite(n[4, 4]).all()
    assert np.isfinite(n[20, 8]).all() and np.isfinite(n[20, 24]).all()
    assert valid_depth(np.array([0.0, np.nan, 0.5]), 0.1, 1.0).tolist() == [False, False, True]


def test_normals_at_pixels_equal_the_full_image_ones():
    rng = np.random.default_rng(3)
    depth = (1.0 + 0.05 * rng.standard_normal((40, 50))).astype(np.float32)
    depth[10:20, 30:] += 0.3                     # a jump
    depth[rng.integers(0, 40, 30), rng.integers(0, 50, 30)] = 0.0   # holes
    full = depth_normals(depth, K, step=2, max_jump=0.05, offset=(7, 11))
    v, u = rng.integers(0, 40, 500), rng.integers(0, 50, 500)   # the image margin included
    at = depth_normals(depth, K, step=2, max_jump=0.05, offset=(7, 11), at=(v, u))
    np.testing.assert_array_equal(at, full[v, u])
    assert np.isnan(at).any() and np.isfinite(at).any()
