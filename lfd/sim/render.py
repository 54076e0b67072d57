"""Offscreen RGB, depth and segmentation renders of a scene's fixed camera.

MUJOCO_GL must be set before mujoco is imported (egl, or osmesa without a GPU driver); this module
defaults it to egl.
"""

from __future__ import annotations

import os

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")


class CameraRenderer:
    """RGB (uint8 HxWx3), depth (float32 metres, z along the optical axis) and geom segmentation."""

    def __init__(self, model, camera: str, width: int, height: int) -> None:
        import mujoco

        try:
            self._r = mujoco.Renderer(model, height=height, width=width)
        except Exception as exc:  # noqa: BLE001 - GL setup failures have many types
            from lfd.errors import LfdUserError

            raise LfdUserError(
                f"offscreen rendering failed ({exc}); install EGL/OSMesa (bash scripts/setup.sh) "
                "or set MUJOCO_GL=osmesa"
            ) from None
        self.camera = camera
        self._mujoco = mujoco

    def rgb(self, data) -> np.ndarray:
        self._r.update_scene(data, camera=self.camera)
        return self._r.render().copy()

    def depth(self, data) -> np.ndarray:
        self._r.enable_depth_rendering()
        self._r.update_scene(data, camera=self.camera)
        out = self._r.render().astype(np.float32)
        self._r.disable_depth_rendering()
        return out

    def segmentation(self, data) -> np.ndarray:
        """(H, W) geom id per pixel, -1 for background."""
        self._r.enable_segmentation_rendering()
        self._r.update_scene(data, camera=self.camera)
        seg = self._r.render()
        self._r.disable_segmentation_rendering()
        ids = seg[..., 0].astype(np.int32)
        ids[seg[..., 1] != int(self._mujoco.mjtObj.mjOBJ_GEOM)] = -1
        return ids

    def world_from_camera(self, model, data) -> np.ndarray:
        """4x4 true pose of the camera in the world, OpenCV frame (x right, y down, z forward): the
        sim's truth, for scoring and tests (MuJoCo's camera looks along -z with +y up)."""
        i = self._mujoco.mj_name2id(model, self._mujoco.mjtObj.mjOBJ_CAMERA, self.camera)
        T = np.eye(4)
        T[:3, :3] = data.cam_xmat[i].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
        T[:3, 3] = data.cam_xpos[i]
        return T

    def close(self) -> None:
        self._r.close()

    def __enter__(self) -> "CameraRenderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
