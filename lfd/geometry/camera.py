"""Pinhole projection and back-projection (seed §4.5), rigid transforms and depth-image normals.

Conventions: OpenCV camera frame (x right, y down, z forward), pixel centres at integer (u, v),
K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], depth = z along the optical axis in metres, 0 or NaN
invalid.  Back-projection inverts eq. (4.1): x = (u - cx) z / fx, y = (v - cy) z / fy.

    import numpy as np
    from lfd.geometry.camera import backproject, transform_points
    K = np.array([[525.0, 0, 319.5], [0, 525.0, 239.5], [0, 0, 1]])
    depth = np.full((480, 640), 0.8, np.float32)
    pts, (v, u) = backproject(depth, K)             # (N, 3) camera frame, metres
    world = transform_points(np.eye(4), pts)         # (N, 3) world frame

`Camera` is lfd's one camera type: a demo's camera.json, a dataset's calibration, what the sim's
calibration estimated and what an environment hands a policy are all `Camera`s.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lfd.constants import DEFAULT_DEPTH_SCALE


@dataclass(frozen=True, eq=False)
class Camera:
    """A pinhole camera: OpenCV intrinsics and distortion, image size, and its pose in the world.

    `world_from_camera` (4x4, OpenCV camera frame) is None where the extrinsics are unknown.
    `depth_scale` (metres per raw depth unit) matters only for depth stored as integers.
    """
    K: np.ndarray                          # (3, 3), pixel centres at integers
    width: int
    height: int
    fps: float = 30.0
    depth_scale: float = DEFAULT_DEPTH_SCALE
    world_from_camera: np.ndarray | None = None
    depth_max: float = np.inf              # metres; farther depth is invalid
    dist: np.ndarray = field(default_factory=lambda: np.zeros(5))   # (5,) OpenCV k1 k2 p1 p2 k3

    @property
    def up_in_camera(self) -> np.ndarray | None:
        """World +z (up) expressed in the camera frame, if the extrinsics are known."""
        if self.world_from_camera is None:
            return None
        return self.world_from_camera[:3, :3].T @ np.array([0.0, 0.0, 1.0])

    def project_px(self, points: np.ndarray) -> np.ndarray:
        """World points (N, 3) -> continuous pixels (N, 2), corner origin (OpenCV centre + 0.5),
        ignoring distortion."""
        T = np.linalg.inv(self.world_from_camera)
        return project(self.K, transform_points(T, points)) + 0.5


def check_intrinsics(K: np.ndarray) -> np.ndarray:
    K = np.asarray(K, dtype=np.float64)
    if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise ValueError(f"K must be a finite 3x3 matrix with positive fx, fy; got {K.tolist()}")
    return K


def depth_to_metres(raw: np.ndarray, depth_scale: float) -> np.ndarray:
    """uint16 depth -> float32 metres (value * depth_scale); 0 stays 0 (invalid)."""
    return raw.astype(np.float32) * np.float32(depth_scale)


def valid_depth(depth: np.ndarray, depth_min: float = 0.0, depth_max: float = np.inf) -> np.ndarray:
    """Boolean mask of usable depth: finite, > 0, inside [depth_min, depth_max] metres."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(depth) & (depth > max(depth_min, 0.0)) & (depth <= depth_max)


def backproject(
    depth: np.ndarray,
    K: np.ndarray,
    mask: np.ndarray | None = None,
    depth_min: float = 0.0,
    depth_max: float = np.inf,
    offset: tuple[int, int] = (0, 0),
) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """Masked depth pixels -> 3D points in the camera frame (metres), invalid depth dropped.

    `depth` may be a crop whose top-left pixel is `offset` = (v0, u0) in the full image.
    Returns (points (N, 3) float64, (v, u) full-image pixel indices of the kept points).
    """
    K = check_intrinsics(K)
    keep = valid_depth(depth, depth_min, depth_max)
    if mask is not None:
        if mask.shape != depth.shape:
            raise ValueError(f"mask shape {mask.shape} differs from depth shape {depth.shape}")
        keep &= mask.astype(bool)
    v, u = np.nonzero(keep)
    z = depth[v, u].astype(np.float64)
    v = v + offset[0]
    u = u + offset[1]
    x = (u - K[0, 2]) * z / K[0, 0]  # eq. (4.1) inverted
    y = (v - K[1, 2]) * z / K[1, 1]
    return np.stack([x, y, z], axis=1), (v, u)


