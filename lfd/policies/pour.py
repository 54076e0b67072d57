"""One-shot pouring from a LeRobot dataset episode: perceive, align (§6.2), plan the replay (§6.3).

    from lfd.policies.pour import load_demo, observe, PourPolicy
    demo = load_demo("outputs/pour/ds_beads", episode=0)
    live = observe(rgb, depth_m, demo.camera)            # cylinders of the live scene, world frame
    plans = PourPolicy(demo).plan(live)                   # grasp candidates, best first
    plans[0].tcp, plans[0].grip                           # TCP poses (Pose) and gripper (1 open) per tick

Conventions: world frame (z up), metres, radians; one tick = one demo frame (1 / fps s).  A source
pose is (centre of its cylinder, rotation); the rotation starts as identity (upright; a cylinder's
spin about its axis is unobservable, so the grasp fixes it) and composes the demo's rotation
vectors on the left (`action` rotvec t: world-frame rotation from frame t to t + 1).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from lfd.datasets.state import ContainerState, unpack_state
from lfd.geometry.camera import Camera, backproject
from lfd.perception.frames import Frame
from lfd.policies.poses import Pose, interpolate

# Plan timing (seconds) and geometry (metres): why each value is what it is.
APPROACH_S, DESCEND_S, CLOSE_S, LIFT_S, CARRY_S, LOWER_S, SETTLE_S = 2.0, 1.0, 0.6, 1.0, 1.6, 1.0, 1.5
PREGRASP_UP = 0.10       # above the grasp before descending: clears the rim with open fingers
GRASP_DEPTH = 0.015      # TCP below the rim: the pads' centre sits on the wall's top 3 cm
FINGER_INSET = 0.002     # rim pinch: TCP this far inside the outer surface (half a thin wall)
CARRY_UP = 0.20          # source base above the table while carried: clears a 17 cm bottle
MAX_OPENING = 0.08       # Panda fingers fully open
WHOLE_TOP_MAX = 0.5 * MAX_OPENING - 0.008   # a top radius below this is grasped whole (a bottle neck)
TOP_SLAB = 0.02          # top radius from points in the top 2 cm of the cylinder


@dataclass(frozen=True)
class Cyl:
    """A live or demo container cylinder (world frame)."""
    center: np.ndarray
    axis: np.ndarray
    radius: float
    height: float
    top_radius: float = np.nan   # outer radius of the top (rim or neck), from the points
    contents: float = 0.0        # share of its silhouette in another colour: what it holds, seen
    shoulder: float = np.nan     # axial span over which the body narrows to the top (a bottle's shoulder)
    top_offset: np.ndarray = field(default_factory=lambda: np.zeros(3))   # a neck's centre from the axis, across it

    @property
    def top(self) -> np.ndarray:
        return self.center + 0.5 * self.height * self.axis


@dataclass
class DemoRef:
    """What a policy reads from one dataset episode (no simulator truth)."""
    source: Cyl                  # first frame
    target: Cyl
    displacement: np.ndarray     # (T, 3) action translation, m
    rotvec: np.ndarray           # (T, 3) action rotation vector, rad
    fps: float
    camera: Camera
    first_rgb: np.ndarray        # (H, W, 3) uint8, for retrieval (baseline)
    name: str = ""
    source_path: np.ndarray | None = None   # (T, 3) perceived source centres, NaN where invalid

    def path_from_target(self) -> np.ndarray:
        """(T, 3) demo source centres with xy relative to the demo target's first-frame centre."""
        return self.source_path - np.array([*self.target.center[:2], 0.0])


def _cyl(c: ContainerState) -> Cyl:
    return Cyl(c.centre.astype(float), c.axis.astype(float), float(c.radius), float(c.height))


