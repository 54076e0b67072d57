"""Benchmark: minimal enclosing cylinder, the seed's BFGS vs lfd's exact-circle search (not a test).

    taskset -c 0 .venv/bin/python eval/bench/bench_cylinder.py               # as reported
    taskset -c 0 .venv/bin/python eval/bench/bench_cylinder.py --clouds 40 --points 5000 --seed 1

Random clouds of N points (seeded): partial cylinder surfaces as a depth camera sees them (arc
90-360 deg, radius 2-8 cm, height 5-20 cm, noise 0.2-2 mm, random pose) and anisotropic
Gaussian and uniform blobs.  Both fits start from the same PCA axis (no hint).  Per cloud:
radius ratio new / BFGS and the time of each (the median of `--repeats` runs, robust to other
processes on a shared core); the speed ratio is median BFGS time / median new time, measured
in this one run (`new_cpu_ms_median`: the thread's CPU time, what one core spends even when
other processes share it).  The surface (least-squares) fit's time on the shells (no normals: three PCA starts) is reported
beside them.  Prints one
JSON line; `ok` says whether the claims hold (new radius never > BFGS by more than 0.5%, speed
ratio >= 10, new fit's median wall-clock time < 2 ms).  Benchmarks print, they do not assert.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

from lfd.geometry.cylinder import (
    fit_enclosing_cylinder,
    fit_enclosing_cylinder_bfgs,
    fit_surface_cylinder,
)


def random_cloud(rng: np.random.Generator, n: int) -> tuple[np.ndarray, str]:
    kind = rng.choice(["shell", "shell", "gauss", "box"])
    if kind == "shell":
        arc, r, h = rng.uniform(0.5, 2.0) * np.pi, rng.uniform(0.02, 0.08), rng.uniform(0.05, 0.2)
        th, z = rng.uniform(-arc / 2, arc / 2, n), rng.uniform(0, h, n)
        P = np.c_[r * np.cos(th), r * np.sin(th), z] + rng.normal(0, rng.uniform(2e-4, 2e-3), (n, 3))
    elif kind == "gauss":
        P = rng.normal(size=(n, 3)) * rng.uniform(0.01, 0.1, 3)
    else:
        P = rng.uniform(-1, 1, (n, 3)) * rng.uniform(0.01, 0.1, 3)
    R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return P @ R.T + rng.uniform(-1, 1, 3), str(kind)


def timed(fn, repeats: int, clock=time.perf_counter):
    times, out = [], None
    for _ in range(repeats):
        t = clock()
        out = fn()
        times.append(clock() - t)
    return out, float(np.median(times))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--clouds", type=int, default=30)
    ap.add_argument("--points", type=int, default=5000)
    ap.add_argument("--repeats", type=int, default=5, help="timing runs of the fast fits per cloud")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    ratios, t_bfgs, t_new, t_surf, t_cpu = [], [], [], [], []
    for _ in range(args.clouds):
        P, kind = random_cloud(rng, args.points)
        ref, tb = timed(lambda: fit_enclosing_cylinder_bfgs(P), 1)
        new, tn = timed(lambda: fit_enclosing_cylinder(P), args.repeats)
        _, tc = timed(lambda: fit_enclosing_cylinder(P), args.repeats, time.thread_time)
        t_cpu.append(tc)
        if kind == "shell":   # a surface fit only means something on a surface
            _, ts = timed(lambda: fit_surface_cylinder(P), 1)
            t_surf.append(ts)
        assert new.radial_distance(P).max() <= new.radius * (1 + 1e-9)   # it encloses every point
        ratios.append(new.radius / ref.radius)
        t_bfgs.append(tb), t_new.append(tn)
    ratios = np.array(ratios)
    res = {
        "clouds": args.clouds, "points": args.points, "seed": args.seed,
        "radius_ratio_max": float(ratios.max()), "radius_ratio_median": float(np.median(ratios)),
        "radius_ratio_min": float(ratios.min()),
        "bfgs_ms_median": 1e3 * float(np.median(t_bfgs)), "new_ms_median": 1e3 * float(np.median(t_new)),
        "new_ms_p90": 1e3 * float(np.percentile(t_new, 90)),
        "new_cpu_ms_median": 1e3 * float(np.median(t_cpu)),
        "speedup": float(np.median(t_bfgs) / np.median(t_new)),
        "surface_ms_median": 1e3 * float(np.median(t_surf)),
        "cpu": platform.processor() or platform.machine(),
        "affinity": sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "load_avg_1min": os.getloadavg()[0],
    }
    res["ok"] = bool(res["radius_ratio_max"] <= 1.005 and res["speedup"] >= 10 and res["new_ms_median"] < 2.0)
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
