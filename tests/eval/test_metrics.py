"""Metrics: values from their definitions (§3.3)."""

import numpy as np
import pytest

from lfd.eval import metrics as M


def test_fractions_and_success():
    assert M.poured_fraction(27, 30) == pytest.approx(0.9)
    assert M.spillage(3, 30) == pytest.approx(0.1)
    assert M.pouring_deviation(0.8, 1.0) == pytest.approx(-0.2)
    assert M.is_success(3, 4) and not M.is_success(2, 4)
    assert not M.is_success(0, 0)
    assert M.is_clean(0) and not M.is_clean(1)


def test_dtw_identical_and_shifted():
    t = np.linspace(0, 1, 50)
    a = np.c_[t, np.sin(t)]
    assert M.dtw_distance(a, a) == pytest.approx(0.0)
    assert M.dtw_distance(a, a + [0.0, 0.01]) == pytest.approx(0.01, rel=1e-6)   # a constant offset
    # a time-warped copy (same path, other speed) is much closer than under lock-step comparison
    b = np.c_[t**2, np.sin(t**2)]
    lockstep = np.linalg.norm(a - b, axis=1).mean()
    assert M.dtw_distance(a, b) < 0.3 * lockstep


def test_dtw_symmetric_and_rejects_empty():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(20, 3)), rng.normal(size=(31, 3))
    assert M.dtw_distance(a, b) == pytest.approx(M.dtw_distance(b, a))
    with pytest.raises(ValueError):
        M.dtw_distance(np.zeros((0, 3)), a)


def test_pouring_curve():
    assert M.pouring_curve([0, 5, 10], 10).tolist() == [0.0, 0.5, 1.0]
