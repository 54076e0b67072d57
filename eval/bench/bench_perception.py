"""Benchmark: container perception frames per second at 640x480 on one core (not a test).

    taskset -c 0 .venv/bin/python eval/bench/bench_perception.py               # as reported
    taskset -c 0 .venv/bin/python eval/bench/bench_perception.py --demo demos/seed3 --frames 150

Frames are decoded (rgb.mp4, depth PNGs) before timing, so the numbers measure lfd only: per
frame, `ContainerPerception.step` = depth segmentation against the table plane (fitted on the
first, untimed frame), connected components, colour filter, back-projection, normals, surface
and enclosing cylinder fits of every container, occlusion check and tracking.  Without --demo a
4 s demo is recorded first (`lfd.sim.record.record_demo`, seed 0).  fps = 1 / median frame time
(robust to other processes on a shared core); `fps_total_time` = frames / total time;
`fps_cpu_time` = 1 / median CPU time of the thread per frame (what one core spends, even when
other processes share it; numpy runs single-threaded here).  Prints one JSON line with the
1-minute load average; `ok` says whether fps (wall clock) is at least 60.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from lfd.perception.frames import iter_frames, read_camera
from lfd.perception.pipeline import ContainerPerception


def demo_folder(arg: Path | None, tmp: Path) -> Path:
    if arg is not None:
        return arg
    os.environ.setdefault("MUJOCO_GL", "egl")
    from lfd.sim.record import record_demo

    record_demo(tmp / "demo", seed=0, duration=4.0)
    return tmp / "demo"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--demo", type=Path, default=None, help="demo folder (default: record a 4 s one)")
    ap.add_argument("--frames", type=int, default=120, help="frames to time (after the first)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        demo = demo_folder(args.demo, Path(tmp))
        camera = read_camera(demo)
        frames = list(iter_frames(demo, camera, args.frames + 1))
    perception = ContainerPerception(camera)
    perception.step(frames[0])                       # table plane fit: once per demo, untimed
    times, cpu, n_obs = [], [], 0
    t_all = time.perf_counter()
    for f in frames[1:]:
        t, c = time.perf_counter(), time.thread_time()
        n_obs += sum(o.valid for _, o in perception.step(f))
        times.append(time.perf_counter() - t)
        cpu.append(time.thread_time() - c)
    total = time.perf_counter() - t_all
    res = {"frames": len(times), "size": f"{camera.width}x{camera.height}",
           "fps": 1.0 / float(np.median(times)), "fps_total_time": len(times) / total,
           "fps_cpu_time": 1.0 / float(np.median(cpu)),
           "ms_median": 1e3 * float(np.median(times)), "ms_p90": 1e3 * float(np.percentile(times, 90)),
           "valid_containers_per_frame": n_obs / max(len(times), 1),
           "affinity": sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
           "load_avg_1min": os.getloadavg()[0]}
    res["ok"] = bool(res["fps"] >= 60)
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