def project(K: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Camera-frame points (N, 3) -> pixels (N, 2) as (u, v); points need z > 0."""
    K = check_intrinsics(K)
    p = np.asarray(points, dtype=np.float64)
    return np.stack([K[0, 0] * p[:, 0] / p[:, 2] + K[0, 2], K[1, 1] * p[:, 1] / p[:, 2] + K[1, 2]], axis=1)


def pixel_rays(K: np.ndarray, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-pixel ray slopes ((u - cx) / fx, (v - cy) / fy), each (height, width) float32.

    A point at depth z on pixel (u, v) is z * (rx, ry, 1), so a plane n.p + d = 0 has signed
    height z * (n . (rx, ry, 1)) + d: one multiply-add per pixel.
    """
    K = check_intrinsics(K)
    rx = ((np.arange(width, dtype=np.float32) - K[0, 2]) / K[0, 0])[None, :]
    ry = ((np.arange(height, dtype=np.float32) - K[1, 2]) / K[1, 1])[:, None]
    return np.broadcast_to(rx, (height, width)), np.broadcast_to(ry, (height, width))


def transform_points(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a 4x4 rigid transform to (N, 3) points."""
    T = np.asarray(T, dtype=np.float64)
    return np.asarray(points, dtype=np.float64) @ T[:3, :3].T + T[:3, 3]


def transform_directions(T: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Rotate (N, 3) or (3,) direction vectors by the rotation part of a 4x4 transform."""
    return np.asarray(dirs, dtype=np.float64) @ np.asarray(T, dtype=np.float64)[:3, :3].T


def check_rigid(T: np.ndarray, what: str = "transform") -> np.ndarray:
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"{what} must be a finite 4x4 matrix")
    R = T[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-5) or np.linalg.det(R) < 0:
        raise ValueError(f"{what} rotation is not orthonormal with det +1")
    return T


def depth_normals(depth: np.ndarray, K: np.ndarray, step: int = 2, max_jump: float = 0.02,
                  offset: tuple[int, int] = (0, 0), at: tuple[np.ndarray, np.ndarray] | None = None
                  ) -> np.ndarray:
    """Unit surface normals from a depth image (or crop at `offset`), camera frame: (H, W, 3),
    or (M, 3) at the crop pixels `at` = (v, u) only (a fit needs a subsample's normals).

    n = (P(u+s) - P(u-s)) x (P(v+s) - P(v-s)), oriented towards the camera (n . P < 0).  Pixels
    whose stencil touches invalid depth or a jump > `max_jump` metres (an object edge), or leaves
    the image, get NaN.  A stencil of `step` pixels averages depth quantisation: the normal's
    angular noise is about sigma_z / (2 * step * pixel_size).
    """
    K = check_intrinsics(K)
    h, w = depth.shape
    s = step
    if at is None:
        v, u = (a.ravel() for a in np.mgrid[0:h, 0:w])
    else:
        v, u = np.asarray(at[0], dtype=np.intp), np.asarray(at[1], dtype=np.intp)
    n = np.full((len(v), 3), np.nan)
    inside = (v >= s) & (v < h - s) & (u >= s) & (u < w - s)
    v, u = v[inside], u[inside]
    zz = np.where(valid_depth(depth), depth, np.nan).astype(np.float64).ravel()
    flat = v * w + u

    def point(dv: int, du: int):   # the stencil's point at (v + dv, u + du); NaN where invalid
        z = zz[flat + (dv * w + du)]
        return (u + (du + offset[1]) - K[0, 2]) * z / K[0, 0], (v + (dv + offset[0]) - K[1, 2]) * z / K[1, 1], z

    c, r, l, d, t = point(0, 0), point(0, s), point(0, -s), point(s, 0), point(-s, 0)
    du = [a - b for a, b in zip(r, l)]                 # central differences along u and v
    dv = [a - b for a, b in zip(d, t)]
    cx = du[1] * dv[2] - du[2] * dv[1]                 # du x dv, written out: np.cross is slow
    cy = du[2] * dv[0] - du[0] * dv[2]
    cz = du[0] * dv[1] - du[1] * dv[0]
    norm = np.sqrt(cx * cx + cy * cy + cz * cz)
    bad = (np.maximum(np.abs(du[2]), np.abs(dv[2])) > max_jump) | ~(norm > 0) | np.isnan(c[2])
    with np.errstate(invalid="ignore", divide="ignore"):
        inv = np.where(bad, np.nan, 1.0 / norm)
        inv *= np.where(cx * c[0] + cy * c[1] + cz * c[2] > 0, -1.0, 1.0)
    n[inside] = np.stack([cx * inv, cy * inv, cz * inv], axis=1)
    return n if at is not None else n.reshape(h, w, 3)
