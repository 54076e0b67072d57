"""The brick-sorting scene of seed 004: 24 Duplo bricks on the table in one of three clutter levels,
three bins at known places, the Panda, and a head-mounted RGB-D camera looking down.

    from lfd.sim.bricks import make_sort_scene, brick_truth
    scene = make_sort_scene("cluttered", seed=3)          # laid out and physically settled
    truth = brick_truth(scene)                             # per brick: pose, colour, length, contacts, state

Bricks have Duplo proportions (16 mm stud pitch: 2x2 = 31.8 x 31.8 x 19.2 mm, 2x4 = 63.8 mm and
2x6 = 95.8 mm long), as boxes that push, topple and stack, with their studs drawn (visual only).
The levels follow the seed's Table I: `uncluttered` 24 bricks in 0.41 x 0.24 m (244 bricks/m^2),
`cluttered` in 0.27 x 0.22 m (404) all on the table, `piled` in 0.22 x 0.19 m (574) with bricks on
top of others.  Layouts: uncluttered by random sequential placement (random yaw, no overlap);
cluttered by rows packed with random gaps of 0-6 mm and jitter; piled as a packed first layer with
the rest dropped onto it.  Then the physics settles them (until every brick is below 2 mm/s).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lfd.sim.camera import CameraConfig
from lfd.sim.scenes.base import _HEADER, ROBOT_BASE, TABLE_HEIGHT, _table

PITCH = 0.016
WIDTH = 0.0318               # a 2-stud side
HEIGHT = 0.0192              # body height, studs not counted
STUD_H, STUD_R = 0.0045, 0.0047
LENGTHS = {2: 0.0318, 4: 0.0638, 6: 0.0958}
COLOURS = {"red": (0.80, 0.10, 0.08), "yellow": (0.95, 0.78, 0.06), "blue": (0.08, 0.28, 0.80)}   # one bin each
MIX = {2: 14, 4: 7, 6: 3}    # 24 bricks by length class
LEVELS = {"uncluttered": (0.41, 0.24), "cluttered": (0.27, 0.22), "piled": (0.22, 0.19)}
AREA_CENTRE = (0.55, 0.05)   # in front of the Panda, where it reaches top-down without folding onto itself
BINS = {"bin_a": (0.30, -0.40), "bin_b": (0.48, -0.40), "bin_c": (0.66, -0.40)}
SORT_KEYS = {"colour": {"red": "bin_a", "yellow": "bin_b", "blue": "bin_c"},     # the bin of each class
             "length": {2: "bin_a", 4: "bin_b", 6: "bin_c"}}
BIN_HALF, BIN_WALL = (0.075, 0.075), (0.006, 0.08)   # inner half size; wall thickness, height
FINGER_STOP_SOLREF = (0.004, 1.0)   # MuJoCo's default (0.02, 1; 0.9, 0.95) lets an empty 60 N grasp cross the
FINGER_STOP_SOLIMP = (0.99, 0.999, 0.001)   # fingers by 5 cm, where they jam (they reopen with these)
GRIP_KP, GRIP_KV = 1000.0, 150.0   # N/m, N s/m: the fingers close at about 0.5 m/s and open in 0.15 s, not slam
                                    # shut at 6 m/s on a 13 g brick (the pick's gains); 75 N on a brick
HEAD_CAMERA = CameraConfig(width=640, height=480, fovy_deg=43.0, position=(1.13, 0.05, 1.40),
                           lookat=(0.55, 0.05, TABLE_HEIGHT))   # a Kinect on a head across the table, looking down


@dataclass(frozen=True)
class Brick:
    name: str
    studs: int               # length class: 2, 4 or 6 studs long
    colour: str
    xy: tuple[float, float]
    yaw: float
    z: float = TABLE_HEIGHT + HEIGHT / 2

    @property
    def length(self) -> float:
        return LENGTHS[self.studs]


def _mix(rng: np.random.Generator, n: int) -> list[tuple[int, str]]:
    """n (studs, colour) pairs: the 24-brick mix scaled to n, colours dealt in turn, shuffled."""
    studs = [s for s, k in MIX.items() for _ in range(round(k * n / 24))]
    studs = (studs + [2] * n)[:n]
    names = list(COLOURS)
    pairs = [(s, names[i % len(names)]) for i, s in enumerate(studs)]
    order = rng.permutation(n)
    return [pairs[i] for i in order]


def brick_corners(xy, yaw: float, length: float, grow: float = 0.0) -> np.ndarray:
    """(4, 2) corners of a brick's footprint at `yaw`, grown by `grow` on every side."""
    from lfd.sim.scenes.pick import _corners

    return _corners(np.asarray(xy, float), (length / 2 + grow, WIDTH / 2 + grow), yaw)


