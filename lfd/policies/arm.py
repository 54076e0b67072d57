"""The robot's own kinematics for planners: the Panda's description alone (as a real robot's URDF
gives it), mounted where its base stands, with damped-least-squares IK (lfd.sim.ik).  It holds
no scene and never sees the simulation a policy is evaluated in.

    from lfd.policies.arm import ArmKinematics
    arm = ArmKinematics(env_info.robot_base)
    plan = arm.plan(poses, q0=obs["agent_pos"][:7], fingers=obs["agent_pos"][7:])   # PandaController.plan's IK
    q, err = arm.solve(q0, pos, rot, iterations=30)                                  # one pose, plain IK

Frames: world, metres; rotations are world-from-TCP with z the approach and y the finger axis.
"""

from __future__ import annotations

import numpy as np

from lfd.sim.ik import IkChain, solve_ik


class ArmKinematics:
    def __init__(self, base: tuple[float, float, float]) -> None:
        import mujoco

        from lfd.sim.panda import ARM_JOINTS, HAND_BODY, TCP_OFFSET
        from lfd.sim.robots import panda_model

        self.model = panda_model(tuple(float(v) for v in base))
        self.chain = IkChain.from_joints(self.model, list(ARM_JOINTS), HAND_BODY, TCP_OFFSET)
        self.scratch = mujoco.MjData(self.model)
        self.q_rest = 0.5 * (self.chain.lower + self.chain.upper)   # mid-range: farthest from the limits
        self._fingers = np.array([self.model.joint(f"panda/finger_joint{i}").qposadr[0] for i in (1, 2)])

    def set_fingers(self, fingers: np.ndarray) -> None:
        """The finger joints the kinematics assume (they move the arm's centre of mass, not the TCP)."""
        self.scratch.qpos[self._fingers] = fingers

    def solve(self, q0: np.ndarray, pos: np.ndarray, rot: np.ndarray, **kw) -> tuple[np.ndarray, float]:
        """lfd.sim.ik.solve_ik on the robot alone."""
        return solve_ik(self.model, self.chain, q0, pos, rot, data=self.scratch, **kw)

    def plan(self, poses: list, q0: np.ndarray, fingers: np.ndarray | None = None, iterations: int = 30,
             rot_weight: float = 0.3):
        """Joint targets for each pose, each IK warm-started from the previous and pulled towards
        mid-range joints (a smooth path): a lfd.sim.panda.Plan."""
        from lfd.sim.panda import Plan

        if fingers is not None:
            self.set_fingers(fingers)
        q, qs, errs = np.asarray(q0, float), [], []
        for p in poses:
            pos, rot = (p.pos, p.rot) if hasattr(p, "pos") else p
            q, e = self.solve(q, pos, rot, iterations=iterations, q_rest=self.q_rest, rot_weight=rot_weight)
            qs.append(q)
            errs.append(e)
        return Plan(np.array(qs).reshape(-1, 7), np.array(errs))
