"""Calibration solvers on detected checkerboard corners (OpenCV), pure functions.

    K, dist, rms = intrinsics_from_views(corner_list, board, (640, 480))
    T_base_cam = camera_in_base(base_from_ee_list, corner_list, board, K, dist)

Frames: T_a_b maps points in frame b to frame a (4x4).  Pixels in OpenCV convention.
"""

from __future__ import annotations

import numpy as np

from lfd.errors import LfdUserError


def intrinsics_from_views(corners: list[np.ndarray], board, size: tuple[int, int]
                          ) -> tuple[np.ndarray, np.ndarray, float]:
    """cv2.calibrateCamera over views of one board: (K, distortion, RMS reprojection error px)."""
    import cv2

    if len(corners) < 4:
        raise LfdUserError(f"intrinsics need at least 4 views with the board found, got {len(corners)}")
    obj = [board.object_points().astype(np.float32)] * len(corners)
    img = [c.astype(np.float32).reshape(-1, 1, 2) for c in corners]
    # k3 fixed at 0 (OpenCV's advice for ordinary lenses: it overfits with few views)
    rms, K, dist, _, _ = cv2.calibrateCamera(obj, img, size, None, None, flags=cv2.CALIB_FIX_K3)
    return K, dist.ravel(), float(rms)


def board_in_camera(corners: np.ndarray, board, K: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """T_cam_board by PnP (IPPE for a planar target, refined by Levenberg-Marquardt)."""
    import cv2

    obj = board.object_points().astype(np.float64)
    ok, rvec, tvec = cv2.solvePnP(obj, corners.astype(np.float64), K, dist, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        raise ValueError("solvePnP failed")
    rvec, tvec = cv2.solvePnPRefineLM(obj, corners.astype(np.float64), K, dist, rvec, tvec)
    T = np.eye(4)
    T[:3, :3] = cv2.Rodrigues(rvec)[0]
    T[:3, 3] = tvec.ravel()
    return T


def camera_in_base(base_from_ee: list[np.ndarray], corners: list[np.ndarray], board, K, dist) -> np.ndarray:
    """Eye-to-hand calibration: T_base_cam from robot poses holding the board and its detections.

    cv2.calibrateHandEye solves the eye-in-hand problem; for a fixed camera it is given the inverted
    robot poses (ee_from_base), and then returns the camera's pose in the base frame (Tsai-Lenz,
    refined by Park-Martin's, both OpenCV).
    """
    import cv2

    if len(corners) < 3:
        raise LfdUserError(f"hand-eye calibration needs at least 3 robot poses with the board seen, got {len(corners)}")
    ee_from_base = [np.linalg.inv(T) for T in base_from_ee]
    cam_from_board = [board_in_camera(c, board, K, dist) for c in corners]
    R, t = cv2.calibrateHandEye([T[:3, :3] for T in ee_from_base], [T[:3, 3] for T in ee_from_base],
                                [T[:3, :3] for T in cam_from_board], [T[:3, 3] for T in cam_from_board],
                                method=cv2.CALIB_HAND_EYE_PARK)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t.ravel()
    return T
