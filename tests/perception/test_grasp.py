"""Grasp (X, Y, M, A) <-> thumb and index tips: exact inverse, documented angle convention and wrap."""

from __future__ import annotations

import numpy as np
import pytest

from lfd.perception.grasp import (INDEX_TIP, THUMB_TIP, angle_diff, grasp_from_keypoints, grasp_to_tips,
                                  tips_to_grasp, wrap_angle)


def _random_tips(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    thumb = rng.uniform(-50, 4000, size=(n, 2))           # px, beyond any image on both sides
    index = thumb + rng.normal(0, 80, size=(n, 2))
    return thumb, index


def test_tips_round_trip_within_1e6_px():
    thumb, index = _random_tips(10_000, seed=0)
    t2, i2 = grasp_to_tips(tips_to_grasp(thumb, index))
    assert np.abs(t2 - thumb).max() < 1e-6
    assert np.abs(i2 - index).max() < 1e-6


def test_grasp_round_trip_for_grasps_in_the_canonical_range():
    rng = np.random.default_rng(1)
    g = np.c_[rng.uniform(0, 1000, (5000, 2)), rng.uniform(0.01, 300, 5000), rng.uniform(-np.pi, np.pi, 5000)]
    g2 = tips_to_grasp(*grasp_to_tips(g))
    assert np.abs(g2[:, :3] - g[:, :3]).max() < 1e-6
    assert np.abs(angle_diff(g2[:, 3], g[:, 3])).max() < 1e-9


@pytest.mark.parametrize(("d", "angle"), [((10, 0), 0.0), ((0, 10), np.pi / 2), ((0, -10), -np.pi / 2),
                                          ((-10, 0), -np.pi), ((10, 10), np.pi / 4)])
def test_angle_convention_image_axes(d, angle):
    """A = atan2(dy, dx) of thumb -> index with y down, wrapped to [-pi, pi): -x is -pi, not +pi."""
    thumb = np.array([100.0, 100.0])
    x, y, m, a = tips_to_grasp(thumb, thumb + d)
    assert a == pytest.approx(angle, abs=1e-12)
    assert (x, y) == pytest.approx(tuple(thumb + np.array(d) / 2))
    assert m == pytest.approx(np.hypot(*d))       # the full distance, not half of it


def test_swapping_the_tips_turns_a_by_pi_and_keeps_centre_and_m():
    thumb, index = _random_tips(1000, seed=2)
    g, g_swapped = tips_to_grasp(thumb, index), tips_to_grasp(index, thumb)
    assert np.allclose(g[:, :3], g_swapped[:, :3])
    assert np.allclose(np.abs(angle_diff(g_swapped[:, 3], g[:, 3])), np.pi)


def test_wrap_range_and_angle_diff_across_the_wrap():
    a = wrap_angle(np.linspace(-20, 20, 4001))
    assert a.min() >= -np.pi and a.max() < np.pi
    assert angle_diff(np.pi - 0.1, -np.pi + 0.1) == pytest.approx(-0.2)


def test_touching_tips_and_absent_hands():
    p = np.array([5.0, 7.0])
    g = tips_to_grasp(p, p)
    assert g.tolist() == [5.0, 7.0, 0.0, 0.0]
    assert all(np.array_equal(q, p) for q in grasp_to_tips(g))
    assert np.isnan(tips_to_grasp(np.full(2, np.nan), p)).all()


def test_grasp_from_keypoints_uses_landmarks_4_and_8_with_batch_shape():
    kp = np.random.default_rng(3).uniform(0, 640, size=(7, 2, 21, 2))   # (T, S, 21, 2)
    g = grasp_from_keypoints(kp)
    assert g.shape == (7, 2, 4)
    assert np.allclose(g, tips_to_grasp(kp[..., THUMB_TIP, :], kp[..., INDEX_TIP, :]))
