"""Table-top point-cloud perception with Open3D, the pipeline of seed 004 (which used PCL):
RGB-D + the calibrated camera -> point cloud -> pass-through box -> RANSAC table plane -> a second
pass-through over the table's extent -> Euclidean clusters of what stands on it.

    from lfd.perception.pointcloud import rgbd_cloud, fit_table, on_table, clusters
    cloud = rgbd_cloud(rgb, depth_m, K, z_range=(0.3, 1.8))
    table = fit_table(cloud.points, seed=0)               # normal, offset, inliers, RMS
    keep = on_table(cloud.points, table)                    # above it, within its extent
    labels = clusters(cloud.points[keep])                  # -1 = noise

Everything is in the camera frame (x right, y down, z forward, metres); `Plane` maps to the
table's own frame (height above the table, in-plane coordinates) for the callers that reason in
it.  RANSAC is seeded (Open3D's global generator), so the same frame and seed give the same plane.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Cloud:
    points: np.ndarray      # (N, 3) float64, camera frame, metres
    colors: np.ndarray      # (N, 3) float64 in [0, 1]
    pixels: np.ndarray      # (N, 2) int (u, v) each point came from


def rgbd_cloud(rgb: np.ndarray, depth_m: np.ndarray, K: np.ndarray, *, z_range=(0.2, 3.0), stride: int = 1) -> Cloud:
    """Back-projected pixels whose depth is valid and within `z_range` (the first pass-through)."""
    v, u = np.mgrid[0:depth_m.shape[0]:stride, 0:depth_m.shape[1]:stride]
    z = depth_m[v, u].astype(np.float64)
    ok = np.isfinite(z) & (z > z_range[0]) & (z < z_range[1])
    u, v, z = u[ok], v[ok], z[ok]
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    pts = np.stack([(u - cx) * z / fx, (v - cy) * z / fy, z], axis=1)
    return Cloud(pts, rgb[v, u].astype(np.float64) / 255.0, np.stack([u, v], axis=1))


@dataclass
class Plane:
    normal: np.ndarray      # unit, pointing to the camera's side
    offset: float           # normal . p + offset = signed height of p above the plane
    inliers: np.ndarray     # indices into the fitted points
    rms: float              # RMS distance of the inliers to the refined plane, metres
    basis: np.ndarray       # (2, 3) in-plane axes
    extent: np.ndarray      # (2, 2) [[u_lo, u_hi], [v_lo, v_hi]] of the inliers in the plane (1-99 %)

    def height(self, points: np.ndarray) -> np.ndarray:
        return points @ self.normal + self.offset

    def in_plane(self, points: np.ndarray) -> np.ndarray:
        return points @ self.basis.T


def _o3d(points: np.ndarray, colors: np.ndarray | None = None):
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.ascontiguousarray(points, np.float64)))
    if colors is not None:
        pcd.colors = o3d.utility.Vector3dVector(np.ascontiguousarray(colors, np.float64))
    return pcd


def fit_table(points: np.ndarray, *, distance: float = 0.01, iterations: int = 500, seed: int = 0,
              voxel: float = 0.005, viewpoint=(0.0, 0.0, 0.0)) -> Plane:
    """The dominant plane by Open3D's RANSAC (on a `voxel` grid, for speed), refined by least
    squares over all points within `distance` of it; its normal points to `viewpoint` (the
    camera: the origin for camera-frame points)."""
    import open3d as o3d

    o3d.utility.random.seed(seed)
    pcd = _o3d(points).voxel_down_sample(voxel) if voxel else _o3d(points)
    (a, b, c, d), _ = pcd.segment_plane(distance_threshold=distance, ransac_n=3, num_iterations=iterations)
    n = np.array([a, b, c]) / np.linalg.norm([a, b, c])
    d = d / np.linalg.norm([a, b, c])
    inliers = np.flatnonzero(np.abs(points @ n + d) < distance)
    centre = points[inliers].mean(axis=0)
    _, _, vt = np.linalg.svd(points[inliers] - centre, full_matrices=False)
    n = vt[2] if vt[2] @ (np.asarray(viewpoint, float) - centre) > 0 else -vt[2]    # towards the camera
    offset = -float(n @ centre)
    rms = float(np.sqrt(np.mean((points[inliers] @ n + offset) ** 2)))
    basis = vt[:2]
    uv = points[inliers] @ basis.T
    extent = np.percentile(uv, [1, 99], axis=0).T
    return Plane(n, offset, inliers, rms, basis, extent)


def on_table(points: np.ndarray, table: Plane, *, min_height: float = 0.008, max_height: float = 0.4,
             margin: float = 0.0) -> np.ndarray:
    """Mask of the points above the table (between the heights) and over its extent (the second
    pass-through, from the table's own inliers, grown by `margin`)."""
    h = table.height(points)
    uv = table.in_plane(points)
    lo, hi = table.extent[:, 0] - margin, table.extent[:, 1] + margin
    return (h > min_height) & (h < max_height) & np.all((uv >= lo) & (uv <= hi), axis=1)


def clusters(points: np.ndarray, *, eps: float = 0.02, min_points: int = 30, voxel: float = 0.005) -> np.ndarray:
    """Euclidean clusters (Open3D's DBSCAN on a `voxel` grid; each point takes its voxel's label):
    labels 0.. by decreasing size, -1 for noise."""
    if len(points) == 0:
        return np.zeros(0, int)
    keys = np.floor(points / voxel).astype(np.int64) if voxel else np.arange(len(points))[:, None]
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    centres = points[first]
    labels = np.asarray(_o3d(centres).cluster_dbscan(eps=eps, min_points=max(1, min_points // 4)))
    per_point = labels[inverse.ravel()]
    out = np.full(len(points), -1, int)
    ids, counts = np.unique(per_point[per_point >= 0], return_counts=True)
    rank = 0
    for k in ids[np.argsort(-counts, kind="stable")]:
        members = per_point == k
        if members.sum() >= min_points:
            out[members] = rank
            rank += 1
    return out
