"""`mobile_fsm`: seed 002's vision-only controller on `lfd/Mobile-v0`: the head camera's tags
(lfd.perception.tags), the blocks5 detector's boxes and the depth at them feed the five-state
machine (lfd.policies.mobile_fsm), whose base commands become wheel speeds and whose arm states
run the pick and place sequences (lfd.policies.mobile_arm).

    from lfd.policies import PolicyOptions, make_policy
    policy = make_policy("mobile_fsm", env.unwrapped.env_info, PolicyOptions())   # the embedded detector
    policy.reset(obs, env.unwrapped.task_description)      # "move the red cube from ..."
    action = policy.act(obs)                               # (7,): arm targets, fingers, wheel speeds

What it reads: the RGB-D frame, the calibrated K and the camera mount (`camera/head`), the task
text; never the simulator's state.  Depth comes from the RGB-D camera (`depth="rgbd"`) or from
the monocular network of `lfd train depth` (`depth="mono"`: lfd.models.depth, `predict(rgb, K,
base_from_camera) -> depth`, the embedded EMBEDDED_DEPTH by default): the only difference between
the seed's two simulations.  The arm (`arm`): "open" is the seed's open-loop arm (the base stops
with the block at a fixed reach straight ahead; the waist stays at 0); "closed" aims the waist and
the reach at the block's 3D position back-projected from its depth when the base stops.

With `depth="mono"` the requested block's place, for the approach's range and for the arm, comes
from where its box's bottom meets the floor (the calibrated camera's ray,
lfd.policies.mobile_percepts.block_centre_on_floor), because the network's depth on a block's face
at grasp range runs 2.5-3 cm short (cubes, dev seeds).  At grasp range a cube's contact is below
the image, so the last contact seen is carried by the wheel odometry (`carried`); a block first
seen that near is reported too near to range (BlockSeen.near) and the base backs away until its
contact is in view.

`report()`: the FSM's transitions and final state, the percepts' counts and where the arm aimed,
from which lfd.eval.mobile names the seed's failure mode of a trial that went wrong.  Units: metres, seconds, radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from lfd.envs import spec as S
from lfd.policies.base import PolicyOptions, register_policy
from lfd.policies.mobile_arm import Waypoint, max_reach, pick_sequence, place_sequence
from lfd.policies.mobile_fsm import BlockSeen, Command, FSMConfig, MobileFSM, Percept, Recovery, State
from lfd.policies.mobile_percepts import CONTACT_MARGIN_PX
from lfd.sim.mobile_robot import ROBOT, MobileRobotConfig

CAMERA = "head"
EMBEDDED_DETECTOR = Path(__file__).resolve().parents[1] / "assets" / "mobile" / "detector"   # train/detector_arena.yaml
EMBEDDED_DEPTH = Path(__file__).resolve().parents[1] / "assets" / "mobile" / "depth"         # train/depth_arena.yaml
CONTROL_DT = 0.1
DEPTH_MODES = ("rgbd", "mono")
ARM_MODES = ("open", "closed")
GRASP_REACH = 0.24            # m ahead of the waist axis: the open-loop arm's pick (the block then in full view)
PLACE_REACH = 0.13            # ... and place (the deposition tag's wall is 0.2 m ahead of the camera then)
# Each class's extent along the approach (the near face to the centre, m) and its height: the
# blocks of seed 002's Table 4.1 (lfd.sim.objects; a lying cylinder's axis points at the robot).
BLOCK_HALF_DEPTH = {"red_cube": 0.02, "green_cube": 0.02, "red_sphere": 0.025, "red_cylinder": 0.05,
                    "green_cylinder": 0.05}
BLOCK_HEIGHT = {"red_cube": 0.04, "green_cube": 0.04, "red_sphere": 0.05, "red_cylinder": 0.05,
                "green_cylinder": 0.05}


def target_class(task: str, names: tuple[str, ...] = tuple(BLOCK_HEIGHT)) -> str:
    """The block class the task text asks for ("move the red cube ..." -> "red_cube")."""
    text = task.lower().replace("_", " ")
    found = [n for n in names if n.replace("_", " ") in text]
    if len(found) != 1:
        raise ValueError(f"task {task!r} names {len(found)} of the block classes {', '.join(names)}; name one")
    return found[0]


def wheel_speeds(v: float, omega: float, c: MobileRobotConfig = ROBOT) -> tuple[float, float]:
    """(left, right) wheel rad/s of a differential drive for forward v (m/s) and yaw rate omega."""
    half = c.track / 2
    return (v - omega * half) / c.wheel_radius, (v + omega * half) / c.wheel_radius


def carried(at, odom_then: tuple[float, float, float], odom_now: tuple[float, float, float],
            max_travel: float = 0.3) -> np.ndarray | None:
    """A fixed point seen at base-frame `at` (x, y) when the odometry read `odom_then`, in the base
    frame at `odom_now`; None once the base has moved more than `max_travel` (m) since (the dead
    reckoning's drift)."""
    (x1, y1, t1), (x2, y2, t2) = odom_then, odom_now
    if math.hypot(x2 - x1, y2 - y1) > max_travel:
        return None
    px = x1 + at[0] * math.cos(t1) - at[1] * math.sin(t1) - x2
    py = y1 + at[0] * math.sin(t1) + at[1] * math.cos(t1) - y2
    return np.array([px * math.cos(t2) + py * math.sin(t2), -px * math.sin(t2) + py * math.cos(t2)])


def grasp_depth(cls: str, c: MobileRobotConfig = ROBOT, reach: float = GRASP_REACH) -> float:
    """Depth (along the camera's axis, m) of a block's near face when its centre is `reach` ahead
    of the waist axis: where the open-loop arm's pick closes on it."""
    ahead = c.arm_mount[0] + reach - c.camera_pos[0]
    return (ahead - BLOCK_HALF_DEPTH[cls]) * math.cos(math.radians(c.camera_pitch_deg))


def expand(waypoints: list[Waypoint], start: tuple[float, ...], waist: float = 0.0,
           dt: float = CONTROL_DT) -> list[tuple[float, ...]]:
    """Per control step (waist, shoulder, elbow, wrist, fingers) targets: each waypoint reached by
    a linear ramp over the first half of its time, then held (no jerk to push the base)."""
    out: list[tuple[float, ...]] = []
    prev = np.asarray(start, float)
    for wp in waypoints:
        goal = np.array([waist, *wp.joints], float)
        n = max(1, round(wp.seconds / dt))
        ramp = max(1, n // 2)
        for k in range(n):
            q = prev + (goal - prev) * min(1.0, (k + 1) / ramp)
            out.append((*q, wp.fingers))
        prev = goal
    return out


@dataclass
class MobileReport:
    block_class: str = ""
    transitions: list = field(default_factory=list)   # [(state, recovery)] as the FSM went
    tag_frames: int = 0
    block_frames: int = 0
    pick_at: list | None = None                       # the block's (x, y, z) in the base frame when the arm set out
    state: str = "NAV_REPOSITORY"                     # the FSM's state when the trial ended


class MobileFSMPolicy:
    camera_every = 2          # a frame every other control step: perception at 5 Hz, control at 10 Hz

    def __init__(self, detector, depth: str = "rgbd", arm: str = "closed", depth_model=None, conf: float = 0.3,
                 config: FSMConfig = FSMConfig(), robot: MobileRobotConfig = ROBOT) -> None:
        if depth not in DEPTH_MODES or arm not in ARM_MODES:
            raise ValueError(f"depth {depth!r} / arm {arm!r}: choose {DEPTH_MODES} / {ARM_MODES}")
        if depth == "mono" and depth_model is None:
            raise ValueError("depth='mono' needs a depth network (lfd train depth)")
        self.detector, self.depth_mode, self.arm_mode = detector, depth, arm
        self.depth_model, self.conf, self.base_cfg, self.robot = depth_model, conf, config, robot
        self._report = MobileReport()

    # --- the protocol ---------------------------------------------------------------------------
    def reset(self, obs: dict, task: str) -> None:
        cls = target_class(task)
        self.fsm = MobileFSM(cls, replace(self.base_cfg, grasp_depth=grasp_depth(cls, self.robot),
                                          camera_ahead=self.robot.camera_pos[0]))
        cam = obs[S.CAMERA][CAMERA]
        self.K, self.base_from_camera = np.asarray(cam["K"], float), np.asarray(cam["base_from_camera"], float)
        self.up = self.base_from_camera[2, :3].copy()
        q = np.asarray(obs[S.AGENT_POS], float)
        self.hold = (*q[:4], 0.0)                      # arm targets held while the base drives
        self.plan: list[tuple[float, ...]] = []
        self._arm_running = False
        self._last_box = None
        self._k, self._seen = 0, None                  # env steps so far; the last frame's percept
        self.odom = (0.0, 0.0, 0.0)                    # the base's pose from its wheel encoders since reset
        self._fix = None                               # mono: the block's last floor contact seen, and odom then
        self._view, self._view_logged = None, None     # the last frame's boxes, tags and depth (recordings)
        self._report = MobileReport(block_class=cls)

    def act(self, obs: dict) -> np.ndarray | None:
        """The next action; `_k` counts the env's steps, so frames are new when it is a multiple of
        camera_every (the env renders at reset and after every camera_every-th step)."""
        self._odometry(obs)
        action = self._act(obs)
        self._k += 1
        return action

    def _odometry(self, obs: dict) -> None:
        """Dead reckoning over the last control step from the measured wheel speeds (agent_pos's
        last two: left, right rad/s), as the robot's own encoders give it."""
        if self._k == 0:
            return
        wl, wr = (float(v) for v in np.asarray(obs[S.AGENT_POS], float)[-2:])
        r, track = self.robot.wheel_radius, self.robot.track
        v, omega = r * (wl + wr) / 2, r * (wr - wl) / track
        x, y, yaw = self.odom
        mid = yaw + omega * CONTROL_DT / 2
        self.odom = (x + v * CONTROL_DT * math.cos(mid), y + v * CONTROL_DT * math.sin(mid), yaw + omega * CONTROL_DT)

    def _act(self, obs: dict) -> np.ndarray | None:
        if self.plan:
            self.hold = self.plan.pop(0)
            return self._action(self.hold)
        p = self._percept(obs)
        cmd = self.fsm.step(p, CONTROL_DT)
        self._report.transitions = [(s.name, r.value) for s, r in self.fsm.transitions]
        if self.fsm.state is State.DONE:
            return None
        if cmd.arm is not None:
            self.plan = self._arm_plan(cmd.arm)
            self._arm_running = True
            self.hold = self.plan.pop(0)
            return self._action(self.hold)
        return self._action(self.hold, cmd)

    def report(self) -> MobileReport:
        if hasattr(self, "fsm"):
            self._report.state = self.fsm.state.name
        return self._report

    def marks(self) -> list:
        return []

    @property
    def phase(self) -> str:
        """The FSM's state and recovery, for a trial's recording."""
        if not hasattr(self, "fsm"):
            return ""
        r = self.fsm.recovery
        return self.fsm.state.name + ("" if r is Recovery.NONE else f" ({r.value})")

    def step_marks(self) -> list:
        """The last frame as the controller saw it, for a trial's recording: the detector's boxes
        (class, score, the range it gave), the tags (id, metres ahead) and, once per new frame, the
        depth it read (the sensor's, or the network's in monocular mode), at a quarter of the side."""
        from lfd.viz.marks import Box2D, Depth2D

        if self._view is None:
            return []
        boxes, tags, depth = self._view
        out = [Box2D("detections", np.array([b for b, _ in boxes], float).reshape(-1, 4),
                     tuple(label for _, label in boxes), camera=CAMERA),
               Box2D("tags", np.array([t.box for t in tags.values() if t.box], float).reshape(-1, 4),
                     tuple(f"tag {i}: {t.forward:.2f} m" for i, t in tags.items() if t.box), camera=CAMERA)]
        if self._view_logged is not self._view:
            self._view_logged = self._view
            out.append(Depth2D(depth[::4, ::4], camera=CAMERA))
        return out

    # --- percepts -------------------------------------------------------------------------------
    def _percept(self, obs: dict) -> Percept:
        """What the frame shows; between frames (camera_every) the last frame's percept again."""
        from lfd.policies.mobile_percepts import tags_seen, wall_ahead

        arm_done, self._arm_running = self._arm_running, False
        state = self.fsm.state
        if self._seen is not None and self._k % self.camera_every and self._seen[0] is state:   # no new frame
            return replace(self._seen[1], arm_done=arm_done, odom=self.odom)
        rgb = obs[S.PIXELS][CAMERA]
        depth = self._depth(obs)
        tags = tags_seen(rgb, self.K, self.up) if state in (State.NAV_REPOSITORY, State.NAV_DEPOSITION) else {}
        self._boxes: list = []                         # (box, label) of each detection (recordings)
        blocks = self._blocks(rgb, depth) if state is State.NAV_BLOCK else ()
        self._report.tag_frames += bool(tags)
        self._report.block_frames += any(b.cls == self.fsm.block_class for b in blocks)
        p = Percept(tags=tags, blocks=blocks, wall_ahead=wall_ahead(depth, self.K, self.up),
                    image_width=rgb.shape[1], arm_done=arm_done, odom=self.odom)
        self._seen = (state, p)
        self._view = (self._boxes, tags, depth)
        return p

    def _depth(self, obs: dict) -> np.ndarray:
        if self.depth_mode == "rgbd":
            return obs[S.DEPTH][CAMERA]
        return self.depth_model.predict(obs[S.PIXELS][CAMERA], self.K, self.base_from_camera)

    def _blocks(self, rgb: np.ndarray, depth: np.ndarray) -> tuple[BlockSeen, ...]:
        boxes, scores, classes = self.detector.predict([np.ascontiguousarray(rgb[..., ::-1])], conf=self.conf)[0]
        names = [self.detector.names[int(c)] for c in classes]
        mine = [i for i, n in enumerate(names) if n == self.fsm.block_class]
        best = max(mine, key=lambda i: float(scores[i])) if mine else None
        seen = []
        for i, (box, score, cls) in enumerate(zip(boxes, scores, names)):
            box = tuple(float(v) for v in box)
            rng, near = self._range(box, depth, cls, i == best)
            seen.append(BlockSeen(cls, (box[0] + box[2]) / 2, rng, float(score), near))
            self._boxes.append((box, f"{cls} {float(score):.2f}" + ("" if rng is None else f", {rng:.2f} m")))
            if i == best:
                self._last_box = (box, depth)
        return tuple(seen)

    def _on_floor(self, box: tuple, cls: str, image_shape: tuple[int, int], mine: bool = False) -> np.ndarray | None:
        """Monocular only: the block's (x, y) in the base frame from its box's floor contact, since
        the network's depth on a block's face at grasp range runs cm short.  Close in, a cube's
        contact drops below the image: for the requested block's box (`mine`) the last contact seen
        then, carried by the wheel odometry (`carried`).  None in RGB-D mode or with neither."""
        from lfd.policies.mobile_percepts import block_centre_on_floor

        if self.depth_mode != "mono":
            return None
        half = BLOCK_HALF_DEPTH[cls]
        at = block_centre_on_floor(box, self.K, self.base_from_camera, half,
                                   half if cls.endswith("sphere") else None, image_shape)
        if mine and at is not None:
            self._fix = (at, self.odom)
        elif mine and self._fix is not None:
            at = carried(*self._fix, self.odom)
        return at

    def _range(self, box: tuple, depth: np.ndarray, cls: str, mine: bool = False) -> tuple[float | None, bool]:
        """The block's near-face depth along the camera's axis, as the FSM's grasp_depth measures it:
        from the floor contact in monocular mode (`_on_floor`), else the depth in its box; and
        whether it is too near to range (BlockSeen.near): the requested block's contact below the
        image with none seen before, where the network's depth would stop the base cm off."""
        from lfd.policies.mobile_percepts import block_depth

        at = self._on_floor(box, cls, depth.shape[:2], mine)
        if at is None:
            below = self.depth_mode == "mono" and mine and box[3] >= depth.shape[0] - CONTACT_MARGIN_PX
            return block_depth(depth, box), below
        ahead = at[0] - self.robot.camera_pos[0] - BLOCK_HALF_DEPTH[cls]
        return float(ahead * math.cos(math.radians(self.robot.camera_pitch_deg))), False

    # --- the arm --------------------------------------------------------------------------------
    def _block_in_base(self) -> np.ndarray | None:
        """The requested block's centre in the base frame (closed loop): in monocular mode its last
        floor contact seen, carried by the odometry from that frame's pose to now; else (or with
        none) from the depth in its last box."""
        from lfd.policies.mobile_percepts import block_centre

        if self._last_box is None:
            return None
        box, depth = self._last_box
        cls = self.fsm.block_class
        at = carried(*self._fix, self.odom) if self.depth_mode == "mono" and self._fix is not None else None
        if at is not None:                        # the contact as its frame saw it, carried to now
            return np.array([at[0], at[1], BLOCK_HEIGHT[cls] / 2])
        return block_centre(depth, box, self.K, self.base_from_camera, BLOCK_HALF_DEPTH[cls])

    def _arm_plan(self, which: str) -> list[tuple[float, ...]]:
        cls = self.fsm.block_class
        height = BLOCK_HEIGHT[cls]
        start = self.hold[:4]
        if which == "place":
            return expand(place_sequence(PLACE_REACH, height, self.robot), start)
        reach, waist = GRASP_REACH, 0.0
        at = self._block_in_base() if self.arm_mode == "closed" else None
        if at is not None:
            dx, dy = at[0] - self.robot.arm_mount[0], at[1] - self.robot.arm_mount[1]
            reach = float(np.clip(math.hypot(dx, dy), 0.14, max_reach(height, self.robot)))   # a block a little
            waist = float(math.atan2(dy, dx))                                  # beyond it: as far as the arm goes
        self._report.pick_at = None if at is None else [round(float(v), 4) for v in at]
        seq = pick_sequence(reach, height, self.robot)
        plan = expand(seq[:-1], start, waist)
        return plan + expand(seq[-1:], plan[-1][:4], 0.0)      # back to the carry pose, the waist straight

    def _action(self, arm: tuple[float, ...], cmd: Command | None = None) -> np.ndarray:
        wl, wr = (0.0, 0.0) if cmd is None else wheel_speeds(cmd.v, cmd.omega, self.robot)
        return np.array([*arm[:5], wl, wr], float)


@register_policy("mobile_fsm", ("mobile",), "seed 002's controller: tags + blocks5 detector + depth -> the five-state "
                 "machine -> wheels and the pick/place arm; --detector DIR, --depth rgbd|mono (--depth-model DIR), --arm open|closed")
def _make(env_info: S.EnvInfo, opts: PolicyOptions) -> MobileFSMPolicy:
    from lfd.models.detector.backends import load_detector

    det = load_detector(opts.detector or EMBEDDED_DETECTOR)
    model = None
    if opts.depth == "mono":
        from lfd.models.depth import load_depth_model

        model = load_depth_model(opts.depth_model or EMBEDDED_DEPTH)
    return MobileFSMPolicy(det, depth=opts.depth, arm=opts.arm, depth_model=model)


__all__ = ["MobileFSMPolicy", "carried", "expand", "grasp_depth", "target_class", "wheel_speeds"]
