"""Real Kinect frames (TUM RGB-D freiburg2 desk via slambook2): the white mug's cylinders.

Kinect settings: depth noise at 1.1-1.3 m is a few mm (disparity steps), so the table band,
the height cut and the robust scale floor are wider than in the sim (configs/perception.yaml).
The mug is picked by a hand-labelled pixel on it in each frame, nothing else.
"""

import cv2
import numpy as np
import pytest

from lfd.geometry.rotations import axis_angle
from lfd.perception.components import label_components
from lfd.perception.config import PerceptionConfig
from lfd.perception.containers import observe_component
from lfd.geometry.camera import Camera
from lfd.perception.frames import Frame
from lfd.perception.segmentation import SEGMENTERS

from tests.conftest import real_data

K = np.array([[520.9, 0.0, 325.1], [0.0, 521.0, 249.7], [0.0, 0.0, 1.0]])   # SOURCE.md
MUG_PIXEL = {1: (465, 320), 2: (426, 335)}                                 # (u, v) on the mug


def kinect_config() -> PerceptionConfig:
    cfg = PerceptionConfig()
    cfg.segmenter.depth.ransac_threshold = 0.012   # ~3 sigma of Kinect depth noise at 1.2 m
    cfg.segmenter.depth.min_height = 0.015
    cfg.fit.min_scale = 0.003
    return cfg


def mug(index: int):
    root = real_data("tum_desk_rgbd") / "rgbd_pair"
    depth = cv2.imread(str(root / f"{index}_depth.png"), cv2.IMREAD_UNCHANGED).astype(np.float32) / 5000.0
    rgb = np.ascontiguousarray(cv2.imread(str(root / f"{index}.png"))[:, :, ::-1])
    cam = Camera(K, 640, 480, 30.0, 1 / 5000.0, None)
    cfg = kinect_config()
    frame = Frame(0, rgb, depth)
    seg = SEGMENTERS.get("depth")(cfg.segmenter, cam, None)
    labels = seg.segment(frame, "cup")
    c = cfg.components
    comps = label_components(labels, c.min_area_px, depth, c.depth_edge, c.morph_open_px, rgb, c.merge_color_distance)
    u, v = MUG_PIXEL[index]
    comp = next(k for k in comps if k.full_mask(depth.shape)[v, u])
    return observe_component(frame, comp, cam, cfg, seg.plane), seg.plane


@pytest.mark.parametrize("index", [1, 2])
def test_white_mug_surface_and_enclosing_cylinders(index):
    obs, table = mug(index)
    assert obs.valid, obs.reason
    s, e = obs.surface, obs.enclosing
    # a mug of ~9 cm diameter (a robust LS circle about the table normal gives 4.5 cm)
    assert 0.035 <= s.radius <= 0.05
    assert np.degrees(axis_angle(s.axis, table.normal)) <= 10.0
    # the enclosing cylinder covers the handle and the depth noise: larger, and it holds every point
    assert e.radius > s.radius + 0.01
    assert 0.08 <= s.height <= 0.13                    # the mug is ~10 cm tall
    print(f"TUM frame {index}: surface r {100 * s.radius:.2f} cm, axis "
          f"{np.degrees(axis_angle(s.axis, table.normal)):.1f} deg from the table normal, "
          f"enclosing r {100 * e.radius:.2f} cm, height {100 * s.height:.1f} cm")
