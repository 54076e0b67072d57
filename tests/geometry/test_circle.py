"""Exact minimal enclosing circle and least-squares circle fits."""

from itertools import combinations

import cv2
import numpy as np
import pytest

from lfd.geometry.circle import fit_circle, fit_circle_algebraic, min_enclosing_circle


def _brute_force_mec(P):
    """Smallest enclosing circle among all diametral and circumscribed circles: O(n^4)."""
    best = np.inf
    for i, j in combinations(range(len(P)), 2):
        c = (P[i] + P[j]) / 2
        r = np.linalg.norm(P[i] - c)
        if r < best and np.all(np.linalg.norm(P - c, axis=1) <= r * (1 + 1e-12)):
            best = r
    for i, j, k in combinations(range(len(P)), 3):
        A = 2 * np.array([P[j] - P[i], P[k] - P[i]])
        if abs(np.linalg.det(A)) < 1e-12:
            continue
        c = np.linalg.solve(A, [P[j] @ P[j] - P[i] @ P[i], P[k] @ P[k] - P[i] @ P[i]])
        r = np.linalg.norm(P[i] - c)
        if r < best and np.all(np.linalg.norm(P - c, axis=1) <= r * (1 + 1e-12)):
            best = r
    return best


@pytest.mark.parametrize("seed", range(8))
def test_mec_equals_brute_force(seed):
    P = np.random.default_rng(seed).normal(size=(14, 2))
    c, r, sup = min_enclosing_circle(P)
    assert r == pytest.approx(_brute_force_mec(P), rel=1e-12)
    d = np.linalg.norm(P - c, axis=1)
    assert d.max() <= r * (1 + 1e-10)
    np.testing.assert_allclose(d[list(sup)], r, rtol=1e-9)     # the support lies on the circle
    assert 2 <= len(sup) <= 3


def test_mec_beats_opencv_by_its_pad_and_warm_start_agrees():
    P = np.random.default_rng(3).normal(size=(5000, 2)) * 0.03
    c, r, sup = min_enclosing_circle(P)
    (_, _), r_cv = cv2.minEnclosingCircle(P.astype(np.float32))
    assert r < r_cv <= r + 1.1e-4                               # OpenCV pads by 1e-4 (input units)
    c2, r2, _ = min_enclosing_circle(P, support=(0, 1))
    assert r2 == pytest.approx(r, rel=1e-12) and np.allclose(c2, c)


def test_mec_degenerate_sets():
    assert min_enclosing_circle(np.array([[1.0, 2.0]]))[1] == 0.0
    c, r, _ = min_enclosing_circle(np.array([[0.0, 0], [2, 0], [1, 0], [0.5, 0]]))   # collinear
    assert r == pytest.approx(1.0) and np.allclose(c, [1, 0])
    with pytest.raises(ValueError, match="NaN"):
        min_enclosing_circle(np.array([[0.0, np.nan], [1, 1]]))


def test_geometric_fit_recovers_a_short_noisy_arc():
    rng = np.random.default_rng(4)
    th = rng.uniform(-0.6, 0.6, 400)                            # a 70-degree arc
    P = np.c_[0.2 + 0.05 * np.cos(th), -0.1 + 0.05 * np.sin(th)] + rng.normal(0, 2e-4, (400, 2))
    c, r, rms = fit_circle(P)
    # 0.2 mm noise over 400 points: ~1e-5 m on the radius of a 70 deg arc
    assert abs(r - 0.05) < 3e-4 and np.linalg.norm(c - [0.2, -0.1]) < 3e-4
    assert rms == pytest.approx(2e-4, rel=0.2)
    _, r_kasa = fit_circle_algebraic(P)
    assert abs(r_kasa - 0.05) >= 0 and abs(r - 0.05) <= abs(r_kasa - 0.05) + 1e-6
