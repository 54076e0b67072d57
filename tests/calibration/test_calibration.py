"""Calibration as a user does it, checked against the sim's truth (which the procedure never reads)."""

from __future__ import annotations

import numpy as np
import pytest

from lfd.sim.calibration import INTRINSIC_BOARD, calibrate, intrinsic_views
from lfd.sim.scenes.workspace import top_camera


def test_corner_order_follows_the_board_not_the_image():
    """The same board seen turned by 180 degrees yields the corners in the same board order."""
    from lfd.calibration.checkerboard import find_corners

    img = intrinsic_views(top_camera(), n=1, seed=3)[0]
    c = find_corners(img, INTRINSIC_BOARD)
    c_rot = find_corners(np.ascontiguousarray(img[::-1, ::-1]), INTRINSIC_BOARD)
    h, w = img.shape[:2]
    np.testing.assert_allclose(c_rot, np.array([w - 1, h - 1]) - c, atol=0.05)


@pytest.mark.slow
def test_calibration_errors_within_bounds():
    cam = top_camera()
    cal = calibrate(cam, seed=0)
    err = cal.errors(cam)
    assert cal.views[0] >= 10 and cal.views[1] >= 10, cal.views
    assert err["focal_rel_error"] < 0.01, err
    assert err["position_error_m"] < 0.005, err
    assert cal.rms_px < 0.5


def test_the_cached_calibration_is_the_calibration(tmp_path, monkeypatch):
    """calibrate_cached computes once, then reads back the same numbers bit for bit."""
    import numpy as np

    import lfd.sim.calibration as C
    from lfd.sim.camera import CameraConfig

    monkeypatch.setenv("LFD_CACHE_DIR", str(tmp_path))
    cam = CameraConfig(width=320, height=240)
    first = C.calibrate_cached(cam, n_intrinsic=8, n_handeye=12)
    assert len(list((tmp_path / "calibration").glob("*.json"))) == 1
    monkeypatch.setattr(C, "calibrate", lambda *a, **k: (_ for _ in ()).throw(AssertionError("recomputed")))
    again = C.calibrate_cached(cam, n_intrinsic=8, n_handeye=12)
    for a, b in ((first.K, again.K), (first.dist, again.dist), (first.base_from_camera, again.base_from_camera)):
        assert np.array_equal(a, b)
    assert again.views == first.views and again.rms_px == first.rms_px
