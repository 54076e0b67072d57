"""The Open3D table-top pipeline on real Kinect frames (TUM RGB-D freiburg2 desk, two views):
the desk plane and the objects standing on it, one cluster each."""

from __future__ import annotations

import numpy as np
import pytest

from lfd.perception.pointcloud import clusters, fit_table, on_table, rgbd_cloud
from tests.conftest import real_data

K_TUM = np.array([[520.9, 0, 325.1], [0, 521.0, 249.7], [0, 0, 1]])
# pixel boxes (u0, v0, u1, v1) of the objects, read off each RGB frame by eye
OBJECTS = {
    "1": {"mug": (444, 292, 490, 356), "left can": (44, 258, 87, 322), "far can": (418, 130, 438, 172),
          "tape roll": (537, 292, 610, 350)},
    "2": {"mug": (400, 305, 444, 368), "left can": (32, 255, 72, 318), "far can": (412, 150, 432, 192),
          "tape roll": (493, 313, 562, 370)},
}
CLUSTERS = {"1": 21, "2": 21}   # everything on the desk (monitor, keyboard, phone, book, mouse, ...) at seed 0


def _frame(name: str):
    import cv2

    root = real_data("tum_desk_rgbd") / "rgbd_pair"
    rgb = cv2.cvtColor(cv2.imread(str(root / f"{name}.png")), cv2.COLOR_BGR2RGB)
    depth = cv2.imread(str(root / f"{name}_depth.png"), cv2.IMREAD_UNCHANGED) / 5000.0   # TUM: metres = value / 5000
    return rgb, depth


@pytest.mark.parametrize("name", ["1", "2"])
def test_desk_plane_and_one_cluster_per_object(name):
    rgb, depth = _frame(name)
    cloud = rgbd_cloud(rgb, depth, K_TUM, z_range=(0.3, 2.4))
    table = fit_table(cloud.points, seed=0)
    assert table.rms <= 0.01 and len(table.inliers) > 50_000          # the desk, fitted within 1 cm RMS
    assert table.normal @ np.array([0, -1, 0]) > 0.8                  # facing up in the image (y is down)
    u, v = cloud.pixels[table.inliers].T
    assert np.percentile(u, 5) < 100 and np.percentile(u, 95) > 500   # spanning the desk, not one object's top
    keep = on_table(cloud.points, table, margin=0.03)
    labels, px = clusters(cloud.points[keep]), cloud.pixels[keep]
    assert labels.max() + 1 == CLUSTERS[name]
    seen = set()
    for obj, (u0, v0, u1, v1) in OBJECTS[name].items():
        inside = (px[:, 0] >= u0) & (px[:, 0] <= u1) & (px[:, 1] >= v0) & (px[:, 1] <= v1)
        ids, counts = np.unique(labels[inside], return_counts=True)
        main = ids[np.argmax(counts)]
        assert main >= 0 and counts.max() >= 0.9 * inside.sum(), (obj, dict(zip(ids.tolist(), counts.tolist())))
        assert (inside & (labels == main)).sum() >= 0.85 * (labels == main).sum(), obj   # not merged with a neighbour
        assert main not in seen, obj
        seen.add(main)


def test_same_frame_same_plane_and_clusters():
    rgb, depth = _frame("1")
    cloud = rgbd_cloud(rgb, depth, K_TUM, z_range=(0.3, 2.4))
    a, b = fit_table(cloud.points, seed=3), fit_table(cloud.points, seed=3)
    assert np.array_equal(a.normal, b.normal) and np.array_equal(a.inliers, b.inliers)
    keep = on_table(cloud.points, a, margin=0.03)
    assert np.array_equal(clusters(cloud.points[keep]), clusters(cloud.points[keep]))
