"""Pouring metrics of the thesis's §3.3, as pure functions (numpy in, numbers out).

    from lfd.eval.metrics import poured_fraction, spillage, is_success, dtw_distance
    poured_fraction(27, 30), spillage(2, 30), is_success(27, 30), dtw_distance(a, b)

Units: fractions of the material's piece count; trajectories (N, D) in metres.
"""

from __future__ import annotations

import numpy as np

SUCCESS_SHARE = 0.75   # success: at least this share of the pieces ends in the target


def poured_fraction(in_target: int, total: int) -> float:
    """Share of the pieces in the target (§3.3.2 reached amount, as a fraction)."""
    return float(in_target) / total if total else 0.0


def spillage(spilled: int, total: int) -> float:
    """Share of the pieces outside both containers (§3.3.1, the fraction of [60])."""
    return float(spilled) / total if total else 0.0


def pouring_deviation(poured: float, expected: float) -> float:
    """Reached minus expected poured fraction (§3.3.2 pouring deviation; negative: too little)."""
    return float(poured - expected)


def is_success(in_target: int, total: int, share: float = SUCCESS_SHARE) -> bool:
    """At least `share` of the pieces landed in the target (§7: material entered the target)."""
    return total > 0 and in_target >= share * total - 1e-9


def is_clean(spilled: int) -> bool:
    """§3.3.2 'rate of successful pours': a pour without any spilled piece."""
    return spilled == 0


def pouring_curve(in_target: np.ndarray, total: int) -> np.ndarray:
    """(T,) fraction in the target over time (§3.3.2 pouring curve, poured ratio)."""
    return np.asarray(in_target, float) / max(total, 1)


def dtw_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Dynamic time warping distance (§3.3.3, [33]): the minimum over monotone alignments of the
    summed Euclidean distances, divided by the alignment's length (a mean distance, metres)."""
    a = np.asarray(a, float).reshape(len(a), -1)
    b = np.asarray(b, float).reshape(len(b), -1)
    if not len(a) or not len(b):
        raise ValueError("dtw_distance needs two non-empty trajectories")
    cost = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2).tolist()   # (N, M)
    n, m = len(a), len(b)
    inf = float("inf")
    D = [[inf] * (m + 1) for _ in range(n + 1)]   # accumulated cost
    L = [[0] * (m + 1) for _ in range(n + 1)]     # length of the best alignment so far
    D[0][0] = 0.0
    for i in range(1, n + 1):
        Di, Dp, Li, Lp, ci = D[i], D[i - 1], L[i], L[i - 1], cost[i - 1]
        for j in range(1, m + 1):
            d, l = Dp[j - 1], Lp[j - 1]          # plain floats: this double loop is the hot spot
            if Dp[j] < d:
                d, l = Dp[j], Lp[j]
            if Di[j - 1] < d:
                d, l = Di[j - 1], Li[j - 1]
            Di[j], Li[j] = ci[j - 1] + d, l + 1
    return float(D[n][m] / L[n][m])


def summarise(values: list[float]) -> dict:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], float)
    if not len(v):
        return {"n": 0}
    return {"n": int(len(v)), "mean": float(v.mean()), "std": float(v.std()), "min": float(v.min()),
            "max": float(v.max())}
