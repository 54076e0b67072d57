"""The depth sensor's noise model: stereo axial noise growing with z^2, quantized disparity, lost
depth at edges and on dark surfaces, seeded, configurable, and off when asked."""

from __future__ import annotations

import numpy as np
import pytest

from lfd.errors import LfdUserError
from lfd.sim.depth_noise import DepthNoise, load_depth_noise

FX = 525.0


def _plane(z: float, shape=(120, 160)) -> np.ndarray:
    return np.full(shape, z)


@pytest.mark.parametrize("z", [0.5, 1.0, 2.0])
def test_axial_noise_is_the_stereo_sigma_at_each_range(z):
    noise = DepthNoise(disparity_step_px=0.0, edge_px=0, speckle_drop=0.0)
    out = noise.apply(_plane(z), None, FX, np.random.default_rng(0))
    err = out[out > 0] - z
    want = z * z * noise.disparity_sigma_px / (FX * noise.baseline_m)
    assert abs(err.std() / want - 1) < 0.05 and abs(err.mean()) < 0.1 * want
    assert (out > 0).all()


def test_quantized_disparity_takes_few_distinct_depths():
    out = DepthNoise(disparity_sigma_px=0.0, edge_px=0, speckle_drop=0.0).apply(
        np.linspace(1.0, 1.01, 1000)[None], None, FX, np.random.default_rng(0))
    step = 1.0 * 1.0 * 0.125 / (FX * 0.05)            # the depth step of 1/8 px of disparity at 1 m
    assert len(np.unique(out)) <= int(0.01 / step) + 2


def test_edges_and_dark_surfaces_lose_depth_and_the_rest_keeps_it():
    z = _plane(1.0)
    z[40:80, 60:100] = 0.8                            # a box standing 20 cm out of a wall
    rgb = np.full((*z.shape, 3), 128, np.uint8)
    rgb[:, :20] = 5                                   # a dark strip
    noise = DepthNoise(speckle_drop=0.0, edge_drop=1.0, dark_drop=1.0)
    out = noise.apply(z, rgb, FX, np.random.default_rng(0))
    assert (out[38:42, 70:90] == 0).all() and (out[:, :20] == 0).all()       # the box's edge, the dark strip
    assert (out[60, 70:90] > 0).all() and (out[10, 30:50] > 0).all()         # its face, the lit wall
    assert (noise.apply(np.zeros((4, 4)), None, FX, np.random.default_rng(0)) == 0).all()  # no depth stays none


def test_seeded_and_off_when_asked():
    z = _plane(0.9)
    a, b = (DepthNoise().apply(z, None, FX, np.random.default_rng([3, 7])) for _ in range(2))
    assert np.array_equal(a, b) and not np.array_equal(a, DepthNoise().apply(z, None, FX, np.random.default_rng(4)))
    assert np.array_equal(load_depth_noise("none").apply(z, None, FX, np.random.default_rng(0)), z.astype(np.float32))


def test_the_shipped_config_is_the_defaults_and_bad_values_name_the_field(tmp_path):
    assert load_depth_noise("configs/depth_noise.yaml") == DepthNoise() == load_depth_noise("default")
    assert not load_depth_noise(None).enabled
    (tmp_path / "n.yaml").write_text("edge_drop: 1.5\n")
    with pytest.raises(LfdUserError, match=r"edge_drop: 1.5 is outside \[0.0, 1.0\]"):
        load_depth_noise(tmp_path / "n.yaml")


def test_a_recorded_demos_camera_is_the_calibrated_estimate(pour_dataset):
    """camera.json of `lfd sim record-demo` is what a user's calibration gives (checkerboard +
    hand-eye), close to the simulator's camera but not it."""
    import json

    from lfd.sim.camera import CameraConfig

    got = json.loads((pour_dataset.parent / "demo" / "camera.json").read_text())
    true = CameraConfig(width=320, height=240)
    K, T = np.array(got["K"]), np.array(got["world_from_camera"])
    assert got["calibration"]["views"][1] >= 12 and not np.array_equal(K, true.K)
    assert abs(K[0, 0] / true.K[0, 0] - 1) < 0.01 and np.linalg.norm(T[:3, 3] - true.world_from_camera[:3, 3]) < 0.005
