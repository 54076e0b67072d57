"""Square crops around a box (lfd augment's training crops, the pick policy's run-time crops)."""

import math

import numpy as np

from lfd.geometry.crop import CROP_MARGIN, CROP_SIZE, crop_to_image, crop_window, square_crop, to_crop


def test_window_is_the_long_side_plus_margins_centred_on_the_box():
    box = (600, 10, 660, 50)
    x0, y0, side = crop_window(box, CROP_MARGIN)
    assert side == math.ceil(60 * (1 + 2 * CROP_MARGIN))
    assert abs(x0 + side / 2 - 630) <= 0.5 and abs(y0 + side / 2 - 30) <= 0.5   # integer px: within half a px


def test_crop_is_zero_padded_where_the_window_leaves_the_image():
    rgb = np.random.default_rng(1).integers(1, 255, (480, 640, 3), dtype=np.uint8)
    ox, oy, side = win = crop_window((600, 10, 660, 70), CROP_MARGIN)
    crop = square_crop(rgb, win, side)                    # size == side: no resampling
    inside = 640 - ox
    np.testing.assert_array_equal(crop[:, :inside], rgb[oy:oy + side, ox:])
    assert not crop[:, inside:].any()
    assert square_crop(rgb, win, CROP_SIZE).shape == (CROP_SIZE, CROP_SIZE, 3)


def test_crop_px_map_back_to_the_image():
    win = crop_window((600, 10, 660, 70), CROP_MARGIN)
    pts = np.array([[610.0, 20.0], [640.0, 65.0]])
    c = to_crop(pts, win, CROP_SIZE)
    g_crop = np.array([*(c.mean(0)), np.linalg.norm(c[1] - c[0]), math.atan2(*(c[1] - c[0])[::-1])])
    g_img = crop_to_image(g_crop, win, CROP_SIZE)
    half = 0.5 * g_img[2] * np.array([math.cos(g_img[3]), math.sin(g_img[3])])
    np.testing.assert_allclose([g_img[:2] - half, g_img[:2] + half], pts, atol=1e-9)   # exact up to float rounding
