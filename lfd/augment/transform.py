"""Random similarity transforms of a cut-out, applied identically to its pixels and its points.

    import numpy as np
    from lfd.augment.transform import Similarity, fit, warp, apply_points
    sim = Similarity(angle=0.5, scale=0.9, flip_h=True, flip_v=False)
    A, size = fit(sim.linear, (40, 20))          # (2, 3) patch -> output patch, (w, h) of the output
    out = warp(rgba, A, size)                    # (h', w', 4)
    tips = apply_points(A, tips)                 # the same map for the grasp points

Coordinates are continuous pixels with the origin at the top-left corner of the top-left pixel
(pixel (i, j) covers [i, i+1) x [j, j+1)), as grasp labels and YOLO boxes.  OpenCV's warpAffine
puts pixel centres at integers, so `cv2_matrix` shifts by half a pixel on both sides; this is the
whole reason grasp points can move exactly as the pixels do.

A transform maps a patch point p to  q = L (p - c) + c'  with  L = R(angle) s F:  F = diag(fx, fy)
(fx = -1 mirrors left-right, fy = -1 top-bottom), s the scale, R the rotation (with y down, a
positive angle turns clockwise on screen), c the patch centre and c' the centre of an output patch
just large enough for the whole turned patch (plus a pixel for the interpolated fringe).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PAD = 1   # px around the turned patch: bilinear interpolation bleeds half a pixel past the edge


@dataclass(frozen=True)
class Similarity:
    angle: float      # radians
    scale: float
    flip_h: bool
    flip_v: bool

    @property
    def linear(self) -> np.ndarray:
        """(2, 2) L = R s F."""
        c, s = math.cos(self.angle), math.sin(self.angle)
        F = np.diag([-1.0 if self.flip_h else 1.0, -1.0 if self.flip_v else 1.0])
        return self.scale * np.array([[c, -s], [s, c]]) @ F


def sample_similarity(rng: np.random.Generator, rotation_deg, scale, p_flip_h: float, p_flip_v: float) -> Similarity:
    """Draw one transform: uniform angle and scale in their ranges, independent flips (4 draws, fixed order)."""
    angle = math.radians(rng.uniform(*rotation_deg))
    s = rng.uniform(*scale)
    fh, fv = rng.random() < p_flip_h, rng.random() < p_flip_v
    return Similarity(angle, float(s), bool(fh), bool(fv))


def fit(linear: np.ndarray, size: tuple[int, int]) -> tuple[np.ndarray, tuple[int, int]]:
    """The (2, 3) affine map of a (w, h) patch under `linear` into its own output patch, and that size."""
    w, h = size
    c = np.array([w / 2, h / 2])
    corners = (np.array([[0, 0], [w, 0], [0, h], [w, h]], float) - c) @ linear.T   # (4, 2)
    lo, hi = corners.min(0), corners.max(0)
    out = (int(math.ceil(hi[0] - lo[0])) + 2 * PAD, int(math.ceil(hi[1] - lo[1])) + 2 * PAD)
    c_out = np.array(out, float) / 2
    return np.hstack([linear, (c_out - linear @ c)[:, None]]), out


def apply_points(A: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(N, 2) points -> A applied (corner-origin coordinates in, and out)."""
    return np.asarray(points, float) @ A[:, :2].T + A[:, 2]


def cv2_matrix(A: np.ndarray) -> np.ndarray:
    """The same map for OpenCV (pixel centres at integers): q_c = L p_c + (L 0.5 + t - 0.5)."""
    L, t = A[:, :2], A[:, 2]
    return np.hstack([L, (L @ np.array([0.5, 0.5]) + t - 0.5)[:, None]])


def warp(rgba: np.ndarray, A: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Warp a (h, w, C) uint8 patch into a size=(w', h') patch; outside pixels are transparent zeros."""
    import cv2

    return cv2.warpAffine(rgba, cv2_matrix(A), size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                          borderValue=0)


def shift(A: np.ndarray, dx: float, dy: float) -> np.ndarray:
    """A followed by a translation."""
    out = A.copy()
    out[:, 2] += (dx, dy)
    return out
