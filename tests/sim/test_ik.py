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
