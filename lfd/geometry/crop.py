"""Square crops around a detection box: lfd augment cuts them for training, the pick policy cuts
them alike at run time (so its regressors see what they were trained on).

Pixels are continuous with the origin at the image's top-left corner.  A window is (x0, y0, side)
in integer image px; crop px = (image px - (x0, y0)) * size / side.  A square keeps the aspect
ratio, so a grasp angle A means the same in the crop as in the image.

    import numpy as np
    from lfd.geometry.crop import CROP_MARGIN, CROP_SIZE, crop_to_image, crop_window, square_crop, to_crop
    rgb = np.zeros((480, 640, 3), np.uint8)
    win = crop_window((600, 10, 660, 70), CROP_MARGIN)       # (591, 1, 78): leaves the image on the right
    crop = square_crop(rgb, win, CROP_SIZE)                  # (128, 128, 3), zero-padded outside the image
    uv = to_crop([[610.0, 20.0]], win, CROP_SIZE)            # (1, 2) crop px
    g = crop_to_image(np.array([64.0, 64.0, 20.0, 0.3]), win, CROP_SIZE)   # (X, Y, M, A) image px
"""

from __future__ import annotations

import math

import numpy as np

CROP_MARGIN = 0.15   # added on each side of the box, a fraction of its long side (AugmentConfig.crop_margin)
CROP_SIZE = 128      # crops are CROP_SIZE x CROP_SIZE px (AugmentConfig.crop_size)


def crop_window(box: tuple[int, int, int, int], margin: float) -> tuple[int, int, int]:
    """x0, y0, side (px) of the square a detector would cut: the box's long side plus `margin` on
    each side, centred on the box.  `box` is x0, y0, x1, y1 in integer px (round a float box first)."""
    x0, y0, x1, y1 = box
    side = int(math.ceil(max(x1 - x0, y1 - y0) * (1 + 2 * margin)))
    return int(math.floor((x0 + x1 - side) / 2 + 0.5)), int(math.floor((y0 + y1 - side) / 2 + 0.5)), side


def square_crop(rgb: np.ndarray, window: tuple[int, int, int], size: int) -> np.ndarray:
    """The window (zero-padded where it leaves the image) resized to size x size.

    cv2.resize maps pixel areas, so crop px = (image px - (x0, y0)) * size / side exactly.
    """
    import cv2

    ox, oy, side = window
    h, w = rgb.shape[:2]
    patch = np.zeros((side, side, 3), np.uint8)
    sx0, sy0, sx1, sy1 = max(ox, 0), max(oy, 0), min(ox + side, w), min(oy + side, h)
    patch[sy0 - oy:sy1 - oy, sx0 - ox:sx1 - ox] = rgb[sy0:sy1, sx0:sx1]
    interp = cv2.INTER_AREA if side > size else cv2.INTER_LINEAR
    return cv2.resize(patch, (size, size), interpolation=interp)


def to_crop(points: np.ndarray, window: tuple[int, int, int], size: int) -> np.ndarray:
    """(N, 2) image px -> crop px."""
    ox, oy, side = window
    return (np.asarray(points, float) - (ox, oy)) * (size / side)


def crop_to_image(grasp: np.ndarray, window: tuple[int, int, int], size: int) -> np.ndarray:
    """A grasp (X, Y, M, A) in crop px -> image px (a square crop keeps A)."""
    ox, oy, side = window
    s = side / size
    return np.array([ox + grasp[0] * s, oy + grasp[1] * s, grasp[2] * s, grasp[3]])


def fit_image(rgb: np.ndarray, size: tuple[int, int] | None) -> np.ndarray:
    """The frame at (width, height) by area averaging (what a camera's binned mode gives); the frame
    itself when `size` is None or already its size.  Rollouts record their camera this way and a
    checkpoint's camera is fitted alike at run time, so a policy sees what it was trained on."""
    if size is None or (rgb.shape[1], rgb.shape[0]) == tuple(size):
        return rgb
    import cv2

    return cv2.resize(rgb, (int(size[0]), int(size[1])), interpolation=cv2.INTER_AREA)
