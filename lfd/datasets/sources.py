"""Inputs of `lfd dataset build`: demo folders (RGB video + depth + camera.json) and plain videos.

    from lfd.datasets.sources import open_source
    src = open_source("demos/seed3")            # or "phone_clip.mp4"
    for rgb, depth_m in src.frames(): ...        # depth_m is None for a plain video

Everything is checked before any frame is processed: a missing or corrupt video, depth with
fewer frames than RGB, a camera.json without K raise `LfdUserError` naming the file and field.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfd import constants as C
from lfd.errors import LfdUserError
from lfd.geometry.camera import Camera
from lfd.datasets.remux import StreamFacts, stream_facts
from lfd.perception.frames import decode_rgb, iter_frames, read_camera, read_meta

VIDEO_SUFFIXES = {".mp4", ".mov", ".mkv", ".avi", ".webm", ".m4v"}


def probe_video(path: Path) -> tuple[int, int, int, float]:
    """(frames, width, height, fps) by decoding the whole stream; errors name the file."""
    import av

    if not path.is_file():
        raise LfdUserError(f"{path}: video not found")
    try:
        with av.open(str(path)) as c:
            if not c.streams.video:
                raise LfdUserError(f"{path}: no video stream; pass an RGB video")
            s = c.streams.video[0]
            fps = float(s.average_rate or s.guessed_rate or 0) or 30.0
            n = sum(1 for _ in c.decode(video=0))
            w, h = s.codec_context.width, s.codec_context.height
    except av.error.FFmpegError as exc:
        raise LfdUserError(f"{path}: cannot decode video ({type(exc).__name__}); re-export it as H.264 MP4") from None
    if n == 0:
        raise LfdUserError(f"{path}: video has no frames")
    return n, w, h, fps


@dataclass
class Source:
    """One episode's input, validated."""

    path: Path
    kind: str                     # "demo" (RGB-D folder) or "video" (RGB only)
    n_frames: int
    width: int
    height: int
    fps: float
    calibration: Camera | None
    task: str | None
    stream: StreamFacts | None = None   # the RGB stream's packets: can it be copied (lfd.datasets.remux)

    def __post_init__(self) -> None:
        if self.stream is None:
            self.stream = stream_facts(self.video, int(round(self.fps)))

    @property
    def video(self) -> Path:
        return self.path / C.DEMO_RGB if self.kind == "demo" else self.path

    @property
    def has_depth(self) -> bool:
        return self.kind == "demo"

    def frames(self) -> Iterator[tuple[np.ndarray, np.ndarray | None]]:
        """(rgb uint8 HxWx3, depth float32 metres HxW with 0 where invalid, or None)."""
        if self.has_depth:
            for frame in iter_frames(self.path, self.calibration):
                yield frame.rgb, frame.depth
        else:
            for rgb in decode_rgb(self.video):
                yield rgb, None


def _demo_source(path: Path) -> Source:
    cal = read_camera(path)
    n, w, h, fps = probe_video(path / C.DEMO_RGB)
    if (w, h) != (cal.width, cal.height):
        raise LfdUserError(f"{path / C.DEMO_RGB}: video is {w}x{h} but camera.json says {cal.width}x{cal.height}")
    depth_dir = path / C.DEMO_DEPTH_DIR
    n_depth = len(list(depth_dir.glob("*.png"))) if depth_dir.is_dir() else 0
    if n_depth < n:
        raise LfdUserError(f"{depth_dir}: {n_depth} depth frames for {n} RGB frames; depth must cover every frame")
    return Source(path, "demo", n, w, h, cal.fps, cal, read_meta(path).get("task"))


def open_source(path: str | Path) -> Source:
    path = Path(path)
    if path.is_dir():
        if not (path / C.DEMO_RGB).exists():
            raise LfdUserError(f"{path}: not a demo folder (no {C.DEMO_RGB}); see datasets/README.md")
        return _demo_source(path)
    if path.suffix.lower() in VIDEO_SUFFIXES:
        n, w, h, fps = probe_video(path)
        return Source(path, "video", n, w, h, fps, None, None)
    if not path.exists():
        raise LfdUserError(f"{path}: not found; pass demo folders or video files")
    raise LfdUserError(f"{path}: neither a demo folder nor a video ({', '.join(sorted(VIDEO_SUFFIXES))})")
