"""Find a checkerboard in an image, with its corner order made unambiguous by the board's red tab.

    from lfd.calibration.checkerboard import find_corners
    corners = find_corners(rgb, board)     # (N, 2) px (OpenCV convention) or None
"""

from __future__ import annotations

import numpy as np


def _tab_centre(rgb: np.ndarray, corners: np.ndarray) -> np.ndarray | None:
    """Centre of the red tab's pixels near the board (within the corners' box grown by half its
    size each way: other red things in view, such as a robot's markings, are not the tab)."""
    r, g, b = (rgb[..., i].astype(np.int16) for i in range(3))
    red = (r > 150) & (g < 90) & (b < 90)
    lo, hi = corners.min(0), corners.max(0)
    x0, y0 = np.floor(lo - 0.5 * (hi - lo)).astype(int)
    x1, y1 = np.ceil(hi + 0.5 * (hi - lo)).astype(int) + 1
    ys, xs = np.nonzero(red[max(y0, 0):max(y1, 0), max(x0, 0):max(x1, 0)])
    return None if xs.size < 3 else np.array([xs.mean() + max(x0, 0), ys.mean() + max(y0, 0)])


def find_corners(rgb: np.ndarray, board) -> np.ndarray | None:
    """(N, 2) inner corners row by row from the corner beside the red tab (the board frame's
    order, `Checkerboard.object_points`), or None when the board or its tab is not found."""
    import cv2

    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    ok, corners = cv2.findChessboardCorners(gray, board.pattern, flags=flags)
    if not ok:
        return None
    crit = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
    corners = cv2.cornerSubPix(gray, corners, (5, 5), (-1, -1), crit).reshape(-1, 2)
    tab = _tab_centre(rgb, corners)
    if tab is None:
        return None  # without the tab the board's pose is ambiguous
    nx, ny = board.pattern
    grid = corners.reshape(ny, nx, 2)
    # cv2 may start at any of the four outer corners; the tab marks the board's corner (0, 0)
    ends = {(False, False): grid[0, 0], (True, False): grid[0, -1], (False, True): grid[-1, 0], (True, True): grid[-1, -1]}
    flip_x, flip_y = min(ends, key=lambda k: np.linalg.norm(ends[k] - tab))
    if flip_x:
        grid = grid[:, ::-1]
    if flip_y:
        grid = grid[::-1]
    return np.ascontiguousarray(grid.reshape(-1, 2))
