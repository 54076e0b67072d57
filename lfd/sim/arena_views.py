"""Labelled views of the mobile testbed from the robot's head camera, for training the blocks5
detector on what the robot will see (seed 002 trained YOLO on its own simulator's images).

    from lfd.sim.arena_views import arena_view
    rgb, boxes = arena_view(seed=3, size=416)      # boxes: [(class name, (x0, y0, x1, y1) px)]
    rgb, depth, boxes = depth_view(seed=3)         # + the true depth (m), for the monocular depth network

View `seed`: a testbed of that seed with 1-6 blocks in the repository (sometimes none: views without
blocks teach the detector what is not one), the robot 0.3-2.6 m from the repository's centre facing
it within +-25 deg, so blocks fall anywhere in the image.  Boxes are the blocks' visible pixels in a
segmentation render (occlusion and the image's edges cut them), kept when at least `min_area` px.

`depth_view` adds the renderer's true depth and draws the robot's pose from what the controller
sees on a trial: 40 % facing the repository as above, 35 % close behind one block facing it
(0.12-0.8 m from the camera, the approach and the grasp), 25 % anywhere in the testbed at any
heading (walls, tags, the empty floor).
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


def _near_block(rng: np.random.Generator, xy: tuple[float, float]) -> tuple[float, float, float]:
    """A pose whose camera is 0.12-0.8 m from the block at `xy`, facing it within 15 deg."""
    cam_ahead = ROBOT.camera_pos[0]
    for _ in range(1000):
        r, bearing = rng.uniform(0.12, 0.8) + cam_ahead, rng.uniform(-math.pi, math.pi)
        x, y = xy[0] + r * math.cos(bearing), xy[1] + r * math.sin(bearing)
        if -1.8 < x < 1.8 and -1.3 < y < 1.3:
            return x, y, math.atan2(xy[1] - y, xy[0] - x) + rng.uniform(-0.26, 0.26)
    raise RuntimeError("no robot pose found near the block")


def depth_view(seed: int, size: int = ROBOT.camera_size, min_area: int = MIN_AREA
               ) -> tuple[np.ndarray, np.ndarray, list]:
    """(H, W, 3) uint8 RGB, (H, W) float32 true depth (m, z along the optical axis) and the visible
    blocks' boxes of one head-camera view (the pose mixture in the module's doc)."""
    import mujoco

    rng = np.random.default_rng([seed, 21])
    n_blocks = int(rng.integers(0, 7))
    centre = testbed_zones()[REPOSITORY].centre
    robot = replace(ROBOT, camera_size=size)
    mode = rng.choice(3, p=[0.4, 0.35, 0.25])
    if mode == 0:
        start = _start(rng, centre)
    elif mode == 2:
        start = (rng.uniform(-1.7, 1.7), rng.uniform(-1.2, 1.2), rng.uniform(-math.pi, math.pi))
    else:
        start, n_blocks = None, max(n_blocks, 1)
    arena = make_arena(seed, n_blocks=n_blocks, robot=robot, start=start)
    model = arena.compile()
    data = mujoco.MjData(model)
    if mode == 1:                                  # the blocks' places, then the robot behind one of them
        mujoco.mj_forward(model, data)
        name = sorted(arena.blocks)[int(rng.integers(len(arena.blocks)))]
        xy = data.xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)][:2]
        arena = make_arena(seed, n_blocks=n_blocks, robot=robot, start=_near_block(rng, (float(xy[0]), float(xy[1]))))
        model = arena.compile()
        data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with CameraRenderer(model, "robot/head", size, size) as r:
        rgb, depth, seg = r.rgb(data), r.depth(data), r.segmentation(data)
    return rgb, depth, _boxes(model, arena.blocks, seg, min_area)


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
