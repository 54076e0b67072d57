"""Cartesian and gripper control of the menagerie Panda: poses in, joint position targets out.

The arm's seven actuators are position servos, so Cartesian control is inverse kinematics
(`lfd.sim.ik`) of each tool-centre-point (TCP) pose, warm-started from the previous solution, sent
as joint targets.  `plan` solves a whole pose sequence before anything moves, so a caller can
reject an unreachable plan (and try another grasp) without touching the simulation.

    import mujoco
    from lfd.sim.panda import PandaController
    ctl = PandaController(model, data)          # model of scene "panda_pour"
    plan = ctl.plan([(pos, rot)] * 10)          # any (pos, rot) pairs or objects with .pos/.rot
    for q in plan.q:
        ctl.command(q, grip=1.0); [mujoco.mj_step(model, data) for _ in range(17)]

Frames: world, metres; rotations are 3x3 world-from-TCP matrices whose z is the approach
direction and y the direction the fingers open along (the Panda hand's own axes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd.sim.ik import IkChain, solve_ik, tool_pose
from lfd.sim.robots import PANDA_PREFIX

ARM_JOINTS = tuple(f"{PANDA_PREFIX}joint{i}" for i in range(1, 8))
HAND_BODY = f"{PANDA_PREFIX}hand"
GRIPPER_ACTUATOR = f"{PANDA_PREFIX}actuator8"
TCP_OFFSET = (0.0, 0.0, 0.1034)   # hand frame: between the fingertip pads (menagerie geometry)
MAX_OPENING = 0.08                # metres between the fingers, fully open
GRIP_FORCE = 60.0                 # N on the gripper tendon when closed on an object (30 N a finger)
GRIP_KP = 200.0                   # N/m on the tendon's opening while it moves freely
GRIP_KV = 10.0                    # N s/m on the tendon's speed (light: the pick's fingers close fast)
# Rubber finger pads (as fitted to Panda fingers for smooth objects): torsional friction over a ~1.5 cm
# patch, so a rim pinch resists the tilted cup's turn about the pinch axis; stiff contacts (two
# timesteps, as the containers'), so 30 N a finger do not sink the pads through a 4 mm wall.
PAD_CONDIM, PAD_FRICTION = 6, (1.0, 0.03, 0.0001)    # sliding, torsional (m), rolling (m)
PAD_SOLREF, PAD_SOLIMP = (0.004, 1.0), (0.95, 0.99, 0.001)


@dataclass
class Plan:
    q: np.ndarray          # (T, 7) joint targets
    error: np.ndarray      # (T,) IK residual (metres, rotation weighted in)

    @property
    def worst(self) -> float:
        return float(self.error.max()) if len(self.error) else 0.0


def strengthen_gripper(model, force: float = GRIP_FORCE, kp: float = GRIP_KP, kv: float = GRIP_KV) -> None:
    """Make actuator8 squeeze with a constant `force` when closed (ctrl 0), like Franka's gripper.

    The menagerie servo (100 N/m towards fully closed) presses a 4 mm rim wall with well under
    1 N, too little to hold a tilted cup.  New law: force = g*ctrl - force - kp*opening - kv*speed,
    so ctrl 255 still opens fully (g*255 = force + kp*0.04) and ctrl 0 pushes closed with at least
    `force`; `kv` (N s/m) sets the free closing speed, about force / kv.
    """
    a = model.actuator(GRIPPER_ACTUATOR).id
    model.actuator_gainprm[a, 0] = (force + kp * MAX_OPENING / 2) / 255.0
    model.actuator_biasprm[a, :3] = (-force, -kp, -kv)
    model.actuator_forcerange[a] = (-force - kp * MAX_OPENING, force + kp * MAX_OPENING)


def rubber_pads(model) -> None:
    """Give the Panda's finger collision geoms the PAD_* contact (friction with torsion, stiff)."""
    fingers = {model.body(f"{PANDA_PREFIX}{s}_finger").id for s in ("left", "right")}
    for g in range(model.ngeom):
        if model.geom_bodyid[g] in fingers and model.geom_contype[g]:
            model.geom_condim[g], model.geom_friction[g] = PAD_CONDIM, PAD_FRICTION
            model.geom_solref[g], model.geom_solimp[g, :3] = PAD_SOLREF, PAD_SOLIMP


