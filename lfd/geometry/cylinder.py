"""Cylinders fitted to 3D points: the seed's BFGS enclosing cylinder, a faster exact one, and a
surface (least-squares) fit.  Units are those of the points (metres in lfd); frames are unchanged.

Three fits, one result type (`Cylinder`: unit axis, centre on the axis at mid-extent, radius,
height = extent of the points along the axis, residual = rms of the radial residuals |d_i| - r):

- `fit_enclosing_cylinder_bfgs`: the seed's method (§4.9, after Petitjean): PCA axis guess,
  centroid point, minimise max_i ||(p_i - c) - ((p_i - c).a) a|| over (a, c) with BFGS.  The
  objective is a max, so it is not differentiable where the farthest point changes; BFGS with
  finite differences stops early, usually above the true minimum.  Kept as the reference.
- `fit_enclosing_cylinder`: the same objective, solved as min over the axis direction (2 angles
  on the sphere, Nelder-Mead) of the exact minimal enclosing circle of the points projected on
  the plane normal to the axis (`circle.min_enclosing_circle`).  Fast because the search runs on
  the few points farthest from the axis and the result is re-checked on all points.
- `fit_surface_cylinder`: robust least squares on the radial residuals (Gauss-Newton over axis,
  axis position and radius, Tukey weights), optionally using surface normals (from a depth image)
  for the axis guess and to drop points whose normal does not face away from the axis.

Which one to use: a single depth view sees only the near side of a container.  Its enclosing
cylinder must cover every point (handle, rim, sensor noise, stray pixels), so it is biased small
where the far side is unseen and large where anything sticks out: use it as a conservative
occupancy bound (collision, clearance).  The surface fit estimates the wall itself and ignores
outliers: use it for the container's pose and size (the state of a pouring policy).

    import numpy as np
    from lfd.geometry.cylinder import fit_enclosing_cylinder, fit_surface_cylinder
    rng = np.random.default_rng(0)
    th, z = rng.uniform(0, 2 * np.pi, 2000), rng.uniform(0, 0.1, 2000)
    pts = np.c_[0.04 * np.cos(th), 0.04 * np.sin(th), z]
    print(fit_enclosing_cylinder(pts).radius, fit_surface_cylinder(pts).radius)   # ~0.04 each
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import math

import cv2
import numpy as np

from lfd.geometry.circle import fit_circle_algebraic, min_enclosing_circle

MIN_POINTS = 10


class DegeneratePointsError(ValueError):
    """The points cannot define a cylinder (too few, non-finite, collinear or planar)."""


@dataclass(frozen=True)
class Cylinder:
    axis: np.ndarray     # (3,) unit direction; its sign is arbitrary
    center: np.ndarray   # (3,) point on the axis, midway along the points' extent
    radius: float
    height: float        # extent of the points along the axis
    residual: float      # rms of the radial residuals |d_i| - radius over the fitted points
    method: str
    n_points: int
    inlier_fraction: float = 1.0
    taper: float = 0.0   # d radius / d axial coordinate (surface fit with taper; 0 for a cylinder)

    def radius_at_ends(self) -> tuple[float, float]:
        """Radii at the -axis and +axis ends (equal unless tapered)."""
        half = 0.5 * self.height * self.taper
        return self.radius - half, self.radius + half

    def radial_distance(self, points: np.ndarray) -> np.ndarray:
        return _radial_T(_cols(points), self.center, self.axis)[1]

    def axial_coordinate(self, points: np.ndarray) -> np.ndarray:
        return self.axis @ (_cols(points) - self.center[:, None])

    def transformed(self, T: np.ndarray) -> Cylinder:
        """The cylinder in another frame: p' = R p + t for the 4x4 transform T."""
        T = np.asarray(T, dtype=np.float64)
        return replace(self, axis=T[:3, :3] @ self.axis, center=T[:3, :3] @ self.center + T[:3, 3])


# Per-point work runs on (3, N) coordinate columns: numpy reduces (N, 3) along its short axis
# about ten times slower, which would dominate a 2 ms budget.

def _cols(points: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(points, dtype=np.float64).T)


