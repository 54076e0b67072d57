"""Typed configs of `lfd augment`: the subtraction model, the generator and a dataset recipe.

    from lfd.config import load_yaml
    from lfd.augment.config import AugmentConfig
    cfg = load_yaml(AugmentConfig, "configs/augment.yaml")   # unknown keys fail with a suggestion

Pixels are image pixels, angles degrees in configs (radians in labels), intensities 0-255.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lfd.geometry.crop import CROP_MARGIN, CROP_SIZE

IMAGE_FORMATS = ("jpg", "png")


def _range(name: str, lo_hi, lo: float, hi: float) -> None:
    a, b = lo_hi
    if not (lo <= a <= b <= hi):
        raise ValueError(f"{name}={list(lo_hi)}: need {lo} <= min <= max <= {hi}")


@dataclass(frozen=True)
class SubtractConfig:
    """Background subtraction (seed 003 §3.1): SSIM map -> Otsu -> clean-up -> largest component."""
    ssim_sigma: float = 1.5       # Gaussian SSIM window (Wang et al. 2004): the paper's SSIM [33]
    denoise_sigma: float = 1.5    # Gaussian blur of both images first, px (sensor noise); 0 = none
    open_px: int = 1              # opening radius: removes speckle the texture leaves above Otsu
    close_px: int = 2             # closing radius: bridges thin gaps between parts of one object
    min_dissimilarity: float = 0.15   # 1 - SSIM must exceed this somewhere, else "no object found"
    min_area_px: int = 12         # a smaller largest component is noise, not an object
    refine_rim: bool = True       # trim the ~3 sigma rim SSIM's window adds (subtract.refine_rim)
    rim_min_difference: int = 12  # 0-255 levels a rim pixel must differ from the background by

    def __post_init__(self) -> None:
        if not 0.3 <= self.ssim_sigma <= 5.0:
            raise ValueError(f"ssim_sigma={self.ssim_sigma}: use 0.3..5 px (1.5 is the SSIM paper's)")
        if self.open_px < 0 or self.close_px < 0:
            raise ValueError(f"open_px={self.open_px}, close_px={self.close_px}: radii must be >= 0")
        if not 0.0 < self.min_dissimilarity < 1.0:
            raise ValueError(f"min_dissimilarity={self.min_dissimilarity}: must be in (0, 1)")
        if self.min_area_px < 1:
            raise ValueError(f"min_area_px={self.min_area_px}: must be >= 1")


@dataclass(frozen=True)
class AugmentConfig:
    """Generator: what each synthetic image draws (seed 003 §3.1; jitter as seed 002 §5.1)."""
    n_train: int = 30000
    n_test: int = 3000
    objects_per_image: tuple[int, int] = (1, 5)      # each registered object at most once per image
    rotation_deg: tuple[float, float] = (-180.0, 180.0)
    scale: tuple[float, float] = (0.8, 1.0)          # "reduced scaling": never enlarged
    flip_h: float = 0.5                              # probability of a horizontal (left-right) flip
    flip_v: float = 0.5                              # probability of a vertical (top-bottom) flip
    brightness: tuple[float, float] = (-30.0, 30.0)  # added to every 0-255 value of the image
    contrast: tuple[float, float] = (0.8, 1.2)       # gain about mid-grey (128)
    placement_tries: int = 50                        # random positions tried per object before skipping it
    image_format: str = "jpg"
    jpeg_quality: int = 95
    png_compression: int = 1                         # 0-9; low is fast (the speed target is 100 images/s)
    crop_size: int = CROP_SIZE                       # crops are crop_size x crop_size
    crop_margin: float = CROP_MARGIN                 # added on each side, as a fraction of the box's long side
    subtract: SubtractConfig = field(default_factory=SubtractConfig)

    def __post_init__(self) -> None:
        if self.n_train < 0 or self.n_test < 0 or self.n_train + self.n_test == 0:
            raise ValueError(f"n_train={self.n_train}, n_test={self.n_test}: need >= 0 each and > 0 in all")
        _range("objects_per_image", self.objects_per_image, 0, 1000)
        _range("rotation_deg", self.rotation_deg, -360.0, 360.0)
        _range("scale", self.scale, 0.05, 1.0)
        _range("brightness", self.brightness, -255.0, 255.0)
        _range("contrast", self.contrast, 0.0, 10.0)
        for name in ("flip_h", "flip_v"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name}={getattr(self, name)}: a probability in [0, 1]")
        if self.placement_tries < 1:
            raise ValueError(f"placement_tries={self.placement_tries}: must be >= 1")
        if self.image_format not in IMAGE_FORMATS:
            raise ValueError(f"image_format={self.image_format!r}: choose one of {IMAGE_FORMATS}")
        if not 1 <= self.jpeg_quality <= 100 or not 0 <= self.png_compression <= 9:
            raise ValueError(f"jpeg_quality={self.jpeg_quality} (1-100), png_compression={self.png_compression} (0-9)")
        if not 16 <= self.crop_size <= 1024 or not 0.0 <= self.crop_margin <= 1.0:
            raise ValueError(f"crop_size={self.crop_size} (16-1024 px), crop_margin={self.crop_margin} (0-1)")

    @property
    def splits(self) -> dict[str, int]:
        return {"train": self.n_train, "test": self.n_test}


@dataclass(frozen=True)
class Recipe:
    """How to regenerate a dataset: the sim's default objects of `group`, a generator config, a seed.

    `config` is a path relative to the recipe file (an AugmentConfig YAML); n_train / n_test, when
    set, override it.
    """
    description: str = ""
    group: str = "oneshot9"
    config: str = "../configs/augment.yaml"
    seed: int = 0
    n_train: int | None = None
    n_test: int | None = None
