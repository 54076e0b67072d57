"""One synthetic image: objects transformed, placed without overlap on the background, jittered.

    from lfd.augment.compose import compose_image
    rgb, instances = compose_image(prepared, cfg, rng)   # (H, W, 3) uint8, list[Instance]

Draw order from `rng` (one generator per image index, so images do not depend on workers): the
number of objects, which ones, then per object its transform and its placement tries, then the
brightness and contrast.  An object is placed where its footprint (every pixel its warped alpha
touches, fringe included) meets no footprint already placed, inside the workspace region: masks
are tested, not boxes, so a pen may lie in the bend of a spoon.  An object that finds no room in
`placement_tries` tries, or whose turned patch is larger than the region, is skipped (counted).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd.augment.config import AugmentConfig
from lfd.augment.registration import ObjectModel, PreparedObjects
from lfd.augment.transform import apply_points, fit, sample_similarity, shift, warp

VISIBLE = 128   # alpha at or above which a pixel belongs to the object's label mask


@dataclass
class Instance:
    class_id: int
    name: str
    box: tuple[int, int, int, int]   # x0, y0, x1, y1 (exclusive) of the label mask, image px
    tips: np.ndarray                 # (2, 2) thumb, index, image px (corner origin)
    mask: np.ndarray                 # (y1 - y0, x1 - x0) bool label mask inside `box`
    footprint: tuple[int, int, np.ndarray]   # x, y, (h, w) bool: every pixel with alpha > 0


@dataclass
class Posed:
    """A transformed cut-out cropped to its non-zero alpha, with its map from the cut-out."""
    rgba: np.ndarray
    A: np.ndarray


def pose(obj: ObjectModel, rng: np.random.Generator, cfg: AugmentConfig) -> Posed | None:
    sim = sample_similarity(rng, cfg.rotation_deg, cfg.scale, cfg.flip_h, cfg.flip_v)
    h, w = obj.rgba.shape[:2]
    A, size = fit(sim.linear, (w, h))
    out = warp(obj.rgba, A, size)
    x0, y0, bw, bh = _bbox(out[..., 3])
    if bw == 0 or not (out[..., 3] >= VISIBLE).any():
        return None
    return Posed(np.ascontiguousarray(out[y0:y0 + bh, x0:x0 + bw]), shift(A, -x0, -y0))


def _bbox(a: np.ndarray) -> tuple[int, int, int, int]:
    """x, y, w, h of the non-zero pixels of a 2-D uint8 array (w = h = 0 when none)."""
    import cv2

    return cv2.boundingRect(np.ascontiguousarray(a))


def find_place(occupied: np.ndarray, foot: np.ndarray, region, rng: np.random.Generator, tries: int):
    """(x, y) top-left where `foot` fits inside `region` touching nothing occupied, or None."""
    rx0, ry0, rx1, ry1 = region
    h, w = foot.shape
    if w > rx1 - rx0 or h > ry1 - ry0:
        return None
    for _ in range(tries):
        x, y = int(rng.integers(rx0, rx1 - w + 1)), int(rng.integers(ry0, ry1 - h + 1))
        if not np.any(occupied[y:y + h, x:x + w] & foot):
            return x, y
    return None


def paste(canvas: np.ndarray, rgba: np.ndarray, x: int, y: int) -> None:
    """Alpha-blend `rgba` onto `canvas` at (x, y), in place (cv2.blendLinear: 3x numpy's speed)."""
    import cv2

    h, w = rgba.shape[:2]
    a = rgba[..., 3].astype(np.float32) * np.float32(1 / 255)          # (h, w)
    dst = canvas[y:y + h, x:x + w]
    dst[:] = cv2.blendLinear(np.ascontiguousarray(rgba[..., :3]), np.ascontiguousarray(dst), a, 1 - a)


def jitter(rgb: np.ndarray, brightness: float, contrast: float) -> np.ndarray:
    """out = clip((in - 128) contrast + 128 + brightness), through a 256-entry table (exact, fast)."""
    import cv2

    lut = np.clip((np.arange(256) - 128.0) * contrast + 128.0 + brightness + 0.5, 0, 255).astype(np.uint8)
    return cv2.LUT(rgb, lut)


def _instance(obj: ObjectModel, posed: Posed, x: int, y: int) -> Instance:
    alpha = posed.rgba[..., 3]
    vis = alpha >= VISIBLE
    bx0, by0, bw, bh = _bbox(vis.view(np.uint8))
    bx1, by1 = bx0 + bw, by0 + bh
    tips = apply_points(shift(posed.A, x, y), obj.tips)
    return Instance(obj.class_id, obj.name, (x + bx0, y + by0, x + bx1, y + by1), tips,
                    vis[by0:by1, bx0:bx1], (x, y, alpha > 0))


def compose_image(prep: PreparedObjects, cfg: AugmentConfig, rng: np.random.Generator
                  ) -> tuple[np.ndarray, list[Instance], list[str]]:
    """The image, its placed instances (in paste order) and the names of objects skipped for room."""
    n = len(prep.objects)
    lo, hi = cfg.objects_per_image
    k = min(int(rng.integers(lo, hi + 1)), n)
    chosen = rng.permutation(n)[:k]
    canvas = prep.background.copy()
    occupied = np.zeros(canvas.shape[:2], bool)
    placed, skipped = [], []
    for i in chosen:
        obj = prep.objects[int(i)]
        posed = pose(obj, rng, cfg)
        spot = None if posed is None else find_place(occupied, posed.rgba[..., 3] > 0, prep.region, rng,
                                                     cfg.placement_tries)
        if spot is None:
            skipped.append(obj.name)
            continue
        x, y = spot
        paste(canvas, posed.rgba, x, y)
        h, w = posed.rgba.shape[:2]
        occupied[y:y + h, x:x + w] |= posed.rgba[..., 3] > 0
        placed.append(_instance(obj, posed, x, y))
    b, c = rng.uniform(*cfg.brightness), rng.uniform(*cfg.contrast)
    return jitter(canvas, b, c), placed, skipped
