"""The mobile task's testbed and robot: seeded, settled, driven by its wheels."""

from __future__ import annotations

import math

import numpy as np

from lfd.sim.arena import DEPOSITION, HALF, REPOSITORY, make_arena
from lfd.sim.mobile_robot import ROBOT


def _ids(model, kind, *names):
    import mujoco

    return [mujoco.mj_name2id(model, kind, n) for n in names]


def test_a_seed_is_one_testbed_with_its_blocks_in_the_repository():
    a, b, c = make_arena(5), make_arena(5), make_arena(6)
    assert a.xml == b.xml and a.xml != c.xml
    assert {t.zone for t in a.tags} == {REPOSITORY, DEPOSITION}
    for tag in a.tags:       # on a wall, facing the testbed's centre
        x, y, _ = tag.world_from_tag[:3, 3]
        assert abs(abs(x) - HALF[0]) < 0.01 and np.dot(tag.world_from_tag[:3, 2], [-x, -y, 0]) > 0
    import mujoco

    model = a.compile()
    data = mujoco.MjData(model)
    for _ in range(1000):                                     # 2 s at rest
        mujoco.mj_step(model, data)
    assert not any(w.number for w in data.warning)
    for body in a.blocks:
        xy = data.body(body).xpos[:2]
        assert a.zones[REPOSITORY].contains(xy), (body, xy)
    assert abs(data.body("robot/base").xpos[2]) < 0.002       # standing on its wheels, not sinking


def test_the_wheels_drive_it_as_a_differential_drive():
    """Both wheels at w for t seconds: r w t forward along its heading (less the spin-up); opposite
    wheels turn it in place by 2 r w t / track."""
    import mujoco

    arena = make_arena(1, start=(0.0, 0.0, 0.5))
    model = arena.compile()
    data = mujoco.MjData(model)
    left, right = _ids(model, mujoco.mjtObj.mjOBJ_ACTUATOR, "robot/wheel_left", "robot/wheel_right")
    for _ in range(250):
        mujoco.mj_step(model, data)
    base = data.body("robot/base")
    p0 = base.xpos.copy()
    data.ctrl[left] = data.ctrl[right] = 3.0
    for _ in range(1000):
        mujoco.mj_step(model, data)
    step = base.xpos[:2] - p0[:2]
    expected = ROBOT.wheel_radius * 3.0 * 2.0
    assert 0.85 * expected < np.linalg.norm(step) < 1.02 * expected
    assert abs(math.atan2(step[1], step[0]) - 0.5) < 0.02
    yaw0 = math.atan2(base.xmat[3], base.xmat[0])
    data.ctrl[left], data.ctrl[right] = -2.0, 2.0
    for _ in range(1000):
        mujoco.mj_step(model, data)
    turned = math.atan2(base.xmat[3], base.xmat[0]) - yaw0
    expected_turn = 2 * ROBOT.wheel_radius * 2.0 * 2.0 / ROBOT.track      # rad
    assert 0.8 * expected_turn < turned < 1.02 * expected_turn
