"""Sign-free axis angles, sign continuity, rotation vectors."""

import numpy as np
import pytest

from lfd.geometry.rotations import axis_angle, orient_axes, rotation_vector


def test_axis_angle_ignores_sign_and_is_accurate_when_small():
    a = np.array([0, 0, 1.0])
    assert axis_angle(a, -a) == 0.0
    assert axis_angle(a, [1.0, 0, 0]) == pytest.approx(np.pi / 2)
    tiny = np.array([np.sin(1e-7), 0, np.cos(1e-7)])
    assert axis_angle(a, tiny) == pytest.approx(1e-7, rel=1e-6)   # arccos would lose it


def test_orient_axes_removes_flips_and_skips_invalid_rows():
    t = np.linspace(0, 2.4, 50)                      # tilting past 90 degrees to ~137
    axes = np.c_[np.sin(t), np.zeros(50), np.cos(t)]
    flipped = axes * np.where(np.arange(50) % 3 == 0, -1, 1)[:, None]
    flipped[10] = np.nan
    valid = np.ones(50, bool)
    valid[20] = False
    out = orient_axes(flipped, reference=np.array([0, 0, 1.0]), valid=valid)
    ok = np.isfinite(out[:, 0]) & valid
    np.testing.assert_allclose(out[ok], axes[ok], atol=1e-12)
    assert np.array_equal(out[20], flipped[20])


def test_rotation_vector_of_a_known_turn():
    a = np.array([0, 0, 1.0])
    b = np.array([np.sin(0.3), 0, np.cos(0.3)])
    np.testing.assert_allclose(rotation_vector(a, b), [0, 0.3, 0], atol=1e-12)
    assert np.allclose(rotation_vector(a, a), 0)
    rv = rotation_vector(np.tile(a, (2, 1)), np.stack([b, a]))
    assert rv.shape == (2, 3) and np.allclose(rv[1], 0)
    # it is perpendicular to both axes: the spin about the axis is not observable
    assert abs(rv[0] @ a) < 1e-12 and abs(rv[0] @ b) < 1e-12
