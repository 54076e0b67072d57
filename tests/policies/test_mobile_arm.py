"""The mobile arm's kinematics, and its pick sequence lifting a block by friction alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfd.policies.mobile_arm import arm_fk, arm_ik, max_reach, pick_sequence, place_sequence
from lfd.sim.mobile_robot import ROBOT


@pytest.mark.parametrize("reach, height", [(0.15, -0.10), (0.20, -0.16), (0.22, -0.12), (0.12, 0.0)])
def test_ik_puts_the_tool_where_asked_pointing_down(reach, height):
    q = arm_ik(reach, height)
    assert np.allclose(arm_fk(q), (reach, height), atol=1e-9)
    assert sum(q) == pytest.approx(math.pi / 2)


def test_out_of_reach_is_refused():
    with pytest.raises(ValueError, match="out of the arm's reach"):
        arm_ik(0.40, -0.15)


@pytest.mark.parametrize("height", [0.04, 0.05])
def test_the_pick_goes_as_far_as_max_reach_and_no_farther(height):
    far = max_reach(height)
    assert 0.24 < far < 0.254                              # beyond the open-loop pick, short of the straight arm
    assert len(pick_sequence(far, height)) == 5
    with pytest.raises(ValueError, match="out of the arm's reach"):
        pick_sequence(far + 0.003, height)


def _run(model, data, waypoints):
    import mujoco

    act = {n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, "robot/" + n)
           for n in ("waist", "shoulder", "elbow", "wrist", "finger_left", "finger_right")}
    for wp in waypoints:
        for name, v in zip(("shoulder", "elbow", "wrist"), wp.joints):
            data.ctrl[act[name]] = v
        data.ctrl[act["finger_left"]] = data.ctrl[act["finger_right"]] = wp.fingers
        for _ in range(int(wp.seconds / model.opt.timestep)):
            mujoco.mj_step(model, data)


@pytest.mark.parametrize("block", ["red_cube", "green_cylinder", "red_sphere"])
def test_the_pick_sequence_lifts_a_block_by_friction_and_places_it(block):
    """The fingers close across the robot's heading: a lying cylinder is held across its 5 cm
    diameter when its axis points at the robot (crosswise, its 10 cm do not fit the 7 cm opening)."""
    import mujoco

    from lfd.sim.arena import make_arena
    from lfd.sim.objects import object_body, object_spec

    spec = object_spec(block)
    reach = 0.21
    x = ROBOT.arm_mount[0] + reach
    xml = make_arena(2, start=(0.0, 0.0, 0.0)).xml.replace(
        "<worldbody>", "<worldbody>" + object_body(spec, "probe", (x, 0.0), 0.0, 0.0), 1)   # a cylinder along x
    model = mujoco.MjModel.from_xml_string(xml)
    assert model.neq == 0                                       # nothing welds a block to the hand
    data = mujoco.MjData(model)
    height = spec.extent[2]
    _run(model, data, pick_sequence(reach, height))
    z = data.body("probe").xpos[2]
    assert z > 0.05, f"{block} not lifted: z = {z:.3f} m"
    _run(model, data, place_sequence(reach, height))
    assert data.body("probe").xpos[2] < 0.005 and abs(data.body("probe").xpos[0] - x) < 0.03   # set down there
