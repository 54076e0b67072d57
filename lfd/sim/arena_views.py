"""Labelled views of the mobile testbed from the robot's head camera, for training the blocks5
detector on what the robot will see (seed 002 trained YOLO on its own simulator's images).

    from lfd.sim.arena_views import arena_view
    rgb, boxes = arena_view(seed=3, size=416)      # boxes: [(class name, (x0, y0, x1, y1) px)]

View `seed`: a testbed of that seed with 1-6 blocks in the repository (sometimes none: views without
blocks teach the detector what is not one), the robot 0.3-2.6 m from the repository's centre facing
it within +-25 deg, so blocks fall anywhere in the image.  Boxes are the blocks' visible pixels in a
segmentation render (occlusion and the image's edges cut them), kept when at least `min_area` px.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from lfd.sim.arena import REPOSITORY, make_arena, testbed_zones
from lfd.sim.mobile_robot import ROBOT
from lfd.sim.render import CameraRenderer

MIN_AREA = 12          # px: smaller specks are not labelled (a block 3 m away is ~ 5 x 5 px at 416)


def _start(rng: np.random.Generator, centre: tuple[float, float]) -> tuple[float, float, float]:
    """A pose 0.3-2.6 m from the repository's centre, inside the testbed, facing it within 25 deg."""
    for _ in range(1000):
        r, bearing = rng.uniform(0.3, 2.6), rng.uniform(math.pi * 0.9, math.pi * 1.6)
        x, y = centre[0] + r * math.cos(bearing), centre[1] + r * math.sin(bearing)
        if -1.75 < x < 1.75 and -1.25 < y < 1.25:
            yaw = math.atan2(centre[1] - y, centre[0] - x) + rng.uniform(-0.45, 0.45)
            return x, y, yaw
    raise RuntimeError("no robot pose found in the testbed")


def arena_view(seed: int, size: int = ROBOT.camera_size, min_area: int = MIN_AREA) -> tuple[np.ndarray, list]:
    """(H, W, 3) uint8 RGB of the head camera and the visible blocks' boxes."""
    import mujoco

    rng = np.random.default_rng([seed, 20])
    n_blocks = int(rng.choice([0, 1, 2, 3, 4, 5, 6], p=[0.1, 0.1, 0.15, 0.2, 0.2, 0.15, 0.1]))
    centre = testbed_zones()[REPOSITORY].centre
    robot = replace(ROBOT, camera_size=size)
    arena = make_arena(seed, n_blocks=n_blocks, robot=robot, start=_start(rng, centre))
    model = arena.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with CameraRenderer(model, "robot/head", size, size) as r:
        rgb, seg = r.rgb(data), r.segmentation(data)
    return rgb, _boxes(model, arena.blocks, seg, min_area)


def _boxes(model, blocks: dict[str, str], seg: np.ndarray, min_area: int) -> list:
    """[(class, (x0, y0, x1, y1))] of each block's pixels in a geom segmentation (continuous px,
    edges of pixels)."""
    import mujoco

    out = []
    for name, cls in blocks.items():
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        mask = np.isin(seg, np.flatnonzero(model.geom_bodyid == body))
        if mask.sum() < min_area:
            continue
        v, u = np.nonzero(mask)
        out.append((cls, (int(u.min()), int(v.min()), int(u.max()) + 1, int(v.max()) + 1)))
    return out
