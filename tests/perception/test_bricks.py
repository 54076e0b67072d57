"""Brick perception (Open3D pipeline) against the simulator's truth, through the calibrated head
camera and the depth noise model; the full measurement is `python -m lfd.eval.sort_perception`
(eval/results/sort_perception.md)."""

from __future__ import annotations

import numpy as np
import pytest

from lfd.perception.bricks import colour_labels

pytest.importorskip("mujoco")
pytest.importorskip("open3d")


@pytest.fixture(scope="module")
def tools():
    from lfd.sim.bricks import HEAD_CAMERA
    from lfd.sim.calibration import calibrate_sensor
    from lfd.sim.depth_noise import load_depth_noise

    return calibrate_sensor(HEAD_CAMERA), load_depth_noise("default")


@pytest.mark.slow
def test_uncluttered_bricks_their_colour_length_and_regions(tools):
    from lfd.eval.sort_perception import run_scene

    rows = [run_scene("uncluttered", s, *tools) for s in (1, 2)]
    assert sum(r["uncluttered_right"] for r in rows) >= 47          # of 48: colour and 2/4/6-stud length
    assert all(r["regions"] == ["uncluttered"] and r["regions_right"] == [True] for r in rows)


@pytest.mark.slow
def test_cluttered_and_piled_regions_are_told_apart(tools):
    from lfd.eval.sort_perception import run_scene

    cl, pi = run_scene("cluttered", 1, *tools), run_scene("piled", 1, *tools)
    assert cl["regions"] == ["cluttered"] and cl["regions_right"] == [True]
    assert "piled" in pi["regions"] and all(pi["regions_right"])
    assert cl["seen"] < cl["bricks"]        # touching same-colour bricks are one cluster, as in the seed


def test_colours_and_the_grey_table_apart():
    from lfd.sim.bricks import COLOURS

    rgb = np.array([c for c in COLOURS.values()] + [(0.10, 0.58, 0.22), (0.52, 0.5, 0.48), (0.95, 0.95, 0.95),
                                                    (0.05, 0.05, 0.05)])
    names = ["red", "yellow", "green", "blue"]
    got = colour_labels(rgb * 0.8)                                  # shaded
    assert [names[k] if k >= 0 else None for k in got] == [*COLOURS, "green", None, None, None]


def test_same_frame_same_bricks(tools):
    from lfd.perception.bricks import perceive_bricks
    from lfd.sim.bricks import make_sort_scene
    from lfd.sim.render import CameraRenderer

    cal, noise = tools
    scene = make_sort_scene("cluttered", seed=3, with_robot=False)
    with CameraRenderer(scene.model, "head", 640, 480) as r:
        rgb, depth = r.rgb(scene.data), r.depth(scene.data)
    depth = noise.apply(depth, rgb, fx=scene.camera.K[0, 0], rng=np.random.default_rng(0))
    a, b = (perceive_bricks(rgb, depth, cal.K, cal.world_from_camera) for _ in range(2))
    assert [(x.colour, x.studs, x.centre.tolist()) for x in a.bricks] == [(x.colour, x.studs, x.centre.tolist()) for x in b.bricks]
