"""Augment benchmark: images per second of `lfd augment generate` at 640x480 on the nine one-shot
objects, against the paper's 24 h for its synthetic data (seed 003 §4) and our 100 images/s target.

    MUJOCO_GL=egl .venv/bin/python eval/bench/bench_augment.py                    # 30,000 + 3,000, all cores
    MUJOCO_GL=egl .venv/bin/python eval/bench/bench_augment.py --n 3000 --workers 1

Times the generation alone (the inputs are rendered and the objects subtracted before the
clock starts), and its CPU time per image over all processes, which a shared machine does not
inflate as it does wall time.  Prints the load average before and after.  The set is written to
a temporary folder and deleted.
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
from dataclasses import replace
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

PAPER_SECONDS = 24 * 3600      # "The whole synthetic data generation process required 24 h" (30,000 + 3,000)
PAPER_IMAGES = 33000


def _load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def _cpu() -> float:
    """CPU seconds of this process and its reaped children (the workers, once the pool is closed)."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=30000, help="training images")
    ap.add_argument("--n-test", type=int, default=3000, help="test images")
    ap.add_argument("--workers", type=int, default=len(os.sched_getaffinity(0)))
    ap.add_argument("--group", default="oneshot9", choices=("oneshot9", "blocks5"))
    args = ap.parse_args()

    from lfd.augment.config import AugmentConfig
    from lfd.augment.generate import generate_prepared
    from lfd.augment.registration import load_registration, prepare_objects
    from lfd.cli.augment import render_defaults

    cfg = replace(AugmentConfig(), n_train=args.n, n_test=args.n_test)
    with tempfile.TemporaryDirectory(prefix="bench-augment-") as tmp:
        objects = render_defaults(args.group, Path(tmp) / "inputs", 0.0)
        print(f"load average before: {_load()}  ({len(os.sched_getaffinity(0))} cores, {args.workers} workers)")
        t0 = time.perf_counter()
        prep = prepare_objects(load_registration(objects), cfg.subtract)
        t1, cpu1 = time.perf_counter(), _cpu()
        manifest = generate_prepared(prep, Path(tmp) / "set", cfg, seed=0, workers=args.workers)
        t2, cpu2 = time.perf_counter(), _cpu()
        size = sum(f.stat().st_size for f in (Path(tmp) / "set").rglob("*") if f.is_file())
        print(f"load average after:  {_load()}")
    n = args.n + args.n_test
    rate = n / (t2 - t1)
    print(f"subtraction of {len(prep.objects)} objects: {t1 - t0:.1f} s")
    print(f"generation: {n} images ({sum(c['instances'] for c in manifest['counts'].values())} objects, crops "
          f"{cfg.crop_size} px, {cfg.image_format}) in {t2 - t1:.1f} s = {rate:.0f} images/s "
          f"(target >= 100), {size / 2**30:.2f} GiB written")
    cpu_ms = 1000 * (cpu2 - cpu1) / n
    print(f"CPU time: {cpu_ms:.1f} ms per image (all processes), so {2000 / cpu_ms:.0f} images/s on 2 idle cores")
    paper_rate = PAPER_IMAGES / PAPER_SECONDS
    print(f"paper: {PAPER_IMAGES} images in 24 h = {paper_rate:.2f} images/s; this run is {rate / paper_rate:,.0f}x "
          f"faster; {PAPER_IMAGES} images here would take {PAPER_IMAGES / rate / 60:.1f} min")


if __name__ == "__main__":
    main()