def load_demo(root: str | Path, episode: int = 0, repo_id: str | None = None) -> DemoRef:
    """State of frame 0, actions and the first RGB frame of one episode of an lfd dataset."""
    from lfd import constants as C
    from lfd.datasets.calibration import read_dataset_calibration
    from lfd.datasets.local import open_dataset

    root = Path(root)
    ds = open_dataset(root, episodes=[episode], repo_id=repo_id or f"lfd/{root.name}")
    h = ds.hf_dataset.with_format("numpy")
    ep = np.asarray(h["episode_index"]) == episode
    state = np.stack(h[C.OBS_STATE])[ep]    # (T, 18)
    action = np.stack(h[C.ACTION])[ep]      # (T, 6)
    first = ds[0][C.OBS_IMAGE]              # (3, H, W) float in [0, 1]
    rgb = (np.asarray(first).transpose(1, 2, 0) * 255).round().astype(np.uint8)
    camera = next(iter(read_dataset_calibration(root, episode).values()))
    source, frame0 = unpack_state(state)["source"], unpack_state(state[0])
    path = np.where(source.valid[:, None] > 0.5, source.centre, np.nan).astype(float)
    return DemoRef(_cyl(frame0["source"]), _cyl(frame0["target"]), action[:, :3].astype(float),
                   action[:, 3:].astype(float), float(ds.fps), camera, rgb, f"{root.name}#{episode}", path)


def _axial_radial(points: np.ndarray, cyl: Cyl) -> tuple[np.ndarray, np.ndarray]:
    """Each point's coordinate along the cylinder's axis (from its centre) and distance from it."""
    rel = points - cyl.center
    s = rel @ cyl.axis
    return s, np.linalg.norm(rel - np.outer(s, cyl.axis), axis=1)


def _top_slab(points: np.ndarray, cyl: Cyl) -> tuple[np.ndarray, np.ndarray]:
    """Which points lie in the top TOP_SLAB of a cylinder (up to 5 mm above it, within 1 cm
    outside its wall), and every point's distance from its axis."""
    s, radial = _axial_radial(points, cyl)
    return (s > 0.5 * cyl.height - TOP_SLAB) & (s < 0.5 * cyl.height + 0.005) & (radial < cyl.radius + 0.01), radial


def top_radius(points: np.ndarray, cyl: Cyl) -> float:
    """Largest radial distance of the points within the top TOP_SLAB of a cylinder (m): the rim's
    (or a bottle neck's) outer radius, which the body's cylinder fit does not tell."""
    near, radial = _top_slab(points, cyl)
    if near.sum() < 10:
        return cyl.radius
    return float(np.percentile(radial[near], 98))


