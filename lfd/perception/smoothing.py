"""Causal One-Euro smoothing of keypoint arrays, with NaN meaning "absent" (Casiez et al., CHI 2012).

    >>> import numpy as np
    >>> from lfd.perception.smoothing import OneEuroFilter, min_cutoff_for_lag
    >>> f = OneEuroFilter(min_cutoff=min_cutoff_for_lag(1.0, fps=30.0), beta=0.02)
    >>> y0 = f(np.zeros((21, 2)), t=0.0)        # first sample passes through unchanged
    >>> y1 = f(np.ones((21, 2)), t=1 / 30)      # later samples are low-passed

The filter is an exponential low-pass per point whose cutoff rises with the point's speed:
`cutoff = min_cutoff + beta * |velocity|` (velocity itself low-passed at `d_cutoff` Hz).  The last
axis of the array is one point's coordinates, so the speed is the norm over that axis (isotropic:
a diagonal motion is filtered like an axis-aligned one).

Lag: with smoothing factor alpha = r / (1 + r), r = 2 pi f_c dt, a ramp x_n = s n settles at
y_n = x_n - s (1 - alpha) / alpha = x_n - s / r.  The cutoff never falls below `min_cutoff`, so the
lag is at most 1 / (2 pi min_cutoff dt) samples for any ramp, and `min_cutoff_for_lag(k, fps)`
gives the cutoff that bounds it by k frames.  The same bound holds frame by frame for any input:
each output is a weighted mean of past inputs whose mean age obeys age_n = (1 - alpha_n)(age_n-1 + 1)
<= (1 - alpha_min) / alpha_min (`alpha` keeps the last factors so callers can check).  Being causal
it never looks ahead.

Absence: a NaN input point yields a NaN output point and forgets that point's state, so a hand
that reappears starts fresh from its first new sample instead of being dragged from a stale one.
"""

from __future__ import annotations

import math

import numpy as np


def min_cutoff_for_lag(max_lag_frames: float, fps: float) -> float:
    """Smallest One-Euro `min_cutoff` (Hz) whose ramp lag is at most `max_lag_frames` at `fps`."""
    if max_lag_frames <= 0 or fps <= 0:
        raise ValueError(f"max_lag_frames and fps must be > 0, got {max_lag_frames}, {fps}")
    return fps / (2.0 * math.pi * max_lag_frames)


def _alpha(cutoff: np.ndarray | float, dt: float) -> np.ndarray:
    r = 2.0 * np.pi * np.asarray(cutoff, dtype=np.float64) * dt
    return r / (1.0 + r)


class OneEuroFilter:
    """Stateful, causal; call once per sample with increasing times `t` in seconds."""

    def __init__(self, min_cutoff: float, beta: float, d_cutoff: float = 1.0) -> None:
        if min_cutoff <= 0 or d_cutoff <= 0 or beta < 0:
            raise ValueError(f"need min_cutoff > 0, d_cutoff > 0, beta >= 0; got {min_cutoff}, {d_cutoff}, {beta}")
        self.min_cutoff, self.beta, self.d_cutoff = float(min_cutoff), float(beta), float(d_cutoff)
        self._y: np.ndarray | None = None    # last output, NaN where the point has no state
        self._dy: np.ndarray | None = None   # last filtered velocity (units / s)
        self._t: float | None = None
        self.alpha: np.ndarray | None = None  # (..., 1) smoothing factors of the last call (1 = no smoothing)

    def reset(self) -> None:
        self._y = self._dy = self._t = None

    def __call__(self, x: np.ndarray, t: float) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        if self._y is None or self._y.shape != x.shape:
            self._y, self._dy, self._t = x.copy(), np.zeros_like(x), float(t)
            self.alpha = np.ones(x.shape[:-1] + (1,))
            return x.copy()
        dt = float(t) - self._t
        if dt <= 0:
            raise ValueError(f"timestamps must increase: got t={t} after t={self._t}")
        self._t = float(t)
        fresh = np.isnan(self._y).any(axis=-1, keepdims=True)    # (..., 1) point had no state
        dx = np.where(fresh, 0.0, (x - self._y) / dt)
        a_d = _alpha(self.d_cutoff, dt)
        self._dy = np.where(fresh, dx, a_d * dx + (1.0 - a_d) * self._dy)
        speed = np.linalg.norm(self._dy, axis=-1, keepdims=True)  # (..., 1)
        a = _alpha(self.min_cutoff + self.beta * speed, dt)
        self.alpha = np.where(fresh, 1.0, a)
        y = np.where(fresh, x, a * x + (1.0 - a) * self._y)
        self._dy = np.where(np.isnan(y), 0.0, self._dy)           # absent now: forget the velocity too
        self._y = y
        return y.copy()
