"""Segmenter backends behind one interface: depth (RANSAC table), colour (HSV), mask files."""

import cv2
import numpy as np
import pytest

from lfd.errors import LfdUserError
from lfd.perception.config import SegmenterConfig
from lfd.perception.frames import Frame
from lfd.perception.segmentation import SEGMENTERS, fit_table_plane

from tests.perception.conftest import TABLE_Z, TWO_CUPS


def test_registry_lists_the_backends_and_suggests_on_typos():
    assert {"depth", "color", "mask"} <= set(SEGMENTERS.names())
    with pytest.raises(LfdUserError, match="did you mean 'depth'"):
        SEGMENTERS.get("dept")


def test_table_plane_matches_the_world_table(camera, two_cups):
    plane = fit_table_plane(two_cups.depth, camera, SegmenterConfig().depth)
    T = camera.world_from_camera
    n_world = T[:3, :3] @ plane.normal
    assert n_world[2] > 0.9999                          # up, ray-cast exact up to 0.1 mm steps
    p = T[:3, :3].T @ (np.array([0.5, 0.3, TABLE_Z]) - T[:3, 3])   # a table point, camera frame
    assert abs(plane.distance(p[None])[0]) < 5e-4


def _cylinder_pixels(camera, frame):
    """Pixels that the ray caster coloured as one of the cylinders."""
    return np.any([np.all(frame.rgb == c.rgb, axis=-1) for c in TWO_CUPS.cylinders], axis=0)


def test_depth_backend_keeps_what_stands_on_the_table(camera, two_cups):
    seg = SEGMENTERS.get("depth")(SegmenterConfig(), camera, None)
    labels = seg.segment(two_cups, "cup")
    truth = _cylinder_pixels(camera, two_cups)
    assert labels.dtype.kind in "iu" and set(np.unique(labels)) == {0, 1}
    # only the bottom 8 mm (min_height) of each cylinder is lost: > 90% of its pixels remain
    assert (labels.astype(bool) & truth).sum() > 0.9 * truth.sum()
    assert (labels.astype(bool) & ~truth).sum() == 0    # nothing of the table or the void


def test_color_backend_uses_hsv_ranges_per_prompt(camera, two_cups):
    seg = SEGMENTERS.get("color")(SegmenterConfig(), camera, None)
    red = np.all(two_cups.rgb == TWO_CUPS.cylinders[0].rgb, axis=-1)
    blue = np.all(two_cups.rgb == TWO_CUPS.cylinders[1].rgb, axis=-1)
    cup = seg.segment(two_cups, "cup").astype(bool)
    assert np.array_equal(cup, red | blue)
    assert not seg.segment(two_cups, "bowl").any()
    with pytest.raises(LfdUserError, match="no HSV range for prompt 'teapot'"):
        seg.segment(two_cups, "teapot")


def test_mask_backend_reads_binary_soft_and_instance_masks(tmp_path, camera):
    frame = Frame(3, np.zeros((20, 30, 3), np.uint8), np.ones((20, 30), np.float32))
    d = tmp_path / "masks" / "cup"
    d.mkdir(parents=True)
    soft = np.zeros((20, 30), np.uint8)
    soft[5:10, 5:10], soft[12:15, 20:25] = 200, 100       # 100 < 127: background
    cv2.imwrite(str(d / "000003.png"), soft)
    inst = np.zeros((20, 30), np.uint16)
    inst[0:4, 0:4], inst[10:20, 10:20] = 1, 7
    cv2.imwrite(str(d / "000004.png"), inst)
    seg = SEGMENTERS.get("mask")(SegmenterConfig(), camera, tmp_path)
    m = seg.segment(frame, "cup")
    assert m.sum() == 25 and m[7, 7] == 1 and m[13, 22] == 0
    frame.index = 4
    assert set(np.unique(seg.segment(frame, "cup"))) == {0, 1, 7}
    frame.index = 5                                        # no file: an empty mask, not an error
    assert not seg.segment(frame, "cup").any()
    with pytest.raises(LfdUserError, match="mask folder not found"):
        SEGMENTERS.get("mask")(SegmenterConfig(), camera, tmp_path / "elsewhere")
