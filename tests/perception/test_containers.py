"""One frame's containers from exact ray-cast RGB-D: cylinders, occlusion, bad input."""

import numpy as np
import pytest

from lfd.geometry.rotations import axis_angle
from lfd.perception.config import PerceptionConfig
from lfd.perception.frames import Frame
from lfd.perception.pipeline import ContainerPerception, check_frame

from tests.perception.conftest import TABLE_Z, TWO_CUPS, Ball, Cyl, Scene, render


def _observe(camera, frame):
    return [o for _, o in ContainerPerception(camera).step(frame)]


def _match(obs, cyl):
    return min(obs, key=lambda o: np.linalg.norm(o.centroid - cyl.center))


def test_two_upright_cylinders_are_recovered(camera, two_cups):
    obs = _observe(camera, two_cups)
    assert len(obs) == 2 and all(o.valid and o.reason == "ok" for o in obs)
    for cyl in TWO_CUPS.cylinders:
        o = _match(obs, cyl)
        s, e = o.surface, o.enclosing
        # exact geometry, 0.1 mm depth steps at ~0.8 m: errors are sub-millimetre
        assert np.linalg.norm(s.center - cyl.center) < 1e-3
        assert np.degrees(axis_angle(s.axis, cyl.unit_axis)) < 0.3
        assert s.radius == pytest.approx(cyl.radius, rel=0.01)
        assert s.height == pytest.approx(cyl.height, abs=2e-3)     # base snapped to the table
        # the enclosing cylinder of the seen half: no larger than the solid, and close to it
        assert cyl.radius * 0.97 < e.radius <= cyl.radius * 1.01
        assert 0 <= o.occluded_share < 0.05


def test_without_the_enclosing_fit_the_surface_fit_is_the_same(camera, two_cups):
    both = ContainerPerception(camera).observe(two_cups)
    alone = ContainerPerception(camera, enclosing=False).observe(two_cups)
    assert len(both) == len(alone) == 2 and all(o.valid and o.enclosing is None for o in alone)
    for a, b in zip(both, alone):
        assert np.array_equal(a.surface.center, b.surface.center) and a.surface.radius == b.surface.radius
    perc = ContainerPerception(camera, enclosing=False)
    perc.step(two_cups)
    tracks = perc.finish().tracks
    assert all(t.valid[0] and np.isnan(t.enclosing.radius[0]) and np.isfinite(t.surface.radius[0]) for t in tracks)


def test_a_tilted_cylinder_in_the_air(camera):
    cyl = Cyl((0.5, 0.0, 0.92), axis=(0.5, 0.2, -0.7), radius=0.048, height=0.1)
    o = _observe(camera, render(Scene([cyl]), camera))[0]
    assert o.valid
    assert np.degrees(axis_angle(o.surface.axis, cyl.unit_axis)) < 0.5
    assert np.linalg.norm(o.surface.center - cyl.center) < 2e-3
    assert o.surface.radius == pytest.approx(0.048, rel=0.01)


def test_a_ball_inside_the_view_is_not_a_container(camera):
    scene = Scene([Cyl((0.45, 0.05, TABLE_Z))], [Ball((0.58, -0.05, TABLE_Z + 0.02))])
    obs = _observe(camera, render(scene, camera))
    assert len(obs) == 1 and obs[0].valid                  # 12.6 cm^2 < min_area_m2 (25 cm^2)


def test_a_cylinder_behind_another_is_flagged_occluded(camera):
    front = Cyl((0.50, -0.02, TABLE_Z), radius=0.045, height=0.14)
    back = Cyl((0.53, 0.12, TABLE_Z), radius=0.05, height=0.10, rgb=(40, 80, 220))
    obs = _observe(camera, render(Scene([front, back]), camera))
    o_front, o_back = _match(obs, front), _match(obs, back)
    assert o_front.valid
    assert not o_back.valid and o_back.reason.startswith("occluded")
    assert o_back.surface is None                          # flagged, not guessed


def test_a_cylinder_cut_by_the_image_border_is_invalid(camera):
    o = _observe(camera, render(Scene([Cyl((0.93, 0.0, TABLE_Z))]), camera))[0]
    assert not o.valid and "image border" in o.reason


def test_bad_frames_get_a_reason_not_a_crash(camera, two_cups):
    perc = ContainerPerception(camera)
    shapes = Frame(0, two_cups.rgb[:, :320], two_cups.depth)
    assert "differ in size" in check_frame(shapes) and perc.step(shapes) == []
    zero = Frame(1, two_cups.rgb, np.zeros_like(two_cups.depth))
    nan = Frame(2, two_cups.rgb, np.full_like(two_cups.depth, np.nan))
    for f in (zero, nan):
        assert perc.step(f) == [] and "no valid depth" in perc.frame_reasons[f.index]
    assert perc.step(Frame(3, two_cups.rgb, two_cups.depth)) != []   # still works after


def test_empty_mask_and_too_few_points(camera, two_cups):
    cfg = PerceptionConfig()
    cfg.segmenter.depth.min_height = 0.5                   # nothing stands 50 cm above the table
    assert ContainerPerception(camera, cfg).step(two_cups) == []
    cfg = PerceptionConfig()
    cfg.fit.min_points = 100000
    obs = [o for _, o in ContainerPerception(camera, cfg).step(two_cups)]
    assert obs and all(not o.valid and o.reason.startswith("too few valid depth points") for o in obs)


def test_planar_objects_give_a_reason(camera):
    box = Scene([Cyl((0.5, 0.0, TABLE_Z), radius=0.2, height=0.02)])   # a flat disc, top seen
    obs = _observe(camera, render(box, camera))
    assert obs and not obs[0].valid and obs[0].reason.startswith("no cylinder")


def _leaning(tilt_deg: float, centre) -> "object":
    from lfd.geometry.cylinder import Cylinder

    t = np.radians(tilt_deg)
    return Cylinder(np.array([np.sin(t), 0.0, np.cos(t)]), np.asarray(centre, float), 0.08, 0.10, 0.0, "surface", 500)


def _bowl_points(z0: float) -> np.ndarray:
    """The wall of a 65 mm tall, 80 mm radius container whose points start at height z0."""
    th, z = np.meshgrid(np.linspace(0, 2 * np.pi, 90, endpoint=False), np.linspace(z0, 0.065, 30))
    return np.stack([0.08 * np.cos(th).ravel(), 0.08 * np.sin(th).ravel(), z.ravel()], axis=1)


def test_a_container_on_the_table_stands_on_its_normal_one_in_the_air_is_left_as_fitted():
    from lfd.geometry.plane import Plane
    from lfd.perception.containers import stand_upright

    table = Plane(np.array([0.0, 0.0, 1.0]), 0.0)
    on_table = _bowl_points(0.008)                       # the segmenter cut the bottom 8 mm off
    up = stand_upright(_leaning(20.0, [0, 0, 0.037]), on_table, table, snap=0.011)
    assert np.allclose(up.axis, [0, 0, 1]) and up.height == pytest.approx(0.057, abs=0.006)
    assert up.center[2] == pytest.approx(0.0365, abs=0.004)
    held = _bowl_points(0.008) + [0, 0, 0.05]            # lifted 5 cm: not standing
    assert np.allclose(stand_upright(_leaning(20.0, [0, 0, 0.087]), held, table, 0.011).axis, _leaning(20.0, [0, 0, 0]).axis)
    lying = stand_upright(_leaning(80.0, [0, 0, 0.037]), on_table, table, 0.011)   # on its side: as fitted
    assert np.degrees(np.arccos(lying.axis[2])) == pytest.approx(80.0)
