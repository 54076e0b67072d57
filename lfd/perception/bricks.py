"""Duplo bricks on a table from one RGB-D frame (seed 004, section V.A), on Open3D:

point cloud (calibrated camera, world frame) -> pass-through -> RANSAC table plane -> second
pass-through over the table -> regions (Euclidean clusters of the brick points, REGION_GAP) ->
bricks (Euclidean clusters of same-colour points: two touching bricks of different colours come
apart, two of the same colour do not, as in the seed) -> per brick its colour, length class
(the top face's minimal rectangle against the 2/4/6-stud lengths), centre, yaw and close
neighbours -> per region its state: `piled` when something stands higher than one brick,
`cluttered` when a brick has a close neighbour, else `uncluttered`.

    from lfd.perception.bricks import perceive_bricks
    seen = perceive_bricks(rgb, depth_m, K, world_from_camera)
    for b in seen.bricks: print(b.colour, b.studs, b.centre, seen.regions[b.region].state)

The camera is the calibration's estimate, never the simulator's; the sizes are the Duplo
dimensions (a task constant, like the pour's table height).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lfd.perception.pointcloud import Plane, clusters, fit_table, on_table, rgbd_cloud

BRICK_HEIGHT = 0.0192
BRICK_WIDTH = 0.0318
BRICK_LENGTHS = {2: 0.0318, 4: 0.0638, 6: 0.0958}
CLOSE = 0.004          # m between two bricks' points: "close to or in contact" (the truth's 5 mm less the depth noise)
REGION_GAP = 0.03      # m: bricks nearer than this share a region
PILED_HEIGHT = 0.035   # m above the table: higher than a brick standing on its side (31.8 mm)
# OpenCV HSV hue ranges (0-179) of the brick colours; saturation and value floors
HUES = {"red": ((0, 9), (170, 180)), "yellow": ((15, 38),), "green": ((45, 90),), "blue": ((95, 130),)}
MIN_SAT, MIN_VAL = 110, 50


@dataclass
class SeenBrick:
    colour: str
    studs: int             # 2, 4, 6; 0 when the top face fits none (e.g. two same-colour bricks as one)
    centre: np.ndarray     # world, the top face's centre
    yaw: float             # rad, of the long side in the world's xy plane
    size: tuple[float, float]   # the top face's rectangle, long and short side (m)
    points: np.ndarray     # indices into BrickScene.points
    top: float             # highest point above the table (m)
    region: int = -1
    neighbours: int = 0


@dataclass
class SeenRegion:
    state: str
    bricks: list[int]
    max_neighbours: int
    top: float
    box: tuple             # cv2.minAreaRect in world xy: ((cx, cy), (w, h), angle_deg)


@dataclass
class BrickScene:
    table: Plane
    points: np.ndarray     # (N, 3) world: the brick-coloured points on the table
    colours: np.ndarray    # (N,) index into HUES
    bricks: list[SeenBrick] = field(default_factory=list)
    regions: list[SeenRegion] = field(default_factory=list)


def colour_labels(rgb_points: np.ndarray) -> np.ndarray:
    """Per point (N, 3 floats 0-1) the index of its colour in HUES, -1 for none (table, robot, bins)."""
    import cv2

    hsv = cv2.cvtColor((np.clip(rgb_points, 0, 1) * 255).astype(np.uint8)[None], cv2.COLOR_RGB2HSV)[0].astype(int)
    h, s, v = hsv.T
    out = np.full(len(rgb_points), -1)
    ok = (s >= MIN_SAT) & (v >= MIN_VAL)
    for k, ranges in enumerate(HUES.values()):
        for lo, hi in ranges:
            out[ok & (h >= lo) & (h < hi)] = k
    return out


def _length_class(long: float, short: float) -> int:
    if not 0.6 * BRICK_WIDTH <= short <= 1.35 * BRICK_WIDTH:
        return 0
    studs, length = min(BRICK_LENGTHS.items(), key=lambda kv: abs(kv[1] - long))
    return studs if abs(length - long) < 0.012 else 0


def _brick(points: np.ndarray, heights: np.ndarray, idx: np.ndarray, colour: str) -> SeenBrick | None:
    import cv2

    top = np.percentile(heights[idx], 98)       # not the max: a speckle or a mixed edge pixel is no pile
    face = idx[heights[idx] > top - 0.008]       # its top face and studs
    if len(face) < 8:
        return None
    (cx, cy), (w, h), angle = cv2.minAreaRect(points[face, :2].astype(np.float32))
    long, short = max(w, h), min(w, h)
    yaw = np.radians(angle if w >= h else angle + 90.0)
    yaw = float((yaw + np.pi / 2) % np.pi - np.pi / 2)
    centre = np.array([cx, cy, float(np.median(points[face, 2]))])
    return SeenBrick(colour, _length_class(long, short), centre, yaw, (float(long), float(short)), idx, float(top))


def _same_colour_bricks(points: np.ndarray, heights: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """Labels of one colour's points by brick.  The upper parts (top faces, studs, anything
    raised) are split into connected components in the image (4-connected pixels): a gap of
    table between two bricks is a few clean pixels there, while in 3D the depth noise (3 mm
    steps at 0.9 m) scatters an obliquely seen face along the view ray and closes a 7 mm gap.
    The lower side faces then join the nearest upper component within 8 mm (3D)."""
    import cv2
    from scipy.spatial import cKDTree

    upper = heights > 0.8 * BRICK_HEIGHT
    labels = np.full(len(points), -1)
    if upper.sum() == 0:
        return labels
    u, v = pixels[upper].T
    mask = np.zeros((v.max() + 2, u.max() + 2), np.uint8)
    mask[v, u] = 1
    n, comp, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=4)
    lab = comp[v, u] - 1
    big = stats[1:, cv2.CC_STAT_AREA] >= 15
    remap = np.where(big, np.cumsum(big) - 1, -1)
    labels[upper] = remap[lab]
    seeds = np.flatnonzero(labels >= 0)
    if len(seeds) and (~upper).any():
        d, j = cKDTree(points[seeds]).query(points[~upper], distance_upper_bound=0.008)
        low = np.flatnonzero(~upper)
        hit = np.isfinite(d)
        labels[low[hit]] = labels[seeds[j[hit]]]
    return labels


def _neighbours(scene: BrickScene) -> None:
    from scipy.spatial import cKDTree

    trees = [cKDTree(scene.points[b.points]) for b in scene.bricks]
    for i, bi in enumerate(scene.bricks):
        for j in range(i + 1, len(scene.bricks)):
            if np.linalg.norm(bi.centre[:2] - scene.bricks[j].centre[:2]) > 0.12:
                continue
            d, _ = trees[j].query(scene.points[bi.points], distance_upper_bound=CLOSE)
            if np.isfinite(d).any():
                bi.neighbours += 1
                scene.bricks[j].neighbours += 1


def _regions(scene: BrickScene, region_of_point: np.ndarray) -> None:
    import cv2

    for b in scene.bricks:
        labels = region_of_point[b.points]
        labels = labels[labels >= 0]
        b.region = int(np.bincount(labels).argmax()) if len(labels) else -1
    for r in range(region_of_point.max() + 1):
        members = [k for k, b in enumerate(scene.bricks) if b.region == r]
        if not members:
            continue
        pts = scene.points[region_of_point == r]
        top = float(max(scene.bricks[k].top for k in members))
        most = max(scene.bricks[k].neighbours for k in members)
        state = "piled" if top > PILED_HEIGHT else "cluttered" if most > 0 else "uncluttered"
        scene.regions.append(SeenRegion(state, members, most, top, cv2.minAreaRect(pts[:, :2].astype(np.float32))))
        for k in members:
            scene.bricks[k].region = len(scene.regions) - 1


def perceive_bricks(rgb: np.ndarray, depth_m: np.ndarray, K: np.ndarray, world_from_camera: np.ndarray,
                    *, seed: int = 0, z_range=(0.3, 2.0)) -> BrickScene:
    """The bricks and regions of one RGB-D frame (see the module's docstring)."""
    cloud = rgbd_cloud(rgb, depth_m, K, z_range=z_range)
    pts = cloud.points @ world_from_camera[:3, :3].T + world_from_camera[:3, 3]
    table = fit_table(pts, seed=seed, viewpoint=world_from_camera[:3, 3])
    keep = on_table(pts, table, min_height=0.005, max_height=0.15)
    labels = colour_labels(cloud.colors[keep])
    pts, px, labels = pts[keep][labels >= 0], cloud.pixels[keep][labels >= 0], labels[labels >= 0]
    scene = BrickScene(table, pts, labels)
    heights = table.height(pts)
    region_of_point = clusters(pts, eps=REGION_GAP, voxel=0.005, min_points=20)
    for k, colour in enumerate(HUES):
        idx = np.flatnonzero(labels == k)
        lab = _same_colour_bricks(pts[idx], heights[idx], px[idx])
        for c in range(lab.max() + 1 if len(lab) else 0):
            b = _brick(pts, heights, idx[lab == c], colour)
            if b is not None:
                scene.bricks.append(b)
    _neighbours(scene)
    _regions(scene, region_of_point)
    return scene
