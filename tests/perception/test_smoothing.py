"""One-Euro filter: causal, lag bounded by max_lag_frames, less jitter, NaN means absent."""

from __future__ import annotations

import numpy as np
import pytest

from lfd.perception.smoothing import OneEuroFilter, min_cutoff_for_lag

FPS = 30.0


def _run(f: OneEuroFilter, x: np.ndarray) -> np.ndarray:
    return np.stack([f(x[n], n / FPS) for n in range(len(x))])


@pytest.mark.parametrize("slope", [0.5, 5.0, 50.0])     # px per frame
@pytest.mark.parametrize("beta", [0.0, 0.02, 1.0])
def test_ramp_lags_at_most_one_frame(slope, beta):
    x = slope * np.arange(120.0)[:, None, None] * np.ones((1, 3, 2))
    y = _run(OneEuroFilter(min_cutoff_for_lag(1.0, FPS), beta), x)
    lag_frames = (x - y) / slope
    assert lag_frames.min() >= 0.0                      # causal low-pass never leads a ramp
    assert lag_frames.max() <= 1.0 + 1e-9
    if beta == 0.0:   # plain EMA: settles exactly at 1 / (2 pi f_c dt) = 1 frame
        assert lag_frames[-1].max() == pytest.approx(1.0, abs=1e-6)


def test_step_crosses_half_on_the_step_frame():
    x = np.r_[np.zeros(30), np.full(30, 100.0)][:, None]
    y = _run(OneEuroFilter(min_cutoff_for_lag(1.0, FPS), beta=0.0), x)[:, 0]
    assert y[29] == 0.0 and y[30] >= 50.0 - 1e-9 and y[31] > y[30]   # alpha_min = 0.5 at a 1-frame lag


def test_per_frame_mean_age_of_weights_is_bounded_for_any_signal():
    """age_n = (1 - alpha_n)(age_n-1 + 1) is the lag of each output; it must stay <= 1 frame."""
    rng = np.random.default_rng(0)
    x = np.cumsum(rng.normal(0, 3, size=(300, 21, 2)), axis=0) + rng.normal(0, 1, size=(300, 21, 2))
    f = OneEuroFilter(min_cutoff_for_lag(1.0, FPS), beta=0.02)
    age = np.zeros((21, 1))
    for n in range(len(x)):
        f(x[n], n / FPS)
        age = (1.0 - f.alpha) * (age + 1.0)
        assert age.max() <= 1.0 + 1e-9


def test_reduces_white_noise_as_an_ema_should():
    """beta = 0 is an EMA: output std = input std * sqrt(alpha / (2 - alpha))."""
    rng = np.random.default_rng(1)
    x = rng.normal(0, 1.0, size=(20_000, 1))
    cutoff = min_cutoff_for_lag(1.0, FPS)
    y = _run(OneEuroFilter(cutoff, beta=0.0), x)
    r = 2 * np.pi * cutoff / FPS
    alpha = r / (1 + r)
    assert y[100:].std() == pytest.approx(np.sqrt(alpha / (2 - alpha)), rel=0.05)


def test_causal_future_samples_do_not_change_the_past():
    rng = np.random.default_rng(2)
    x = rng.normal(size=(50, 4, 2))
    x2 = x.copy()
    x2[30:] += 100.0
    f = lambda: OneEuroFilter(min_cutoff_for_lag(1.0, FPS), beta=0.05)  # noqa: E731
    assert np.array_equal(_run(f(), x)[:30], _run(f(), x2)[:30])


def test_absent_points_are_nan_and_restart_fresh():
    f = OneEuroFilter(min_cutoff_for_lag(1.0, FPS), beta=0.0)
    seq = [np.array([[0.0, 0.0]]), np.array([[1.0, 1.0]]), np.full((1, 2), np.nan), np.array([[50.0, 60.0]]),
           np.array([[51.0, 61.0]])]
    out = [f(x, n / FPS) for n, x in enumerate(seq)]
    assert np.isnan(out[2]).all()
    assert np.array_equal(out[3], seq[3])            # no drag from the stale (1, 1)
    assert 50.0 < out[4][0, 0] < 51.0


def test_constant_passes_unchanged_and_bad_arguments_fail():
    f = OneEuroFilter(min_cutoff_for_lag(1.0, FPS), beta=0.1)
    x = np.full((21, 2), 123.25)
    assert all(np.array_equal(f(x, n / FPS), x) for n in range(10))
    with pytest.raises(ValueError, match="increase"):
        f(x, 0.0)
    with pytest.raises(ValueError):
        min_cutoff_for_lag(0.0, FPS)
    with pytest.raises(ValueError):
        OneEuroFilter(0.0, 0.1)
