"""Circles in the plane: the exact minimal enclosing circle and least-squares circle fits.

`min_enclosing_circle` is exact in float64.  It grows a support set of at most 3 points, each
step solving the enclosing circle of <= 4 points by enumeration, until no point lies outside:
the iterative form of Welzl's algorithm.  Every step strictly grows the radius, so it
terminates, and the minimal circle of a subset that holds all points is the minimal one of all.
OpenCV's `minEnclosingCircle` only warm-starts it: its centre is right to float32, but its radius
is padded by 1e-4 of the input unit.

Per-point work is done on coordinate columns (x, y): numpy reduces a (N, 2) array along its
short axis about ten times slower.

    import numpy as np
    from lfd.geometry.circle import min_enclosing_circle, fit_circle
    pts = np.random.default_rng(0).normal(size=(1000, 2))
    centre, r, support = min_enclosing_circle(pts)        # support: indices of 2 or 3 points
    c2, r2, rms = fit_circle(np.c_[np.cos(np.arange(9)), np.sin(np.arange(9))])   # r2 == 1
"""

from __future__ import annotations

from itertools import combinations

import cv2
import numpy as np

_REL_TOL = 1e-10  # containment tolerance relative to the radius (float64 rounding of circumcentres)

# index tables of the 2- and 3-point subsets of up to 4 points, by point count
_PAIRS = {n: np.array(list(combinations(range(n), 2)), dtype=int).reshape(-1, 2) for n in range(2, 5)}
_TRIPLES = {n: np.array(list(combinations(range(n), 3)), dtype=int).reshape(-1, 3) for n in range(2, 5)}


def _mec_small(points: np.ndarray) -> tuple[np.ndarray, float, tuple[int, ...]]:
    """Exact minimal enclosing circle of <= 4 points: the smallest enclosing one among the
    diametral circles of all pairs and the circumcircles of all triples (vectorised)."""
    n = len(points)
    if n == 1:
        return points[0].copy(), 0.0, (0,)
    pairs, triples = _PAIRS[n], _TRIPLES[n]
    C = 0.5 * (points[pairs[:, 0]] + points[pairs[:, 1]])
    first = pairs[:, 0]
    if len(triples):
        a, b, c = points[triples[:, 0]], points[triples[:, 1]], points[triples[:, 2]]
        ab, ac = b - a, c - a
        det = 2.0 * (ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0])
        bb, cc = (ab * ab).sum(1), (ac * ac).sum(1)
        ok = np.abs(det) > 1e-14 * np.maximum(bb, cc)   # collinear triples have no circumcircle
        det = np.where(ok, det, 1.0)
        cen = a + np.stack([ac[:, 1] * bb - ab[:, 1] * cc, ab[:, 0] * cc - ac[:, 0] * bb], 1) / det[:, None]
        C = np.concatenate([C, cen[ok]])
        first = np.concatenate([first, triples[ok, 0]])
    diff = points[None, :, :] - C[:, None, :]
    dist = np.sqrt((diff * diff).sum(2))                # (M, n)
    r = dist[np.arange(len(C)), first]                  # every defining point lies on its circle
    encloses = (dist <= r[:, None] * (1 + _REL_TOL) + 1e-15).all(axis=1)
    m = int(np.argmin(np.where(encloses, r, np.inf)))
    on = np.flatnonzero(dist[m] >= r[m] * (1 - 1e-9) - 1e-15)  # the support: points on the circle
    return C[m], float(r[m]), tuple(on[:3].tolist())


def _check_2d(points: np.ndarray) -> np.ndarray:
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 2 or len(P) == 0:
        raise ValueError(f"need (N, 2) points with N >= 1, got shape {P.shape}")
    if not np.all(np.isfinite(P)):
        raise ValueError("points contain NaN or inf")
    return P


