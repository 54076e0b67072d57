"""The pour's grasp holds by contact and friction alone: no weld or other constraint attaches the
source to the hand at any step of a trial, and the source still leaves the table in the hand."""

from __future__ import annotations

import numpy as np

from lfd.envs import spec as S

LIFT_STEPS = 150   # approach, descend, close and lift of the replay's plan (5 s at 30 Hz)


def _equalities(model) -> list[tuple[str, str, str]]:
    import mujoco

    names = {int(mujoco.mjtEq.mjEQ_JOINT): ("joint", mujoco.mjtObj.mjOBJ_JOINT)}
    out = []
    for i in range(model.neq):
        kind, obj = names.get(int(model.eq_type[i]), (str(model.eq_type[i]), mujoco.mjtObj.mjOBJ_BODY))
        out.append((kind, mujoco.mj_id2name(model, obj, model.eq_obj1id[i]), mujoco.mj_id2name(model, obj, model.eq_obj2id[i])))
    return out


def test_the_source_is_lifted_by_the_fingers_alone(pour_dataset):
    import lfd.envs
    from lfd.eval.pour import demo_scene
    from lfd.policies import PolicyOptions, make_policy

    env_kw, _, _ = demo_scene(pour_dataset)
    env = lfd.envs.make("pour", **{**env_kw, "width": 320, "height": 240, "max_episode_steps": LIFT_STEPS})
    u = env.unwrapped
    policy = make_policy("replay", u.env_info, PolicyOptions(datasets=(str(pour_dataset),)))
    u.camera_every = 0
    obs, info = env.reset(seed=0)
    policy.reset(obs, u.task_description)
    model, data, source = u._model, u._data, u._model.body("source").id
    assert _equalities(model) == [("joint", "panda/finger_joint1", "panda/finger_joint2")]   # the hand's own coupling
    assert model.nmocap == 0                                            # no mocap hand either
    assert model.body_weldid[source] == source and model.body_jntnum[source] == 1   # a free body of its own
    z0, heights, held = data.xpos[source][2], [], []
    try:
        while (action := policy.act(obs)) is not None:
            obs, _, _, truncated, info = env.step(action)
            assert model.neq == 1 and data.eq_active[0] == 1                # nothing added, the coupling as it was
            heights.append(data.xpos[source][2] - z0)
            held.append(info["grasp"]["held"])
            if truncated:
                break
    finally:
        env.close()
    assert len(heights) == LIFT_STEPS and obs[S.AGENT_POS].shape == (9,)
    lifted = np.array(heights) > 0.05
    assert lifted.any() and np.array(held)[lifted].all()                # up in the air only while both fingers hold it
    assert info["grasp"]["ever_held"] and info["grasp"]["dropped_at"] is None
