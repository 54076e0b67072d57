"""Grasp as (X, Y, M, A) from the thumb tip and the index tip, and back (paper §3.1, §3.3).

    >>> import numpy as np
    >>> from lfd.perception.grasp import tips_to_grasp, grasp_to_tips
    >>> g = tips_to_grasp(np.array([100.0, 200.0]), np.array([130.0, 160.0]))  # thumb, index (px)
    >>> g.round(4).tolist()                       # X, Y (px), M (px), A (rad)
    [115.0, 180.0, 50.0, -0.9273]
    >>> thumb, index = grasp_to_tips(g)

Conventions (pure numpy, any leading batch shape, float64 out):
- X, Y: the midpoint of the two tips, in the same units and frame as the tips (image pixels here:
  x to the right, y down, origin at the top-left pixel corner).
- M: the full distance |index - thumb| (not the half distance), same units as X, Y.
- A: the direction of the vector thumb -> index, `atan2(dy, dx)` in radians, wrapped to [-pi, pi).
  Because y points down in an image, a positive A turns *clockwise* on screen.  The order matters:
  (X, Y, M, A + pi) is the same pair of points with the roles swapped, so the mapping is one-to-one
  only because the thumb is always the first point.  Compare or average angles with `angle_diff`
  / on the circle, never with plain subtraction across the wrap.
- M = 0 (touching tips) gives A = 0; the inverse still returns the two (equal) points exactly.
- NaN tips (an absent hand) give NaN grasps and back.
"""

from __future__ import annotations

import numpy as np

THUMB_TIP = 4   # MediaPipe hand landmark indices: the two points that touch the object (§3.1)
INDEX_TIP = 8


def wrap_angle(a: np.ndarray | float) -> np.ndarray:
    """Wrap radians to [-pi, pi)."""
    a = np.asarray(a, dtype=np.float64)
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def angle_diff(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
    """Signed smallest difference a - b in radians, in [-pi, pi)."""
    return wrap_angle(np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64))


def tips_to_grasp(thumb: np.ndarray, index: np.ndarray) -> np.ndarray:
    """(..., 2) thumb tip and (..., 2) index tip -> (..., 4) grasp (X, Y, M, A)."""
    thumb = np.asarray(thumb, dtype=np.float64)
    index = np.asarray(index, dtype=np.float64)
    d = index - thumb                                           # (..., 2)
    centre = 0.5 * (thumb + index)                              # (..., 2)
    m = np.hypot(d[..., 0], d[..., 1])
    a = wrap_angle(np.arctan2(d[..., 1], d[..., 0]))
    return np.concatenate([centre, m[..., None], a[..., None]], axis=-1)


def grasp_to_tips(grasp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(..., 4) grasp (X, Y, M, A) -> ((..., 2) thumb tip, (..., 2) index tip)."""
    g = np.asarray(grasp, dtype=np.float64)
    half = 0.5 * g[..., 2:3] * np.stack([np.cos(g[..., 3]), np.sin(g[..., 3])], axis=-1)  # (..., 2)
    centre = g[..., 0:2]
    return centre - half, centre + half


def grasp_from_keypoints(keypoints_px: np.ndarray) -> np.ndarray:
    """(..., 21, 2) hand keypoints -> (..., 4) grasp from landmarks 4 (thumb tip) and 8 (index tip)."""
    k = np.asarray(keypoints_px, dtype=np.float64)
    return tips_to_grasp(k[..., THUMB_TIP, :], k[..., INDEX_TIP, :])
