"""IK: reaches poses the Panda can reach (checked by forward kinematics), leaves others' state alone."""

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def panda():
    from lfd.sim.scenes import SceneConfig, build_scene

    model = build_scene("panda_pour", SceneConfig(source_mocap=False, n_material=0)).compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    return model, data


def test_ik_reaches_a_forward_kinematics_pose(panda):
    from lfd.sim.ik import tool_pose, solve_ik
    from lfd.sim.panda import PandaController

    model, data = panda
    ctl = PandaController(model, data)
    q_true = ctl.q + np.array([0.3, 0.2, -0.2, 0.3, 0.2, -0.3, 0.4])
    scratch = mujoco.MjData(model)
    scratch.qpos[:] = data.qpos
    scratch.qpos[ctl.chain.qpos_adr] = q_true
    mujoco.mj_kinematics(model, scratch)
    pos, rot = tool_pose(model, scratch, ctl.chain)
    q, err = solve_ik(model, ctl.chain, ctl.q, pos, rot, iterations=200)
    scratch.qpos[ctl.chain.qpos_adr] = q
    mujoco.mj_kinematics(model, scratch)
    p2, r2 = tool_pose(model, scratch, ctl.chain)
    assert np.linalg.norm(p2 - pos) < 1e-3            # 1 mm
    assert np.arccos(np.clip((np.trace(r2.T @ rot) - 1) / 2, -1, 1)) < 1e-2   # 0.6 deg
    assert np.all(q >= ctl.chain.lower) and np.all(q <= ctl.chain.upper)


def test_unreachable_target_reports_error(panda):
    from lfd.sim.ik import solve_ik
    from lfd.sim.panda import PandaController

    model, data = panda
    ctl = PandaController(model, data)
    _, err = solve_ik(model, ctl.chain, ctl.q, np.array([3.0, 0.0, 1.0]), None)
    assert err > 1.0    # 3 m away, the arm is under 1 m long


def _plain_solve_ik(model, chain, q0, target_pos, target_rot, data, iterations, damping=0.05, rot_weight=0.3,
                    tol=1e-4, max_step=0.2, q_rest=None, rest_gain=0.1):
    """solve_ik as first written (one NumPy call per step of the maths): the reference its faster
    loop must equal bit for bit."""
    from lfd.sim.ik import _forward, rotation_error, tool_pose

    q = np.clip(np.asarray(q0, float).copy(), chain.lower, chain.upper)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    err_norm = np.inf
    for _ in range(iterations):
        data.qpos[chain.qpos_adr] = q
        _forward(model, data)
        pos, rot = tool_pose(model, data, chain)
        e = target_pos - pos
        mujoco.mj_jac(model, data, jacp, jacr, pos, chain.body)
        J = jacp[:, chain.dof_adr]
        if target_rot is not None:
            e = np.concatenate([e, rot_weight * rotation_error(target_rot, rot)])
            J = np.vstack([J, rot_weight * jacr[:, chain.dof_adr]])
        err_norm = float(np.linalg.norm(e))
        if err_norm < tol:
            break
        JJ = J.T @ np.linalg.inv(J @ J.T + damping**2 * np.eye(len(e)))
        dq = JJ @ e
        if q_rest is not None:
            dq += (np.eye(len(q)) - JJ @ J) @ (rest_gain * (q_rest - q))
        scale = max(1.0, np.abs(dq).max() / max_step)
        q = np.clip(q + dq / scale, chain.lower, chain.upper)
    return q, err_norm


def test_ik_equals_its_plain_form_bit_for_bit(panda):
    """The planners' IK (solve_ik's buffered loop) gives the same bits as the plain form, with and
    without the rest posture and the orientation, converged or not (so no pour result moves)."""
    from lfd.sim.ik import solve_ik
    from lfd.sim.panda import PandaController

    model, data = panda
    ctl = PandaController(model, data)
    rng = np.random.default_rng(3)
    q_rest = 0.5 * (ctl.chain.lower + ctl.chain.upper)
    for i in range(40):
        pos = np.array([0.45, 0.0, 1.0]) + rng.uniform(-0.25, 0.25, 3)
        quat, rot = rng.normal(size=4), np.empty(9)
        mujoco.mju_quat2Mat(rot, quat / np.linalg.norm(quat))
        rot = None if i % 4 == 0 else rot.reshape(3, 3)
        kw = dict(iterations=10 + i, q_rest=q_rest if i % 2 else None)
        q1, e1 = _plain_solve_ik(model, ctl.chain, ctl.q, pos, rot, mujoco.MjData(model), **kw)
        q2, e2 = solve_ik(model, ctl.chain, ctl.q, pos, rot, data=mujoco.MjData(model), **kw)
        assert np.array_equal(q1, q2) and e1 == e2, i
