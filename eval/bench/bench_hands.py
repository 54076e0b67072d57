"""Benchmark: hand tracking frames per second at 640x480 in VIDEO mode (a benchmark, not a test).

    taskset -c 0 .venv/bin/python eval/bench/bench_hands.py            # one core, as reported
    taskset -c 0 .venv/bin/python eval/bench/bench_hands.py --frames 300 --width 640 --height 480

Frames of the real hand video are decoded and resized to WIDTHxHEIGHT before timing, so the
numbers measure lfd + MediaPipe only: `detect` is HandLandmarker.detect_for_video alone, `step`
is what `lfd hands` does per frame (colour conversion, detection, identity, One-Euro smoothing).
fps = 1 / median frame time (robust to other processes on a shared core); `step_fps_total_time`
is frames / total time.  Prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from lfd.perception.hands import HandsConfig, VideoHandTracker, iter_frames, open_video

VIDEO = Path(__file__).resolve().parents[3] / "shared" / "data" / "real" / "hand_video" / "human_hand_video.mp4"


def load_frames(path: Path, n: int, size: tuple[int, int]) -> list[np.ndarray]:
    import cv2

    cap, _ = open_video(path)
    frames = [cv2.resize(f, size, interpolation=cv2.INTER_AREA) for _, f in zip(range(n), iter_frames(cap))]
    cap.release()
    return frames


def time_steps(frames: list[np.ndarray], fps: float, warmup: int) -> tuple[float, float, float, float]:
    """(step fps, detect-only fps from median frame times, step fps from the total time, fraction
    of frames with a hand) over the frames after `warmup`."""
    cfg = HandsConfig(video_width=0)  # frames are already at the benchmark size
    step_s, detect_s, seen = [], [], 0
    with VideoHandTracker(cfg, fps) as tracker:
        for i, f in enumerate(frames):
            t0 = time.perf_counter()
            out = tracker.step(f, i)
            t1 = time.perf_counter()
            if i >= warmup:
                step_s.append(t1 - t0)
                seen += bool(out.present.any())
    # detect-only: a fresh landmarker so its tracking state starts the same way
    with VideoHandTracker(cfg, fps) as tracker:
        for i, f in enumerate(frames):
            t0 = time.perf_counter()
            tracker._detect(f, i)
            if i >= warmup:
                detect_s.append(time.perf_counter() - t0)
    n = len(step_s)
    # the median frame time resists other processes that share the core now and then
    return 1.0 / float(np.median(step_s)), 1.0 / float(np.median(detect_s)), n / sum(step_s), seen / n


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--video", type=Path, default=VIDEO)
    p.add_argument("--frames", type=int, default=621, help="frames to time (the real video has 621)")
    p.add_argument("--warmup", type=int, default=10, help="first frames not timed")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    a = p.parse_args()
    frames = load_frames(a.video, a.frames + a.warmup, (a.width, a.height))
    step_fps, detect_fps, mean_fps, present = time_steps(frames, 30.0, a.warmup)
    print(json.dumps({"bench": "hands", "size": f"{a.width}x{a.height}", "frames": len(frames) - a.warmup,
                      "step_fps": round(step_fps, 1), "detect_fps": round(detect_fps, 1),
                      "step_fps_total_time": round(mean_fps, 1),
                      "hand_present": round(present, 3), "cpus": sorted(os.sched_getaffinity(0)),
                      "cpu": platform.processor() or platform.machine()}))


if __name__ == "__main__":
    main()
