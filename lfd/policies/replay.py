"""Pouring planners on the Pour env: `replay` (the thesis's alignment + replay, §6.2-6.3) and the
`dinobot` baseline (§5: retrieve the most similar demo, replay it relative to the grasped object).

    from lfd.policies import PolicyOptions, make_policy
    policy = make_policy("replay", env_info, PolicyOptions(datasets=("outputs/pour/ds_beads",)))

Both look once: at reset they perceive the live RGB-D frame with the calibrated camera (container
cylinders, lfd.policies.pour.observe), plan every grasp candidate (lfd.policies.pour.PourPolicy),
keep the one whose path the arm's IK tracks best (position weighted over tilt, judged on every 3rd
tick), and then stream its joint targets, one per demo frame.  `hand_yaw` (+1 or -1) keeps the
candidates of that hand yaw only: the two yaws differ by half a turn of the wrist, so a demonstrator
that takes either per scene gives a learned policy two modes to average (`lfd dataset rollouts
--hand-yaw`).  `rim_side` (+1 or -1) does the same for the two sides of the rim: which of them the IK
tracks best changes across scenes, a second switch between modes (`--rim-side`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lfd.envs import spec as S
from lfd.envs.spec import EnvInfo
from lfd.errors import LfdUserError
from lfd.policies.base import PolicyOptions, register_policy

ROT_WEIGHT = 0.15     # m per rad in the IK: at the edge of reach the lip's place beats the last degrees of tilt
CAMERA = "front"


@dataclass
class PourReport:
    """What the planner saw and chose (an evaluation's failure reasons read it)."""
    demo: str = ""                            # the demo it replayed (name root#episode)
    containers_seen: int = 0
    error: str = ""                           # why it did not act ("" when it did)
    grasp: str = ""                           # the grasp candidate it executed
    ik_worst: float | None = None             # worst weighted IK residual of the plan (m)
    source_xy: tuple[float, float] | None = None   # the live cylinder it took for the source
    replay_span: tuple[int, int] | None = None     # action steps [start, stop) of the demo's replay
    demo_fps: float = 0.0
    demo_path: np.ndarray | None = field(default=None, repr=False, metadata={"row": False})   # (T, 3) demo
    # source path, xy relative to the demo's target (the DTW reference)


class PourPlanner:
    camera_every = 0

    def __init__(self, env_info: EnvInfo, demo, library: list | None = None, hand_yaw: int = 0,
                 rim_side: int = 0) -> None:
        from lfd.policies.arm import ArmKinematics

        for flag, value in (("--hand-yaw", hand_yaw), ("--rim-side", rim_side)):
            if value not in (-1, 0, 1):
                raise LfdUserError(f"{flag} {value}: choose +1 or -1 (or 0: either, per scene)")
        self.env_info, self.demo, self.library = env_info, demo, library
        self.hand_yaw, self.rim_side = hand_yaw, rim_side
        self.arm = ArmKinematics(env_info.robot_base)
        self._marks: list = []
        self._ik = None
        self._report = PourReport()

    def reset(self, obs: dict, task: str) -> None:
        from lfd.policies.dinobot import retrieve
        from lfd.policies.pour import PourPolicy, observe
        from lfd.policies.poses import Pose

        self._k, self._ik, self._plan = 0, None, None
        rgb, depth = obs[S.PIXELS][CAMERA], obs[S.DEPTH][CAMERA]
        live = observe(rgb, depth, S.camera_from_obs(obs, CAMERA))
        used = retrieve(rgb, self.library) if self.library else self.demo
        self._check_rate(used)
        self._report = PourReport(used.name, len(live), demo_fps=used.fps, demo_path=used.path_from_target())
        self._marks = self._live_marks(live)
        ee = obs[S.EE_POSE]
        try:
            yaws = (float(self.hand_yaw),) if self.hand_yaw else (1.0, -1.0)
            sides = (float(self.rim_side),) if self.rim_side else (-1.0, 1.0)
            plans = PourPolicy(used, align=self.library is None, yaws=yaws,
                               sides=sides).plan(live, Pose(ee[:3, 3], ee[:3, :3]), task)
        except ValueError as exc:   # fewer than two containers seen
            self._report.error = str(exc)
            return
        q0, fingers = obs[S.AGENT_POS][:S.ARM_JOINTS], obs[S.AGENT_POS][S.ARM_JOINTS:]
        best = min(plans, key=lambda p: self.arm.plan(p.tcp[::3], q0, fingers, rot_weight=ROT_WEIGHT).worst)
        self._plan, self._ik = best, self.arm.plan(best.tcp, q0, fingers, rot_weight=ROT_WEIGHT)
        r = self._report
        r.grasp, r.ik_worst = best.grasp, self._ik.worst
        r.source_xy = tuple(float(v) for v in best.info["source"].center[:2])
        r.replay_span = (best.replay_from, best.replay_from + len(best.reference))
        self._marks += self._plan_marks(best)

    def _check_rate(self, demo) -> None:
        dt = self.env_info.control_dt
        if abs(1.0 / demo.fps - dt) > 0.5 * 0.002:   # more than half a physics step a tick off
            raise LfdUserError(f"demo {demo.name} is at {demo.fps:g} fps but the env steps at {1 / dt:.1f} Hz; "
                               f"make the env with control_hz={demo.fps:g}")

    def act(self, obs: dict) -> np.ndarray | None:
        if self._ik is None or self._k >= len(self._ik.q):
            return None
        k, self._k = self._k, self._k + 1
        return np.r_[self._ik.q[k], self._plan.grip[k]]

    @property
    def phase(self) -> str:
        return self._plan.phase[self._k - 1] if self._plan is not None and 0 < self._k <= len(self._plan.phase) else ""

    def report(self) -> PourReport:
        return self._report

    def marks(self) -> list:
        return list(self._marks)

    @staticmethod
    def _live_marks(live) -> list:
        from lfd.viz.marks import Cylinder

        return [Cylinder(f"cylinders/live_{i}", c.center, c.axis, c.radius, c.height) for i, c in enumerate(live)]

    @staticmethod
    def _plan_marks(plan) -> list:
        from lfd.viz.marks import Path3D, Text

        return [Path3D("plan/source_reference", plan.reference),
                Path3D("plan/tcp", np.array([p.pos for p in plan.tcp])), Text("plan/grasp", plan.grasp)]


def _demos(opts: PolicyOptions) -> list:
    from lfd.policies.pour import load_demo

    roots = opts.need("datasets", "--dataset", "the pour policies replay a demo from an lfd dataset "
                      "(`lfd dataset build`)")
    return [load_demo(r, opts.episode) for r in roots]


@register_policy("replay", ("pour",), "align the demo's first frame to the live scene and replay its actions "
                 "(thesis §6.2-6.3); --dataset: the demo")
def make_replay(env_info: EnvInfo, opts: PolicyOptions) -> PourPlanner:
    return PourPlanner(env_info, _demos(PolicyOptions(datasets=opts.datasets[:1], episode=opts.episode))[0],
                       hand_yaw=opts.hand_yaw, rim_side=opts.rim_side)


@register_policy("dinobot", ("pour",), "DINOBot-style baseline (§5): retrieve the most similar demo among "
                 "--dataset ..., replay it relative to the grasped object")
def make_dinobot(env_info: EnvInfo, opts: PolicyOptions) -> PourPlanner:
    library = _demos(opts)
    return PourPlanner(env_info, library[0], library=library, hand_yaw=opts.hand_yaw, rim_side=opts.rim_side)
