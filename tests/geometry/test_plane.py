"""Least-squares and RANSAC planes."""

import numpy as np
import pytest

from lfd.geometry.plane import fit_plane_lsq, ransac_plane


def _table_and_clutter(rng, n_table=2000, n_out=1500):
    n = np.array([0.1, -0.8, -0.5])
    n /= np.linalg.norm(n)
    e1 = np.cross(n, [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    uv = rng.uniform(-0.5, 0.5, (n_table, 2))
    table = 0.9 * -n + uv[:, :1] * e1 + uv[:, 1:] * e2 + rng.normal(0, 0.002, (n_table, 1)) * n
    clutter = rng.uniform(-0.5, 0.5, (n_out, 3)) + [0, 0, 1.0]
    return np.vstack([table, clutter]), n, 0.9


def test_ransac_finds_the_table_among_43_percent_clutter():
    rng = np.random.default_rng(0)
    P, n, d = _table_and_clutter(rng)
    plane, inliers = ransac_plane(P, threshold=0.008, iterations=300, rng=rng)
    sign = np.sign(plane.normal @ n)
    # 2000 points, 2 mm noise: the LS normal is good to ~2 mm / 0.5 m / sqrt(2000) rad
    assert np.degrees(np.arccos(min(1.0, sign * plane.normal @ n))) < 0.1
    assert abs(sign * plane.offset - d) < 1e-3
    assert inliers[:2000].mean() > 0.99 and inliers[2000:].mean() < 0.05


def test_normal_hint_rejects_a_larger_wall():
    rng = np.random.default_rng(1)
    floor = np.c_[rng.uniform(-1, 1, (800, 2)), np.zeros(800)]
    wall = np.c_[rng.uniform(-1, 1, 1600), np.full(1600, 1.0), rng.uniform(0, 2, 1600)]
    P = np.vstack([floor, wall])
    plane, _ = ransac_plane(P, 0.01, 200, rng)
    assert abs(plane.normal[1]) > 0.99                        # unguided: the bigger wall
    plane, _ = ransac_plane(P, 0.01, 200, rng, normal_hint=[0, 0, 1.0], max_angle_deg=30)
    assert abs(plane.normal[2]) > 0.99 and abs(plane.offset) < 1e-3   # wall feet within 1 cm join
    assert plane.oriented_towards(np.array([0, 0, 1.0])).normal[2] > 0


def test_degenerate_input_raises():
    with pytest.raises(ValueError, match="at least 3"):
        fit_plane_lsq(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="collinear"):
        fit_plane_lsq(np.outer(np.arange(10.0), [1, 2, 3]))
