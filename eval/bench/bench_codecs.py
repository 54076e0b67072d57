"""Video codecs of `lfd dataset build`: encoding CPU, decoding CPU, size and fidelity of each choice.

    MUJOCO_GL=egl .venv/bin/python eval/bench/bench_codecs.py

RGB: `--video-codec av1` (the default, lerobot's) and `h264`, on 300 frames of a 640x480
sim demo and of the real hand video (1280x720), with the build's encoder options (lerobot's
`RGBEncoderConfig`, one encoder thread); fidelity as the mean PSNR of the decoded frames
against the source.  Depth: lerobot's 12-bit log quantisation of the sim demo's depth through
lossless x265, lerobot's default x265 settings against the build's (`features.depth_encoder`);
both must decode to the very same codes.  CPU is this process's (encoder threads included).
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
from pathlib import Path

import numpy as np

HAND_VIDEO = Path(__file__).resolve().parents[3] / "shared" / "data" / "real" / "hand_video" / "human_hand_video.mp4"


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def encode(path: Path, cfg, frames: list[np.ndarray], fmt: str) -> float:
    """CPU seconds to encode `frames` with lerobot encoder config `cfg`, as lerobot's encoder does."""
    import av

    c0 = _cpu()
    with av.open(str(path), "w") as out:
        st = out.add_stream(cfg.vcodec, rate=30, options=cfg.get_codec_options(1, as_strings=True))
        st.width, st.height, st.pix_fmt = frames[0].shape[1], frames[0].shape[0], cfg.pix_fmt
        for f in frames:
            out.mux(st.encode(av.VideoFrame.from_ndarray(f, format=fmt)))
        out.mux(st.encode())
    return _cpu() - c0


def decode(path: Path, fmt: str) -> tuple[list[np.ndarray], float]:
    import av

    c0 = _cpu()
    with av.open(str(path)) as c:
        c.streams.video[0].thread_count = 1
        frames = [f.to_ndarray(format=fmt) for f in c.decode(video=0)]
    return frames, _cpu() - c0


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    return float(10 * np.log10(255.0**2 / np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--hand-video", type=Path, default=HAND_VIDEO, help="'' to skip the real video")
    args = ap.parse_args()
    os.environ.setdefault("SVT_LOG", "1")
    from lerobot.configs.video import DepthEncoderConfig
    from lerobot.datasets.depth_utils import quantize_depth

    from lfd.datasets.features import VIDEO_CODECS, depth_encoder, rgb_encoder
    from lfd.datasets.sources import open_source
    from lfd.perception.frames import decode_rgb
    from lfd.sim.record import record_demo

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        record_demo(tmp / "demo", seed=1, duration=args.frames / 30)
        sim = list(open_source(tmp / "demo").frames())
        clips = {"sim 640x480": [rgb for rgb, _ in sim]}
        if args.hand_video and args.hand_video.is_file():
            clips["real hand video 1280x720"] = [f for _, f in zip(range(args.frames), decode_rgb(args.hand_video))]
        print(f"RGB, {args.frames} frames, one encoder thread")
        for name, frames in clips.items():
            for codec in VIDEO_CODECS:
                cfg = rgb_encoder(codec)
                enc = encode(tmp / "v.mp4", cfg, frames, "rgb24")
                back, dec = decode(tmp / "v.mp4", "rgb24")
                assert len(back) == len(frames)
                print(f"  {name:26s} {codec:5s}: encode {enc:5.2f} CPU-s, decode {dec:4.2f} CPU-s, "
                      f"{(tmp / 'v.mp4').stat().st_size / 1e6:5.2f} MB, PSNR {np.mean([psnr(a, b) for a, b in zip(back, frames)]):.2f} dB")
        ours = depth_encoder()
        lerobot = DepthEncoderConfig(depth_min=ours.depth_min, depth_max=ours.depth_max,
                                     extra_options={"x265-params": "lossless=1:log-level=error"})
        q = dict(depth_min=ours.depth_min, depth_max=ours.depth_max, shift=ours.shift, use_log=ours.use_log)
        codes = [np.ascontiguousarray(quantize_depth(d[..., None], video_backend=None, **q).reshape(d.shape)) for _, d in sim]
        print(f"depth, {args.frames} frames of 12-bit codes, lossless x265, one encoder thread")
        for name, cfg in (("lerobot's x265 settings", lerobot), ("the build's (features.depth_encoder)", ours)):
            enc = encode(tmp / "d.mp4", cfg, codes, "gray12le")
            back, dec = decode(tmp / "d.mp4", "gray12le")
            same = len(back) == len(codes) and all(np.array_equal(a, b) for a, b in zip(back, codes))
            print(f"  {name:38s}: encode {enc:5.2f} CPU-s, decode {dec:4.2f} CPU-s, "
                  f"{(tmp / 'd.mp4').stat().st_size / 1e6:5.2f} MB, lossless: {same}")


if __name__ == "__main__":
    main()
