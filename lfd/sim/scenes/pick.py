"""The "pick" scene: the Panda at the table, the one-shot objects on the mat under the top camera, a bin.

    import numpy as np
    from lfd.sim.scenes.pick import make_pick_scene, random_placements
    from lfd.sim.scenes import SceneConfig
    placements = random_placements(np.random.default_rng(0), "pen", n_objects=4)
    scene = make_pick_scene(placements, SceneConfig())
    model = scene.compile()          # the Panda attached at ROBOT_BASE; cameras "front" and "top"

The table, mat, lights and top camera are lfd.sim.scenes.workspace's (the camera of the augmentation
inputs), so a live image looks like the one-shot renders the models were trained from.  The bin
(BIN_CENTRE, outside the top camera's view so the detector never sees it) is a static open box.
Placements are seeded, inside the mat with a margin, and non-overlapping: footprints are the
objects' rotated bounding rectangles grown by GAP, compared by the separating-axis test.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lfd.sim.containers import material_spec
from lfd.sim.objects import ONESHOT9, object_spec
from lfd.sim.scenes import workspace as _ws
from lfd.sim.scenes.base import ROBOT_BASE, SCENES, TABLE_HEIGHT, Scene, SceneConfig

BIN_CENTRE = (0.42, -0.30)        # world x, y: beside the mat (y < -0.165 is outside the top view)
BIN_INNER_HALF = (0.08, 0.08)     # 16 x 16 cm inside
BIN_WALL = (0.005, 0.06)          # wall half thickness, wall height (metres)
GAP = 0.02                        # free space between footprints, metres (room for a finger, 2 cm wide)
MARGIN = 0.01                     # free space between a footprint and the mat's edge


@dataclass
class PickScene(Scene):
    placements: tuple[_ws.Placement, ...] = ()
    target: str = ""              # the object the trial asks for (evaluation bookkeeping only)


def _corners(centre: np.ndarray, half: tuple[float, float], yaw: float) -> np.ndarray:
    """(4, 2) corners of a footprint rectangle (half extents along the object's x, y) at `yaw`."""
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * np.asarray(half)
    return local @ np.array([[c, s], [-s, c]]) + centre


def rectangles_overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Separating-axis test of two convex quadrilaterals given as (4, 2) corners."""
    for poly in (a, b):
        for k in range(4):
            edge = poly[(k + 1) % 4] - poly[k]
            axis = np.array([-edge[1], edge[0]])
            pa, pb = a @ axis, b @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


def _footprint(name: str) -> tuple[np.ndarray, tuple[float, float]]:
    """Footprint centre (object frame, x y) and half extents, grown by GAP / 2 on every side."""
    spec = object_spec(name)
    xs = [(p.pos[0] - p.half_extent_xy()[0], p.pos[0] + p.half_extent_xy()[0]) for p in spec.parts]
    ys = [(p.pos[1] - p.half_extent_xy()[1], p.pos[1] + p.half_extent_xy()[1]) for p in spec.parts]
    x0, x1, y0, y1 = min(x[0] for x in xs), max(x[1] for x in xs), min(y[0] for y in ys), max(y[1] for y in ys)
    return np.array([(x0 + x1) / 2, (y0 + y1) / 2]), ((x1 - x0 + GAP) / 2, (y1 - y0 + GAP) / 2)


def _inside_mat(corners: np.ndarray) -> bool:
    lo = np.array(_ws.WORKSPACE_CENTRE) - np.array(_ws.WORKSPACE_HALF) + MARGIN
    hi = np.array(_ws.WORKSPACE_CENTRE) + np.array(_ws.WORKSPACE_HALF) - MARGIN
    return bool(np.all(corners >= lo) and np.all(corners <= hi))


def random_placements(rng: np.random.Generator, target: str, n_objects: int = 4,
                      pool: Sequence[str] = ONESHOT9, tries: int = 200, layouts: int = 20) -> list[_ws.Placement]:
    """The target plus n_objects - 1 other objects of `pool`, at uniform yaw and position on the mat,
    footprints (grown by GAP) not overlapping each other and MARGIN inside the mat's edge.  A layout
    that leaves no room for one object is drawn again (up to `layouts` times) from the same stream."""
    for _ in range(layouts):
        out = _layout(rng, target, n_objects, pool, tries)
        if out is not None:
            return out
    raise ValueError(f"no room on the mat for {n_objects} objects in {layouts} layouts; use fewer objects")


def _layout(rng, target, n_objects, pool, tries) -> list[_ws.Placement] | None:
    others = [n for n in pool if n != target]
    names = [target] + [str(n) for n in rng.choice(others, size=min(n_objects - 1, len(others)), replace=False)]
    placed: list[tuple[_ws.Placement, np.ndarray]] = []
    for name in names:
        offset, half = _footprint(name)
        for _ in range(tries):
            yaw = float(rng.uniform(-math.pi, math.pi))
            origin = np.array(_ws.WORKSPACE_CENTRE) + rng.uniform(-1, 1, 2) * np.array(_ws.WORKSPACE_HALF)
            c, s = math.cos(yaw), math.sin(yaw)
            corners = _corners(origin + np.array([[c, -s], [s, c]]) @ offset, half, yaw)
            if _inside_mat(corners) and not any(rectangles_overlap(corners, q) for _, q in placed):
                break
        else:
            return None
        placed.append((_ws.Placement(name, (float(origin[0]), float(origin[1])), yaw), corners))
    return [p for p, _ in placed]


def _bin() -> str:
    (cx, cy), (hx, hy), (t, h) = BIN_CENTRE, BIN_INNER_HALF, BIN_WALL
    z = TABLE_HEIGHT
    boxes = [(0, 0, z + t, hx + 2 * t, hy + 2 * t, t),                  # floor, then four walls
             (hx + t, 0, z + h / 2, t, hy + 2 * t, h / 2), (-hx - t, 0, z + h / 2, t, hy + 2 * t, h / 2),
             (0, hy + t, z + h / 2, hx, t, h / 2), (0, -hy - t, z + h / 2, hx, t, h / 2)]
    geoms = []
    for k, (x, y, zc, sx, sy, sz) in enumerate(boxes):
        geoms.append(f'<geom name="bin_g{k}" type="box" size="{sx:.4f} {sy:.4f} {sz:.4f}" pos="{x:.4f} {y:.4f} '
                     f'{zc:.4f}" rgba="0.25 0.35 0.55 1" class="object"/>')
    return f'<body name="bin" pos="{cx} {cy} 0">{"".join(geoms)}</body>'


def pick_xml(placements: Sequence[_ws.Placement], cfg: SceneConfig) -> str:
    """The workspace MJCF (table, mat, cameras, objects) with the bin added to the world body."""
    xml = _ws.workspace_xml(placements, cfg)
    return xml.replace("</worldbody>", f"{_bin()}</worldbody>", 1).replace('model="workspace"', 'model="pick"', 1)


def make_pick_scene(placements: Sequence[_ws.Placement], cfg: SceneConfig, target: str = "") -> PickScene:
    return PickScene("pick", pick_xml(placements, cfg), cfg, {}, material_spec(cfg.material), [],
                     robot_base=ROBOT_BASE, placements=tuple(placements), target=target)


def in_bin(xyz: np.ndarray) -> bool:
    """Whether a world point lies inside the bin's walls and below their top (the success test)."""
    (cx, cy), (hx, hy), (_, h) = BIN_CENTRE, BIN_INNER_HALF, BIN_WALL
    return bool(abs(xyz[0] - cx) < hx and abs(xyz[1] - cy) < hy and TABLE_HEIGHT < xyz[2] < TABLE_HEIGHT + h)


@SCENES.register("pick")
def pick_scene(cfg: SceneConfig) -> Scene:
    """Four of the nine one-shot objects at seed-0 poses with the Panda and the bin; `cfg`'s
    container and material fields are unused."""
    return make_pick_scene(random_placements(np.random.default_rng(0), "pen", 4), cfg, target="pen")
