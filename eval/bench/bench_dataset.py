"""Dataset build speed: a 10 s, 30 fps, 640x480 RGB-D demo through `lfd dataset build`, against
lerobot writing the same frames (RGB + depth videos, no perception) in the same run.

    MUJOCO_GL=egl .venv/bin/python eval/bench/bench_dataset.py

Reports the build without and with MediaPipe hands (the build's default), each as wall time and as
a ratio to the lerobot-only baseline of the same run (same encoder settings as the build: lerobot's
codecs, one thread per stream).  The acceptance bar: at most 10 s (real time)
on 2 cores.
"""

from __future__ import annotations

import argparse
import shutil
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


def main() -> None:
    argparse.ArgumentParser(description=__doc__).parse_args()
    from lfd.datasets.build import build_dataset
    from lfd.datasets.extract import ExtractOptions
    from lfd.sim.record import record_demo

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        record_demo(tmp / "demo", seed=1, duration=10.0)
        base = lerobot_only(tmp / "demo", tmp / "raw")
        times = {}
        for hands in (False, True):
            t0 = time.perf_counter()
            build_dataset([tmp / "demo"], tmp / "ds", "bench/lfd", opts=ExtractOptions(hands=hands), progress=False)
            times[hands] = time.perf_counter() - t0
            shutil.rmtree(tmp / "ds")
    print(f"lerobot alone (RGB + depth videos, no perception): {base:.1f} s for 10 s of demo")
    for hands, t in times.items():
        print(f"lfd dataset build ({'with' if hands else 'without'} hands): {t:.1f} s "
              f"= {10.0 / t:.2f}x real time, {t / base:.2f}x the lerobot-only time")


if __name__ == "__main__":
    main()
