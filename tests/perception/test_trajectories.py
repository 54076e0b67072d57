"""Trajectories (seed §6.1): zero-phase smoothing, velocities, rotational change."""

import numpy as np
import pytest

from lfd.perception.trajectories import runs, smooth_runs, trajectory

FPS = 30.0


def test_savgol_is_zero_phase_and_keeps_quadratics():
    t = np.arange(61) / FPS
    pulse = np.exp(-((t - 1.0) / 0.2) ** 2)
    sm = smooth_runs(pulse[:, None], np.ones(61, bool), 9, 2)[:, 0]
    assert int(np.argmax(sm)) == int(np.argmax(pulse)) == 30      # the peak does not move
    # symmetric weights: a time-reversed input gives the time-reversed output
    np.testing.assert_allclose(smooth_runs(pulse[::-1, None], np.ones(61, bool), 9, 2)[::-1, 0], sm,
                               atol=1e-12)
    quad = 0.3 + 0.2 * t - 0.5 * t ** 2
    np.testing.assert_allclose(smooth_runs(quad[:, None], np.ones(61, bool), 9, 2)[:, 0], quad, atol=1e-12)


def test_runs_are_smoothed_separately():
    valid = np.array([1, 1, 1, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 1], bool)
    assert runs(valid) == [(0, 3), (4, 13), (15, 16)]
    x = np.where(valid, np.arange(16.0), 1e6)[:, None]             # garbage where invalid
    out = smooth_runs(x, valid, 9, 2)[:, 0]
    assert np.isnan(out[[3, 13, 14]]).all()
    np.testing.assert_allclose(out[valid], np.arange(16.0)[valid], atol=1e-9)   # a line survives


def test_linear_motion_and_steady_tilt():
    n = 45
    t = np.arange(n) / FPS
    centre = np.c_[0.2 * t, -0.1 * t, 0.8 + 0.0 * t]
    theta = 1.2 * t                                                 # tilt at 1.2 rad/s about +y
    axis = np.c_[np.sin(theta), np.zeros(n), np.cos(theta)]
    axis[5] *= -1                                                   # a sign flip of the fit
    tr = trajectory(centre, axis, np.ones(n, bool), FPS)
    np.testing.assert_allclose(tr.velocity[:-1], np.broadcast_to([0.2, -0.1, 0.0], (n - 1, 3)), atol=1e-9)
    np.testing.assert_allclose(tr.displacement[:-1], tr.velocity[:-1] / FPS)
    # smoothing sin/cos with a quadratic fit over 9 frames (0.36 rad of turn) is exact to third
    # order, ~(0.36)^3 / 48 ~ 1e-3; the 4 frames at each end use a one-sided fit: checked looser
    inner = slice(4, n - 5)
    np.testing.assert_allclose(tr.angular_velocity[inner], np.broadcast_to([0, 1.2, 0], (n - 9, 3)), atol=2e-3)
    np.testing.assert_allclose(tr.angular_velocity[:-1, 1], 1.2, atol=1e-2)
    np.testing.assert_allclose(tr.rotation_angle[inner], 1.2 / FPS, rtol=2e-3)
    np.testing.assert_allclose(tr.tilt, theta, atol=2e-3)
    assert np.isnan(tr.velocity[-1]).all() and np.isnan(tr.rotation_angle[-1])


def test_invalid_frames_break_differences():
    n = 20
    centre = np.c_[np.arange(n) * 0.01, np.zeros(n), np.zeros(n)]
    axis = np.tile([0, 0, 1.0], (n, 1))
    valid = np.ones(n, bool)
    valid[7] = False
    centre[7] = np.nan
    tr = trajectory(centre, axis, valid, FPS, window=5)
    assert np.isnan(tr.velocity[6]).all() and np.isnan(tr.velocity[7]).all()
    assert tr.velocity[5, 0] == pytest.approx(0.3) and tr.velocity[8, 0] == pytest.approx(0.3)
    assert np.all(tr.tilt[valid] < 1e-12)


def test_savgol_equals_scipy_interp_mode():
    from scipy.signal import savgol_filter

    from lfd.perception.trajectories import savgol

    rng = np.random.default_rng(0)
    for n, w, p in [(3, 3, 1), (9, 9, 2), (10, 5, 2), (301, 9, 2), (40, 7, 3)]:
        x = rng.normal(size=(n, 3))
        np.testing.assert_allclose(savgol(x, w, p), savgol_filter(x, w, p, axis=0, mode="interp"), atol=1e-12)
    with pytest.raises(ValueError, match="odd window"):
        savgol(np.zeros((5, 3)), 4, 2)
