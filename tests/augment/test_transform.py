"""Grasp points move exactly as the object's pixels do: markers painted on the pixels are found
where the transformed points say, flips included; no grasp label leaves its box."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from lfd.augment.transform import Similarity, apply_points, fit, sample_similarity, warp
from lfd.perception.grasp import grasp_to_tips

SUB = 16   # markers are drawn at 1/16 px and area-averaged: their centroid is the point to ~1/16 px


def _marker_patch(w: int, h: int, points: np.ndarray, radius: float = 3.0) -> np.ndarray:
    """(h, w, 4) patch: channel k holds an anti-aliased disc at points[k] (corner-origin px)."""
    import cv2

    out = np.zeros((h, w, 4), np.uint8)
    for k, p in enumerate(points):
        big = np.zeros((h * SUB, w * SUB), np.uint8)
        cv2.circle(big, (int(p[0] * SUB), int(p[1] * SUB)), int(radius * SUB), 255, -1)
        out[..., k] = cv2.resize(big, (w, h), interpolation=cv2.INTER_AREA)
    return out


def _centroid(channel: np.ndarray) -> np.ndarray:
    ys, xs = np.mgrid[: channel.shape[0], : channel.shape[1]]
    m = channel.astype(float)
    return np.array([(xs * m).sum() / m.sum(), (ys * m).sum() / m.sum()]) + 0.5   # pixel centres -> corner origin


def test_linear_part_composes_rotation_scale_and_flips():
    L = Similarity(math.pi / 2, 0.5, flip_h=True, flip_v=False).linear
    np.testing.assert_allclose(L @ [1.0, 0.0], [0.0, -0.5], atol=1e-12)   # mirrored to -x, then turned to -y
    np.testing.assert_allclose(L @ [0.0, 1.0], [-0.5, 0.0], atol=1e-12)


@pytest.mark.parametrize("flip_h,flip_v", [(False, False), (True, False), (False, True), (True, True)])
def test_markers_land_where_the_points_are_mapped(flip_h, flip_v):
    """400 random patches, angles, scales (0.5-1) and marker positions per flip combination."""
    rng = np.random.default_rng(int(flip_h) * 2 + int(flip_v))
    worst = 0.0
    for _ in range(100):
        w, h = (int(v) for v in rng.integers(24, 120, 2))
        pts = rng.uniform([5, 5], [w - 5, h - 5], (3, 2))
        sim = Similarity(rng.uniform(-math.pi, math.pi), rng.uniform(0.5, 1.0), flip_h, flip_v)
        A, size = fit(sim.linear, (w, h))
        out = warp(_marker_patch(w, h, pts), A, size)
        assert out.shape[:2] == (size[1], size[0])
        for k, q in enumerate(apply_points(A, pts)):
            worst = max(worst, float(np.linalg.norm(_centroid(out[..., k]) - q)))
    # a half-pixel convention slip or a flip about the wrong axis moves a marker by >= 0.5 px
    assert worst < 0.2, f"marker {worst:.3f} px from its mapped point"


def test_whole_patch_stays_inside_the_fitted_output():
    rng = np.random.default_rng(5)
    for _ in range(50):
        w, h = (int(v) for v in rng.integers(5, 300, 2))
        sim = sample_similarity(rng, (-180, 180), (0.3, 1.0), 0.5, 0.5)
        A, (ow, oh) = fit(sim.linear, (w, h))
        corners = apply_points(A, np.array([[0, 0], [w, 0], [0, h], [w, h]], float))
        assert corners.min() >= 0.99 and (corners[:, 0] <= ow - 0.99).all() and (corners[:, 1] <= oh - 0.99).all()


def _two_marker_registration(tmp_path, shots):
    """An asymmetric L-shaped grey object with a red disc at the thumb tip and a blue one at the index tip."""
    import cv2

    from lfd.augment.registration import write_registration

    img = shots.background.copy()
    cv2.rectangle(img, (250, 200), (379, 229), (90, 90, 90), -1)   # the L: a bar ...
    cv2.rectangle(img, (250, 230), (279, 289), (90, 90, 90), -1)   # ... and a leg, so flips show
    thumb, index = np.array([300.5, 214.5]), np.array([360.5, 214.5])
    for p, colour in ((thumb, (255, 0, 0)), (index, (0, 0, 255))):
        cv2.circle(img, (int(p[0] * SUB - SUB // 2), int(p[1] * SUB - SUB // 2)), 5 * SUB, colour, -1,
                   cv2.LINE_AA, shift=4)
    return write_registration(tmp_path, shots.background, {"ell": {"rgb": img, "tips": [thumb, index]}},
                              shots.workspace_px)


def _colour_centroid(rgb: np.ndarray, box, channel: int) -> np.ndarray:
    """Centroid, in image px, of the pixels inside `box` dominated by `channel` (0 red, 2 blue)."""
    x0, y0, x1, y1 = box
    sub = rgb[y0:y1, x0:x1].astype(float)
    other = [c for c in range(3) if c != channel]
    weight = np.clip(sub[..., channel] - sub[..., other].max(axis=2) - 40, 0, None)
    c = _centroid(weight)
    return c + (x0, y0)


def test_generated_grasp_labels_follow_the_painted_tips(tmp_path, shots):
    """End to end through `generate`: in every image the red and blue discs are where the label's
    thumb and index tips are, whatever rotation, scale and flips the image drew."""
    import cv2

    from lfd.augment.config import AugmentConfig
    from lfd.augment.generate import generate

    reg = _two_marker_registration(tmp_path / "in", shots)
    cfg = AugmentConfig(n_train=30, n_test=0, image_format="png", brightness=(0.0, 0.0), contrast=(1.0, 1.0))
    out = tmp_path / "set"
    generate(reg, out, cfg, seed=11)
    rows = list(csv.DictReader(open(out / "grasps" / "train.csv")))
    assert len(rows) == 30
    worst = 0.0
    for r in rows:
        rgb = cv2.imread(str(out / "images" / "train" / f"{r['image']}.png"))[..., ::-1]
        box = [int(r[k]) for k in ("box_x0", "box_y0", "box_x1", "box_y1")]
        thumb, index = grasp_to_tips(np.array([float(r[k]) for k in "XYMA"]))
        worst = max(worst, np.linalg.norm(_colour_centroid(rgb, box, 0) - thumb),
                    np.linalg.norm(_colour_centroid(rgb, box, 2) - index))
    assert worst < 0.35, f"a painted tip is {worst:.2f} px from its label"


def test_no_grasp_label_outside_its_box(small_set):
    for split in ("train", "test"):
        for r in csv.DictReader(open(small_set / "grasps" / f"{split}.csv")):
            x0, y0, x1, y1 = (float(r[k]) for k in ("box_x0", "box_y0", "box_x1", "box_y1"))
            assert x0 <= float(r["X"]) <= x1 and y0 <= float(r["Y"]) <= y1, r
