"""Container segmentation behind one interface, with a registry of backends.

A segmenter maps (frame, text prompt) to an integer label image (uint8 or int32): 0 =
background, k > 0 = pixels of instance k (a binary mask is labels {0, 1}).  Connected components (`components.py`) split each
label further, so a backend need not separate instances.

Backends (`SEGMENTERS`, each built as `SEGMENTERS.get(name)(config, camera, source_dir)`):
- `depth`: fits the table plane with RANSAC (once, or every `refit_every` frames) and keeps the
  pixels standing `min_height`..`max_height` above it.  Ignores the prompt: anything on the
  table is a candidate; size, colour and geometry reject the rest downstream.
- `color`: HSV boxes per prompt from the config, for scenes without depth.
- `mask`: reads masks made elsewhere, by any external segmenter (SAM, CLIP-DINOiser, ...), from
  `<demo>/masks/<prompt>/<frame:06d>.png` (uint8: foreground >= threshold; uint16: instance ids).

Plugging in a learned, text-prompted segmenter (the thesis used CLIP-DINOiser, seed §6.1, whose
weights cannot be fetched here, so no such backend ships): write a class with
`__init__(self, cfg: SegmenterConfig, camera: Camera, source_dir: Path | None)` and
`segment(self, frame: Frame, prompt: str) -> np.ndarray` (integer labels as above), load its
weights lazily in `__init__` (raise LfdUserError naming the `pip install` if missing), and
register it: `SEGMENTERS.register("clip_dinoiser")(ClipDinoiserSegmenter)`.  Or run it offline
and hand its masks to the `mask` backend.

    from lfd.perception.config import SegmenterConfig
    from lfd.perception.segmentation import SEGMENTERS
    seg = SEGMENTERS.get("depth")(SegmenterConfig(), camera, None)
    labels = seg.segment(frame, "cup")          # (H, W) integer labels
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

import cv2
import numpy as np

from lfd.errors import LfdUserError
from lfd.geometry.camera import Camera, pixel_rays, valid_depth
from lfd.geometry.plane import Plane, ransac_plane
from lfd.perception.config import SegmenterConfig
from lfd.perception.frames import Frame
from lfd.registry import Registry


class Segmenter(Protocol):
    """`segment` gives a frame's labels.  A class attribute `frame_independent = True` says the
    labels depend on nothing but the frame (and the table plane, for the depth backend), so the
    dataset builder may segment an episode's frames in chunks in parallel processes."""

    def segment(self, frame: Frame, prompt: str) -> np.ndarray: ...


SEGMENTERS: Registry[type] = Registry("segmenter")


def known_table_plane(camera: Camera, table_z: float) -> Plane:
    """The plane z = `table_z` of the calibrated world, in the camera frame, normal up: for a table
    whose top returns no depth (glossy, dark), when its height is known (a robot's own table)."""
    if camera.world_from_camera is None:
        raise ValueError("table_z needs the camera's extrinsics (world_from_camera in camera.json)")
    T = np.asarray(camera.world_from_camera, np.float64)
    n = T[:3, :3].T @ np.array([0.0, 0.0, 1.0])
    p = T[:3, :3].T @ (np.array([0.0, 0.0, float(table_z)]) - T[:3, 3])   # a point of the plane, camera frame
    return Plane(n, float(-n @ p))


def fit_table_plane(depth: np.ndarray, camera: Camera, cfg) -> Plane:
    """RANSAC plane of the supporting surface, normal pointing up (towards the camera side); the
    known plane (`known_table_plane`) where the config gives the table's height.

    Among near-horizontal planes (within `max_plane_tilt_deg` of world up, or of camera -y when
    the extrinsics are unknown) the largest wins; a second large one above it (a table over a
    floor) wins over it, since objects stand on the highest support.
    """
    if getattr(cfg, "table_z", None) is not None:
        return known_table_plane(camera, cfg.table_z)
    ok = valid_depth(depth, 0.05, camera.depth_max)
    v, u = np.nonzero(ok)
    if len(v) < 3:
        raise ValueError("no valid depth to fit the table plane")
    rng = np.random.default_rng(cfg.seed)
    pick = rng.choice(len(v), size=min(cfg.ransac_points, len(v)), replace=False)
    v, u = v[pick], u[pick]
    z = depth[v, u].astype(np.float64)
    K = camera.K
    P = np.stack([(u - K[0, 2]) * z / K[0, 0], (v - K[1, 2]) * z / K[1, 1], z], axis=1)
    up = camera.up_in_camera if camera.up_in_camera is not None else np.array([0.0, -1.0, 0.0])
    plane, inl = ransac_plane(P, cfg.ransac_threshold, cfg.ransac_iterations, rng, up, cfg.max_plane_tilt_deg)
    plane = plane if plane.normal @ up > 0 else plane.flipped()
    above = plane.distance(P) > 3 * cfg.ransac_threshold
    if above.sum() >= 0.3 * inl.sum():
        try:
            hi, hi_inl = ransac_plane(P[above], cfg.ransac_threshold, cfg.ransac_iterations, rng, up,
                                      cfg.max_plane_tilt_deg)
            if hi_inl.sum() >= 0.3 * inl.sum():
                plane = hi if hi.normal @ up > 0 else hi.flipped()
        except ValueError:
            pass
    return plane


