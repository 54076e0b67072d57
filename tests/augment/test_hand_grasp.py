"""Grasp from a photo of a hand: the registration takes MediaPipe's thumb tip (4) and index tip (8)
from a real photo (../shared/data/real/hand_photos)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from lfd.errors import LfdUserError
from tests.conftest import real_data


@pytest.fixture(scope="module")
def hand_photo() -> tuple[Path, np.ndarray]:
    """A real photo in which MediaPipe finds a hand, and that hand's 21 keypoints (px)."""
    from lfd.perception import hand_model
    from lfd.perception.hands import detect_image

    try:
        hand_model.resolve_hand_model()
    except LfdUserError as exc:
        pytest.skip(f"hand model not available: {exc}")
    for path in sorted(real_data("hand_photos").glob("call_*.jpg"))[:6]:
        track = detect_image(path)
        if track.present[0, 0]:
            return path, track.keypoints_px[0, 0]
    pytest.skip("no hand found in the first photos")


def _registration(tmp: Path, photo: Path, kp: np.ndarray, hand: str) -> Path:
    """A plain background of the photo's size, and an 'object' (a bar) painted under the grasp centre."""
    h, w = cv2.imread(str(photo)).shape[:2]
    rng = np.random.default_rng(0)
    bg = np.clip(150 + rng.normal(0, 2, (h, w, 3)), 0, 255).astype(np.uint8)
    obj = bg.copy()
    c = 0.5 * (kp[4] + kp[8])
    cv2.rectangle(obj, (int(c[0]) - 40, int(c[1]) - 8), (int(c[0]) + 40, int(c[1]) + 8), (40, 60, 200), -1)
    cv2.imwrite(str(tmp / "bg.png"), bg)
    cv2.imwrite(str(tmp / "obj.png"), obj)
    (tmp / "objects.yaml").write_text(f"background: bg.png\nobjects:\n  - name: bar\n    image: obj.png\n"
                                      f"    hand_photo: {hand}\n")
    return tmp / "objects.yaml"


def test_grasp_comes_from_the_thumb_and_index_tips(tmp_path, hand_photo):
    from lfd.augment.registration import load_registration, prepare_objects

    photo, kp = hand_photo
    obj = prepare_objects(load_registration(_registration(tmp_path, photo, kp, str(photo)))).objects[0]
    assert obj.info["grasp_source"] == "hand_photo" and obj.info["grasp_snapped_px"] == 0
    np.testing.assert_allclose(obj.tips + obj.origin, np.stack([kp[4], kp[8]]), atol=1e-6)


def test_a_photo_without_a_hand_names_the_object(tmp_path, hand_photo):
    from lfd.augment.registration import load_registration, prepare_objects

    photo, kp = hand_photo
    reg = _registration(tmp_path, photo, kp, "bg.png")   # the empty background: no hand in it
    with pytest.raises(LfdUserError, match=r"object 'bar': no hand found in bg.png"):
        prepare_objects(load_registration(reg))
