"""RGB-D frames and the demo folder's camera: reading `camera.json`, `rgb.mp4` and `depth/*.png`.

The demo folder format is documented in datasets/README.md.  Errors name the file and the fix
(`LfdUserError`, exit status 2 from the CLI).  RGB is decoded with PyAV, depth PNGs are read
with `cv2.IMREAD_UNCHANGED` (uint16, metres = value * depth_scale, 0 = invalid).

    from lfd.perception.frames import read_camera, iter_frames
    cam = read_camera("demos/seed3")
    for frame in iter_frames("demos/seed3", cam):
        print(frame.index, frame.rgb.shape, frame.depth.dtype)   # (480, 640, 3) float32 metres
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfd import constants as C
from lfd.errors import LfdUserError
from lfd.geometry.camera import Camera, check_intrinsics, check_rigid


@dataclass
class Frame:
    index: int
    rgb: np.ndarray     # (H, W, 3) uint8, RGB order
    depth: np.ndarray   # (H, W) float32 metres, 0 = invalid


def camera_from_dict(d: dict, where: str = "camera") -> Camera:
    try:
        K = check_intrinsics(np.asarray(d["K"], dtype=np.float64))
        width, height, fps = int(d["width"]), int(d["height"]), float(d["fps"])
        scale = float(d.get("depth_scale", C.DEFAULT_DEPTH_SCALE))
        T = d.get("world_from_camera")
        T = None if T is None else check_rigid(np.asarray(T, dtype=np.float64), "world_from_camera")
        depth_max = float(d.get("depth_max", np.inf))
    except KeyError as exc:
        raise LfdUserError(f"{where}: missing field {exc}; see datasets/README.md for camera.json") from None
    except (TypeError, ValueError) as exc:
        raise LfdUserError(f"{where}: {exc}; see datasets/README.md for camera.json") from None
    if width <= 0 or height <= 0 or fps <= 0 or scale <= 0:
        raise LfdUserError(f"{where}: width, height, fps and depth_scale must be positive")
    return Camera(K, width, height, fps, scale, T, depth_max)


def read_camera(demo_dir: str | Path) -> Camera:
    path = Path(demo_dir) / C.DEMO_CAMERA
    if not path.is_file():
        raise LfdUserError(f"{path}: not found; a demo folder needs camera.json (see datasets/README.md)")
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise LfdUserError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    return camera_from_dict(data, str(path))


def read_meta(demo_dir: str | Path) -> dict:
    path = Path(demo_dir) / C.DEMO_META
    if not path.is_file():
        return {}
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise LfdUserError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None


def depth_paths(demo_dir: str | Path) -> list[Path]:
    d = Path(demo_dir) / C.DEMO_DEPTH_DIR
    if not d.is_dir():
        raise LfdUserError(f"{d}: not found; a demo folder needs depth/000000.png ... (uint16 PNG)")
    paths = sorted(d.glob("*.png"))
    if not paths:
        raise LfdUserError(f"{d}: holds no .png depth frames")
    return paths


def read_depth(path: Path, camera: Camera) -> np.ndarray:
    import cv2

    raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if raw is None:
        raise LfdUserError(f"{path}: not a readable PNG; depth frames are uint16 PNGs")
    if raw.dtype != np.uint16 or raw.ndim != 2:
        raise LfdUserError(f"{path}: depth must be a single-channel uint16 PNG, got {raw.dtype} "
                           f"with shape {raw.shape}")
    depth = raw.astype(np.float32) * np.float32(camera.depth_scale)
    depth[depth > camera.depth_max] = 0.0
    return depth


def decode_frames(path: str | Path) -> Iterator:
    """The decoded frames (`av.VideoFrame`) of a video file, in order, on one thread."""
    import av

    try:
        container = av.open(str(path))
    except av.FFmpegError as exc:
        raise LfdUserError(f"{path}: cannot open the video ({exc})") from None
    with container:
        # one thread: ~1500 frames/s of 640x480 H.264 here, far ahead of any consumer, and 30%
        # less CPU than FFmpeg's frame threads, CPU that the perception beside it needs
        container.streams.video[0].thread_count = 1
        yield from container.decode(video=0)


def decode_rgb(path: str | Path) -> Iterator[np.ndarray]:
    """The frames of a video file as (H, W, 3) uint8 RGB."""
    for frame in decode_frames(path):
        yield frame.to_ndarray(format="rgb24")


def _demo_rgb(demo_dir: str | Path) -> Path:
    path = Path(demo_dir) / C.DEMO_RGB
    if not path.is_file():
        raise LfdUserError(f"{path}: not found; a demo folder needs rgb.mp4 (H.264)")
    return path


def iter_frames(demo_dir: str | Path, camera: Camera | None = None, limit: int | None = None
                ) -> Iterator[Frame]:
    """RGB-D frames of a demo folder in order; stops at the shorter of video and depth files
    (a length mismatch is an error naming both)."""
    for make in iter_frame_makers(demo_dir, camera, limit):
        yield make()


def iter_frame_makers(demo_dir: str | Path, camera: Camera | None = None, limit: int | None = None
                      ) -> Iterator:
    """`iter_frames` as callables, one per frame, that make the `Frame`: the video is decoded in
    order (a video only decodes that way), but a frame's RGB conversion and its depth PNG cost
    only when it is called, so a consumer of a later part of the demo skips the rest cheaply."""
    camera = camera or read_camera(demo_dir)
    paths = depth_paths(demo_dir)
    n = 0
    for i, vf in enumerate(decode_frames(_demo_rgb(demo_dir))):
        if limit is not None and i >= limit:
            return
        if i >= len(paths):
            raise LfdUserError(f"{Path(demo_dir) / C.DEMO_RGB}: has more frames than "
                               f"{Path(demo_dir) / C.DEMO_DEPTH_DIR} ({len(paths)} PNGs); re-record the demo")
        yield lambda i=i, vf=vf: Frame(i, vf.to_ndarray(format="rgb24"), read_depth(paths[i], camera))
        n += 1
    if n < len(paths) and (limit is None or n < limit):
        raise LfdUserError(f"{Path(demo_dir) / C.DEMO_RGB}: has {n} frames but "
                           f"{Path(demo_dir) / C.DEMO_DEPTH_DIR} has {len(paths)} PNGs; re-record the demo")
