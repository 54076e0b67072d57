"""The mobile task's world (seed 002, section 4.5): a 4 x 3 m testbed with 0.3 m walls, a material
repository holding blocks of the blocks5 classes and a deposition zone in diagonally opposite
corners, each marked by an 18 cm AprilTag (tag36h11) on the wall behind it, and lfd's mobile
manipulator (lfd.sim.mobile_robot) at a seeded start.

    from lfd.sim.arena import make_arena
    arena = make_arena(seed=3)                 # an Arena: xml, tags, blocks, start
    model = arena.compile()

World frame: origin at the testbed's centre on the floor, x along the 4 m side, z up.  A tag's
frame is OpenCV's ArUco convention: origin at the centre of its black square, x right and y up as
one faces it, z out of the wall towards the viewer; `tag_size` is the black square's edge (8 of
its cells, the 6 x 6 code inside a one-cell border), on a white board one cell wider all round.
The tag is built from geoms (one box per run of black cells), so its edges are as sharp as the
renderer draws and need no texture file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lfd.geometry.apriltag import tag_cells
from lfd.sim.mobile_robot import ROBOT, MobileRobotConfig, robot_actuators, robot_xml
from lfd.sim.objects import BLOCKS5, object_body, object_spec

HALF = (2.0, 1.5)                 # inner half extents of the testbed, metres
WALL_HEIGHT, WALL_HALF_T = 0.3, 0.01
TAG_SIZE = 0.18                   # black square's edge (seed 002, section 4.4)
TAG_HEIGHT = 0.115                # centre above the floor: the board (22.5 cm) just clears it, and 0.2 m away the
                                  # tag and its border are in view of the head camera (13 cm up, pitched 5 deg down)
TAG_FAMILY = "tag36h11"
ZONE_HALF = 0.35                  # each zone is a 0.7 x 0.7 m floor patch in its corner
REPOSITORY, DEPOSITION = "repository", "deposition"


@dataclass(frozen=True)
class Tag:
    id: int
    zone: str
    world_from_tag: np.ndarray    # 4x4


@dataclass(frozen=True)
class Zone:
    name: str
    centre: tuple[float, float]
    half: float = ZONE_HALF

    def contains(self, xy) -> bool:
        return bool(abs(xy[0] - self.centre[0]) <= self.half and abs(xy[1] - self.centre[1]) <= self.half)


@dataclass
class Arena:
    xml: str
    tags: tuple[Tag, ...]
    zones: dict[str, Zone]
    blocks: dict[str, str]                   # body name -> blocks5 class
    start: tuple[float, float, float]        # robot x, y, yaw
    robot: MobileRobotConfig = field(default_factory=lambda: ROBOT)

    def compile(self):
        import mujoco

        return mujoco.MjModel.from_xml_string(self.xml)


def _tag_xml(tag: Tag, size: float = TAG_SIZE) -> str:
    """A white board and one thin black box per horizontal run of black cells, in the tag frame
    (boxes stand 1 mm out of the board so that the renderer never mixes the two)."""
    cell = size / 8
    T = tag.world_from_tag
    R = T[:3, :3]
    xyaxes = " ".join(f"{v:.6f}" for v in (*R[:, 0], *R[:, 1]))
    pos = " ".join(f"{v:.6f}" for v in T[:3, 3])
    parts = [f'<geom type="box" size="{5 * cell:.5f} {5 * cell:.5f} 0.001" pos="0 0 -0.001" rgba="1 1 1 1" '
             'contype="0" conaffinity="0"/>']
    cells = tag_cells(tag.id)
    for r in range(8):
        c = 0
        while c < 8:
            if not cells[r, c]:
                c += 1
                continue
            c0 = c
            while c < 8 and cells[r, c]:
                c += 1
            x = (c0 + c) / 2 * cell - size / 2
            y = size / 2 - (r + 0.5) * cell
            parts.append(f'<geom type="box" size="{(c - c0) * cell / 2:.5f} {cell / 2:.5f} 0.0005" '
                         f'pos="{x:.5f} {y:.5f} 0.0005" rgba="0 0 0 1" contype="0" conaffinity="0"/>')
    return f'<body name="tag_{tag.id}" pos="{pos}" xyaxes="{xyaxes}">{"".join(parts)}</body>'


def _wall_tag(tag_id: int, zone: str, wall_x: float, y: float) -> Tag:
    """A tag on the wall at x = wall_x, facing the testbed's centre."""
    inward = -math.copysign(1.0, wall_x)
    z_axis = np.array([inward, 0.0, 0.0])
    y_axis = np.array([0.0, 0.0, 1.0])
    x_axis = np.cross(y_axis, z_axis)
    T = np.eye(4)
    T[:3, :3] = np.stack([x_axis, y_axis, z_axis], axis=1)
    T[:3, 3] = (wall_x + inward * 0.0025, y, TAG_HEIGHT)
    return Tag(tag_id, zone, T)


