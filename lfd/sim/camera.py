"""The fixed RGB-D camera: config, MJCF element, intrinsics and extrinsics in OpenCV convention.

Conventions (written into every demo's camera.json):
- pixel (u, v) has its centre at integer coordinates (OpenCV), so cx = (width - 1) / 2;
- the camera frame is OpenCV's (x right, y down, z forward); world z is up;
- MuJoCo's depth render is the z-distance along the optical axis, in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CameraConfig:
    width: int = 640
    height: int = 480
    fovy_deg: float = 50.0
    position: tuple[float, float, float] = (0.50, -0.62, 1.20)
    lookat: tuple[float, float, float] = (0.50, 0.0, 0.80)
    fps: int = 30
    depth_max: float = 3.0   # metres; farther depth is written as 0 (invalid), like a real sensor

    def __post_init__(self) -> None:
        if int(self.width) <= 0 or int(self.height) <= 0:
            raise ValueError(f"camera resolution {self.width}x{self.height} must be positive; "
                             "pass e.g. --width 640 --height 480")
        if not 1.0 <= self.fovy_deg <= 170.0:
            raise ValueError(f"camera.fovy_deg={self.fovy_deg} must lie in [1, 170] degrees")
        if self.fps <= 0:
            raise ValueError(f"camera.fps={self.fps} must be positive")
        if np.allclose(self.position, self.lookat):
            raise ValueError("camera.position equals camera.lookat; move the camera away from its target")

    @property
    def K(self) -> np.ndarray:
        fy = 0.5 * self.height / math.tan(math.radians(self.fovy_deg) / 2)
        return np.array([[fy, 0.0, (self.width - 1) / 2], [0.0, fy, (self.height - 1) / 2], [0.0, 0.0, 1.0]])

    @property
    def world_from_camera(self) -> np.ndarray:
        """4x4 pose of the OpenCV camera frame in the world."""
        pos = np.asarray(self.position, float)
        fwd = np.asarray(self.lookat, float) - pos
        fwd /= np.linalg.norm(fwd)
        right = np.cross(fwd, [0.0, 0.0, 1.0])
        if np.linalg.norm(right) < 1e-6:  # looking straight down: pick world x as "right"
            right = np.array([1.0, 0.0, 0.0])
        right /= np.linalg.norm(right)
        down = np.cross(fwd, right)
        T = np.eye(4)
        T[:3, :3] = np.stack([right, down, fwd], axis=1)
        T[:3, 3] = pos
        return T

    def camera(self):
        """The true camera as a `lfd.geometry.camera.Camera` (the sim's truth: demo folders and
        tests; a policy gets an estimated one)."""
        from lfd.geometry.camera import Camera

        return Camera(self.K, int(self.width), int(self.height), float(self.fps),
                      world_from_camera=self.world_from_camera, depth_max=self.depth_max)

    def mjcf(self, name: str) -> str:
        """MuJoCo camera element: MuJoCo cameras look along -z with +y up (OpenGL)."""
        R = self.world_from_camera[:3, :3]
        x_axis, y_axis = R[:, 0], -R[:, 1]
        xy = " ".join(f"{v:.6f}" for v in (*x_axis, *y_axis))
        pos = " ".join(f"{v:.6f}" for v in self.position)
        return f'<camera name="{name}" pos="{pos}" xyaxes="{xy}" fovy="{self.fovy_deg:.6f}"/>'

    def camera_json(self, depth_scale: float) -> dict:
        return {
            "width": int(self.width),
            "height": int(self.height),
            "fps": int(self.fps),
            "K": self.K.tolist(),
            "depth_scale": depth_scale,
            "depth_max": self.depth_max,
            "world_from_camera": self.world_from_camera.tolist(),
            "convention": "opencv: x right, y down, z forward; pixel centres at integers; depth = z in metres",
        }
