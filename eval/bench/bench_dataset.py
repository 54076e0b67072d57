"""Dataset build speed: a 10 s, 30 fps, 640x480 RGB-D demo through `lfd dataset build`, against
lerobot writing the same frames (RGB + depth videos, no perception) in the same run.

    MUJOCO_GL=egl .venv/bin/python eval/bench/bench_dataset.py

Reports the build without and with MediaPipe hands (the build's default), each as wall time (median
and range over interleaved runs), as a ratio to the lerobot-only baseline of the same runs, and as
CPU seconds of the main process (decoding, lerobot and its encoder threads) and of the extraction
processes.  The baseline uses the build's encoder settings (lerobot's codecs, one thread per
stream).  The acceptance bar: at most 10 s (real time) on 2 cores.  Times are in-process, after
the imports (`lfd dataset build` adds ~5 CPU-s importing lerobot, torch and transformers, partly
overlapped with the extraction).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import tempfile
import time
from pathlib import Path


def lerobot_only(demo: Path, out: Path) -> float:
    """Baseline: the same images and depth through LeRobotDataset, no extraction."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from lfd import constants as C
    from lfd.datasets.build import ENCODER_THREADS, QUEUE, _wait_for_encoder
    from lfd.datasets.features import build_features, depth_encoder
    from lfd.datasets.sources import open_source

    t0 = time.perf_counter()
    src = open_source(demo)
    feats = {k: v for k, v in build_features(src.width, src.height, True).items() if k in (C.OBS_IMAGE, C.OBS_DEPTH)}
    ds = LeRobotDataset.create("bench/raw", fps=int(src.fps), features=feats, root=out, use_videos=True,
                               streaming_encoding=True, encoder_queue_maxsize=QUEUE, depth_encoder=depth_encoder(),
                               encoder_threads=ENCODER_THREADS)   # the build's setting
    for rgb, depth in src.frames():
        _wait_for_encoder(ds, QUEUE - 2)  # lerobot drops frames when its queue is full
        ds.add_frame({C.OBS_IMAGE: rgb, C.OBS_DEPTH: depth[..., None], "task": "pour"})
    ds.save_episode()
    ds.finalize()
    return time.perf_counter() - t0


def _cpu() -> tuple[float, float]:
    """CPU seconds so far of this process (its threads: lerobot's encoders) and of its reaped
    children (the extraction processes)."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime, kids.ru_utime + kids.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3, help="interleaved repetitions (machine noise is +-10%%)")
    args = ap.parse_args()
    from lfd.datasets.build import build_dataset
    from lfd.datasets.extract import ExtractOptions
    from lfd.sim.record import record_demo

    rows: dict[str, list[tuple[float, float, float]]] = {}   # what -> [(wall, main CPU, children CPU)]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        record_demo(tmp / "demo", seed=1, duration=10.0)
        for _ in range(args.runs):
            for what in ("lerobot alone", "without hands", "with hands"):
                c0, t0 = _cpu(), time.perf_counter()
                if what == "lerobot alone":
                    lerobot_only(tmp / "demo", tmp / "ds")
                else:
                    build_dataset([tmp / "demo"], tmp / "ds", "bench/lfd", opts=ExtractOptions(hands=what == "with hands"),
                                  progress=False)
                wall, c1 = time.perf_counter() - t0, _cpu()
                rows.setdefault(what, []).append((wall, c1[0] - c0[0], c1[1] - c0[1]))
                shutil.rmtree(tmp / "ds")
    base = statistics.median(r[0] for r in rows["lerobot alone"])
    print(f"10 s, 30 fps, 640x480 RGB-D demo; {args.runs} runs; {os.cpu_count()} cores; median [min-max]")
    for what, rs in rows.items():
        walls = [r[0] for r in rs]
        med = statistics.median(walls)
        print(f"{what:14s}: {med:5.2f} s [{min(walls):.2f}-{max(walls):.2f}] = {10.0 / med:.2f}x real time, "
              f"{med / base:.2f}x lerobot alone; CPU s: main {statistics.median(r[1] for r in rs):.1f}, "
              f"extraction processes {statistics.median(r[2] for r in rs):.1f}")


if __name__ == "__main__":
    main()