def neck_circle(points: np.ndarray, cyl: Cyl) -> tuple[float, np.ndarray]:
    """A bottle's neck: its radius (m) and its centre's offset from the body's axis (world,
    across the axis), from a circle fitted to the points within the top TOP_SLAB, in the plane
    across the axis, its centre free (algebraic fit, then refitted twice without the points off it
    by more than 2.5 robust sigmas, 2 mm at least); NaN and no offset with under 10 points.  The
    radial distances from the body's axis (`top_radius`) are no measure of a neck under the depth
    noise: there the body's fitted axis lies up to 12 mm off the neck's centre, and the neck (26 mm)
    came out at 32-38 mm, too wide for the whole grasp, on 6 of dev seeds 630-649; its circle at
    24-25."""
    near, _ = _top_slab(points, cyl)
    none = (np.nan, np.zeros(3))
    if near.sum() < 10:
        return none
    u = np.cross(cyl.axis, [1.0, 0.0, 0.0] if abs(cyl.axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(cyl.axis, u)
    rel = points[near] - cyl.center
    x, y = rel @ u, rel @ v
    keep = np.ones(len(x), bool)
    for _ in range(3):
        A = np.c_[2 * x[keep], 2 * y[keep], np.ones(keep.sum())]
        (cx, cy, k), *_ = np.linalg.lstsq(A, x[keep] ** 2 + y[keep] ** 2, rcond=None)
        r = float(np.sqrt(max(k + cx * cx + cy * cy, 0.0)))
        res = np.abs(np.hypot(x - cx, y - cy) - r)
        keep = res < max(2.5 * 1.4826 * float(np.median(res[keep])), 0.002)
        if keep.sum() < 10:
            return none
    return r, cx * u + cy * v


SHOULDER_TOL = 0.006    # a slice within this of the body's (or the top's) radius belongs to it
SLICE = 0.005           # axial slices of the shoulder's profile


def shoulder_height(points: np.ndarray, cyl: Cyl) -> float:
    """A bottle's shoulder (m along the axis) from the points: the slope of the radius profile
    between the highest slice near the body's radius and the lowest one above it near the top's
    (`Cyl.top_radius`), over the whole drop between the two radii (NaN where the profile does not
    show both)."""
    s, radial = _axial_radial(points, cyl)
    keep = (radial < cyl.radius + 0.01) & (np.abs(s) < 0.5 * cyl.height + 0.005)
    s, radial = s[keep], radial[keep]
    edges = np.arange(-0.5 * cyl.height, 0.5 * cyl.height + SLICE, SLICE)
    idx = np.digitize(s, edges)
    prof = [(edges[i - 1] + 0.5 * SLICE, np.percentile(radial[idx == i], 98))
            for i in range(1, len(edges)) if (idx == i).sum() >= 10]
    body = [(z, r) for z, r in prof if r >= cyl.radius - SHOULDER_TOL]
    if not body:
        return np.nan
    zb, rb = max(body)
    neck = [(z, r) for z, r in prof if z > zb and r <= cyl.top_radius + SHOULDER_TOL]
    if not neck or rb <= min(neck)[1]:
        return np.nan
    zn, rn = min(neck)
    # the slope between the two slices, over the whole drop from the body's radius to the top's
    return float((zn - zb) * (cyl.radius - cyl.top_radius) / (rb - rn))


def observe(rgb: np.ndarray, depth: np.ndarray, camera: Camera, cfg=None) -> list[Cyl]:
    """Container cylinders of one live RGB-D frame (perception's surface fit, world frame)."""
    from lfd.perception.pipeline import ContainerPerception

    perc = ContainerPerception(camera, cfg)
    perc.step(Frame(0, rgb, depth.astype(np.float32)))
    tracks = perc.finish()
    pts_cam, _ = backproject(depth, camera.K, depth_min=0.05, depth_max=camera.depth_max)
    T = camera.world_from_camera
    pts = pts_cam @ T[:3, :3].T + T[:3, 3]
    out = []
    for tr in tracks.tracks:
        if not tr.valid[0]:
            continue
        s = tr.surface
        c = Cyl(s.center[0], s.axis[0] / np.linalg.norm(s.axis[0]), float(s.radius[0]), float(s.height[0]))
        top = Cyl(c.center, c.axis, c.radius, c.height, top_radius(pts, c), float(tr.foreign_share[0]))
        if shape_kind(top) == "bottle":   # its top is a neck: its own circle, then the shoulder down to it
            neck, offset = neck_circle(pts, top)
            if np.isfinite(neck) and neck < top.top_radius:
                top = replace(top, top_radius=neck, top_offset=offset)
            top = replace(top, shoulder=shoulder_height(pts, top))
        out.append(top)
    return out


# The container words of a task text, by what each looks like to the camera (`shape_kind`), and
# the size words that tell two of one kind apart.
KIND_WORDS = {"bottle": ("bottle", "bottles", "flask"), "bowl": ("bowl", "bowls", "basin"),
              "cup": ("cup", "cups", "mug", "mugs", "glass", "beaker", "tumbler")}
SIZE_WORDS = {-1: ("small", "smaller", "smallest", "little", "short", "shorter"),
              1: ("large", "larger", "largest", "big", "bigger", "biggest", "tall", "taller")}
NECK_SHARE = 0.75      # a top narrower than this share of the body's radius is a neck: a bottle
BOTTLE_ASPECT = 1.6    # or a container taller than this many times its width (neck and shoulder
                       # over a body; a cup is about as tall as wide): a sensor's depth noise hides a neck
BOWL_ASPECT = 0.75     # a container less tall than this share of its width is a bowl
CONTENTS_SEEN = 0.02   # a container shows its contents when this much more of its silhouette is in
                       # another colour (beads in a bowl: 11-14 %; inside a cup, hidden: under 1 %)


def shape_kind(c: Cyl) -> str:
    """What a perceived cylinder is, by the words' own meaning: a bottle's top (its neck) is much
    narrower than its body, or it is much taller than wide; a bowl is wider than it is tall; any
    other container is a cup."""
    top = c.top_radius if np.isfinite(c.top_radius) else c.radius
    if top < NECK_SHARE * c.radius or c.height > BOTTLE_ASPECT * 2.0 * c.radius:
        return "bottle"
    if c.height < BOWL_ASPECT * 2.0 * c.radius:
        return "bowl"
    return "cup"


def _named(phrase: str) -> tuple[str, int] | None:
    words = re.findall(r"[a-z]+", phrase)
    kind = next((k for k, ws in KIND_WORDS.items() if any(w in ws for w in words)), None)
    size = next((s for s, ws in SIZE_WORDS.items() if any(w in ws for w in words)), 0)
    return None if kind is None else (kind, size)


def task_roles(task: str | None) -> tuple[tuple[str, int], tuple[str, int]] | None:
    """The (kind, size) of the source and of the target a task text names, as in "pour the beads
    from the small cup into the bowl" (size -1 small, +1 large, 0 not said); None unless it names
    a container kind on both sides of from ... into (or to, onto, in)."""
    m = re.search(r"\bfrom\b(.*?)\b(?:into|onto|to|in)\b(.*)", (task or "").lower())
    if m is None:
        return None
    src, tgt = _named(m.group(1)), _named(m.group(2))
    return (src, tgt) if src and tgt else None


def _size_cost(c: Cyl, d: Cyl) -> float:
    return abs(np.log(c.radius / d.radius)) + abs(np.log(c.height / d.height))


def match_roles(live: list[Cyl], demo: DemoRef, task: str | None = None) -> tuple[Cyl, Cyl]:
    """(source, target) among the live cylinders.  When `task` names both (`task_roles`): a pair
    of the named kinds (`shape_kind`), the smaller or larger of a kind where the text says so, and
    of two alike the one whose contents show (`Cyl.contents`, `CONTENTS_SEEN` more than the
    other's: the source holds the material) as the source.  Otherwise, or when no live pair has
    the named kinds: the pair whose sizes best match the demo's source and target (sum of |log
    ratio| of radius and height; among the named pairs, the last tie break).  Rule stated in
    eval/pour_recipe.md."""
    if len(live) < 2:
        raise ValueError(f"live observation has {len(live)} container(s); need a source and a target")
    pairs = [(i, j) for i in range(len(live)) for j in range(len(live)) if i != j]
    named = task_roles(task)
    if named is not None:
        kinds = [shape_kind(c) for c in live]
        volume = [c.radius ** 2 * c.height for c in live]

        def wrong_size(i: int, want: tuple[str, int]) -> int:
            same = [volume[k] for k in range(len(live)) if kinds[k] == want[0]]
            return int(want[1] != 0 and volume[i] != (min(same) if want[1] < 0 else max(same)))

        fits = [p for p in pairs if kinds[p[0]] == named[0][0] and kinds[p[1]] == named[1][0]]
        if fits:
            i, j = min(fits, key=lambda p: (wrong_size(p[0], named[0]) + wrong_size(p[1], named[1]),
                                            int(live[p[1]].contents > live[p[0]].contents + CONTENTS_SEEN),
                                            _size_cost(live[p[0]], demo.source) + _size_cost(live[p[1]], demo.target)))
            return live[i], live[j]
    i, j = min(pairs, key=lambda p: _size_cost(live[p[0]], demo.source) + _size_cost(live[p[1]], demo.target))
    return live[i], live[j]


def reference_path(start: np.ndarray, disp: np.ndarray, rotvec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Source centres (T, 3) and rotations (T, 3, 3) from integrating the actions from `start`
    (§6.3: the demo's velocities and rotational changes, replayed)."""
    from scipy.spatial.transform import Rotation

    n = len(disp)
    centres = start + np.vstack([np.zeros(3), np.cumsum(disp[:-1], axis=0)])
    rots = [np.eye(3)]
    for rv in rotvec[:-1]:
        rots.append(Rotation.from_rotvec(rv).as_matrix() @ rots[-1])
    return centres.reshape(n, 3), np.stack(rots)


def aligned_start(src: Cyl, tgt: Cyl, demo: DemoRef) -> np.ndarray:
    """§6.2: where the source centre must start so that it stands to the target as in the demo's
    first frame.  xy: the demo's offset; z: the live source's own centre height (both containers
    stand on the table, so the demo's z offset only reflects the two containers' sizes)."""
    offset = demo.source.center - demo.target.center
    return np.array([tgt.center[0] + offset[0], tgt.center[1] + offset[1], src.center[2]])


@dataclass
class PourPlan:
    """TCP poses and gripper commands per tick, and the reference source path being replayed."""
    tcp: list                    # list[Pose]
    grip: np.ndarray             # (N,) 1 open, 0 closed
    phase: list[str]             # (N,) phase name per tick
    replay_from: int             # tick index where the demo replay starts
    reference: np.ndarray        # (T, 3) planned source centres during the replay
    grasp: str = ""
    info: dict = field(default_factory=dict)


def grasp_candidates(src: Cyl, towards: np.ndarray, yaws: tuple[float, ...] = (1.0, -1.0),
                     sides: tuple[float, ...] = (-1.0, 1.0)) -> list[tuple[str, "object"]]:
    """TCP poses in the source's frame (origin at its cylinder centre, world-aligned axes), best first.

    A wider top is pinched at its rim from above (one finger inside, one outside) at either side of
    the pour direction `towards` (`sides`: -1 for side-, +1 for side+), each with the hand yaws
    `yaws` (+1, -1: half a wrist turn apart).  A top narrower than the open gripper (a bottle neck)
    is taken whole from the side, at the neck's own centre (`Cyl.top_offset`): the hand level,
    coming in across the pour direction from either side, the fingers closing along the pour
    direction, so the tilt is a roll about the hand's own approach axis and the palm stays beside
    the neck's opening, not over it.  (The top-down whole
    grasp before it dropped 34 of 40 full bottles in the tilt, seeds 7000-7009, and its palm lay
    3 cm over the opening.)  Which candidate the Panda can carry through the whole tilt
    depends on where the pour happens; the planner checks each by IK and takes the best tracked.

    A rim pinch keeps the hand's +y axis pointing out of the container (`outward_pinch`): side- with
    yaw -1, side+ with yaw +1.  The other two, a half wrist turn away, were the grasp of every
    failed pour of the demo's own cell (spilled beads or pieces left in the source: 20 of 20 over
    seeds 4000-4019, 7000-7009 and the development seeds 500-559; eval/pour_recipe.md).  Where
    `yaws` and `sides` leave only the others, those are kept.
    """
    d = np.array([towards[0], towards[1], 0.0])
    d /= np.linalg.norm(d)
    a = np.cross([0.0, 0.0, 1.0], d)
    z = np.array([0.0, 0.0, -1.0])
    top_z = 0.5 * src.height - GRASP_DEPTH
    r_top = src.top_radius if np.isfinite(src.top_radius) else src.radius
    whole = r_top < WHOLE_TOP_MAX
    out = []
    if whole:
        for label, s in (("side-", -1.0), ("side+", 1.0)):
            for yaw in yaws:
                zh, yh = -s * a, yaw * d      # approach towards the axis; fingers along the pour
                out.append((f"neck {label} yaw{yaw:+.0f}", Pose(np.array([0.0, 0.0, top_z]) + src.top_offset,
                                                                 np.stack([np.cross(yh, zh), yh, zh], axis=1))))
        return out
    # Rim pinches: either side of the rim, fingers across the pour direction, so the tilt is a roll
    # about the finger axis.  (The back of the rim, fingers along the pour, was tried: its tilted
    # wrist lands beyond the Panda's reach in every seeded scene.)
    asked = [(label, s * a, yaw) for label, s in (("side-", -1.0), ("side+", 1.0)) if s in sides for yaw in yaws]
    for label, rim, yaw in [c for c in asked if outward_pinch(c[1], c[2] * a)] or asked:
        y = yaw * a
        R = np.stack([np.cross(y, z), y, z], axis=1)
        p = np.array([0.0, 0.0, top_z]) + (r_top - FINGER_INSET) * rim
        out.append((f"rim {label} yaw{yaw:+.0f}", Pose(p, R)))
    return out


def outward_pinch(rim: np.ndarray, finger_y: np.ndarray) -> bool:
    """A rim pinch at `rim` (the horizontal direction from the container's axis to the grasp) whose
    hand +y axis `finger_y` points out of the container (`grasp_candidates`)."""
    return float(rim @ finger_y) > 0.0


FLOW_SLOPE = np.radians(45.0)   # the material pours over a slope this steep (at 30 deg it dribbled: dev seeds 600-609)
MAX_TILT = np.radians(165.0)    # no more than this: the Panda's wrist, and the pour stays a pour


def needed_tilt(c: Cyl) -> float:
    """The tilt (rad from upright) at which material inside `c` runs out over its top: a cup or a
    bowl empties over its rim past 90 deg; behind a bottle's shoulder (body radius R down to the
    neck's r over the shoulder's height h) it must also roll down the shoulder, 90 deg + atan((R -
    r) / h) + FLOW_SLOPE (a shoulder not seen is taken as 45 deg), at most MAX_TILT."""
    if shape_kind(c) != "bottle" or not np.isfinite(c.top_radius):
        return 0.0
    drop = max(c.radius - c.top_radius, 0.0)
    h = c.shoulder if np.isfinite(c.shoulder) and c.shoulder > 0 else drop
    return float(min(np.pi / 2 + np.arctan2(drop, h) + FLOW_SLOPE, MAX_TILT))


def tilt_gain(src: Cyl, demo: DemoRef) -> float:
    """Factor on the demo's rotational changes (§6.3) so that its largest tilt reaches the live
    source's `needed_tilt`; 1 where the demo's own tilt already does."""
    _, rots = reference_path(np.zeros(3), demo.displacement, demo.rotvec)
    demo_tilt = float(np.arccos(np.clip(rots[:, 2, 2], -1.0, 1.0)).max())
    need = needed_tilt(src)
    return need / demo_tilt if demo_tilt > 0 and need > demo_tilt else 1.0


class PourPolicy:
    """Plans the pour of `demo` for a live observation; `align=False` is the baseline's replay
    relative to the grasped object alone; `yaws` and `sides` the hand yaws and rim sides of its grasp
    candidates (`grasp_candidates`)."""

    def __init__(self, demo: DemoRef, align: bool = True, yaws: tuple[float, ...] = (1.0, -1.0),
                 sides: tuple[float, ...] = (-1.0, 1.0)) -> None:
        self.demo, self.align, self.yaws, self.sides = demo, align, yaws, sides

    def plan(self, live: list[Cyl], home_tcp, task: str | None = None) -> list[PourPlan]:
        """Every grasp candidate's plan; `task`: the command, whose container words choose the
        roles (`match_roles`)."""
        src, tgt = match_roles(live, self.demo, task)
        start = aligned_start(src, tgt, self.demo) if self.align else src.center.copy()
        k = tilt_gain(src, self.demo)
        centres, rots = reference_path(start, self.demo.displacement, self.demo.rotvec * k)
        towards = tgt.center - start if self.align else self.demo.target.center - self.demo.source.center
        plans = []
        for name, grasp in grasp_candidates(src, towards, self.yaws, self.sides):
            plans.append(self._plan_for(src, start, centres, rots, grasp, home_tcp, name))
            plans[-1].info.update(source=src, target=tgt, start=start)
        return plans

    def _plan_for(self, src: Cyl, start, centres, rots, grasp, home_tcp, name: str) -> PourPlan:
        fps = self.demo.fps
        n = lambda s: max(2, int(round(s * fps)))  # noqa: E731 - ticks of a phase
        at = lambda c, R=np.eye(3): Pose(c, R).compose(grasp)  # noqa: E731 - TCP for a source pose
        up = np.array([0.0, 0.0, CARRY_UP])
        g0 = at(src.center)
        segs = [("approach", interpolate(home_tcp, at(src.center + [0, 0, PREGRASP_UP]), n(APPROACH_S)), 1.0),
                ("descend", interpolate(at(src.center + [0, 0, PREGRASP_UP]), g0, n(DESCEND_S)), 1.0),
                ("close", [g0] * n(CLOSE_S), 0.0),
                ("lift", interpolate(g0, at(src.center + up), n(LIFT_S)), 0.0),
                ("carry", interpolate(at(src.center + up), at(start + up), n(CARRY_S)), 0.0),
                ("lower", interpolate(at(start + up), at(start), n(LOWER_S)), 0.0)]
        tcp, grip, phase = [], [], []
        for label, poses, g in segs:
            tcp += poses
            grip += [g] * len(poses)
            phase += [label] * len(poses)
        replay_from = len(tcp)
        tcp += [at(c, R) for c, R in zip(centres, rots)]
        tcp += [tcp[-1]] * n(SETTLE_S)
        grip += [0.0] * (len(tcp) - len(grip))
        phase += ["replay"] * len(centres) + ["settle"] * n(SETTLE_S)
        return PourPlan(tcp, np.array(grip), phase, replay_from, centres, name)