def _scatter(rng, pairs, size, gap: float = 0.007, tries: int = 3000) -> list[Brick] | None:
    """Random sequential placement in a size[0] x size[1] box: random yaw, at least `gap` apart;
    long bricks first (they jam last otherwise).  Only neighbours within their bounding circles
    take the exact (separating-axis) test."""
    from lfd.sim.scenes.pick import rectangles_overlap

    placed, polys, centres, radii = [], [], [], []
    for k, (studs, colour) in enumerate(sorted(pairs, key=lambda p: -p[0])):
        radius = np.hypot(LENGTHS[studs] / 2 + gap / 2, WIDTH / 2 + gap / 2)
        for _ in range(tries):
            yaw = rng.uniform(-np.pi / 2, np.pi / 2)
            half = np.abs(brick_corners((0, 0), yaw, LENGTHS[studs])).max(axis=0)
            xy = rng.uniform(-np.asarray(size) / 2 + half, np.asarray(size) / 2 - half)
            near = np.flatnonzero(np.hypot(*(np.asarray(centres) - xy).T) < np.asarray(radii) + radius) \
                if centres else []
            poly = brick_corners(xy, yaw, LENGTHS[studs], gap / 2)
            if not any(rectangles_overlap(poly, polys[i]) for i in near):
                break
        else:
            return None
        polys.append(poly)
        centres.append(xy)
        radii.append(radius)
        placed.append(Brick(f"brick{k:02d}", studs, colour, tuple(xy), float(yaw)))
    return placed


