"""A bottle in noisy depth: the surface fit finds the body's axis, not a tilt that lets the neck in."""

from __future__ import annotations

import numpy as np

from lfd.geometry.cylinder import fit_surface_cylinder
from lfd.geometry.rotations import axis_angle


def _bottle_seen_from_the_front(noise: float, rng: np.random.Generator, n: int = 1500):
    """Points (and noisy normals) of the camera-facing half of a bottle standing on z = 0: body r
    42 mm up to 10 cm, a shoulder to r 27 mm at 12 cm, a neck to 17 cm; depth noise along the
    line of sight (the camera looks along +y, 33 deg down)."""
    h = rng.uniform(0.0, 0.17, n)
    r = np.where(h < 0.10, 0.042, np.where(h < 0.12, 0.042 - (h - 0.10) * 0.75, 0.027))
    th = rng.uniform(-np.pi * 0.45, np.pi * 0.45, n) - np.pi / 2         # the half facing -y
    p = np.c_[r * np.cos(th), r * np.sin(th), h]
    normal = np.c_[np.cos(th), np.sin(th), np.zeros(n)]
    sight = np.array([0.0, np.cos(np.radians(33)), -np.sin(np.radians(33))])
    p += rng.normal(0.0, noise, (n, 1)) * sight
    normal += rng.normal(0.0, 0.3, normal.shape)
    return p, normal / np.linalg.norm(normal, axis=1, keepdims=True)


def test_a_noisy_bottles_axis_is_its_bodys():
    rng = np.random.default_rng(0)
    for noise in (0.0, 0.002):
        p, normals = _bottle_seen_from_the_front(noise, rng)
        c = fit_surface_cylinder(p, normals, taper=True)
        assert np.degrees(axis_angle(c.axis, np.array([0.0, 0.0, 1.0]))) < 2.0, (noise, c.axis)
        assert abs(c.radius - 0.042) < 0.002, (noise, c.radius)
