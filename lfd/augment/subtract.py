"""The subtraction model (seed 003 §3.1): object mask and RGBA cut-out from an object image and
the empty-workspace image of the same camera.

    from lfd.augment.subtract import object_mask, cut_out
    mask, info = object_mask(background_rgb, object_rgb)    # (H, W) bool
    cut = cut_out(object_rgb, mask)                         # RGBA patch of the mask's box

Steps: the structural similarity (SSIM, Gaussian window) of every colour channel; the
dissimilarity 1 - min over channels (a red object on a grey mat may match in one channel, not in
all); Otsu's threshold on it; an opening (speckle) and a closing (gaps); the largest connected
component; holes filled (SSIM barely sees the flat inside of an object whose colour is near the
mat's, but it sees its edges, and the edge ring encloses it).  SSIM is local, so that mask
reaches about 3 sigma past the true edge; `refine_rim` trims that rim by colour difference.
Thin objects (a few pixels wide) still lose more of their IoU to the edge than large ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd.augment.config import SubtractConfig


class EmptyMask(ValueError):
    """The images do not differ enough for any object to be found."""


def dissimilarity(background: np.ndarray, image: np.ndarray, sigma: float = 1.5) -> np.ndarray:
    """(H, W) float32 in [0, 2]: 1 - the smallest per-channel SSIM, for two (H, W, 3) uint8 images."""
    from skimage.metrics import structural_similarity

    _, s = structural_similarity(background, image, channel_axis=2, data_range=255, full=True,
                                 gaussian_weights=True, sigma=sigma, use_sample_covariance=False)
    return (1.0 - s.min(axis=2)).astype(np.float32)   # (H, W)


def _disc(r: int) -> np.ndarray:
    import cv2

    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))


def _largest_component(mask: np.ndarray) -> np.ndarray:
    import cv2

    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    if n <= 1:
        return np.zeros_like(mask, bool)
    return labels == 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))


def _fill_holes(mask: np.ndarray) -> np.ndarray:
    import cv2

    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    out = np.zeros(mask.shape, np.uint8)
    cv2.drawContours(out, contours, -1, 1, thickness=cv2.FILLED)
    return out.astype(bool)


def object_mask(background: np.ndarray, image: np.ndarray, cfg: SubtractConfig = SubtractConfig()
                ) -> tuple[np.ndarray, dict]:
    """(H, W) bool mask of the one object that `image` adds to `background`, and the threshold used.

    Raises EmptyMask when the images hardly differ or nothing survives the clean-up.
    """
    import cv2
    from skimage.filters import threshold_otsu

    if cfg.denoise_sigma > 0:  # sensor noise in flat areas decorrelates SSIM's structure term
        blur = lambda im: cv2.GaussianBlur(im, (0, 0), cfg.denoise_sigma)  # noqa: E731
        d = dissimilarity(blur(background), blur(image), cfg.ssim_sigma)
    else:
        d = dissimilarity(background, image, cfg.ssim_sigma)
    peak = float(d.max())
    if peak < cfg.min_dissimilarity:
        raise EmptyMask(f"the image differs from the background by at most {peak:.3f} (1 - SSIM), "
                        f"below {cfg.min_dissimilarity}")
    t = float(threshold_otsu(d))
    m = (d > t).astype(np.uint8)
    if cfg.open_px:
        m = cv2.morphologyEx(m, cv2.MORPH_OPEN, _disc(cfg.open_px))
    if cfg.close_px:
        m = cv2.morphologyEx(m, cv2.MORPH_CLOSE, _disc(cfg.close_px))
    mask = _fill_holes(_largest_component(m))
    if cfg.refine_rim and mask.any():
        mask = _fill_holes(_largest_component(refine_rim(background, image, mask, cfg)))
    if mask.sum() < cfg.min_area_px:
        raise EmptyMask(f"the largest changed region has {int(mask.sum())} px, fewer than {cfg.min_area_px}")
    return mask, {"otsu": t, "peak": peak}


def colour_difference(background: np.ndarray, image: np.ndarray) -> np.ndarray:
    """(H, W) uint8: the largest per-channel absolute difference."""
    import cv2

    return cv2.absdiff(background, image).max(axis=2)


def refine_rim(background: np.ndarray, image: np.ndarray, mask: np.ndarray, cfg: SubtractConfig) -> np.ndarray:
    """Trim the rim that SSIM's window adds around the object.

    The Gaussian window spreads dissimilarity about 3 sigma past the true edge, so the Otsu mask is
    that much too large (IoU 0.8 for a 60 px cube at sigma 1.5).  Inside a rim of that width a
    pixel stays only if its colour differs from the background more than 99.5 % of the pixels far
    from the object do (the image's own noise floor), and by at least `rim_min_difference` levels.
    The core, farther inside, is kept as SSIM found it (flat object parts of near-background colour).
    """
    import cv2

    r = max(1, int(np.ceil(3 * cfg.ssim_sigma)))
    m8 = mask.astype(np.uint8)
    core = cv2.erode(m8, _disc(r)).astype(bool)
    far = ~cv2.dilate(m8, _disc(2 * r)).astype(bool)
    diff = colour_difference(background, image)
    floor = float(np.percentile(diff[far], 99.5)) if far.any() else 0.0
    keep = diff > max(floor, cfg.rim_min_difference)
    return core | (mask & keep)


@dataclass
class CutOut:
    """An object's RGBA patch over its mask's bounding box (alpha 0 or 255) and where it came from."""
    rgba: np.ndarray                    # (h, w, 4) uint8
    origin: tuple[int, int]             # x0, y0 of the patch in the source image, px

    @property
    def mask(self) -> np.ndarray:
        return self.rgba[..., 3] > 0

    def to_patch(self, points: np.ndarray) -> np.ndarray:
        """Source-image points (N, 2) -> patch coordinates (continuous px, corner origin)."""
        return np.asarray(points, float) - np.asarray(self.origin, float)


def mask_box(mask: np.ndarray) -> tuple[int, int, int, int]:
    """x0, y0, x1, y1 (exclusive) of the True pixels."""
    ys, xs = np.nonzero(mask)
    return int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1


def cut_out(image: np.ndarray, mask: np.ndarray) -> CutOut:
    x0, y0, x1, y1 = mask_box(mask)
    rgba = np.dstack([image[y0:y1, x0:x1], (mask[y0:y1, x0:x1] * 255).astype(np.uint8)])
    return CutOut(np.ascontiguousarray(rgba), (x0, y0))


def iou(a: np.ndarray, b: np.ndarray) -> float:
    union = np.logical_or(a, b).sum()
    return float(np.logical_and(a, b).sum() / union) if union else 1.0
