"""Inverse kinematics by damped least squares (Levenberg-Marquardt) on MuJoCo Jacobians.

Solves for the joint positions of a chain that put a point fixed on a body (the tool centre point)
at a world position and the body at a world orientation.  It works on a scratch `MjData` so the
simulation's state is never touched; only the chain's joints move, other bodies keep their pose.

    import mujoco, numpy as np
    from lfd.sim.ik import IkChain, solve_ik
    chain = IkChain.from_joints(model, [f"panda/joint{i}" for i in range(1, 8)], "panda/hand",
                                point=(0, 0, 0.103))
    q, err = solve_ik(model, chain, q0, target_pos=np.array([0.45, 0, 0.95]), target_rot=np.diag([1, -1, -1]))

Frames: world; rotations are 3x3 world-from-body matrices; errors are metres and radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class IkChain:
    body: int                 # body id carrying the tool point
    point: np.ndarray         # (3,) tool point in the body frame, metres
    qpos_adr: np.ndarray      # (n,) qpos address of each chain joint (hinge/slide: one each)
    dof_adr: np.ndarray       # (n,) dof address of each chain joint
    lower: np.ndarray         # (n,) joint limits, rad
    upper: np.ndarray

    @classmethod
    def from_joints(cls, model, joints: list[str], body: str, point=(0.0, 0.0, 0.0)) -> "IkChain":
        ids = [model.joint(j).id for j in joints]
        rng = model.jnt_range[ids]
        return cls(model.body(body).id, np.asarray(point, float), model.jnt_qposadr[ids].copy(),
                   model.jnt_dofadr[ids].copy(), rng[:, 0].copy(), rng[:, 1].copy())


def rotation_error(target_rot: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Rotation vector (world frame, rad) taking `rot` to `target_rot`.

    mju_subQuat gives it in `rot`'s own frame (q_target = q * exp(e)); rot @ e is the world one.
    (MuJoCo's C helpers: 20x faster than scipy's Rotation here, which dominated the IK's time.)"""
    import mujoco

    qt, q, e = np.empty(4), np.empty(4), np.empty(3)
    mujoco.mju_mat2Quat(qt, np.ascontiguousarray(target_rot).ravel())
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(rot).ravel())
    mujoco.mju_subQuat(e, qt, q)
    return rot @ e


def tool_pose(model, data, chain: IkChain) -> tuple[np.ndarray, np.ndarray]:
    """World position of the tool point and rotation of its body, from `data`'s kinematics."""
    R = data.xmat[chain.body].reshape(3, 3)
    return data.xpos[chain.body] + R @ chain.point, R.copy()


def _forward(model, data) -> None:
    import mujoco

    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)   # cdof, which mj_jac needs


def solve_ik(model, chain: IkChain, q0: np.ndarray, target_pos: np.ndarray, target_rot: np.ndarray | None,
             *, data=None, iterations: int = 50, damping: float = 0.05, rot_weight: float = 0.3,
             tol: float = 1e-4, max_step: float = 0.2, q_rest: np.ndarray | None = None,
             rest_gain: float = 0.1) -> tuple[np.ndarray, float]:
    """Joint positions (n,) reaching the target from q0, and the final weighted error norm.

    rot_weight scales orientation error against position error (metres per radian): 0.3 means a
    0.1 rad miss weighs like 3 cm.  Damping keeps steps finite near singularities; steps are
    clipped to `max_step` rad and to the joint limits.  target_rot None solves position only.
    q_rest: a posture pulled towards in the Jacobian's null space (keeps the wrist off its limits).

    The loop keeps NumPy's per-call overhead out (the target's quaternion once, buffers filled in
    place, MuJoCo's own 3-vector helpers): the same arithmetic in the same order as the plain
    form, so the same bits (tests/sim/test_ik.py checks it against that form), in 1/1.22 of the
    time (400 random solves); the planners solve ~1200 poses a pour trial.
    """
    import mujoco

    if data is None:
        data = mujoco.MjData(model)
    lower, upper, dofs, body = chain.lower, chain.upper, chain.dof_adr, chain.body
    q = np.clip(np.asarray(q0, float).copy(), lower, upper)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    m, n = (3 if target_rot is None else 6), len(q)
    e, J = np.empty(m), np.empty((m, n))
    damp = damping**2 * np.eye(m)
    null_eye = np.eye(n)
    qt, qb, erot, pos = np.empty(4), np.empty(4), np.empty(3), np.empty(3)
    if target_rot is not None:
        mujoco.mju_mat2Quat(qt, np.ascontiguousarray(target_rot, dtype=float).ravel())
    qpos = data.qpos
    err_norm = np.inf
    for _ in range(iterations):
        qpos[chain.qpos_adr] = q
        _forward(model, data)
        R = data.xmat[body].reshape(3, 3)
        np.add(data.xpos[body], R @ chain.point, out=pos)
        np.subtract(target_pos, pos, out=e[:3])
        mujoco.mj_jac(model, data, jacp, jacr, pos, body)
        J[:3] = jacp[:, dofs]
        if target_rot is not None:
            mujoco.mju_mat2Quat(qb, data.xmat[body])
            mujoco.mju_subQuat(erot, qt, qb)
            np.multiply(rot_weight, R @ erot, out=e[3:])
            np.multiply(rot_weight, jacr[:, dofs], out=J[3:])
        err_norm = float(np.sqrt(e @ e))
        if err_norm < tol:
            break
        JJ = J.T @ np.linalg.inv(J @ J.T + damp)
        dq = JJ @ e
        if q_rest is not None:
            dq += (null_eye - JJ @ J) @ (rest_gain * (q_rest - q))
        scale = max(1.0, float(np.abs(dq).max()) / max_step)
        q = np.minimum(np.maximum(q + dq / scale, lower), upper)
    return q, err_norm
