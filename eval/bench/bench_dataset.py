"""Dataset build speed: a 10 s, 30 fps, 640x480 RGB-D demo through `lfd dataset build`, against
lerobot writing the same frames (RGB + depth videos, no perception) in the same run.

    MUJOCO_GL=egl .venv/bin/python eval/bench/bench_dataset.py

Reports the build without and with MediaPipe hands (the build's default), each as wall time
(median and range over interleaved runs, after one untimed round of each), as a ratio to the
lerobot-only baseline of the same runs, and as CPU seconds of the main process (decoding, lerobot
and its encoder threads) and of the extraction processes.  The baseline is lerobot encoding the
frames with the build's encoder settings: RGB in AV1 (lerobot's default codec; "lerobot alone,
h264": x264), depth lossless HEVC, one thread per stream.  The build copies the demo's H.264
stream by default (`--video-codec copy`, lfd.datasets.remux), so its RGB costs no encode;
`--video-codec av1` times the build encoding it as the baseline does.

The acceptance bar: at most 10 s (real time) on 2 cores.  Times are in-process, after the
imports, except in the "CLI" row: it runs `lfd dataset build` as a command, Python's start and
the imports included (lerobot's alone are ~4.5 CPU-s: torch, torchvision, transformers), and its
CPU is all counted under "extraction processes".  The sim demo shows no hand; the "hand:" rows
time the same demo with the real hand video's frames as its RGB (a hand in every frame:
MediaPipe then runs its landmark model on every frame and its palm search too, for the second
hand).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HAND_VIDEO = Path(__file__).resolve().parents[3] / "shared" / "data" / "real" / "hand_video" / "human_hand_video.mp4"

def lerobot_only(demo: Path, out: Path, video_codec: str = "av1") -> float:
    """Baseline: the same images and depth through LeRobotDataset, no extraction, with the build's
    encoder settings."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from lfd import constants as C
    from lfd.datasets.build import ENCODER_THREADS, QUEUE, _wait_for_encoder
    from lfd.datasets.features import build_features, depth_encoder, rgb_encoder
    from lfd.datasets.sources import open_source

    t0 = time.perf_counter()
    src = open_source(demo)
    feats = {k: v for k, v in build_features(src.width, src.height, True).items() if k in (C.OBS_IMAGE, C.OBS_DEPTH)}
    ds = LeRobotDataset.create("bench/raw", fps=int(src.fps), features=feats, root=out, use_videos=True,
                               streaming_encoding=True, encoder_queue_maxsize=QUEUE, depth_encoder=depth_encoder(),
                               rgb_encoder=rgb_encoder(video_codec), encoder_threads=ENCODER_THREADS)  # the build's
    for rgb, depth in src.frames():
        _wait_for_encoder(ds, QUEUE - 2)  # lerobot drops frames when its queue is full
        ds.add_frame({C.OBS_IMAGE: rgb, C.OBS_DEPTH: depth[..., None], "task": "pour"})
    ds.save_episode()
    ds.finalize()
    return time.perf_counter() - t0


