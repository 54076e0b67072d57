"""Connected components of a segmentation (seed §4.1) with a minimum area and depth-aware splits.

Steps: (optionally) threshold a soft mask (`binarize`, the seed's cv2.threshold at 127); cut the
mask along depth discontinuities, so that a container in front of another separates even where
their silhouettes touch; open it morphologically (drops 1-2 px bridges); label with
`cv2.connectedComponentsWithStats` (8-connected), per instance label; merge a touching piece of
the same colour lying behind and within a component's width (the inside of a bowl seen over its
front rim is cut off by the rim's depth jump); drop components below `min_area_px`.

    import numpy as np
    from lfd.perception.components import label_components
    mask = np.zeros((120, 160), np.int32); mask[10:50, 10:40] = 1; mask[60:100, 90:150] = 1
    comps = label_components(mask, min_area_px=100)
    [(c.area, c.bbox) for c in comps]     # [(1200, (10, 10, 30, 40)), (2400, (90, 60, 60, 40))]
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass
class Component:
    area: int                          # pixels
    bbox: tuple[int, int, int, int]    # x, y, w, h (OpenCV's stats order)
    mask: np.ndarray                   # (h, w) bool crop at bbox
    label: int = 0                     # 1.. in order of decreasing area

    @property
    def offset(self) -> tuple[int, int]:
        """(v0, u0): the crop's top-left pixel in the full image."""
        return self.bbox[1], self.bbox[0]

    def full_mask(self, shape: tuple[int, int]) -> np.ndarray:
        out = np.zeros(shape, bool)
        x, y, w, h = self.bbox
        out[y:y + h, x:x + w] = self.mask
        return out


def binarize(mask: np.ndarray, threshold: int = 127, invert: bool = False) -> np.ndarray:
    """Soft uint8 mask -> bool by `cv2.threshold` (seed §4.1): I >= threshold is foreground; the
    seed's form keeps I < 127 (a dark foreground), which is `invert=True`."""
    kind = cv2.THRESH_BINARY_INV if invert else cv2.THRESH_BINARY
    _, out = cv2.threshold(np.asarray(mask, np.uint8), threshold - 1, 255, kind)  # > t-1 == >= t
    return out > 0


def depth_edges(depth: np.ndarray, jump: float) -> np.ndarray:
    """Pixels whose 4-neighbour depth differs by more than `jump` metres (either side marked)."""
    d = depth.astype(np.float32)
    edge = np.zeros(d.shape, bool)
    dv = np.abs(np.diff(d, axis=0)) > jump      # (H-1, W)
    du = np.abs(np.diff(d, axis=1)) > jump      # (H, W-1)
    edge[:-1] |= dv
    edge[1:] |= dv
    edge[:, :-1] |= du
    edge[:, 1:] |= du
    return edge


def _components_of(binary: np.ndarray, min_area_px: int) -> list[Component]:
    n, labels, stats, _ = cv2.connectedComponentsWithStats(binary.astype(np.uint8), connectivity=8)
    comps = []
    for k in range(1, n):
        x, y, w, h, area = (int(s) for s in stats[k])
        if area >= min_area_px:
            comps.append(Component(area, (x, y, w, h), labels[y:y + h, x:x + w] == k))
    return comps