def _walls() -> str:
    hx, hy = HALF
    t, h = WALL_HALF_T, WALL_HEIGHT / 2
    spec = [(0, hy + t, hx + 2 * t, t), (0, -hy - t, hx + 2 * t, t), (hx + t, 0, t, hy), (-hx - t, 0, t, hy)]
    return "".join(f'<geom name="wall_{k}" type="box" size="{sx} {sy} {h}" pos="{x} {y} {h}" rgba="0.82 0.8 0.76 1" '
                   'friction="0.6 0.01 0.001"/>' for k, (x, y, sx, sy) in enumerate(spec))


def _zone_xml(z: Zone, rgba: str) -> str:
    return (f'<geom name="zone_{z.name}" type="box" size="{z.half} {z.half} 0.0005" pos="{z.centre[0]} {z.centre[1]} '
            f'0.0005" rgba="{rgba}" contype="0" conaffinity="0"/>')


AISLE = 0.7                       # the mouth of that strip, this far from the tag's wall: where a robot surveys the
                                  # repository from (0.3 m from the tag, reversed 0.3 m: lfd.policies.mobile_fsm)
CLEAR_HALF = 0.23                 # the strip the robot drives along to the repository's tag: its half width


def _place_blocks(rng: np.random.Generator, zone: Zone, n: int, keep_clear: tuple[float, float],
                  first: str | None = None) -> list:
    """n (class, x, y, yaw) in the zone, 12 cm apart, outside the strip in front of the tag the robot
    drives along (|y - keep_clear_y| > CLEAR_HALF: the base is 31 cm wide, a bar pokes 5 cm), at least 0.2 m from the
    wall; the first of class `first` when given.  Cubes and spheres lie at any yaw; a cylinder (a
    10 cm bar) points at the strip's mouth (AISLE) within +-15 deg, as bars are stocked on a rack
    facing its aisle, because the 4-DoF arm has no wrist roll and its 7 cm gripper closes only
    across a bar that points at it."""
    placed: list = []
    for _ in range(2000):
        if len(placed) == n:
            break
        x = rng.uniform(zone.centre[0] - zone.half + 0.05, zone.centre[0] + zone.half - 0.05)
        y = rng.uniform(zone.centre[1] - zone.half + 0.05, zone.centre[1] + zone.half - 0.05)
        if abs(y - keep_clear[1]) < CLEAR_HALF or abs(x - keep_clear[0]) < 0.2:
            continue
        if all(math.hypot(x - p[1], y - p[2]) > 0.12 for p in placed):
            cls = BLOCKS5[int(rng.integers(len(BLOCKS5)))]
            cls = first if first is not None and not placed else cls      # the same draws either way
            yaw = float(rng.uniform(-math.pi, math.pi))
            if cls.endswith("cylinder"):       # the bar points at the aisle's mouth, within +-15 deg (the same draw)
                yaw = math.atan2(keep_clear[1] - y, keep_clear[0] - AISLE - x) + math.radians(15) * yaw / math.pi
            placed.append((cls, x, y, yaw))
    return placed


