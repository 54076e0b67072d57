"""Cylinder fits: the seed's BFGS reference, the exact-circle enclosing fit, the surface fit."""

import numpy as np
import pytest

from lfd.geometry.cylinder import (
    Cylinder,
    _group_medians,
    DegeneratePointsError,
    dense_extent,
    fit_enclosing_cylinder,
    fit_enclosing_cylinder_bfgs,
    fit_surface_cylinder,
    normals_axis,
    with_extent_of,
)
from lfd.geometry.rotations import axis_angle


def _pose(rng):
    R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return R * np.sign(np.linalg.det(R)), rng.uniform(-1, 1, 3)


def shell(rng, n=3000, arc=np.pi, r=0.045, h=0.1, noise=0.0, taper=0.0):
    """Points (and outward normals) on a cylinder (or frustum) wall, arc centred on +x, random pose."""
    th, z = rng.uniform(-arc / 2, arc / 2, n), rng.uniform(0, h, n)
    rad = r + taper * (z - h / 2)
    P = np.c_[rad * np.cos(th), rad * np.sin(th), z]
    N = np.c_[np.cos(th), np.sin(th), -taper * np.ones(n)]
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    R, t = _pose(rng)
    P = P @ R.T + t + rng.normal(0, noise, (n, 3)) if noise else P @ R.T + t
    axis = R[:, 2]
    return P, N @ R.T, axis, t + axis * h / 2


def test_enclosing_full_shell_is_the_shell():
    rng = np.random.default_rng(0)
    P, _, axis, centre = shell(rng, arc=2 * np.pi)
    # exact points on r = 0.045: the minimal enclosing radius is <= r and >= the largest gap's
    # chord; an axis off by the search tolerance xatol costs at most (h / 2) xatol of radius
    for xatol in (2e-3, 1e-6):
        c = fit_enclosing_cylinder(P, xatol=xatol)
        assert 0.045 * np.cos(np.pi / 50) <= c.radius <= 0.045 + 0.05 * xatol + 1e-9
    assert np.degrees(axis_angle(c.axis, axis)) < 0.01
    assert np.linalg.norm(c.center - centre) < 1e-3
    assert c.height == pytest.approx(0.1, abs=1e-3)


@pytest.mark.parametrize("seed", range(6))
def test_enclosing_encloses_and_is_never_worse_than_the_seed_bfgs(seed):
    rng = np.random.default_rng(seed)
    if seed % 2:
        P = rng.normal(size=(1500, 3)) * rng.uniform(0.01, 0.1, 3) @ _pose(rng)[0].T
    else:
        P = shell(rng, n=1500, arc=rng.uniform(0.6, 2) * np.pi, noise=1e-3)[0]
    new, ref = fit_enclosing_cylinder(P), fit_enclosing_cylinder_bfgs(P)
    for c in (new, ref):
        assert c.radial_distance(P).max() <= c.radius * (1 + 1e-9)   # both are enclosing
        assert abs(np.linalg.norm(c.axis) - 1) < 1e-12
    assert new.radius <= ref.radius * 1.005


def test_enclosing_default_tolerance_is_close_to_a_tight_search():
    rng = np.random.default_rng(7)
    P = shell(rng, n=3000, arc=0.9 * np.pi, noise=5e-4)[0]
    tight = fit_enclosing_cylinder(P, xatol=1e-7, n_start=3000)
    # xatol = 2e-3 rad moves the radius by at most ~ (h / 2) xatol against a kink: 0.1 mm here
    assert fit_enclosing_cylinder(P).radius <= tight.radius + 0.05 * 2e-3 + 1e-9


def test_enclosing_with_fixed_axis_is_the_exact_circle_about_it():
    rng = np.random.default_rng(8)
    P, _, axis, _ = shell(rng, n=2000, arc=2 * np.pi, noise=1e-3)
    c = fit_enclosing_cylinder(P, axis_hint=axis, max_tilt=0.0)
    assert np.allclose(c.axis, axis)
    assert c.radial_distance(P).max() == pytest.approx(c.radius, rel=1e-9)
    free = fit_enclosing_cylinder(P, axis_hint=axis)
    assert free.radius <= c.radius * (1 + 1e-9)


@pytest.mark.parametrize("noise", [0.0, 5e-4, 2e-3])
def test_surface_fit_recovers_a_half_seen_cylinder(noise):
    rng = np.random.default_rng(1)
    P, N, axis, centre = shell(rng, n=3000, arc=0.9 * np.pi, noise=noise)
    c = fit_surface_cylinder(P, N)
    # LS on n points: radius error ~ noise / sqrt(n) (x a few for the one-sided arc)
    tol = 1e-6 + 10 * noise / np.sqrt(3000)
    assert abs(c.radius - 0.045) < tol
    assert np.degrees(axis_angle(c.axis, axis)) < 0.05 + np.degrees(30 * noise / 0.1 / np.sqrt(3000))
    assert np.linalg.norm(c.center - centre) < 1e-3 + 5 * noise
    assert c.inlier_fraction > 0.9 and c.residual < 2 * noise + 1e-6
    c_no_normals = fit_surface_cylinder(P)
    assert abs(c_no_normals.radius - 0.045) < tol


