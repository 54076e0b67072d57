"""Container trajectories (seed §6.1): per frame a cylinder, then velocities and rotational change.

Conventions (frame t at time t / fps; world frame, metres, radians):
- centre[t], axis[t]: the cylinder (axis signs made continuous, the first pointing up).
- Smoothing: a centred Savitzky-Golay filter (window `window` frames, polynomial `polyorder`)
  on each run of consecutive valid frames.  Its weights are symmetric, so it is zero-phase: it
  does not shift the signal in time, and it reproduces polynomials up to `polyorder` exactly.
  Runs shorter than the window use the largest odd window that fits.  Axes are smoothed as
  vectors and renormalised.
- velocity[t] = (centre[t+1] - centre[t]) * fps: the motion from frame t to t+1, i.e. action t
  (the forward difference is centred at t + 1/2).  NaN where frame t or t+1 is invalid and at
  the last frame.
- rotation_angle[t] = angle between axis[t] and axis[t+1] (rad, >= 0), rotvec[t] = the rotation
  vector of the smallest rotation taking axis[t] to axis[t+1], angular_velocity = rotvec * fps.
- tilt[t] = angle between axis[t] and world up (rad): 0 upright, pi/2 lying, > pi/2 pouring.

What a cylinder cannot observe: rotation about its own axis (a symmetric cylinder looks the same
after any spin about it), so rotvec is always perpendicular to the axis and a container's spin
(a handle swinging round) is lost; nor which end is the opening (the sign of the axis is fixed
by continuity from the first frame, assumed upright, so across a gap of invalid frames in which
the container turns by more than 90 degrees the sign, and with it tilt > 90 deg, is a guess).

    import numpy as np
    from lfd.perception.trajectories import trajectory
    t = np.arange(30) / 30.0
    centre = np.c_[0.1 * t, 0 * t, 0.8 + 0 * t]
    axis = np.c_[np.sin(t), 0 * t, np.cos(t)]
    tr = trajectory(centre, axis, np.ones(30, bool), fps=30.0)
    tr.velocity[0], tr.angular_velocity[0]       # ~(0.1, 0, 0) m/s, ~(0, 1, 0) rad/s
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd.geometry.rotations import orient_axes, rotation_vector

UP = np.array([0.0, 0.0, 1.0])


@dataclass
class Trajectory:
    fps: float
    valid: np.ndarray             # (T,) bool
    centre: np.ndarray            # (T, 3) smoothed, NaN where invalid
    axis: np.ndarray              # (T, 3) smoothed unit, NaN where invalid
    velocity: np.ndarray          # (T, 3) m/s, frame t -> t+1
    rotation_angle: np.ndarray    # (T,) rad between axis t and t+1
    rotvec: np.ndarray            # (T, 3) rad, frame t -> t+1
    angular_velocity: np.ndarray  # (T, 3) rad/s
    tilt: np.ndarray              # (T,) rad from world up

    @property
    def displacement(self) -> np.ndarray:
        """(T, 3) metres from frame t to t+1 (= velocity / fps): the action's translation."""
        return self.velocity / self.fps


def runs(valid: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) index pairs of the runs of True in a boolean array."""
    v = np.r_[False, np.asarray(valid, bool), False]
    edges = np.flatnonzero(v[1:] != v[:-1])
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def savgol(x: np.ndarray, window: int, polyorder: int) -> np.ndarray:
    """Savitzky-Golay smoothing along axis 0, as scipy.signal.savgol_filter(x, window, polyorder,
    axis=0, mode="interp"): each interior sample is the value at its centre of the least-squares
    polynomial through its window; the first and last window // 2 samples take the end windows'
    polynomials.  (Here so that perception does not import scipy.signal, 0.4 s.)"""
    x = np.asarray(x, dtype=np.float64)
    n, h = len(x), window // 2
    if window % 2 == 0 or not polyorder < window <= n:
        raise ValueError(f"savgol: need an odd window in (polyorder, len] = ({polyorder}, {n}], got {window}")
    V = np.vander(np.arange(window, dtype=np.float64) - h, polyorder + 1, increasing=True)
    H = V @ np.linalg.pinv(V)                       # (window, window): samples -> fitted values
    out = np.empty_like(x)
    windows = np.lib.stride_tricks.sliding_window_view(x, window, axis=0)   # (n - window + 1, ..., window)
    out[h:n - h] = windows @ H[h]
    out[:h] = np.tensordot(H[:h], x[:window], axes=1)
    out[n - h:] = np.tensordot(H[window - h:], x[n - window:], axes=1)
    return out


def smooth_runs(x: np.ndarray, valid: np.ndarray, window: int, polyorder: int) -> np.ndarray:
    """Centred Savitzky-Golay along axis 0 on each valid run separately; invalid rows -> NaN."""
    out = np.full(np.shape(x), np.nan)
    for a, b in runs(valid):
        n = b - a
        w = min(window, n if n % 2 else n - 1)
        if w > polyorder and w >= 3:
            out[a:b] = savgol(x[a:b], w, polyorder)
        else:
            out[a:b] = x[a:b]
    return out


def trajectory(centre: np.ndarray, axis: np.ndarray, valid: np.ndarray, fps: float,
               window: int = 9, polyorder: int = 2, up: np.ndarray = UP) -> Trajectory:
    """Smoothed trajectory of one container from per-frame cylinders (world frame)."""
    valid = np.asarray(valid, bool) & np.all(np.isfinite(centre), 1) & np.all(np.isfinite(axis), 1)
    axis = orient_axes(axis, reference=up, valid=valid)
    c = smooth_runs(np.asarray(centre, float), valid, window, polyorder)
    a = smooth_runs(axis, valid, window, polyorder)
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    pair = valid[:-1] & valid[1:]                        # frames t with t and t+1 valid
    n = len(valid)
    vel = np.full((n, 3), np.nan)
    rv = np.full((n, 3), np.nan)
    ang = np.full(n, np.nan)
    vel[:-1][pair] = (c[1:][pair] - c[:-1][pair]) * fps
    rv[:-1][pair] = rotation_vector(a[:-1][pair], a[1:][pair])
    ang[:-1][pair] = np.linalg.norm(rv[:-1][pair], axis=1)
    with np.errstate(invalid="ignore"):
        tilt = np.arccos(np.clip(a @ up, -1.0, 1.0))
    return Trajectory(fps, valid, c, a, vel, ang, rv, rv * fps, tilt)

