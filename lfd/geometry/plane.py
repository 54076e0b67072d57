"""Planes n . p + d = 0 (n unit): least squares and RANSAC fits, signed distances.

    import numpy as np
    from lfd.geometry.plane import ransac_plane
    rng = np.random.default_rng(0)
    pts = np.c_[rng.uniform(-1, 1, (500, 2)), np.zeros(500)]
    plane, inliers = ransac_plane(pts, threshold=0.005, rng=rng)   # plane.normal ~ (0, 0, +-1)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Plane:
    normal: np.ndarray  # (3,) unit
    offset: float       # d in n . p + d = 0, metres

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance (metres), positive on the side the normal points to."""
        return np.asarray(points, dtype=np.float64) @ self.normal + self.offset

    def flipped(self) -> Plane:
        return Plane(-self.normal, -self.offset)

    def oriented_towards(self, point: np.ndarray) -> Plane:
        """The same plane with its normal pointing to the side that holds `point`."""
        return self if float(self.distance(np.asarray(point)[None])[0]) >= 0 else self.flipped()


def fit_plane_lsq(points: np.ndarray) -> Plane:
    """Total least squares plane: normal = smallest principal direction of the centred points."""
    P = np.asarray(points, dtype=np.float64)
    if len(P) < 3:
        raise ValueError(f"a plane needs at least 3 points, got {len(P)}")
    c = P.mean(axis=0)
    _, s, vt = np.linalg.svd(P - c, full_matrices=False)
    if s[1] < 1e-9 * max(s[0], 1e-12):
        raise ValueError("points are collinear; a plane is not defined")
    n = vt[2]
    return Plane(n, float(-n @ c))


def ransac_plane(
    points: np.ndarray,
    threshold: float,
    iterations: int = 200,
    rng: np.random.Generator | None = None,
    normal_hint: np.ndarray | None = None,
    max_angle_deg: float = 90.0,
) -> tuple[Plane, np.ndarray]:
    """RANSAC plane (inlier band +-threshold metres), refined by least squares on the inliers.

    With `normal_hint`, candidate planes whose normal is more than `max_angle_deg` from it are
    skipped (e.g. keep the table, not a wall).  Returns (plane, inlier mask).  All candidate
    planes are scored in one vectorised step.
    """
    P = np.asarray(points, dtype=np.float64)
    if len(P) < 3:
        raise ValueError(f"RANSAC needs at least 3 points, got {len(P)}")
    rng = rng if rng is not None else np.random.default_rng(0)
    idx = rng.integers(0, len(P), size=(iterations, 3))
    a, b, c = P[idx[:, 0]], P[idx[:, 1]], P[idx[:, 2]]
    n = np.cross(b - a, c - a)                         # (I, 3)
    norm = np.linalg.norm(n, axis=1)
    ok = norm > 1e-12
    n[ok] /= norm[ok, None]
    if normal_hint is not None:
        hint = np.asarray(normal_hint, float) / np.linalg.norm(normal_hint)
        ok &= np.abs(n @ hint) >= np.cos(np.radians(max_angle_deg))
    if not ok.any():
        raise ValueError("no RANSAC sample gave a plane (degenerate points or no plane near the hint)")
    n, a = n[ok], a[ok]
    d = -np.einsum("ij,ij->i", n, a)
    counts = (np.abs(P @ n.T + d) < threshold).sum(axis=0)  # (I,) inliers per candidate
    best = int(np.argmax(counts))
    inliers = np.abs(P @ n[best] + d[best]) < threshold
    plane = fit_plane_lsq(P[inliers])
    inliers = np.abs(plane.distance(P)) < threshold
    return plane, inliers