class PandaController:
    """Joint targets for TCP poses and a gripper command in [0, 1] (1 = open)."""

    def __init__(self, model, data, *, grip_force: float = GRIP_FORCE, grip_kp: float = GRIP_KP,
                 grip_kv: float = GRIP_KV) -> None:
        import mujoco

        strengthen_gripper(model, grip_force, kp=grip_kp, kv=grip_kv)
        self.grip_force, self.grip_kp = grip_force, grip_kp
        self.model, self.data = model, data
        self.chain = IkChain.from_joints(model, list(ARM_JOINTS), HAND_BODY, TCP_OFFSET)
        self.arm_act = np.array([model.actuator(j).id for j in ARM_JOINTS])
        self.grip_act = model.actuator(GRIPPER_ACTUATOR).id
        self.finger_adr = np.array([model.joint(f"{PANDA_PREFIX}finger_joint{i}").qposadr[0] for i in (1, 2)])
        self._scratch = mujoco.MjData(model)
        self.q = data.qpos[self.chain.qpos_adr].copy()
        self.q_rest = 0.5 * (self.chain.lower + self.chain.upper)   # mid-range: farthest from the limits

    def tcp(self) -> tuple[np.ndarray, np.ndarray]:
        """(position, rotation) of the TCP now."""
        return tool_pose(self.model, self.data, self.chain)

    def plan(self, poses: list, q0: np.ndarray | None = None, iterations: int = 30, rot_weight: float = 0.3) -> Plan:
        """Joint targets for each pose, each IK warm-started from the previous (a smooth path)."""
        self._scratch.qpos[:] = self.data.qpos
        q = self.q if q0 is None else q0
        qs, errs = [], []
        for p in poses:
            pos, rot = (p.pos, p.rot) if hasattr(p, "pos") else p
            q, e = solve_ik(self.model, self.chain, q, pos, rot, data=self._scratch, iterations=iterations,
                            q_rest=self.q_rest, rot_weight=rot_weight)
            qs.append(q)
            errs.append(e)
        return Plan(np.array(qs).reshape(-1, 7), np.array(errs))

    def command(self, q: np.ndarray, grip: float) -> None:
        self.q = np.asarray(q, float)
        self.data.ctrl[self.arm_act] = self.q
        self.data.ctrl[self.grip_act] = 255.0 * float(np.clip(grip, 0.0, 1.0))

    def grip_for(self, width: float) -> float:
        """The gripper command that holds the fingers `width` apart (m) when nothing is between them."""
        return float(np.clip((self.grip_force + self.grip_kp * width / 2) / (self.grip_force + self.grip_kp * MAX_OPENING / 2),
                             0.0, 1.0))

    def opening(self) -> float:
        """Current distance between the fingers, metres."""
        return float(2 * np.mean(self.data.qpos[self.finger_adr]))


DROP_STEPS = 5   # control steps without both fingers on the body: a drop, not contact chatter


class GraspMonitor:
    """What the hand holds, read from contacts alone (nothing attaches `body` to the hand).

    `update(closed)` once per control step: held = the gripper commanded closed and both fingers
    touching the body.  From the first held step it keeps the body's pose in the hand frame, and
    measures how far it has since moved in the hand (`slip_mm`, `slip_deg`, the worst so far); a
    hold lost for DROP_STEPS steps in a row while the gripper stays closed is a drop (`dropped_at`:
    the step it was lost)."""

    def __init__(self, model, data, body: str = "source") -> None:
        self.data = data
        self.hand, self.body = model.body(HAND_BODY).id, model.body(body).id
        fingers = [model.body(f"{PANDA_PREFIX}{s}_finger").id for s in ("left", "right")]
        gb = model.geom_bodyid
        self._finger_of = {int(g): int(gb[g]) for g in range(model.ngeom) if gb[g] in fingers}
        self._body_geoms = {int(g) for g in range(model.ngeom) if gb[g] == self.body}
        self._fingers = set(fingers)
        self.held = self.ever = False
        self.dropped_at: int | None = None
        self.slip_mm = self.slip_deg = 0.0
        self._k = self._off = 0
        self._rel0: tuple[np.ndarray, np.ndarray] | None = None

    def fingers_touch(self) -> bool:
        """Both fingers in contact with the body's geoms."""
        touching = set()
        for g1, g2 in self.data.contact.geom[: self.data.ncon]:
            if g1 in self._body_geoms and g2 in self._finger_of:
                touching.add(self._finger_of[g2])
            elif g2 in self._body_geoms and g1 in self._finger_of:
                touching.add(self._finger_of[g1])
        return touching == self._fingers

    def _relative(self) -> tuple[np.ndarray, np.ndarray]:
        d = self.data
        R = d.xmat[self.hand].reshape(3, 3)
        return R.T @ (d.xpos[self.body] - d.xpos[self.hand]), R.T @ d.xmat[self.body].reshape(3, 3)

    def update(self, closed: bool) -> None:
        self._k += 1
        self.held = bool(closed) and self.fingers_touch()
        if self.held and self._rel0 is None:
            self.ever, self._rel0 = True, self._relative()
        if self.held:
            p, R = self._relative()
            p0, R0 = self._rel0
            cos = np.clip((np.trace(R0.T @ R) - 1.0) / 2.0, -1.0, 1.0)
            self.slip_mm = max(self.slip_mm, 1000.0 * float(np.linalg.norm(p - p0)))
            self.slip_deg = max(self.slip_deg, float(np.degrees(np.arccos(cos))))
        self._off = 0 if self.held or not (closed and self.ever) else self._off + 1
        if self._off == DROP_STEPS and self.dropped_at is None:
            self.dropped_at = self._k - DROP_STEPS + 1

    def summary(self) -> dict:
        return {"held": self.held, "ever_held": self.ever, "dropped_at": self.dropped_at,
                "slip_mm": round(self.slip_mm, 2), "slip_deg": round(self.slip_deg, 2)}