def testbed_zones() -> dict[str, Zone]:
    """The repository (+x, +y corner) and the deposition zone (the opposite corner): every seed's."""
    hx, hy = HALF
    return {REPOSITORY: Zone(REPOSITORY, (hx - ZONE_HALF, hy - ZONE_HALF)),
            DEPOSITION: Zone(DEPOSITION, (-hx + ZONE_HALF, -hy + ZONE_HALF))}


HEADER = """<mujoco model="lfd_mobile">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{dt}" integrator="implicitfast" cone="elliptic" impratio="5"/>
  <visual><global offwidth="{w}" offheight="{w}"/><quality shadowsize="0"/>
    <headlight ambient="0.5 0.5 0.5" diffuse="0.45 0.45 0.45" specular="0 0 0"/></visual>
  <default><default class="object"><geom friction="1.0 0.01 0.001" condim="4" solref="0.004 1"/></default></default>
  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.62 0.62 0.6" rgb2="0.55 0.55 0.53" width="64" height="64"/>
    <material name="floor_mat" texture="floor_tex" texrepeat="8 6" reflectance="0"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.8 0.85 0.9" rgb2="0.5 0.55 0.6" width="32" height="32"/>
  </asset>
"""


def make_arena(seed: int, n_blocks: int = 3, robot: MobileRobotConfig = ROBOT, timestep: float = 0.002,
               start: tuple[float, float, float] | None = None, block: str | None = None) -> Arena:
    """The testbed for seed `seed`: block classes and places in the repository, the robot's start
    (anywhere in the middle 2 x 1.6 m, any heading) unless `start` (x, y, yaw) is given; `block`: a
    class the repository must hold (its first block)."""
    rng = np.random.default_rng(seed)
    hx, hy = HALF
    zones = testbed_zones()
    tags = (_wall_tag(0, REPOSITORY, hx, zones[REPOSITORY].centre[1]),
            _wall_tag(1, DEPOSITION, -hx, zones[DEPOSITION].centre[1]))
    if block is not None and block not in BLOCKS5:
        raise ValueError(f"block {block!r}: choose one of {', '.join(BLOCKS5)}")
    blocks = _place_blocks(rng, zones[REPOSITORY], n_blocks, (hx, zones[REPOSITORY].centre[1]), block)
    if start is None:
        start = (float(rng.uniform(-1.0, 1.0)), float(rng.uniform(-0.8, 0.8)), float(rng.uniform(-math.pi, math.pi)))
    bodies = {f"block_{k}": cls for k, (cls, *_rest) in enumerate(blocks)}
    block_xml = "".join(object_body(object_spec(cls), f"block_{k}", (x, y), yaw, 0.0)
                        for k, (cls, x, y, yaw) in enumerate(blocks))
    world = (f'<geom name="floor" type="plane" size="{hx + 0.5} {hy + 0.5} 0.05" material="floor_mat" '
             f'friction="0.9 0.01 0.001"/>{_walls()}'
             f'{_zone_xml(zones[REPOSITORY], "0.72 0.6 0.42 1")}{_zone_xml(zones[DEPOSITION], "0.45 0.6 0.75 1")}'
             f'{"".join(_tag_xml(t) for t in tags)}<light pos="0 0 3" dir="0 0 -1" diffuse="0.35 0.35 0.35"/>'
             f'{block_xml}{robot_xml(robot, start[:2], start[2])}')
    xml = (HEADER.format(dt=timestep, w=max(robot.camera_size, 640)) + f"<worldbody>{world}</worldbody>"
           f"<actuator>{robot_actuators(robot)}</actuator></mujoco>")
    return Arena(xml, tags, zones, bodies, tuple(start), robot)