def _rows(rng, pairs, size, max_gap: float = 0.006) -> tuple[list[Brick], list[tuple[int, str]]]:
    """Bricks packed in rows along x across a size box (random order, gaps 0..max_gap, small
    jitter); returns the bricks and the pairs that did not fit."""
    placed, left = [], list(pairs)
    n_rows = int(size[1] // (WIDTH + max_gap / 2))
    pitch = size[1] / n_rows
    for r in range(n_rows):
        x, y = -size[0] / 2, -size[1] / 2 + pitch * (r + 0.5)
        while left:
            studs, colour = left[0]
            gap = rng.uniform(0.0, max_gap)
            if x + gap + LENGTHS[studs] > size[0] / 2:
                break
            left.pop(0)
            cx = x + gap + LENGTHS[studs] / 2
            placed.append(Brick("", studs, colour, (cx, y + rng.uniform(-1, 1) * 0.002), float(rng.uniform(-0.08, 0.08))))
            x = cx + LENGTHS[studs] / 2
    return placed, left


def layout(level: str, seed: int, n: int = 24) -> list[Brick]:
    """The bricks' initial poses (before settling), centred on AREA_CENTRE."""
    if level not in LEVELS:
        raise ValueError(f"scene {level!r}: choose one of {', '.join(LEVELS)}")
    rng = np.random.default_rng([seed, 4])
    size = LEVELS[level]
    pairs = _mix(rng, n)
    if level == "uncluttered":
        for _ in range(50):
            bricks = _scatter(rng, pairs, size)
            if bricks is not None:
                break
        else:
            raise RuntimeError("could not scatter the bricks without overlap")
    else:
        bricks, left = _rows(rng, pairs, size)
        if level == "piled":   # the rest (at least a quarter) dropped onto the first layer
            spill = bricks[int(0.75 * n):] if not left else []
            bricks, left = bricks[:len(bricks) - len(spill)], [(b.studs, b.colour) for b in spill] + left
            for k, (studs, colour) in enumerate(left):
                xy = rng.uniform(-np.asarray(size) / 2 + 0.03, np.asarray(size) / 2 - 0.03)
                bricks.append(Brick("", studs, colour, tuple(xy), float(rng.uniform(-np.pi / 2, np.pi / 2)),
                                    z=TABLE_HEIGHT + HEIGHT * (1.6 + 1.1 * (k % 3))))
        elif left:
            raise RuntimeError(f"{len(left)} bricks did not fit the {level} rows")
    return [Brick(f"brick{k:02d}", b.studs, b.colour, (b.xy[0] + AREA_CENTRE[0], b.xy[1] + AREA_CENTRE[1]), b.yaw, b.z)
            for k, b in enumerate(bricks)]


def _brick_xml(b: Brick) -> str:
    r, g, bl = COLOURS[b.colour]
    rgba = f"{r} {g} {bl} 1"
    studs = "".join(
        f'<geom type="cylinder" size="{STUD_R} {STUD_H / 2}" pos="{x:.4f} {y:.4f} {HEIGHT / 2 + STUD_H / 2:.4f}" '
        f'rgba="{rgba}" contype="0" conaffinity="0" mass="0"/>'
        for x in (np.arange(b.studs // 2) - (b.studs // 2 - 1) / 2) * 2 * PITCH for y in (-PITCH / 2, PITCH / 2))
    quat = f"{np.cos(b.yaw / 2):.6f} 0 0 {np.sin(b.yaw / 2):.6f}"
    return (f'<body name="{b.name}" pos="{b.xy[0]:.5f} {b.xy[1]:.5f} {b.z:.5f}" quat="{quat}"><freejoint/>'
            f'<geom name="{b.name}_g" type="box" size="{b.length / 2:.5f} {WIDTH / 2:.5f} {HEIGHT / 2:.5f}" '
            f'rgba="{rgba}" class="brick"/>{studs}</body>')


def _bin_xml(name: str, centre) -> str:
    (hx, hy), (t, h) = BIN_HALF, BIN_WALL
    z = TABLE_HEIGHT
    boxes = [(0, 0, z + t / 2, hx + t, hy + t, t / 2), (hx + t / 2, 0, z + h / 2, t / 2, hy + t, h / 2),
             (-hx - t / 2, 0, z + h / 2, t / 2, hy + t, h / 2), (0, hy + t / 2, z + h / 2, hx, t / 2, h / 2),
             (0, -hy - t / 2, z + h / 2, hx, t / 2, h / 2)]
    geoms = "".join(f'<geom type="box" size="{sx:.4f} {sy:.4f} {sz:.4f}" pos="{x:.4f} {y:.4f} {zc:.4f}" '
                    f'rgba="0.55 0.55 0.6 1"/>' for x, y, zc, sx, sy, sz in boxes)
    return f'<body name="{name}" pos="{centre[0]} {centre[1]} 0">{geoms}</body>'


def sort_xml(bricks: list[Brick], camera: CameraConfig = HEAD_CAMERA, timestep: float = 0.002) -> str:
    header = _HEADER.format(timestep=timestep, w=camera.width, h=camera.height).replace(
        "<default>", '<default>\n    <default class="brick">\n      <geom friction="0.45 0.005 0.0005" '
        'solref="0.004 1" solimp="0.95 0.99 0.001" condim="4" density="700"/>\n    </default>', 1)
    world = "".join(_bin_xml(k, c) for k, c in BINS.items()) + "".join(_brick_xml(b) for b in bricks)
    return (f'<mujoco model="sort">{header}<worldbody><light pos="0.4 0 2.2" dir="0 0 -1" diffuse="0.5 0.5 0.5"/>'
            f'<geom name="floor" type="plane" size="3 3 0.1" material="floor_mat"/>{_table()}'
            f'{camera.mjcf("head")}{world}</worldbody></mujoco>')


@dataclass
class SortScene:
    level: str
    seed: int
    bricks: list[Brick]
    model: object
    data: object
    camera: CameraConfig = field(default=HEAD_CAMERA)
    settle_s: float = 0.0


def settle(model, data, bodies: list[int], max_s: float = 3.0, speed: float = 0.002, on_step=None) -> float:
    """Step until every body in `bodies` moves slower than `speed` m/s (checked every 10 ms, when
    `on_step()` is called too)."""
    import mujoco

    steps = max(1, int(round(0.01 / model.opt.timestep)))
    while data.time < max_s:
        for _ in range(steps):
            mujoco.mj_step(model, data)
        if on_step is not None:
            on_step()
        v = np.array([np.linalg.norm(data.cvel[b][3:]) for b in bodies])
        if data.time > 0.1 and v.max() < speed:
            break
    return float(data.time)


def make_sort_scene(level: str, seed: int, n: int = 24, with_robot: bool = True,
                    camera: CameraConfig = HEAD_CAMERA) -> SortScene:
    """The scene compiled (the Panda attached at ROBOT_BASE, in its home pose) and settled."""
    import mujoco

    bricks = layout(level, seed, n)
    spec = mujoco.MjSpec.from_string(sort_xml(bricks, camera))
    if with_robot:
        from lfd.sim.robots import PANDA_PREFIX, attach_panda

        attach_panda(spec, ROBOT_BASE)
        for body in spec.bodies:       # Franka's controller compensates the arm's weight: no sag under the servos
            if body.name.startswith(PANDA_PREFIX):
                body.gravcomp = 1.0
    model = spec.compile()
    data = mujoco.MjData(model)
    if with_robot:   # at home, commanded to stay there
        from lfd.sim.panda import ARM_JOINTS, PandaController
        from lfd.sim.robots import PANDA_HOME

        for j, q in zip(ARM_JOINTS, PANDA_HOME):
            data.qpos[model.joint(j).qposadr[0]] = q
        for i in (1, 2):   # stiff finger stops: closed on nothing, 60 N would push the fingers 5 cm through
            j = model.joint(f"panda/finger_joint{i}").id        # their limit and jam them there
            model.jnt_solref[j], model.jnt_solimp[j, :3] = FINGER_STOP_SOLREF, FINGER_STOP_SOLIMP
        PandaController(model, data, grip_kp=GRIP_KP, grip_kv=GRIP_KV).command(np.asarray(PANDA_HOME), grip=1.0)
    mujoco.mj_forward(model, data)
    scene = SortScene(level, seed, bricks, model, data, camera)
    scene.settle_s = settle(model, data, [model.body(b.name).id for b in bricks])
    return scene


CLOSE = 0.005         # bricks closer than this (m) are "close to or in contact with" each other
REGION_GAP = 0.03     # bricks closer than this share a region (the seed's Euclidean clustering threshold)
STATES = ("uncluttered", "cluttered", "piled")


def _gaps(model, data, geoms: list[int], distmax: float) -> np.ndarray:
    """(n, n) distances between the bricks' box geoms (MuJoCo's mj_geomDistance), distmax where farther."""
    import mujoco

    n = len(geoms)
    out = np.full((n, n), distmax)
    fromto = np.zeros(6)
    for i in range(n):
        for j in range(i + 1, n):
            out[i, j] = out[j, i] = mujoco.mj_geomDistance(model, data, geoms[i], geoms[j], distmax, fromto)
    return out


def _components(adjacent: np.ndarray) -> np.ndarray:
    labels = np.full(len(adjacent), -1)
    for seed in range(len(adjacent)):
        if labels[seed] >= 0:
            continue
        labels[seed], todo = labels.max() + 1, [seed]
        while todo:
            i = todo.pop()
            for j in np.flatnonzero(adjacent[i] & (labels < 0)):
                labels[j] = labels[seed]
                todo.append(j)
    return labels


def brick_truth(scene: SortScene) -> dict:
    """The simulator's truth (for evaluation only, never for a policy): per brick its centre,
    yaw, colour, studs, whether it rests on the table, its close neighbours; the regions (bricks
    closer than REGION_GAP, transitively) and each region's state: `piled` if a brick rests above
    the first layer, else `cluttered` if two bricks are closer than CLOSE, else `uncluttered`."""
    m, d = scene.model, scene.data
    geoms = [m.geom(f"{b.name}_g").id for b in scene.bricks]
    pos = np.array([d.xpos[m.body(b.name).id] for b in scene.bricks])
    xmat = np.array([d.xmat[m.body(b.name).id].reshape(3, 3) for b in scene.bricks])
    gaps = _gaps(m, d, geoms, REGION_GAP * 2)
    np.fill_diagonal(gaps, np.inf)
    close = gaps < CLOSE
    raised = pos[:, 2] > TABLE_HEIGHT + 0.75 * HEIGHT + 0.004    # resting on something, not the table
    fallen = pos[:, 2] < TABLE_HEIGHT - 0.01
    regions = _components(gaps < REGION_GAP)
    states = []
    for r in range(regions.max() + 1):
        members = regions == r
        states.append("piled" if raised[members].any() else "cluttered" if close[members].any() else "uncluttered")
    bricks = [{"name": b.name, "colour": b.colour, "studs": b.studs, "centre": pos[k].tolist(),
               "yaw": float(np.arctan2(xmat[k][1, 0], xmat[k][0, 0])), "on_table": not raised[k] and not fallen[k],
               "fallen": bool(fallen[k]), "neighbours": int(close[k].sum()), "region": int(regions[k])}
              for k, b in enumerate(scene.bricks)]
    return {"bricks": bricks, "region_states": states}