def min_enclosing_circle(
    points: np.ndarray, support: tuple[int, ...] | None = None, max_iter: int = 1000
) -> tuple[np.ndarray, float, tuple[int, ...]]:
    """Exact minimal enclosing circle of (N, 2) points.

    `support` (indices) warm-starts the search, e.g. with the support of a nearby problem.
    Returns (centre (2,), radius, support indices (<= 3)).
    """
    P = _check_2d(points)
    x, y = P[:, 0].copy(), P[:, 1].copy()
    if support is None:   # warm start: the 3 points farthest from OpenCV's centre (of <= 1000)
        (cx, cy), _ = cv2.minEnclosingCircle(P[:: max(1, len(P) // 1000)].astype(np.float32))
        d2 = (x - cx) ** 2 + (y - cy) ** 2
        sup: list[int] = sorted(set(np.argpartition(d2, -min(3, len(P)))[-3:].tolist()))
    else:
        sup = sorted(set(int(i) for i in support))[:3]
    centre, r, local = _mec_small(P[sup])
    sup = [sup[i] for i in local]
    for _ in range(max_iter):
        d2 = (x - centre[0]) ** 2 + (y - centre[1]) ** 2
        j = int(np.argmax(d2))
        if np.sqrt(d2[j]) <= r * (1 + _REL_TOL) + 1e-15:
            return centre, r, tuple(sup)
        cand = sup + [j]
        centre, r, local = _mec_small(P[cand])
        sup = [cand[i] for i in local]
    # only reachable through rounding cycles on near-degenerate input: stay enclosing
    return centre, float(np.sqrt(((x - centre[0]) ** 2 + (y - centre[1]) ** 2).max())), tuple(sup)


def fit_circle_algebraic(points: np.ndarray, weights: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """Kasa fit: least squares on x^2 + y^2 + D x + E y + F = 0 (linear; biased small on short arcs)."""
    P = _check_2d(points)
    w = np.ones(len(P)) if weights is None else np.asarray(weights, dtype=np.float64)
    if (w > 0).sum() < 3:
        raise ValueError("a circle needs at least 3 weighted points")
    x, y = P[:, 0], P[:, 1]
    mx, my = np.average(x, weights=w), np.average(y, weights=w)
    x, y = x - mx, y - my                                     # centred for conditioning
    A = np.stack([x, y, np.ones_like(x)])                     # (3, N)
    Aw = A * w
    sol = np.linalg.lstsq(Aw @ A.T, -(Aw @ (x * x + y * y)), rcond=None)[0]
    c = -0.5 * sol[:2]
    r2 = c @ c - sol[2]
    if not np.isfinite(r2) or r2 <= 0:
        raise ValueError("points do not define a circle (collinear?)")
    return c + (mx, my), float(np.sqrt(r2))


def fit_circle(points: np.ndarray, weights: np.ndarray | None = None, iterations: int = 20,
               tol: float = 1e-12) -> tuple[np.ndarray, float, float]:
    """Geometric circle fit: minimise sum w (|p - c| - r)^2 by Gauss-Newton from the Kasa fit.

    Returns (centre, radius, weighted rms of the radial residuals).
    """
    P = _check_2d(points)
    w = np.ones(len(P)) if weights is None else np.asarray(weights, dtype=np.float64)
    c, r = fit_circle_algebraic(P, w)
    x, y = P[:, 0], P[:, 1]
    for _ in range(iterations):
        dx, dy = x - c[0], y - c[1]
        dist = np.maximum(np.sqrt(dx * dx + dy * dy), 1e-15)
        J = np.stack([-dx / dist, -dy / dist, -np.ones_like(dist)])  # (3, N): d e / d (cx, cy, r)
        Jw = J * w
        step = np.linalg.solve(Jw @ J.T + 1e-12 * np.eye(3), -(Jw @ (dist - r)))
        c, r = c + step[:2], r + step[2]
        if np.abs(step).max() < tol * max(r, 1.0):
            break
    e = np.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2) - r
    return c, float(r), float(np.sqrt((w * e ** 2).sum() / w.sum()))