@SEGMENTERS.register("depth")
class DepthSegmenter:
    frame_independent = True   # given the plane, which is fitted once unless refit_every > 0

    def __init__(self, cfg: SegmenterConfig, camera: Camera, source_dir: Path | None = None) -> None:
        self.cfg, self.camera = cfg.depth, camera
        self.plane: Plane | None = None
        self._fitted_at = -1
        self._g: np.ndarray | None = None

    def table_plane(self, frame: Frame) -> Plane:
        every = self.cfg.refit_every
        if self.plane is None or (every > 0 and frame.index - self._fitted_at >= every):
            self.plane = fit_table_plane(frame.depth, self.camera, self.cfg)
            self._fitted_at = frame.index
            self._g = None
        return self.plane

    def heights(self, frame: Frame) -> np.ndarray:
        """Signed height (metres) of each pixel's point above the table; invalid depth gives the
        plane offset d < 0.  A pixel's point is z (rx, ry, 1), so height = z (n . (rx, ry, 1)) + d:
        one multiply-add per pixel with n . ray cached."""
        plane = self.table_plane(frame)
        if self._g is None or self._g.shape != frame.depth.shape:
            rx, ry = pixel_rays(self.camera.K, frame.depth.shape[1], frame.depth.shape[0])
            n = plane.normal.astype(np.float32)
            self._g = np.ascontiguousarray(n[0] * rx + n[1] * ry + n[2])   # per-pixel n . ray
        return frame.depth * self._g + np.float32(plane.offset)

    def segment(self, frame: Frame, prompt: str) -> np.ndarray:
        h = self.heights(frame)
        # in C, one pass each (NaN depth gives NaN height, outside any range)
        keep = cv2.inRange(h, self.cfg.min_height, self.cfg.max_height)
        valid = cv2.threshold(np.ascontiguousarray(frame.depth, np.float32), 0.0, 1.0, cv2.THRESH_BINARY)[1]
        return cv2.bitwise_and(keep, valid.astype(np.uint8))   # uint8 labels {0, 1}


@SEGMENTERS.register("color")
class ColorSegmenter:
    frame_independent = True

    def __init__(self, cfg: SegmenterConfig, camera: Camera | None = None,
                 source_dir: Path | None = None) -> None:
        self.cfg = cfg.color

    def boxes(self, prompt: str) -> list:
        c = self.cfg
        names = c.aliases.get(prompt, [prompt])
        unknown = [n for n in names if n not in c.ranges]
        if unknown:
            raise LfdUserError(f"color segmenter: no HSV range for prompt '{prompt}'; add "
                               f"segmenter.color.ranges.{unknown[0]} to the config (known: {sorted(c.ranges)})")
        return [box for n in names for box in c.ranges[n]]

    def segment(self, frame: Frame, prompt: str) -> np.ndarray:
        hsv = cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2HSV)
        keep = np.zeros(hsv.shape[:2], np.uint8)
        for lo, hi in self.boxes(prompt):
            keep |= cv2.inRange(hsv, np.array(lo, np.uint8), np.array(hi, np.uint8))
        return (keep > 0).astype(np.int32)


@SEGMENTERS.register("mask")
class MaskFileSegmenter:
    frame_independent = True

    def __init__(self, cfg: SegmenterConfig, camera: Camera | None = None,
                 source_dir: Path | None = None) -> None:
        if source_dir is None:
            raise LfdUserError("mask segmenter: needs the demo folder that holds the masks")
        self.cfg, self.root = cfg.mask, Path(source_dir) / cfg.mask.dir
        if not self.root.is_dir():
            raise LfdUserError(f"{self.root}: mask folder not found; write masks as "
                               f"{cfg.mask.dir}/{cfg.mask.pattern} or choose another segmenter backend")

    def path(self, index: int, prompt: str) -> Path:
        return self.root / self.cfg.pattern.format(prompt=prompt, frame=index)

    def segment(self, frame: Frame, prompt: str) -> np.ndarray:
        path = self.path(frame.index, prompt)
        if not path.is_file():
            return np.zeros(frame.depth.shape, np.int32)   # no mask written: nothing found
        m = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
        if m is None:
            raise LfdUserError(f"{path}: not a readable image; masks are uint8 or uint16 PNGs")
        if m.ndim == 3:
            m = m[..., 0]
        if m.dtype == np.uint16:
            return m.astype(np.int32)          # instance ids
        fg = m < self.cfg.threshold if self.cfg.invert else m >= self.cfg.threshold
        return fg.astype(np.int32)
