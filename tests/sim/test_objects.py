"""Contract tests over the object registry: real sizes and masses, stable rest poses, true grasps
on the object's surface, and one-shot renders whose truth agrees with the geometry."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from lfd.sim.objects import BLOCKS5, ONESHOT9, OBJECTS, grasp_tips_object, group_names, object_spec
from lfd.sim.scenes import SceneConfig, TABLE_HEIGHT
from lfd.sim.scenes.workspace import WORKSPACE_CENTRE, Placement, make_workspace_scene

PANDA_MAX_OPENING = 0.08   # metres between the Panda's fingers, fully open


def _alone(name: str, yaw: float = 0.4):
    sc = make_workspace_scene([Placement(name, WORKSPACE_CENTRE, yaw)], SceneConfig())
    model = sc.compile()
    return model, mujoco.MjData(model)


def test_groups_are_the_papers_objects():
    assert group_names("oneshot9") == list(ONESHOT9) and len(ONESHOT9) == 9
    assert group_names("blocks5") == list(BLOCKS5)
    assert sorted(OBJECTS.names()) == sorted(ONESHOT9 + BLOCKS5)


def test_block_sizes_follow_table_4_1():
    assert object_spec("red_cube").extent == pytest.approx((0.04, 0.04, 0.04))
    assert object_spec("green_cylinder").extent == pytest.approx((0.10, 0.05, 0.05))   # r 2.5 cm, 10 cm long
    assert object_spec("red_sphere").extent == pytest.approx((0.05, 0.05, 0.05))


@pytest.mark.parametrize("name", OBJECTS.names())
def test_object_rests_where_it_is_put_with_its_mass(name):
    """1 s on the table: no MuJoCo warning, the body moves < 5 mm and tilts < 6 deg (the screw and
    the screwdriver tip onto their point/shaft by ~3 deg: real ones do too)."""
    model, data = _alone(name)
    body = model.body(name).id
    assert model.body_subtreemass[body] == pytest.approx(object_spec(name).mass, rel=1e-6)
    mujoco.mj_forward(model, data)
    start = data.xpos[body].copy()
    for _ in range(int(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert not any(int(data.warning[i].number) for i in range(len(data.warning)))
    assert np.linalg.norm(data.xpos[body] - start) < 0.005
    tilt = math.degrees(math.acos(np.clip(data.xmat[body].reshape(3, 3)[2, 2], -1, 1)))
    assert tilt < 6.0, f"{name} tilted {tilt:.1f} deg"


@pytest.mark.parametrize("name", OBJECTS.names())
def test_true_grasp_fingertips_touch_the_surface(name):
    """A ray from 2 cm beyond each fingertip towards the grasp centre meets the object at the tip."""
    spec = object_spec(name)
    assert 0 < spec.grasp_width <= PANDA_MAX_OPENING
    model, data = _alone(name, yaw=0.0)
    mujoco.mj_forward(model, data)
    origin = np.array([*WORKSPACE_CENTRE, TABLE_HEIGHT])
    centre = origin + spec.grasp_centre
    for tip in grasp_tips_object(spec):
        tip = origin + np.array(tip)
        d = (tip - centre) / np.linalg.norm(tip - centre)
        geom = np.zeros(1, np.int32)
        dist = mujoco.mj_ray(model, data, tip + 0.02 * d, -d, None, 1, -1, geom)
        assert model.geom_bodyid[geom[0]] == model.body(name).id
        assert dist == pytest.approx(0.02, abs=0.001), f"{name}: surface {dist - 0.02:+.4f} m from the tip"


def test_one_shot_renders_agree_with_the_geometry():
    from lfd.sim.scenes.workspace import render_oneshot

    shots = render_oneshot(["red_cube", "pen"])
    px_per_m = shots.camera.K[1, 1] / 0.70                 # 0.70 m above the table top
    cube = shots.objects["red_cube"].mask
    ys, xs = np.nonzero(cube)
    assert np.ptp(xs) + 1 == pytest.approx(0.04 * px_per_m * 0.70 / (0.70 - 0.04), abs=2)  # its top face
    for name, shot in shots.objects.items():
        centre = shot.tips_px.mean(0)
        assert shot.mask[int(centre[1]), int(centre[0])], f"{name}: grasp centre off the object"
        far = ~shot.mask
        # no shadows: every pixel the object does not cover is exactly the empty-mat pixel
        grown = np.zeros_like(shot.mask)
        grown[1:-1, 1:-1] = shot.mask[:-2, 1:-1] | shot.mask[2:, 1:-1] | shot.mask[1:-1, :-2] | shot.mask[1:-1, 2:]
        np.testing.assert_array_equal(shot.rgb[far & ~grown], shots.background[far & ~grown])