def median_u8(x: np.ndarray) -> float:
    """np.median of uint8 values by counting (O(N), no sort): the middle value, or the mean of
    the two middle ones."""
    c = np.cumsum(np.bincount(x, minlength=256))
    n = len(x)
    return 0.5 * float(np.searchsorted(c, (n - 1) // 2, "right") + np.searchsorted(c, n // 2, "right"))


def lab_chroma(rgb: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lab chroma of the mask's pixels as columns (2, N) float32, and their medians (2,) float32."""
    lab = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2LAB)
    a, b = lab[..., 1][mask], lab[..., 2][mask]
    med = np.array([median_u8(a), median_u8(b)], np.float32) if len(a) else np.full(2, np.nan, np.float32)
    return np.stack([a, b]).astype(np.float32), med


def _chroma(rgb: np.ndarray, c: Component) -> np.ndarray:
    x, y, w, h = c.bbox
    return lab_chroma(rgb[y:y + h, x:x + w], c.mask)[1]


def _touch(a: Component, b: Component, gap: int) -> bool:
    """Whether the masks come within `gap` pixels of each other."""
    ax, ay, aw, ah = a.bbox
    bx, by, bw, bh = b.bbox
    if bx > ax + aw + gap or ax > bx + bw + gap or by > ay + ah + gap or ay > by + bh + gap:
        return False
    x0, y0 = min(ax, bx) - gap, min(ay, by) - gap
    W, H = max(ax + aw, bx + bw) + gap - x0, max(ay + ah, by + bh) + gap - y0
    ma, mb = np.zeros((H, W), np.uint8), np.zeros((H, W), bool)
    ma[ay - y0:ay - y0 + ah, ax - x0:ax - x0 + aw] = a.mask
    mb[by - y0:by - y0 + bh, bx - x0:bx - x0 + bw] = b.mask
    grown = cv2.dilate(ma, np.ones((2 * gap + 1, 2 * gap + 1), np.uint8)).astype(bool)
    return bool((grown & mb).any())


def _merge(a: Component, b: Component) -> Component:
    x0, y0 = min(a.bbox[0], b.bbox[0]), min(a.bbox[1], b.bbox[1])
    x1 = max(a.bbox[0] + a.bbox[2], b.bbox[0] + b.bbox[2])
    y1 = max(a.bbox[1] + a.bbox[3], b.bbox[1] + b.bbox[3])
    m = np.zeros((y1 - y0, x1 - x0), bool)
    for c in (a, b):
        x, y, w, h = c.bbox
        m[y - y0:y - y0 + h, x - x0:x - x0 + w] |= c.mask
    return Component(a.area + b.area, (x0, y0, x1 - x0, y1 - y0), m)


def _is_inside_of(a: Component, b: Component, za: float, zb: float, margin: float = 0.1, gap: int = 0) -> bool:
    """Whether b can be a's inside seen over its rim: farther, and within a's width (x range
    grown by `margin` of it and by `gap` px, the depth a sensor loses at a's silhouette); a
    different object behind a's outline reaches past it."""
    ax, _, aw, _ = a.bbox
    bx, _, bw, _ = b.bbox
    grow = margin * aw + gap
    return zb > za and bx >= ax - grow and bx + bw <= ax + aw + grow


def merge_same_color(comps: list[Component], rgb: np.ndarray, max_distance: float,
                     depth: np.ndarray | None = None, gap: int = 6) -> list[Component]:
    """Merge a component into another when they touch (within `gap` px: a depth cut removes a
    pixel on each side of the jump, and a depth sensor loses a few more at a rim), share a
    colour (Lab chroma within `max_distance`) and it can be that one's inside (`_is_inside_of`): the inside of a bowl, cut from its outside by
    the rim's depth jump, rejoins it, while a mug in front of a white telephone, or a cup in
    front of a bowl, stays apart."""
    comps = list(comps)
    chroma = [_chroma(rgb, c) for c in comps]
    z = [0.0 if depth is None else float(np.median(depth[c.bbox[1]:c.bbox[1] + c.bbox[3],
                                                         c.bbox[0]:c.bbox[0] + c.bbox[2]][c.mask]))
         for c in comps]
    merged = True
    while merged:
        merged = False
        for i in range(len(comps)):
            for j in range(len(comps)):
                if i == j or not _is_inside_of(comps[i], comps[j], z[i], z[j], gap=gap):
                    continue
                if np.linalg.norm(chroma[i] - chroma[j]) <= max_distance and _touch(comps[i], comps[j], gap):
                    wi, wj = comps[i].area, comps[j].area
                    chroma[i] = (chroma[i] * wi + chroma[j] * wj) / (wi + wj)
                    comps[i] = _merge(comps[i], comps[j])
                    del comps[j], chroma[j], z[j]
                    merged = True
                    break
            if merged:
                break
    return comps


def label_components(labels: np.ndarray, min_area_px: int, depth: np.ndarray | None = None,
                     depth_edge: float = 0.0, open_px: int = 0, rgb: np.ndarray | None = None,
                     merge_color_distance: float = 0.0) -> list[Component]:
    """Components of every label > 0 (each instance labelled separately), largest first.

    With `depth` and `depth_edge` > 0, depth jumps cut components apart before labelling; with
    `rgb` and `merge_color_distance` > 0, touching pieces of one colour are merged back
    (`merge_same_color`).  `open_px` > 1 applies a morphological opening with a square kernel.
    Pieces are merged before the `min_area_px` filter, so an inside smaller than it rejoins.
    """
    labels = np.asarray(labels)
    fg_full = labels > 0
    rows, cols = np.flatnonzero(fg_full.any(axis=1)), np.flatnonzero(fg_full.any(axis=0))
    if len(rows) == 0:
        return []
    # work on the foreground's bounding box (a few % of the frame): labelling is O(pixels)
    y0, y1, x0, x1 = max(rows[0] - 1, 0), rows[-1] + 2, max(cols[0] - 1, 0), cols[-1] + 2
    comps = _label_crop(labels[y0:y1, x0:x1], fg_full[y0:y1, x0:x1], min_area_px,
                        None if depth is None else depth[y0:y1, x0:x1], depth_edge, open_px,
                        None if rgb is None else rgb[y0:y1, x0:x1], merge_color_distance)
    for c in comps:
        c.bbox = (c.bbox[0] + x0, c.bbox[1] + y0, c.bbox[2], c.bbox[3])
    comps.sort(key=lambda c: (-c.area, c.bbox))
    for i, c in enumerate(comps):
        c.label = i + 1
    return comps


def _label_crop(labels, fg, min_area_px, depth, depth_edge, open_px, rgb, merge_color_distance):
    if depth is not None and depth_edge > 0:
        fg &= ~depth_edges(depth, depth_edge)
    if open_px > 1:
        kernel = np.ones((open_px, open_px), np.uint8)
        fg = cv2.morphologyEx(fg.astype(np.uint8), cv2.MORPH_OPEN, kernel).astype(bool)
    ids = np.unique(labels[fg])
    merging = rgb is not None and merge_color_distance > 0
    floor = max(1, min_area_px // 10) if merging else min_area_px   # small pieces may rejoin
    comps: list[Component] = []
    for k in ids:
        comps += _components_of(fg & (labels == k) if len(ids) > 1 else fg, floor)
    if merging and len(comps) > 1:
        comps = merge_same_color(comps, rgb, merge_color_distance, depth)
    return [c for c in comps if c.area >= min_area_px]
