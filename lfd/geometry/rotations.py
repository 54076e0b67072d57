"""Axis directions over time: sign-free angles, sign continuity, rotation vectors (radians), and
the quaternion that stands a +z-aligned shape (a rerun cylinder) along an axis.

A cylinder's axis is a line direction: a and -a are the same cylinder.  `orient_axes` picks the
signs so that consecutive axes agree (and the first points along a reference, e.g. world up), so
that differences between frames are real rotations and not 180-degree flips.

    import numpy as np
    from lfd.geometry.rotations import axis_angle, orient_axes, rotation_vector
    a = orient_axes(np.array([[0, 0, 1.0], [0, 0.1, -1.0]]), reference=np.array([0, 0, 1.0]))
    rotation_vector(a[0], a[1])   # ~(-0.0997, 0, 0): a small turn about -x, not a flip
"""

from __future__ import annotations

import numpy as np


def _unit_rows(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def axis_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle (rad, in [0, pi/2]) between axis lines a and b (..., 3), ignoring their signs."""
    a, b = _unit_rows(a), _unit_rows(b)
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    return np.arctan2(cross, np.abs((a * b).sum(-1)))   # atan2: accurate for small angles too


def orient_axes(axes: np.ndarray, reference: np.ndarray | None = None,
                valid: np.ndarray | None = None) -> np.ndarray:
    """Flip axis signs (T, 3) for continuity: each valid axis agrees (dot > 0) with the previous
    valid one; the first valid one agrees with `reference` (default: kept as is).  Invalid rows
    (NaN or `valid` False) are returned unchanged."""
    out = np.array(axes, dtype=np.float64, copy=True)
    ok = np.all(np.isfinite(out), axis=1)
    if valid is not None:
        ok &= np.asarray(valid, dtype=bool)
    prev = None if reference is None else np.asarray(reference, dtype=np.float64)
    for t in np.flatnonzero(ok):
        if prev is not None and out[t] @ prev < 0:
            out[t] = -out[t]
        prev = out[t]
    return out


def rotation_vector(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation vector (..., 3) of the smallest rotation taking unit a to unit b: direction
    a x b / |a x b|, length the angle (rad).  The rotation about the axis itself is not
    observable from two directions and is taken as zero."""
    a, b = _unit_rows(a), _unit_rows(b)
    c = np.cross(a, b)
    s = np.linalg.norm(c, axis=-1, keepdims=True)
    angle = np.arctan2(s, (a * b).sum(-1, keepdims=True))
    with np.errstate(invalid="ignore", divide="ignore"):
        k = np.where(s > 1e-15, angle / s, 1.0)   # angle/sin(angle) -> 1 for small angles
    return c * k


def quat_z_to(axis: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) rotating +z onto `axis` (rerun's cylinders stand along +z)."""
    z = np.array([0.0, 0.0, 1.0])
    a = np.asarray(axis, float) / (np.linalg.norm(axis) + 1e-12)
    v, w = np.cross(z, a), 1.0 + float(z @ a)
    if w < 1e-9:
        return np.array([1.0, 0.0, 0.0, 0.0])
    q = np.array([*v, w])
    return q / np.linalg.norm(q)