def _median(x: np.ndarray) -> float:
    """The (lower) median by one partition: np.median costs ~10x more per call, and the
    robust fits call it once per iteration."""
    k = (len(x) - 1) // 2
    return float(np.partition(x, k)[k])


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _perp_basis(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing unit `a` to a right-handed orthonormal frame (scalar code:
    np.cross costs ~40 us, more than a Gauss-Newton step's arithmetic)."""
    ax, ay, az = float(a[0]), float(a[1]), float(a[2])
    if abs(ax) < 0.9:                      # e1 = a x (1, 0, 0)
        n = math.sqrt(ay * ay + az * az)
        e1 = (0.0, az / n, -ay / n)
    else:                                  # e1 = a x (0, 1, 0)
        n = math.sqrt(ax * ax + az * az)
        e1 = (-az / n, 0.0, ax / n)
    e2 = (ay * e1[2] - az * e1[1], az * e1[0] - ax * e1[2], ax * e1[1] - ay * e1[0])
    return np.array(e1), np.array(e2)


def _radial_T(XT: np.ndarray, q: np.ndarray, a: np.ndarray):
    """For columns XT (3, N): unit radial directions (3, N), distances to the axis line through q
    along a (N,), and axial coordinates (N,)."""
    w = XT - q[:, None]
    h = a @ w
    v = w - a[:, None] * h
    d = np.maximum(np.sqrt((v * v).sum(0)), 1e-15)
    return v / d, d, h


def check_points(points: np.ndarray, min_points: int = MIN_POINTS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validate a cloud for a cylinder fit.

    Returns (mean (3,), centred columns (3, N), principal directions as rows, largest first).
    Raises DegeneratePointsError naming the problem: too few, non-finite, collinear, planar.
    """
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3:
        raise DegeneratePointsError(f"need (N, 3) points, got shape {P.shape}")
    if len(P) < min_points:
        raise DegeneratePointsError(f"too few points ({len(P)} < {min_points})")
    XT = np.ascontiguousarray(P.T)
    if not np.all(np.isfinite(XT)):
        raise DegeneratePointsError("points contain NaN or inf")
    mean = XT.mean(axis=1)
    XT -= mean[:, None]
    lam, V = np.linalg.eigh(XT @ XT.T)                 # ascending variances along V's columns
    s = np.sqrt(np.maximum(lam[::-1], 0.0))             # singular values, largest first
    if s[0] <= 1e-12 or s[1] < 1e-4 * s[0]:
        raise DegeneratePointsError("points are collinear (or coincide)")
    if s[2] < 1e-4 * s[1]:
        raise DegeneratePointsError("points are planar: no curvature to fit a cylinder to")
    return mean, XT, V[:, ::-1].T


def dense_extent(s: np.ndarray, bin_width: float, min_share: float = 0.1) -> tuple[float, float]:
    """Extent of axial coordinates `s` over the run of well-filled bins around their median.

    Bins of `bin_width` holding fewer than `min_share` of the median filled bin's count end the
    run: a few stray points (a ball at the lip that happens to sit at the wall's radius) cannot
    stretch the height, while a wall seen end to end is dense everywhere.
    """
    lo, hi = float(s.min()), float(s.max())
    n_bins = max(1, int(np.ceil((hi - lo) / bin_width)))
    if n_bins < 3:
        return lo, hi
    idx = np.minimum(((s - lo) * (n_bins / (hi - lo))).astype(np.intp), n_bins - 1)
    counts = np.bincount(idx, minlength=n_bins)                # np.histogram, without its overhead
    edges = lo + (hi - lo) * np.arange(n_bins + 1) / n_bins
    dense = counts >= min_share * _median(counts[counts > 0])
    k = int(np.clip(np.searchsorted(edges, _median(s)) - 1, 0, n_bins - 1))
    a = k
    while a > 0 and dense[a - 1]:
        a -= 1
    b = k
    while b < n_bins - 1 and dense[b + 1]:
        b += 1
    inside = (s >= edges[a]) & (s <= edges[b + 1])
    return float(s[inside].min()), float(s[inside].max())


def _finish(mean: np.ndarray, XT: np.ndarray, axis: np.ndarray, point: np.ndarray, radius: float,
            method: str, inliers: np.ndarray | None = None, taper: float = 0.0,
            extent_bin: float = 0.0) -> Cylinder:
    """Cylinder from an axis line (through `point`, centred coordinates) and radius (at `point`;
    it changes by `taper` per metre along the axis): centre at mid-extent of the (inlier) points,
    radius reported there.  `extent_bin` > 0 measures the extent with `dense_extent`."""
    QT = XT if inliers is None else XT[:, inliers]
    s = axis @ (QT - point[:, None])
    lo, hi = dense_extent(s, extent_bin) if extent_bin > 0 else (float(s.min()), float(s.max()))
    mid = 0.5 * (lo + hi)
    center = point + axis * mid
    _, d, h = _radial_T(QT, center, axis)
    r_mid = radius + taper * mid
    frac = 1.0 if inliers is None else float(inliers.mean())
    rms = float(np.sqrt(np.mean((d - r_mid - taper * h) ** 2)))
    return Cylinder(axis, mean + center, float(r_mid), hi - lo, rms, method, XT.shape[1], frac, float(taper))


def with_extent_of(cyl: Cylinder, points: np.ndarray, extent_bin: float = 0.005) -> Cylinder:
    """The same axis line and wall, with centre and height set by the dense extent of `points`
    along the axis (`dense_extent`): e.g. a bottle's body gives the wall, all its points the
    height.  A taper keeps the wall: the mid radius moves with the centre."""
    s = cyl.axial_coordinate(points)
    lo, hi = dense_extent(s, extent_bin) if extent_bin > 0 else (float(s.min()), float(s.max()))
    mid = 0.5 * (lo + hi)
    return replace(cyl, center=cyl.center + cyl.axis * mid, height=hi - lo,
                   radius=float(cyl.radius + cyl.taper * mid))


# --- seed reference: BFGS on the max radial distance ---------------------------------------------

def _max_radial(theta: np.ndarray, XT: np.ndarray) -> float:
    a = theta[:3] / np.linalg.norm(theta[:3])
    return float(_radial_T(XT, theta[3:], a)[1].max())


def fit_enclosing_cylinder_bfgs(points: np.ndarray) -> Cylinder:
    """The seed's minimal enclosing cylinder (§4.9): theta0 = (PCA axis, centroid), BFGS on r."""
    from scipy.optimize import minimize   # here: its import costs 0.4 s, and only this reference needs it

    mean, XT, vt = check_points(points)   # centred: same optimum, better conditioned differences
    theta0 = np.r_[vt[0], np.zeros(3)]
    res = minimize(_max_radial, theta0, args=(XT,), method="BFGS")
    return _finish(mean, XT, _unit(res.x[:3]), res.x[3:], _max_radial(res.x, XT), "enclosing_bfgs")


# --- exact minimal enclosing circle over the axis direction --------------------------------------

def _tilt_basis(u: float, v: float, dtype=np.float64) -> np.ndarray:
    """(3, 3) rotation taking local z to a = (u, v, 1)/|.| by the smallest turn; columns b1, b2, a.

    Written with scalars: it runs once per objective evaluation, where numpy's small-array
    overhead (cross, norm) would dominate.
    """
    s = 1.0 / np.sqrt(1.0 + u * u + v * v)
    ax, ay, az = u * s, v * s, s
    k = 1.0 / (1.0 + az)
    return np.array([[1.0 - ax * ax * k, -ax * ay * k, ax],
                     [-ax * ay * k, 1.0 - ay * ay * k, ay],
                     [-ax, -ay, az]], dtype=dtype)


def _nelder_mead_2d(f, x0: tuple[float, float], step: float, xatol: float, max_evals: int = 200):
    """Plain Nelder-Mead in 2D on Python floats (scipy's wrapper costs more than our objective)."""
    pts = [x0, (x0[0] + step, x0[1]), (x0[0], x0[1] + step)]
    vals = [f(*p) for p in pts]
    evals = 3
    while evals < max_evals:
        order = sorted(range(3), key=vals.__getitem__)
        pts, vals = [pts[i] for i in order], [vals[i] for i in order]
        (bx, by), (mx, my), (wx, wy) = pts
        if max(abs(mx - bx), abs(my - by), abs(wx - bx), abs(wy - by)) < xatol:
            break
        cx, cy = 0.5 * (bx + mx), 0.5 * (by + my)
        rx, ry = 2 * cx - wx, 2 * cy - wy                        # reflection
        fr = f(rx, ry)
        evals += 1
        if fr < vals[0]:
            ex, ey = 3 * cx - 2 * wx, 3 * cy - 2 * wy            # expansion
            fe = f(ex, ey)
            evals += 1
            pts[2], vals[2] = ((ex, ey), fe) if fe < fr else ((rx, ry), fr)
        elif fr < vals[1]:
            pts[2], vals[2] = (rx, ry), fr
        else:
            kx, ky = (0.5 * (cx + rx), 0.5 * (cy + ry)) if fr < vals[2] else (0.5 * (cx + wx), 0.5 * (cy + wy))
            fk = f(kx, ky)                                        # contraction
            evals += 1
            if fk < min(fr, vals[2]):
                pts[2], vals[2] = (kx, ky), fk
            else:                                                 # shrink towards the best
                pts = [pts[0]] + [(0.5 * (bx + x), 0.5 * (by + y)) for x, y in pts[1:]]
                vals = [vals[0]] + [f(*p) for p in pts[1:]]
                evals += 2
    i = min(range(3), key=vals.__getitem__)
    return pts[i], vals[i]


def _optimise_tilt(Xl: np.ndarray, uv0: tuple[float, float], trust: float, step: float,
                   xatol: float, bound: float = np.inf) -> tuple[float, float]:
    """Axis tilt (u, v) within `trust` of `uv0` and `bound` of 0, in the local frame of the rows
    `Xl`, minimising their projected MEC radius (OpenCV's: exact centre to float32, radius + a
    1e-4 pad, which cannot move the minimiser once the points are scaled to radius ~100)."""
    Xs = (Xl * (100.0 / max(float(np.abs(Xl).max()), 1e-12))).astype(np.float32)
    u0, v0, trust2, bound2 = uv0[0], uv0[1], trust * trust, bound * bound
    mec, sqrt = cv2.minEnclosingCircle, math.sqrt

    def f(u: float, v: float) -> float:
        if (u - u0) ** 2 + (v - v0) ** 2 > trust2 or u * u + v * v > bound2:   # a small working set
            return np.inf                                                    # may run off
        s = 1.0 / sqrt(1.0 + u * u + v * v)           # the first two columns of _tilt_basis
        ax, ay, k = u * s, v * s, 1.0 / (1.0 + s)
        B = np.array((1.0 - ax * ax * k, -ax * ay * k, -ax * ay * k, 1.0 - ay * ay * k, -ax, -ay),
                     dtype=np.float32).reshape(3, 2)
        return mec(Xs @ B)[1]

    uv, _ = _nelder_mead_2d(f, uv0, step, xatol)
    return uv


def _farthest_T(XlT: np.ndarray, k: int, tilt: float = 0.0) -> np.ndarray:
    """Indices of the k points (columns of XlT, (3, N), axis = z) that can decide the enclosing
    circle for axes within `tilt` rad: ranked by distance from the projected MEC centre plus
    |z| tilt, the most a tilt can move a point's projection."""
    if k >= XlT.shape[1]:
        return np.arange(XlT.shape[1])
    (cx, cy), _ = cv2.minEnclosingCircle(np.ascontiguousarray(XlT[:2].T, dtype=np.float32))
    reach = np.sqrt((XlT[0] - cx) ** 2 + (XlT[1] - cy) ** 2) + tilt * np.abs(XlT[2])
    return np.argpartition(reach, -k)[-k:]


def fit_enclosing_cylinder(points: np.ndarray, axis_hint: np.ndarray | None = None,
                           n_start: int = 32, n_add: int = 32, step: float = 0.03,
                           xatol: float = 2e-3, trust: float = 0.3, max_rounds: int = 20,
                           restart_step: float = 0.005, resume_step: float = 0.0075,
                           start_tilt: float = 0.05, max_tilt: float | None = None) -> Cylinder:
    """Minimal enclosing cylinder: min over axis a of the exact MEC radius of the projection.

    Constraint generation: the axis tilt is searched (Nelder-Mead, `step` rad initial simplex,
    `xatol` rad tolerance, within `trust` rad per round) on a small working set of points, the
    `n_start` farthest from the start axis.  All points are then
    checked against the working set's circle and the `n_add` farthest outside join the set
    (the next round resumes with a `resume_step` simplex).  When none lies outside, the working
    set's local optimum is one of all points (the full objective is >= the working set's
    everywhere and equal there); Nelder-Mead is restarted once with a `restart_step` simplex,
    since it can stall on the kinks of a max.  The radius returned is the exact MEC radius of
    all points at the final axis (`circle.min_enclosing_circle`): it encloses every point.

    The search starts at `axis_hint`, else at the first principal direction, as the seed's
    does: the same objective from the same start ends in the same basin, lower.  A squat cloud's
    first principal direction lies across it (a full cup shell 9 cm wide and 10 cm tall), so the
    other two are tried as well when their plain enclosing circle is already smaller than that
    result.  (Starting only at the direction with the smallest circle was worse than BFGS by up
    to 9% on 1 of 150 random blobs: a small circle at the start is not a deep basin.)
    `max_tilt` (rad) keeps the axis within that angle of its start, e.g. to keep a wide bowl's
    cylinder upright rather than lying across it; 0 fixes the axis.
    """
    mean, XT, vt = check_points(points)
    opts = (n_start, n_add, step, xatol, trust, max_rounds, restart_step, resume_step, start_tilt,
            np.inf if max_tilt is None else float(np.tan(max_tilt)))   # |(u, v)| = tan(tilt)
    if axis_hint is not None:
        return _finish(mean, XT, *_enclose_from(XT, _unit(np.asarray(axis_hint, dtype=np.float64)), opts),
                       "enclosing")
    a, point, r = _enclose_from(XT, vt[0], opts)
    for other in vt[1:]:
        B = np.stack(_perp_basis(other), axis=1)
        if cv2.minEnclosingCircle((B.T @ XT).T.astype(np.float32))[1] < r:   # a better basin there
            a2, point2, r2 = _enclose_from(XT, other, opts)
            if r2 < r:
                a, point, r = a2, point2, r2
    return _finish(mean, XT, a, point, r, "enclosing")


def _enclose_from(XT: np.ndarray, a0: np.ndarray, opts) -> tuple[np.ndarray, np.ndarray, float]:
    """(axis, point on it, exact radius) of the constraint-generation search from axis a0."""
    n_start, n_add, step, xatol, trust, max_rounds, restart_step, resume_step, start_tilt, bound = opts
    F = np.stack([*_perp_basis(a0), a0], axis=1)      # columns e1, e2, a0
    if bound == 0.0:   # axis fixed: the exact MEC of the projection is the whole answer
        c, r, _ = min_enclosing_circle(np.ascontiguousarray((F[:, :2].T @ XT).T))
        return F[:, 2], F[:, :2] @ c, r
    XlT = F.T @ XT                                    # (3, N) local coordinates, start axis = z
    Xl = np.ascontiguousarray(XlT.T)                  # rows, for the working-set objective
    work = _farthest_T(XlT, n_start, start_tilt)
    uv, restarted, r_best = (0.0, 0.0), False, np.inf
    for k in range(max_rounds):
        uv = _optimise_tilt(Xl[work], uv, trust, step if k == 0 else restart_step if restarted else resume_step,
                            xatol, bound)
        R = _tilt_basis(*uv)
        YT = R[:, :2].T @ XlT                         # (2, N) projection on the normal plane
        (cx, cy), _ = cv2.minEnclosingCircle(np.ascontiguousarray(YT[:, work].T, dtype=np.float32))
        d = np.sqrt((YT[0] - cx) ** 2 + (YT[1] - cy) ** 2)
        r_w = float(d[work].max())
        out = np.flatnonzero(d > r_w * (1 + 1e-7))
        if len(out):
            work = np.union1d(work, out[np.argsort(d[out])[-n_add:]])
            restarted = False
        elif restarted and r_w >= r_best * (1 - 1e-5):
            break   # a fresh simplex found nothing better: converged
        else:       # Nelder-Mead can stall on the kinks of a max: restart it once
            restarted, r_best = True, min(r_w, r_best)
    sup = tuple(work[np.argsort(d[work])[-3:]].tolist())
    c, r, _ = min_enclosing_circle(np.ascontiguousarray(YT.T), support=sup)   # exact, all points
    return F @ R[:, 2], F @ (R[:, :2] @ c), r


# --- surface fit: robust least squares on radial residuals ---------------------------------------

TUKEY_C = 4.685  # Tukey biweight constant: 95% efficiency under Gaussian noise


def _tukey(e: np.ndarray, scale: float) -> np.ndarray:
    u = e / (TUKEY_C * scale)
    return np.where(np.abs(u) < 1.0, (1.0 - u * u) ** 2, 0.0)


def normals_axis(normals: np.ndarray, n_pairs: int = 64, tol: float = 0.1, seed: int = 0) -> np.ndarray:
    """Axis guess from surface normals (N, 3): wall normals are all perpendicular to the axis.

    RANSAC: the cross product of two wall normals is the axis.  Of `n_pairs` random pairs, the
    candidate whose perpendicular normals (|n . a| < `tol`) spread most wins: the middle
    eigenvalue of their scatter, since a wall's normals fan out round the axis while a base or
    rim seen face-on (all normals alike, and all perpendicular to any axis across it) has one
    direction only.  It is refined as the direction of least spread of its perpendicular
    normals (smallest eigenvector of sum n n^T).  A plain eigenvector of all normals fails when
    a base fills the view.
    """
    NT = _cols(normals)
    NT = NT[:, np.all(np.isfinite(NT), axis=0) & np.any(NT != 0, axis=0)]
    n = NT.shape[1]
    if n < MIN_POINTS:
        raise DegeneratePointsError(f"too few finite normals ({n})")
    rng = np.random.default_rng(seed)
    i, j = rng.integers(0, n, (2, n_pairs))
    A = np.cross(NT[:, i].T, NT[:, j].T)                      # (P, 3) candidate axes
    norm = np.linalg.norm(A, axis=1)
    A = A[norm > 0.2] / norm[norm > 0.2, None]                # pairs ~parallel say nothing
    if len(A) == 0:
        return np.linalg.eigh(NT @ NT.T)[1][:, 0]
    sub = NT[:, :: max(1, n // 500)]                          # (3, M)
    perp = (np.abs(A @ sub) < tol).astype(np.float64)         # (P, M)
    outer = (sub[:, None, :] * sub[None, :, :]).reshape(9, -1)  # (9, M) n n^T per normal
    S = (perp @ outer.T).reshape(-1, 3, 3)                    # (P, 3, 3) scatter of each set
    a = A[int(np.argmax(np.linalg.eigvalsh(S)[:, 1]))]
    wall = NT[:, np.abs(a @ NT) < 2 * tol]
    return np.linalg.eigh(wall @ wall.T)[1][:, 0] if wall.shape[1] >= MIN_POINTS else a


def _gn_step(XT, q, a, r, k, vhat, d, h, wts, taper):
    """One damped Gauss-Newton step on e_i = |P_perp(x_i - q)| - (r + k h_i) over (q in the
    normal plane, tilt of a, r[, k]), from the radial geometry (vhat, d, h) at (q, a).
    Tilting a by t along e1 changes d by -h (vhat.e1) t and h by d (vhat.e1) t."""
    e1, e2 = _perp_basis(a)
    g1, g2 = e1 @ vhat, e2 @ vhat
    lever = h + k * d
    cols = [-g1, -g2, -lever * g1, -lever * g2, -np.ones_like(d)] + ([-h] if taper else [])
    JT = np.stack(cols)                                       # (5 or 6, N): d e / d params
    JW = JT * wts
    A = JW @ JT.T
    step = np.linalg.solve(A + 1e-9 * np.diag(np.diag(A) + 1e-12), -(JW @ (d - r - k * h)))
    k2 = k + step[5] if taper else k
    return q + step[0] * e1 + step[1] * e2, _unit(a + step[2] * e1 + step[3] * e2), r + step[4], k2, step


def _centre_from_normals(Y: np.ndarray, M: np.ndarray, iterations: int = 3) -> np.ndarray:
    """Axis position on the normal plane: the least-squares meeting point of the normal lines
    {p - t n}.  Every wall normal passes through the axis whatever the wall's radius, so a
    bottle's body and neck agree (Kasa's circle fit is pulled off by the mixed radii).  Lines
    are weighted by |n_2d|^2 (normals along the axis say nothing) and, after the first pass,
    down-weighted by their distance from the estimate (Cauchy, scale = median distance)."""
    L2 = (M * M).sum(0)
    ok = L2 > 1e-6
    Y, M, w = Y[:, ok], M[:, ok] / np.sqrt(L2[ok]), L2[ok]
    c = Y.mean(axis=1)
    for _ in range(iterations):
        A = np.array([[np.sum(w * (1 - M[0] ** 2)), -np.sum(w * M[0] * M[1])],
                      [-np.sum(w * M[0] * M[1]), np.sum(w * (1 - M[1] ** 2))]])
        # (I - n n^T) p summed: p - n (n . p)
        npd = (M * Y).sum(0)
        b = np.array([np.sum(w * (Y[0] - M[0] * npd)), np.sum(w * (Y[1] - M[1] * npd))])
        if abs(np.linalg.det(A)) < 1e-12 * max(np.trace(A), 1e-30) ** 2:
            break   # parallel normals (a flat patch): keep the last estimate
        c = np.linalg.solve(A, b)
        D = Y - c[:, None]
        dist = np.abs(D[0] * M[1] - D[1] * M[0])             # distance of c from each line
        w = L2[ok] / (1.0 + (dist / max(_median(dist), 1e-9)) ** 2)
    return c


def _radius_mode(d: np.ndarray, min_scale: float) -> float:
    """Most common distance from the axis (histogram, bins of 2 `min_scale`, 3-bin smoothing):
    the wall that most points lie on.  Kasa's radius or the median would settle between a
    bottle's body and its neck, or between a mug's wall and its handle."""
    width = 2.0 * min_scale
    hi = float(np.percentile(d, 99))
    n = int(min(max(hi / width, 3), 1000))
    idx = (d * (n / hi)).astype(np.intp)
    counts = np.bincount(idx[idx < n], minlength=n)
    edges = hi * np.arange(n + 1) / n
    smooth = np.convolve(counts, np.ones(3), mode="same")
    i = int(np.argmax(smooth))
    return float(0.5 * (edges[i] + edges[i + 1]))


def _initial_line(XT, NT, a, min_scale):
    """(q, r) for an initial axis direction a: the axis position from the normal lines (or a
    Kasa circle without normals) and the modal radius."""
    e1, e2 = _perp_basis(a)
    Y = np.stack([e1 @ XT, e2 @ XT])                          # (2, N) on the normal plane
    if NT is not None:   # an initial guess: 500 lines are plenty
        step = max(1, Y.shape[1] // 500)
        c2 = _centre_from_normals(Y[:, ::step], np.stack([e1 @ NT[:, ::step], e2 @ NT[:, ::step]]))
    else:
        c2, _ = fit_circle_algebraic(np.ascontiguousarray(Y.T))
    q = c2[0] * e1 + c2[1] * e2
    return q, _radius_mode(_radial_T(XT, q, a)[1], min_scale)


def _surface_from(XT, NT, a, min_scale, cos_gate, iterations, taper, start=None, keep=None):
    """IRLS Gauss-Newton from an initial axis (or `start` = (q, a, r)): each iteration
    re-weights (Tukey, MAD scale, normal gate, the `keep` mask) and takes one Gauss-Newton step,
    halved while it raises the weighted cost.  Returns (q, a, r, k, inlier mask, final scale)."""
    if start is None:
        q, r = _initial_line(XT, NT, a, min_scale)
    else:
        q, a, r = start
    vhat, d, h = _radial_T(XT, q, a)
    k = 0.0
    wts = np.ones(XT.shape[1])
    for _ in range(iterations):
        e = d - r - k * h
        ae = np.abs(e[wts > 0])
        scale = max(1.4826 * _median(ae[:: max(1, len(ae) // 500)]), min_scale)  # MAD
        wts = _tukey(e, scale)
        if NT is not None:   # a wall point's normal faces away from the axis; inner walls face in
            wts = np.where((NT * vhat).sum(0) >= cos_gate, wts, 0.0)
        if keep is not None:
            wts = np.where(keep, wts, 0.0)
        if np.count_nonzero(wts) < MIN_POINTS:
            raise DegeneratePointsError("too few points agree on one cylinder surface")
        cost = float(wts @ (e * e))
        q2, a2, r2, k2, step = _gn_step(XT, q, a, r, k, vhat, d, h, wts, taper)
        for _ in range(6):
            vhat2, d2, h2 = _radial_T(XT, q2, a2)
            if float(wts @ ((d2 - r2 - k2 * h2) ** 2)) <= cost * (1 + 1e-12):
                break
            step = 0.5 * step
            q2, a2, r2, k2 = 0.5 * (q + q2), _unit(a + 0.5 * (a2 - a)), 0.5 * (r + r2), 0.5 * (k + k2)
        q, a, r, k, vhat, d, h = q2, a2, r2, k2, vhat2, d2, h2
        if np.abs(step).max() < 1e-1 * min_scale:   # well below the noise floor
            break
    return q, a, r, k, wts > 0, scale


def _slice_circle(xy: np.ndarray, min_scale: float = 5e-4) -> tuple[np.ndarray, float, float, float]:
    """Robust circle through 2D points (algebraic fit, Tukey re-weighted): centre, radius, weight,
    the residuals' robust scale (the depth's noise)."""
    w = np.ones(len(xy))
    c, r, scale = xy.mean(0), 0.0, min_scale
    for _ in range(5):
        A = np.c_[2 * xy, np.ones(len(xy))]
        sol = np.linalg.lstsq(A * w[:, None], (xy * xy).sum(1) * w, rcond=None)[0]
        c, r = sol[:2], float(np.sqrt(max(sol[2] + sol[:2] @ sol[:2], 1e-12)))
        e = np.linalg.norm(xy - c, axis=1) - r
        scale = max(1.4826 * float(np.median(np.abs(e))), min_scale)
        w = _tukey(e, scale)
    return c, r, float(w.sum()), scale


def _group_medians(b: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per group of integer labels `b`: the groups (ascending), their sizes, np.median of their
    `x` (bit for bit: the middle value or the mean of the two) and the position of each element's
    group.  One sort for all groups, where a loop of np.median costs ~20 us a call."""
    order = np.lexsort((x, b))
    bs, xs = b[order], x[order]
    starts = np.flatnonzero(np.r_[True, bs[1:] != bs[:-1]])
    counts = np.diff(np.r_[starts, len(bs)])
    med = (xs[starts + (counts - 1) // 2] + xs[starts + counts // 2]) / 2
    return bs[starts], counts, med, np.searchsorted(bs[starts], b)


def _radius_steps(XT, q, a, min_tol: float, thick: float, min_slice: int) -> bool:
    """Whether the median radial distance of slices along the axis departs from a line (in the
    slice's position) by more than the slices' spread (at least `min_tol`)."""
    _, d, h = _radial_T(XT, q, a)
    b = np.floor((h - h.min()) / thick).astype(np.int64)
    groups, ns, meds, at = _group_medians(b, d)
    _, _, mads, _ = _group_medians(b, np.abs(d - meds[at]))
    full = ns >= min_slice
    if np.count_nonzero(full) < 4:
        return False
    x, meds, ns = groups[full].astype(float), meds[full], ns[full]
    line = np.polyval(np.polyfit(x, meds, 1, w=np.sqrt(ns)), x)
    return bool(np.abs(meds - line).max() > max(1.4826 * float(np.median(mads[full])), min_tol))


def _body_of_revolution(XT, q, a, min_tol: float = 0.002, thick: float = 0.01, min_slice: int = 30,
                        rounds: int = 4):
    """For a wall whose radius steps along the axis (a bottle's shoulder and neck): the axis as the
    line through the centres of circles fitted to slices of `thick` metres (every slice of a solid
    of revolution is centred on it, whatever its radius), and the points of the body, the heaviest
    run of slices of one radius, at one end, the others narrower.  None when the slices' radii
    follow one line within the tolerance (twice the slices' noise scale, at least `min_tol`: a
    cylinder or a frustum, whose wall fit stands) or when no such body is there (a mug's handle
    widens its middle).  A first look at the radial distances' medians per slice about the given
    axis spares the circle fits where the wall is one cylinder or frustum (nearly always)."""
    if not _radius_steps(XT, q, a, min_tol, thick, min_slice):
        return None
    for _ in range(rounds):
        e1 = _unit(np.cross(a, [1.0, 0, 0]) if abs(a[0]) < 0.9 else np.cross(a, [0, 1.0, 0]))
        e2 = np.cross(a, e1)
        R = XT - q[:, None]
        h = a @ R
        b = np.floor((h - h.min()) / thick).astype(np.int64)
        rows = []
        for j in np.unique(b):
            m = b == j
            if m.sum() >= min_slice:
                c, r, w, sc = _slice_circle(np.c_[e1 @ R[:, m], e2 @ R[:, m]])
                rows.append((j, q + (h.min() + (j + 0.5) * thick) * a + c[0] * e1 + c[1] * e2, r, w, sc))
        if len(rows) < 4:
            return None
        C, W = np.array([x[1] for x in rows]), np.array([x[3] for x in rows])
        mid = (C * W[:, None]).sum(0) / W.sum()
        a2 = np.linalg.svd((C - mid) * np.sqrt(W)[:, None], full_matrices=False)[2][0]
        q, a = mid, (a2 if a2 @ a > 0 else -a2)
    hs, rs = np.array([x[0] for x in rows], float), np.array([x[2] for x in rows])
    tol = max(2.0 * float(np.median([x[4] for x in rows])), min_tol)
    line = np.polyval(np.polyfit(hs, rs, 1, w=np.sqrt(W)), hs)
    if np.abs(rs - line).max() <= tol:
        return None
    runs, cur = [], [0]                # consecutive slices within tol of their run's median radius
    for i in range(1, len(rows)):
        if rows[i][0] == rows[cur[-1]][0] + 1 and abs(rs[i] - np.median(rs[cur])) <= tol:
            cur.append(i)
        else:
            runs.append(cur)
            cur = [i]
    runs.append(cur)
    best = max(runs, key=lambda run: W[run].sum())
    rest = [i for i in range(len(rows)) if i not in best]
    at_an_end = best[0] == 0 or best[-1] == len(rows) - 1
    if len(best) < 2 or not rest or not at_an_end or np.median(rs[rest]) > np.median(rs[best]) - tol:
        return None                    # not a body narrowing to a neck (a handle widens a mug's middle)
    return q, a, np.isin(b, [rows[i][0] for i in best])


def fit_surface_cylinder(points: np.ndarray, normals: np.ndarray | None = None,
                         axis_hint: np.ndarray | None = None, min_scale: float = 5e-4,
                         max_normal_angle_deg: float = 60.0, iterations: int = 25,
                         max_radius: float = 1.0, taper: bool = False, min_taper: float = 0.15,
                         extent_bin: float = 0.005) -> Cylinder:
    """Robust least-squares cylinder through the points (the wall surface), axis and radius free.

    Minimises sum_i w_i (|P_perp(p_i - q)| - r)^2 by Gauss-Newton over the axis line and r.
    Axis guesses: `axis_hint`, else the normals' axis (`normals_axis`), else each principal
    direction (the one with fewest off-surface points wins).  Tukey weights with scale
    max(1.4826 MAD, `min_scale` metres) reject outliers (material, a handle, a neck); with
    `normals` (N, 3), points whose normal is more than `max_normal_angle_deg` from the outward
    radial direction get weight 0 (inner walls, rims, bases).  With `taper`, the radius may vary
    linearly along the axis (a frustum: bowls); `radius` is then the one at mid-height and
    `taper` its slope; a slope below `min_taper` (8.5 deg of wall lean for 0.15) is taken as
    noise (a mug's silhouette edges) and the fit is redone as a straight cylinder.  The height is the inliers' dense extent (`dense_extent`, bins of
    `extent_bin` metres).  `inlier_fraction` reports the share of points kept.
    """
    mean, XT, vt = check_points(points)
    NT = None
    if normals is not None:
        N = np.asarray(normals, dtype=np.float64)
        if N.shape != (XT.shape[1], 3):
            raise ValueError(f"normals shape {N.shape} differs from points shape {(XT.shape[1], 3)}")
        NT = np.nan_to_num(_cols(N))   # a NaN normal becomes 0 and fails the gate: weight 0
    if axis_hint is not None:
        starts = [_unit(np.asarray(axis_hint, dtype=np.float64))]
    elif NT is not None:
        starts = [normals_axis(NT.T)]
    else:
        starts = list(vt)
    cos_gate = float(np.cos(np.radians(max_normal_angle_deg)))
    fits = [_surface_from(XT, NT, a0, min_scale, cos_gate, iterations, taper) for a0 in starts]
    if len(fits) > 1:   # compare starts by their robust cost at one common scale
        scale = min(f[5] for f in fits)

        def robust_cost(f):
            _, d, h = _radial_T(XT, f[0], f[1])
            return float(np.sum(1.0 - _tukey(d - f[2] - f[3] * h, scale)))
        fits.sort(key=robust_cost)
    q, a, r, k, inl, scale = fits[0]
    if taper and abs(k) < min_taper:   # no real slope: refit as a straight cylinder from here
        q, a, r, k, inl, scale = _surface_from(XT, NT, a, min_scale, cos_gate, iterations, False, (q, a, r))
    body = _body_of_revolution(XT, q, a)
    if body is not None:               # a neck or shoulder: the body's wall, on the slices' axis
        try:
            q, a, r, k, inl, _ = _surface_from(XT, NT, body[1], min_scale, cos_gate, iterations, bool(k),
                                               (body[0], body[1], r), body[2])
        except DegeneratePointsError:
            pass
    extent = float(np.ptp(vt[0] @ XT))
    if not (0 < r < max_radius) or r > 50 * extent or abs(k) > 2.0:
        raise DegeneratePointsError(f"surface fit radius {r:.3g} is implausible (no curvature?)")
    return _finish(mean, XT, a, q, r, "surface", inliers=inl, taper=k, extent_bin=extent_bin)
