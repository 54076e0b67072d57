"""`cvrzs_pick` on the Pick env: seed 003's chain (prompt -> detector -> CVR-ZS grasp -> the
calibrated camera and the table plane) planned once at reset, then executed segment by segment.

    from lfd.policies import PolicyOptions, make_policy
    policy = make_policy("cvrzs_pick", env_info, PolicyOptions())   # the models embedded in lfd
    policy.reset(obs, "please pick up the pen")

Each waypoint's segment is solved when it is reached, from the joints last commanded: a straight
TCP line (IK every IK_EVERY control steps, joints linear in between) or, for free moves, IK of
the goal (from the current joints, else from seeded random joints) and minimum-jerk joint
interpolation.  A segment whose IK misses by more than IK_OK is not executed: the policy gives
up (`report().unreachable`).  After the last waypoint it holds its command for 1 s while whatever
it released lands.  The grip command ramps over each segment: a step to "closed" drives the light
fingers at metres per second, through a 9 mm pen in one 2 ms timestep.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd.envs import spec as S
from lfd.envs.spec import EnvInfo
from lfd.policies.base import PolicyOptions, register_policy

IK_OK = 0.01            # worst weighted IK residual (m) a segment may have to be executed
IK_EVERY = 5            # control steps between IK solutions on a straight line
IK_SEEDS = 12           # extra seeded starts for a free move's goal when the current joints do not converge
LAND_S = 1.0            # hold after the last waypoint: whatever was released lands
CAMERA = "top"


@dataclass
class PickReport:
    """What the policy saw and did (an evaluation's failure reasons read it)."""
    prompt: str = ""
    status: str = ""                         # ok | rejected_prompt | not_detected | refused
    object: str | None = None                # what the prompt classifier understood
    prompt_conf: float = 0.0
    box: list | None = None                  # xyxy image px of the detection
    det_conf: float = 0.0
    grasp_px: list | None = None             # X, Y, M (image px), A (rad)
    spread_px: float = 0.0
    spread_deg: float = 0.0
    grasp_centre: list | None = None         # world (m), where it meant to close the fingers
    worst_ik: float | None = None            # worst IK residual over the segments it planned
    unreachable: bool = False


def line_segment(arm, q_now: np.ndarray, cur, wp):
    """A straight TCP line: IK every IK_EVERY steps, warm-started, joints linear in between (steps
    are millimetres apart, so the TCP leaves the line by microns).  Plain damped least squares:
    a null-space pull to mid-range joints leaves 3-5 mm of TCP error, as much as a screw is wide."""
    from lfd.policies.pick import segment_poses
    from lfd.sim.panda import Plan

    poses = segment_poses(*cur, wp)
    keys = list(range(IK_EVERY - 1, len(poses), IK_EVERY))
    if not keys or keys[-1] != len(poses) - 1:
        keys.append(len(poses) - 1)
    q, qs, errs = q_now, [], []
    for i in keys:
        q, e = arm.solve(q, *poses[i], iterations=30)
        qs.append(q)
        errs.append(e)
    t, q0 = np.r_[-1, keys], np.r_[[q_now], qs]
    q = np.stack([np.interp(np.arange(len(poses)), t, q0[:, j]) for j in range(q0.shape[1])], 1)
    return Plan(q, np.array(errs))


def joint_segment(arm, q_now: np.ndarray, wp):
    """A free move: IK of the goal from the current joints, else from seeded random joints
    (deterministic), then minimum-jerk interpolation in joint space."""
    from lfd.geometry.trajectory import min_jerk
    from lfd.sim.panda import Plan

    rng = np.random.default_rng(0)
    lo, hi = arm.chain.lower, arm.chain.upper
    seeds = [q_now] + [lo + (hi - lo) * (0.2 + 0.6 * rng.random(len(lo))) for _ in range(IK_SEEDS)]
    best = (None, np.inf)
    for seed in seeds:
        q, e = arm.solve(seed, wp.pos, wp.rot, iterations=60)
        if e < best[1]:
            best = (q, e)
        if e < 1e-3:
            break
    s = min_jerk(np.arange(1, wp.steps + 1) / wp.steps)[:, None]   # progress in (0, 1]
    return Plan(q_now + s * (best[0] - q_now), np.full(1, best[1]))


class CvrzsPick:
    camera_every = 0

    def __init__(self, env_info: EnvInfo, models, cfg=None) -> None:
        from lfd.policies.arm import ArmKinematics

        self.env_info, self.models, self.cfg = env_info, models, cfg
        self.arm = ArmKinematics(env_info.robot_base)
        self._n_land = int(round(LAND_S / env_info.control_dt))
        self._report, self._marks, self._waypoints = PickReport(), [], []

    def _perceive(self, obs: dict, task: str):
        """Make the planner for this observation's camera (self.policy) and perceive the prompt's object."""
        from lfd.policies.pick import PickPolicy

        cal = obs[S.CAMERA][CAMERA]
        self.policy = PickPolicy(self.models, S.camera_from_obs(obs, CAMERA), table_z=float(
            cal["world_from_camera"][2, 3] - cal["base_from_camera"][2, 3]), cfg=self.cfg)   # the base's height
        return self.policy.perceive(obs[S.PIXELS][CAMERA], task)

    def reset(self, obs: dict, task: str) -> None:
        ee = obs[S.EE_POSE]
        seen = self._perceive(obs, task)
        ok = seen.status == "ok" and seen.object is not None
        self._waypoints = self.policy.plan(seen, ee[:3, 3]) if ok else []
        self._report = self._perceived(seen)
        self._report.worst_ik = 0.0 if ok else None
        self._q, self._cur, self._grip = np.asarray(self.env_info.home_q, float), (ee[:3, 3], ee[:3, :3]), 1.0
        self._segment, self._i, self._j, self._land, self._last, self.phase = [], 0, 0, 0, None, ""
        self._marks = self._seen_marks(seen)

    def _perceived(self, seen) -> PickReport:
        r = PickReport(seen.prompt, seen.status, seen.object, seen.prompt_conf,
                       None if seen.box is None else [float(v) for v in seen.box], seen.det_conf,
                       None if seen.grasp_px is None else [float(v) for v in seen.grasp_px],
                       seen.spread_px, seen.spread_deg)
        if seen.grasp_px is not None:
            r.grasp_centre = [float(v) for v in self.policy.grasp_world(seen)[0]]
        return r

    def act(self, obs: dict) -> np.ndarray | None:
        while self._j >= len(self._segment):
            if self._i >= len(self._waypoints):
                return self._hold()
            if not self._next_segment():
                return None
        q, g = self._segment[self._j]
        self._j += 1
        self._q, self._last = q, np.r_[q, g]
        return self._last

    def _next_segment(self) -> bool:
        wp = self._waypoints[self._i]
        plan = joint_segment(self.arm, self._q, wp) if wp.joint_space else line_segment(self.arm, self._q, self._cur, wp)
        self._report.worst_ik = max(self._report.worst_ik, plan.worst)
        if plan.worst > IK_OK:
            self._report.unreachable, self._waypoints, self._last = True, [], None
            return False
        grips = np.linspace(self._grip, wp.grip, len(plan.q) + 1)[1:]
        self._segment, self._j = list(zip(plan.q, grips)), 0
        self._cur, self._grip, self.phase = (wp.pos, wp.rot), wp.grip, wp.phase
        self._i += 1
        return True

    def _hold(self) -> np.ndarray | None:
        if self._last is None or self._land >= self._n_land:
            return None
        self._land += 1
        self.phase = "land"
        return self._last

    def report(self) -> PickReport:
        return self._report

    def marks(self) -> list:
        return list(self._marks)

    def _seen_marks(self, seen) -> list:
        from lfd.policies.pick import grasp_tips_px
        from lfd.viz.marks import Box2D, Lines2D, Points2D, Text

        out = [Text("prompt", f"{seen.prompt} -> {seen.object} ({seen.prompt_conf:.2f}); {seen.status}")]
        if seen.box is not None:
            out.append(Box2D("detection", seen.box, f"{seen.object} {seen.det_conf:.2f}", camera=CAMERA))
        if seen.grasp_px is not None:
            out += [Lines2D("grasp", [grasp_tips_px(seen.grasp_px)], camera=CAMERA),
                    Points2D("grasp_centre", np.array([seen.grasp_px[:2]]), camera=CAMERA)]
        return out


@register_policy("cvrzs_pick", ("pick",), "seed 003's chain: prompt classifier -> detector -> CVR-ZS grasp -> "
                 "top-down pick into the bin; --prompt-model/--detector/--cvrzs, default: the embedded models")
def make_cvrzs_pick(env_info: EnvInfo, opts: PolicyOptions) -> CvrzsPick:
    from lfd.policies.pick import PickModels, default_models

    dirs = (opts.prompt_model, opts.detector, opts.cvrzs)
    if None in dirs:
        m = default_models()
        dirs = tuple(d or m[k] for d, k in zip(dirs, ("prompt", "detector", "cvrzs")))
    return CvrzsPick(env_info, PickModels.load(*dirs))
