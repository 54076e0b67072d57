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


@dataclass
class Plan:
    q: np.ndarray          # (T, 7) joint targets
    error: np.ndarray      # (T,) IK residual (metres, rotation weighted in)

    @property
    def worst(self) -> float:
        return float(self.error.max()) if len(self.error) else 0.0


def strengthen_gripper(model, force: float = GRIP_FORCE, kp: float = GRIP_KP) -> None:
    """Make actuator8 squeeze with a constant `force` when closed (ctrl 0), like Franka's gripper.

    The menagerie servo (100 N/m towards fully closed) presses a 4 mm rim wall with well under
    1 N, too little to hold a tilted cup.  New law: force = g*ctrl - force - kp*opening, so ctrl 255
    still opens fully (g*255 = force + kp*0.04) and ctrl 0 pushes closed with at least `force`.
    """
    a = model.actuator(GRIPPER_ACTUATOR).id
    model.actuator_gainprm[a, 0] = (force + kp * MAX_OPENING / 2) / 255.0
    model.actuator_biasprm[a, :3] = (-force, -kp, -10.0)
    model.actuator_forcerange[a] = (-force - kp * MAX_OPENING, force + kp * MAX_OPENING)


class PandaController:
    """Joint targets for TCP poses and a gripper command in [0, 1] (1 = open)."""

    def __init__(self, model, data, *, grip_force: float = GRIP_FORCE) -> None:
        import mujoco

        strengthen_gripper(model, grip_force)
        self.model, self.data = model, data
        self.chain = IkChain.from_joints(model, list(ARM_JOINTS), HAND_BODY, TCP_OFFSET)
        self.arm_act = np.array([model.actuator(j).id for j in ARM_JOINTS])
        self.grip_act = model.actuator(GRIPPER_ACTUATOR).id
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

    def opening(self) -> float:
        """Current distance between the fingers, metres."""
        return float(2 * np.mean([self.data.qpos[self.model.joint(f"{PANDA_PREFIX}finger_joint{i}").qposadr[0]]
                                  for i in (1, 2)]))


GRASP_WELD = "grasp"
GRASP_FORCE_CONTACT = 10.0   # N tendon force while the weld holds: fingers rest on the wall, no tunnelling


def compile_with_grasp(scene, body: str = "source"):
    """Compile a robot `Scene` with an inactive weld between the Panda hand and `body`.

    Why a weld: MuJoCo's soft contacts let light fingers that squeeze a 4 mm wall with the force
    a tilted, filled cup needs (tens of newtons) tunnel through it.  So the gripper closes
    physically, and once both fingers touch the container (`fingers_touch`) the weld takes over
    the friction's job (`GraspWeld.attach`).  Material, containers and the arm stay plain physics.
    """
    import mujoco

    from lfd.sim.robots import attach_panda

    spec = mujoco.MjSpec.from_string(scene.xml)
    attach_panda(spec, scene.robot_base)
    eq = spec.add_equality()
    eq.name, eq.type, eq.objtype = GRASP_WELD, mujoco.mjtEq.mjEQ_WELD, mujoco.mjtObj.mjOBJ_BODY
    eq.name1, eq.name2, eq.active = HAND_BODY, body, False
    eq.solref = [0.004, 1.0]   # 2 timesteps: a stiff weld (a cup has tiny inertia, a soft one lets it swing)
    eq.solimp = [0.99, 0.999, 0.001, 0.5, 2.0]
    return spec.compile()


class GraspWeld:
    """Attach/detach the hand-container weld of `compile_with_grasp` at the current relative pose."""

    def __init__(self, model, data, body: str = "source") -> None:
        self.model, self.data = model, data
        self.eq = model.equality(GRASP_WELD).id
        self.hand, self.body = model.body(HAND_BODY).id, model.body(body).id
        self.fingers = {model.body(f"{PANDA_PREFIX}{s}_finger").id for s in ("left", "right")}

    @property
    def attached(self) -> bool:
        return bool(self.data.eq_active[self.eq])

    def fingers_touch(self) -> bool:
        """Both fingers in contact with the container's geoms."""
        touching = set()
        gb = self.model.geom_bodyid
        for c in self.data.contact[: self.data.ncon]:
            b1, b2 = gb[c.geom1], gb[c.geom2]
            if b1 == self.body and b2 in self.fingers:
                touching.add(b2)
            elif b2 == self.body and b1 in self.fingers:
                touching.add(b1)
        return touching == self.fingers

    def attach(self) -> None:
        """Weld at the present relative pose: relpos = body origin in the hand frame, relquat = q_hand^-1 q_body."""
        import mujoco

        d, m = self.data, self.model
        R1 = d.xmat[self.hand].reshape(3, 3)
        m.eq_data[self.eq, 0:3] = 0.0
        m.eq_data[self.eq, 3:6] = R1.T @ (d.xpos[self.body] - d.xpos[self.hand])
        q = np.zeros(4)
        neg = np.zeros(4)
        mujoco.mju_negQuat(neg, d.xquat[self.hand])
        mujoco.mju_mulQuat(q, neg, d.xquat[self.body])
        m.eq_data[self.eq, 6:10] = q
        m.eq_data[self.eq, 10] = 1.0
        d.eq_active[self.eq] = 1

    def detach(self) -> None:
        self.data.eq_active[self.eq] = 0