def test_surface_fit_ignores_a_handle_and_inner_wall():
    rng = np.random.default_rng(2)
    P, N, axis, _ = shell(rng, n=3000, arc=0.9 * np.pi)
    clean = fit_surface_cylinder(P, N)
    out = rng.choice(3000, 300, replace=False)
    handle = P[out] + 0.02 * N[out]             # a blob 2 cm outside the wall, normals radial
    inner = P[:800] - 0.008 * N[:800]           # an inner wall 8 mm in, its normals face the axis
    c = fit_surface_cylinder(np.vstack([P, handle, inner]), np.vstack([N, N[out], -N[:800]]))
    assert abs(c.radius - clean.radius) < 1e-4
    assert np.degrees(axis_angle(c.axis, axis)) < 0.1
    assert c.inlier_fraction <= 3000 / 4100 + 0.01   # handle and inner wall are not the wall


def test_surface_fit_of_a_frustum_and_a_straight_cup():
    rng = np.random.default_rng(3)
    P, N, axis, centre = shell(rng, n=3000, arc=0.9 * np.pi, r=0.075, h=0.065, taper=0.3)
    c = fit_surface_cylinder(P, N, taper=True)
    assert c.radius == pytest.approx(0.075, abs=2e-4) and abs(abs(c.taper) - 0.3) < 0.01
    lo, hi = sorted(c.radius_at_ends())
    assert lo == pytest.approx(0.075 - 0.3 * 0.065 / 2, abs=5e-4)
    P, N, _, _ = shell(rng, n=3000, arc=0.9 * np.pi)
    straight = fit_surface_cylinder(P, N, taper=True)
    assert straight.taper == 0.0 and straight.radius == pytest.approx(0.045, abs=1e-5)


def test_normals_axis_survives_a_base_filling_the_view():
    rng = np.random.default_rng(4)
    _, N, axis, _ = shell(rng, n=1000, arc=0.9 * np.pi)
    base = np.broadcast_to(axis, (3000, 3)) + rng.normal(0, 0.01, (3000, 3))
    a = normals_axis(np.vstack([N, base]))
    assert np.degrees(axis_angle(a, axis)) < 0.5
    plain = np.linalg.eigh(np.vstack([N, base]).T @ np.vstack([N, base]))[1][:, 0]
    assert np.degrees(axis_angle(plain, axis)) > 45       # why RANSAC: the plain eigenvector fails


@pytest.mark.parametrize("pts, reason", [
    (np.zeros((5, 3)), "too few"),
    (np.full((20, 3), np.nan), "NaN"),
    (np.outer(np.linspace(0, 1, 20), [1.0, 2, 3]), "collinear"),
    (np.c_[np.random.default_rng(0).random((50, 2)), np.zeros(50)], "planar"),
    (np.ones((30, 3)), "collinear"),
])
def test_degenerate_clouds_raise_with_a_reason(pts, reason):
    for fit in (fit_enclosing_cylinder, fit_surface_cylinder, fit_enclosing_cylinder_bfgs):
        with pytest.raises(DegeneratePointsError, match=reason):
            fit(pts)


def test_dense_extent_ignores_a_sparse_tail_and_with_extent_of_moves_the_centre():
    s = np.r_[np.linspace(0, 0.1, 2000), np.linspace(0.1, 0.16, 6)]   # 6 stray points beyond
    lo, hi = dense_extent(s, 0.005)
    assert lo == 0 and hi == pytest.approx(0.1, abs=0.005)
    c = Cylinder(np.array([0, 0, 1.0]), np.zeros(3), 0.04, 0.05, 0.0, "surface", 10, taper=0.1)
    pts = np.c_[np.zeros(100), np.zeros(100), np.linspace(-0.1, 0.1, 100)]
    e = with_extent_of(c, pts, 0.0)
    assert e.height == pytest.approx(0.2) and np.allclose(e.center, 0) and e.radius == pytest.approx(0.04)
    e = with_extent_of(c, pts + [0, 0, 0.1], 0.0)
    assert e.center[2] == pytest.approx(0.1) and e.radius == pytest.approx(0.04 + 0.1 * 0.1)


def test_transformed_moves_axis_and_centre():
    c = Cylinder(np.array([0, 0, 1.0]), np.array([1.0, 0, 0]), 0.04, 0.1, 0.0, "surface", 10)
    T = np.eye(4)
    T[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    T[:3, 3] = [0, 0, 0.5]
    m = c.transformed(T)
    assert np.allclose(m.center, [0, 1, 0.5]) and np.allclose(m.axis, [0, 0, 1]) and m.radius == 0.04


def test_group_medians_are_numpys_median_of_each_group_bit_for_bit():
    rng = np.random.default_rng(3)
    b = rng.integers(0, 12, 999)
    b[b == 5] = 4                                   # a missing group, odd and even sizes
    x = rng.normal(size=999)
    groups, counts, med, at = _group_medians(b, x)
    assert list(groups) == sorted(set(b)) and counts.sum() == len(b)
    for g, n, m in zip(groups, counts, med):
        assert n == np.count_nonzero(b == g) and m == np.median(x[b == g])
    assert np.array_equal(groups[at], b)
