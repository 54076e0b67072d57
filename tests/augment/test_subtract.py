"""The subtraction model on rendered objects: IoU with the renderer's segmentation, per object."""

from __future__ import annotations

import numpy as np
import pytest

from lfd.augment.config import SubtractConfig
from lfd.augment.subtract import EmptyMask, cut_out, iou, mask_box, object_mask
from lfd.sim.objects import BLOCKS5, ONESHOT9

WIDE_PX = 30   # the line: objects whose smaller side spans this many px must reach IoU 0.9


def _required(truth: np.ndarray) -> float:
    x0, y0, x1, y1 = mask_box(truth)
    return 0.9 if min(x1 - x0, y1 - y0) >= WIDE_PX else 0.7


def _ious(shots, noise_sd: float) -> dict[str, float]:
    rng = np.random.default_rng(0)

    def noisy(im):  # independent sensor noise in the two photos, as a real camera gives
        return np.clip(im + rng.normal(0, noise_sd, im.shape), 0, 255).astype(np.uint8) if noise_sd else im

    bg = shots.background
    return {n: iou(object_mask(noisy(bg), noisy(shots.objects[n].rgb))[0], shots.objects[n].mask)
            for n in ONESHOT9 + BLOCKS5}


@pytest.mark.parametrize("noise_sd", [0.0, 4.0])
def test_iou_with_the_sim_segmentation_per_object(shots, noise_sd, capsys):
    ious = _ious(shots, noise_sd)
    with capsys.disabled():
        print(f"\nsubtraction IoU (sensor noise sd {noise_sd}):",
              " ".join(f"{n}={v:.3f}" for n, v in ious.items()))
    low = {n: round(v, 3) for n, v in ious.items() if v < _required(shots.objects[n].mask)}
    assert not low, f"IoU below the bar (0.9 if the smaller side >= {WIDE_PX} px, else 0.7): {low}"


def test_ssim_alone_overshoots_and_the_rim_refinement_is_what_fixes_it(shots):
    """Without the rim step the mask covers the SSIM window's blur: larger than the truth."""
    o = shots.objects["red_cube"]
    raw, _ = object_mask(shots.background, o.rgb, SubtractConfig(refine_rim=False))
    assert raw.sum() > 1.15 * o.mask.sum() and iou(raw, o.mask) < 0.9
    assert raw[o.mask].all(), "the raw SSIM mask must still contain the whole object"


def test_identical_images_give_an_empty_mask(shots):
    with pytest.raises(EmptyMask, match="differs from the background by at most"):
        object_mask(shots.background, shots.background.copy())


def test_cut_out_keeps_the_object_pixels_and_alpha(shots):
    o = shots.objects["spoon"]
    mask, _ = object_mask(shots.background, o.rgb)
    cut = cut_out(o.rgb, mask)
    x0, y0 = cut.origin
    h, w = cut.rgba.shape[:2]
    np.testing.assert_array_equal(cut.rgba[..., :3][cut.mask], o.rgb[y0:y0 + h, x0:x0 + w][mask[y0:y0 + h, x0:x0 + w]])
    assert cut.mask.sum() == mask.sum()
