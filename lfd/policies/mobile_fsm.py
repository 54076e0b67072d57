"""The mobile manipulator's finite-state controller (seed 002, section 4.3, Figures 4.2-4.3): five
states, each with its base or arm controller, and two recoveries.

    from lfd.policies.mobile_fsm import MobileFSM, Percept, TagSeen, BlockSeen
    fsm = MobileFSM(block_class="red_cube")
    cmd = fsm.step(Percept(tags={0: TagSeen(forward=1.8, lateral=0.1)}), dt=0.1)
    cmd.v, cmd.omega, cmd.arm, fsm.state

States: 1 NAV_REPOSITORY (drive at the repository's tag until it is `repository_stop` ahead),
2 NAV_BLOCK (reverse `survey_back_s` out of the repository, whose blocks lie beside the approach,
so that turning in place sweeps none; turn to the requested block by eq. 4.1, drive until it is
`grasp_depth` ahead),
3 PICK (the arm's pick sequence), 4 NAV_DEPOSITION (the deposition tag, to `deposition_stop`),
5 PLACE (the arm's place sequence), then DONE.  Recoveries (Figure 4.3(d)): the tag or block of
the state out of sight -> ROTATE in place until it is back; in states 1, 2 and 4 a wall nearer
than `wall_stop` ahead -> BACK_OFF for `back_off_s`, then the state again.  A target missing
for under `lost_grace_s` (a frame or few the detector or tag detector missed) keeps the last
command; the rotation turns towards the side it was last seen on.

Driving at a tag (Figure 4.3(a)) the robot aims at a point out along the tag's normal, 0.8 of the
distance left in front of it (at most `approach_lead`; at most `aim_off_max` from the tag, which
stays in view), so it arrives facing the tag squarely along the strip kept clear of blocks
instead of on whatever line it started (the seed's failure mode 1); a tag seen without its pose
gives the seed's plain bearing.  Far out and off that line, the robot first drives to the
repository's aisle mouth on the tag's normal by wheel odometry (`Percept.odom`), turns back to the
tag and then approaches it (`_via_aisle`): coming at the tag from the side sweeps the blocks that
lie either side of its strip.

Eq. 4.1: omega = (213 - centroid_x) / 45 rad/s on 416 px images, clamped to +-0.05 rad/s.  Here
213, the seed's "midpoint", is the optical centre of the calibrated camera ((416 - 1) / 2 = 207.5
with pixel centres at integers; 213 would steer every approach 5 px to one side), and the pixel
error is scaled by 416 / image width, so the gain holds for any camera size; the clamp is the seed's.  The percepts are what the robot sees (tags by lfd.perception.tags, blocks by the
detector and depth), never the simulator's truth.  Units: metres, seconds, rad/s.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field


class State(enum.IntEnum):
    NAV_REPOSITORY = 1
    NAV_BLOCK = 2
    PICK = 3
    NAV_DEPOSITION = 4
    PLACE = 5
    DONE = 6


class Recovery(enum.Enum):
    NONE = "none"
    ROTATE = "rotate"
    BACK_OFF = "back_off"


@dataclass(frozen=True)
class TagSeen:
    forward: float           # metres ahead of the camera (the seed's d, its x-direction)
    lateral: float           # metres to the right of the optical axis
    normal: tuple[float, float] | None = None   # the tag's face normal (towards the viewer): (right, forward)
    box: tuple[float, float, float, float] | None = None   # its corners' bounds in the image (px; recordings)


@dataclass(frozen=True)
class BlockSeen:
    cls: str
    centroid_x: float        # px
    depth: float | None      # metres to the block (None: no depth there)
    score: float = 1.0
    near: bool = False       # nearer than its range can be told (the monocular floor contact below the image)


@dataclass(frozen=True)
class Percept:
    tags: dict[int, TagSeen] = field(default_factory=dict)
    blocks: tuple[BlockSeen, ...] = ()
    wall_ahead: float | None = None      # metres to the nearest wall straight ahead (depth), None: unknown
    image_width: int = 416
    arm_done: bool = False               # the arm finished its last sequence
    odom: tuple[float, float, float] | None = None   # the base's (x, y, yaw) from its wheel encoders (any fixed frame)


@dataclass(frozen=True)
class Command:
    v: float = 0.0                       # m/s forward
    omega: float = 0.0                   # rad/s, counter-clockwise seen from above
    arm: str | None = None               # a sequence to start: "pick" | "place"


@dataclass(frozen=True)
class FSMConfig:
    repository_tag: int = 0
    deposition_tag: int = 1
    repository_stop: float = 0.3         # the seed's i for state 1 (Figure 4.3(a))
    deposition_stop: float = 0.2         # ... and for state 4
    grasp_depth: float = 0.32            # block this far ahead of the camera: in the arm's reach
    v_max: float = 0.2
    k_heading: float = 1.2               # rad/s per rad of bearing to a tag
    approach_lead: float = 1.0           # aim this far out along the tag's normal (0.8 of the distance left, at most) ...
    aim_off_max: float = 0.4             # ... but at most this far (rad) from the tag, which stays in the 60 deg view
    omega_max: float = 0.5               # driving towards a tag
    block_omega_max: float = 0.05        # eq. 4.1's clamp
    block_centred_px: float = 12.0       # drive forward only once the block is this near the centre (416 px)
    rotate_omega: float = 0.4            # rotate-recovery speed, towards the side the target was last seen
    lost_grace_s: float = 0.5            # a target missing this briefly (detector or tag flicker): the last command goes on
    grasp_tol: float = 0.01              # the block's depth within this of grasp_depth: pick (nearer: back up)
    stop_tol: float = 0.015              # a tag within this of its stop distance: arrived (closer, it leaves the view)
    v_min: float = 0.02                  # the slowest approach (a proportional approach alone never arrives)
    near_back_v: float = -0.05           # a block too near to range (BlockSeen.near): back away this fast
    wall_stop: float = 0.25
    back_off_s: float = 1.5
    back_off_v: float = -0.1
    survey_back_s: float = 3.0           # at the repository's tag: reverse this long (0.3 m) before the search
    repository_aisle: float = 0.7        # line up this far out along the repository tag's normal first (0: off) ...
    aisle_offset: float = 0.08           # ... when the base is farther than this off that line (m)
    aisle_tol: float = 0.05              # the aisle point reached (m)
    face_tol: float = 0.08               # then turned to the tag's remembered place within this (rad)
    camera_ahead: float = 0.115          # the camera's optical centre ahead of the odometry's origin (the axle), m


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class MobileFSM:
    def __init__(self, block_class: str, config: FSMConfig = FSMConfig()) -> None:
        self.block_class, self.cfg = block_class, config
        self.state, self.recovery = State.NAV_REPOSITORY, Recovery.NONE
        self._back_off_left = 0.0
        self._arm_started = False
        self._dt, self._unseen_s, self._last, self._side = 0.1, float("inf"), Command(), 1.0
        self._last_forward: float | None = None      # the target tag's distance when last seen
        self._aisle: tuple | None = None             # (phase, aisle point, tag place) in the odometry frame
        self.transitions: list[tuple[State, Recovery]] = [(self.state, self.recovery)]

    def _set(self, state: State | None = None, recovery: Recovery | None = None) -> None:
        state = self.state if state is None else state
        recovery = self.recovery if recovery is None else recovery
        if (state, recovery) != (self.state, self.recovery):
            if state is not self.state:                  # a new target: nothing of the last one is remembered
                self._unseen_s, self._last, self._side = float("inf"), Command(), 1.0
            self.state, self.recovery = state, recovery
            self.transitions.append((state, recovery))

    def step(self, p: Percept, dt: float) -> Command:
        """One control step: the command for the base or the arm, after any transition."""
        self._dt = dt
        if self.state in (State.PICK, State.PLACE):
            return self._arm(p)
        if self.state is State.DONE:
            return Command()
        if self.recovery is Recovery.BACK_OFF:
            self._back_off_left -= dt
            if self._back_off_left > 0:
                return Command(v=self.cfg.back_off_v)
            self._set(recovery=Recovery.NONE)
        if p.wall_ahead is not None and p.wall_ahead < self.cfg.wall_stop and not self._target_close(p):
            self._back_off_left = self.cfg.back_off_s
            self._set(recovery=Recovery.BACK_OFF)
            return Command(v=self.cfg.back_off_v)
        if self.state is State.NAV_BLOCK:
            return self._to_block(p)
        if self.state is State.NAV_REPOSITORY and (cmd := self._via_aisle(p)) is not None:
            return cmd
        tag = self.cfg.repository_tag if self.state is State.NAV_REPOSITORY else self.cfg.deposition_tag
        stop = self.cfg.repository_stop if self.state is State.NAV_REPOSITORY else self.cfg.deposition_stop
        return self._to_tag(p.tags.get(tag), stop)

    def _target_close(self, p: Percept) -> bool:
        """Near its goal the wall is meant to be close (the tags hang on walls): no back-off then,
        nor while the target was seen within `lost_grace_s` (a frame the detector missed)."""
        recent = self._unseen_s + self._dt <= self.cfg.lost_grace_s
        if self.state is State.NAV_BLOCK:
            return self._block(p) is not None or recent
        tag = self.cfg.repository_tag if self.state is State.NAV_REPOSITORY else self.cfg.deposition_tag
        forward = p.tags[tag].forward if tag in p.tags else (self._last_forward if recent else None)
        return forward is not None and forward < 2 * self.cfg.repository_stop

    def _lost(self) -> Command:
        """The target out of sight: the last command for `lost_grace_s`, then rotate towards the
        side it was last seen on (Figure 4.3(d))."""
        self._unseen_s += self._dt
        if self._unseen_s <= self.cfg.lost_grace_s:
            return self._last
        self._set(recovery=Recovery.ROTATE)
        return Command(omega=self.cfg.rotate_omega * self._side)

    def _seen(self, cmd: Command) -> Command:
        self._unseen_s, self._last = 0.0, cmd
        if cmd.omega:
            self._side = 1.0 if cmd.omega > 0 else -1.0
        return cmd

    def _to_tag(self, tag: TagSeen | None, stop: float) -> Command:
        """Figure 4.3(a): face the tag and drive while d > i; then the state's next."""
        if tag is None:
            return self._lost()
        self._set(recovery=Recovery.NONE)
        if tag.forward <= stop + self.cfg.stop_tol:
            if self.state is State.NAV_REPOSITORY:            # back out of the zone before turning to search
                self._set(State.NAV_BLOCK, Recovery.BACK_OFF)
                self._back_off_left = self.cfg.survey_back_s
            else:
                self._set(State.PLACE)
            self._arm_started = False
            return Command()
        bearing = math.atan2(-tag.lateral, tag.forward)    # rad, positive: the tag is to the left
        if tag.normal is not None:                         # aim out along its normal, the tag kept in view
            lead = min(self.cfg.approach_lead, 0.8 * max(0.0, tag.forward - stop))
            aim = math.atan2(-(tag.lateral + lead * tag.normal[0]), max(tag.forward + lead * tag.normal[1], 1e-3))
            bearing += max(-self.cfg.aim_off_max, min(self.cfg.aim_off_max, aim - bearing))
        omega = max(-self.cfg.omega_max, min(self.cfg.omega_max, self.cfg.k_heading * bearing))
        v = max(self.cfg.v_min, min(self.cfg.v_max, tag.forward - stop)) if abs(bearing) < 0.35 else 0.0
        self._last_forward = tag.forward
        return self._seen(Command(v=v, omega=omega))

    def _via_aisle(self, p: Percept) -> Command | None:
        """The repository's blocks lie either side of the strip in front of its tag: a robot that
        comes at the tag from the side sweeps them.  Seen from farther than `repository_aisle` out
        and more than `aisle_offset` off the tag's normal, the robot first drives to the aisle's
        mouth on that normal by odometry (the tag may leave the view; each new sighting moves the
        point), turns to where the tag was, then approaches it as usual.  None: the usual approach."""
        c = self.cfg
        if not c.repository_aisle or p.odom is None:
            return None
        x, y, yaw = p.odom
        seen = p.tags.get(c.repository_tag)
        phase = None if self._aisle is None else self._aisle[0]
        if seen is not None and seen.normal is not None and phase != "done":
            cam = (x + math.cos(yaw) * (c.camera_ahead + seen.forward) + math.sin(yaw) * seen.lateral,
                   y + math.sin(yaw) * (c.camera_ahead + seen.forward) - math.cos(yaw) * seen.lateral)
            n = (math.cos(yaw) * seen.normal[1] + math.sin(yaw) * seen.normal[0],
                 math.sin(yaw) * seen.normal[1] - math.cos(yaw) * seen.normal[0])    # the tag's normal, odometry frame
            rel = (x - cam[0], y - cam[1])
            along, off = rel[0] * n[0] + rel[1] * n[1], rel[0] * n[1] - rel[1] * n[0]
            if phase is None:
                phase = "aisle" if along > c.repository_aisle + 0.15 and abs(off) > c.aisle_offset else "done"
            self._aisle = (phase, (cam[0] + c.repository_aisle * n[0], cam[1] + c.repository_aisle * n[1]), cam)
        if phase not in ("aisle", "face"):
            return None
        _, goal, tag_at = self._aisle
        if phase == "aisle":
            dx, dy = goal[0] - x, goal[1] - y
            if math.hypot(dx, dy) > c.aisle_tol:
                bearing = _wrap(math.atan2(dy, dx) - yaw)
                omega = max(-c.omega_max, min(c.omega_max, c.k_heading * bearing))
                v = max(c.v_min, min(c.v_max, math.hypot(dx, dy))) if abs(bearing) < 0.35 else 0.0
                return self._seen(Command(v=v, omega=omega))
            self._aisle = ("face", goal, tag_at)
        bearing = _wrap(math.atan2(tag_at[1] - y, tag_at[0] - x) - yaw)
        if abs(bearing) > c.face_tol:
            return self._seen(Command(omega=math.copysign(c.rotate_omega, bearing)))
        self._aisle = ("done", goal, tag_at)
        return None

    def _block(self, p: Percept) -> BlockSeen | None:
        mine = [b for b in p.blocks if b.cls == self.block_class]
        return max(mine, key=lambda b: b.score) if mine else None

    def _to_block(self, p: Percept) -> Command:
        """Figure 4.3(b), eq. 4.1: turn the block to the image centre, then drive to grasp range."""
        block = self._block(p)
        if block is None:
            return self._lost()
        self._set(recovery=Recovery.NONE)
        error_px = ((p.image_width - 1) / 2 - block.centroid_x) * 416 / p.image_width   # eq. 4.1's 213 - centroid_x
        omega = max(-self.cfg.block_omega_max, min(self.cfg.block_omega_max, error_px / 45))
        if block.near:                                    # back away until its range can be told
            return self._seen(Command(v=self.cfg.near_back_v, omega=omega))
        gap = None if block.depth is None else block.depth - self.cfg.grasp_depth
        if gap is not None and abs(gap) <= self.cfg.grasp_tol and abs(error_px) < self.cfg.block_centred_px:
            self._set(State.PICK)
            self._arm_started = False
            return self._arm(p)
        centred = abs(error_px) < 3 * self.cfg.block_centred_px
        if gap is not None and gap < -self.cfg.grasp_tol and not centred:   # too close to turn to: back away as it turns
            return self._seen(Command(v=self.cfg.near_back_v, omega=omega))
        v = 0.0 if not centred or gap is None else math.copysign(max(self.cfg.v_min, min(self.cfg.v_max, abs(gap))), gap)
        return self._seen(Command(v=v, omega=omega))

    def _arm(self, p: Percept) -> Command:
        """Figure 4.3(c): start the state's arm sequence once, wait for it, then the next state."""
        if not self._arm_started:
            self._arm_started = True
            return Command(arm="pick" if self.state is State.PICK else "place")
        if p.arm_done:
            self._set(State.NAV_DEPOSITION if self.state is State.PICK else State.DONE)
        return Command()