def hand_demo(sim_demo: Path, video: Path, out: Path) -> Path:
    """The sim demo with its RGB replaced by the real hand video's frames (640x480, a hand in
    every frame): MediaPipe's cost with a hand in view.  Depth and RGB no longer match, so only
    the timing means anything."""
    import av
    import cv2

    from lfd.perception.frames import decode_rgb

    shutil.copytree(sim_demo, out, ignore=shutil.ignore_patterns("rgb.mp4"))
    n = len(list((sim_demo / "depth").glob("*.png")))
    frames = [cv2.resize(f, (640, 480), interpolation=cv2.INTER_AREA) for _, f in zip(range(n), decode_rgb(video))]
    frames += frames[::-1] * (n // max(len(frames), 1))   # a shorter video plays back and forth
    with av.open(str(out / "rgb.mp4"), "w") as c:
        st = c.add_stream("h264", rate=30)
        st.width, st.height, st.pix_fmt = 640, 480, "yuv420p"
        st.options = {"g": "10"}   # as `lfd sim record-demo` writes (so its stream is copied as the demo's)
        for f in frames[:n]:
            c.mux(st.encode(av.VideoFrame.from_ndarray(f, format="rgb24")))
        c.mux(st.encode())
    return out


def _cpu() -> tuple[float, float]:
    """CPU seconds so far of this process (its threads: lerobot's encoders) and of its reaped
    children (the extraction processes)."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime, kids.ru_utime + kids.ru_stime


def main() -> None:
    from lfd.datasets.features import VIDEO_CODECS

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3, help="interleaved repetitions (machine noise is +-10%%)")
    ap.add_argument("--warmup", type=int, default=1,
                    help="untimed rounds of every row first (the first run in a process pays lazy imports and "
                         "codec set-up: lerobot alone took up to 2x its median there)")
    ap.add_argument("--video-codec", default=VIDEO_CODECS[0], choices=VIDEO_CODECS,
                    help="the build's RGB codec (its default: copy, the demo's own stream); the baselines "
                         "encode with av1 and h264")
    ap.add_argument("--hand-video", type=Path, default=HAND_VIDEO,
                    help="also time a demo whose RGB is this video's (a hand in view); '' to skip")
    args = ap.parse_args()
    from lfd.datasets.build import build_dataset
    from lfd.datasets.extract import ExtractOptions
    from lfd.sim.record import record_demo

    rows: dict[str, list[tuple[float, float, float]]] = {}   # what -> [(wall, main CPU, children CPU)]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        record_demo(tmp / "demo", seed=1, duration=10.0)
        other = "h264"
        runs = {"lerobot alone": ("demo", None), f"lerobot alone, {other}": ("demo", other),
                "without hands": ("demo", False), "with hands": ("demo", True), "CLI, with hands": ("demo", "cli")}
        if args.video_codec != "av1":   # the build encoding its RGB as the baseline does, in the same runs
            runs["with hands, RGB av1"] = ("demo", "av1")
        if args.hand_video and args.hand_video.is_file():
            hand_demo(tmp / "demo", args.hand_video, tmp / "hand")
            runs |= {"hand: lerobot alone": ("hand", None), "hand: with hands": ("hand", True)}
        for run in range(args.warmup + args.runs):
            for what, (demo, hands) in runs.items():
                c0, t0 = _cpu(), time.perf_counter()
                if hands == "cli":   # the whole command: Python start, imports (lerobot's ~5 CPU-s), build
                    subprocess.run([sys.executable, "-m", "lfd.cli.main", "dataset", "build", str(tmp / demo),
                                    "--out", str(tmp / "ds"), "--repo-id", "bench/lfd", "--video-codec",
                                    args.video_codec], check=True, capture_output=True)
                elif hands is None or hands == other:
                    lerobot_only(tmp / demo, tmp / "ds", hands or "av1")
                else:
                    build_dataset([tmp / demo], tmp / "ds", "bench/lfd", opts=ExtractOptions(hands=bool(hands)),
                                  progress=False, video_codec="av1" if hands == "av1" else args.video_codec)
                wall, c1 = time.perf_counter() - t0, _cpu()
                if run >= args.warmup:
                    rows.setdefault(what, []).append((wall, c1[0] - c0[0], c1[1] - c0[1]))
                shutil.rmtree(tmp / "ds")
    print(f"10 s, 30 fps, 640x480 RGB-D demo; RGB {args.video_codec}; {args.runs} runs after {args.warmup} "
          f"untimed; {os.cpu_count()} cores; median [min-max]")
    for what, rs in rows.items():
        walls = [r[0] for r in rs]
        med = statistics.median(walls)
        base = statistics.median(r[0] for r in rows["hand: lerobot alone" if what.startswith("hand") else "lerobot alone"])
        print(f"{what:19s}: {med:5.2f} s [{min(walls):.2f}-{max(walls):.2f}] = {10.0 / med:.2f}x real time, "
              f"{med / base:.2f}x lerobot alone; CPU s: main {statistics.median(r[1] for r in rs):.1f}, "
              f"extraction processes {statistics.median(r[2] for r in rs):.1f}")


if __name__ == "__main__":
    main()
