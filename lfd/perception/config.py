"""Typed configuration of container perception; `configs/perception.yaml` is an instance.

    from lfd.perception.config import load_perception_config
    cfg = load_perception_config("configs/perception.yaml")
    cfg.segmenter.backend, cfg.components.min_area_px, cfg.smoothing.window
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from lfd.config.base import from_dict, load_yaml


def _positive(name: str, value: float) -> None:
    if not value > 0:
        raise ValueError(f"{name}={value!r} must be > 0")


@dataclass
class DepthSegmentation:
    """Table plane by RANSAC, then keep what stands on it (heights in metres above the plane)."""
    min_height: float = 0.008        # below: table, or its depth noise
    max_height: float = 0.6          # above: not on the table (a person, a shelf)
    ransac_threshold: float = 0.006  # inlier band, metres: > depth noise at the table's range
    ransac_iterations: int = 300
    ransac_points: int = 4000        # random valid pixels that RANSAC sees
    max_plane_tilt_deg: float = 35.0  # from world up (or camera -y when extrinsics are unknown)
    refit_every: int = 0             # frames between plane refits; 0 = fit once (static camera)
    seed: int = 0
    table_z: float | None = None     # metres: the table top's height in the calibrated world frame (a
    #   robot's own table: its base's mount); set, it is the plane, no RANSAC (a glossy or dark top
    #   that returns no depth); needs the camera's extrinsics

    def __post_init__(self) -> None:
        if self.table_z is not None and not math.isfinite(self.table_z):
            raise ValueError(f"depth.table_z={self.table_z!r} must be a finite height in metres")
        if not 0 <= self.min_height < self.max_height:
            raise ValueError(f"depth: need 0 <= min_height < max_height, got {self.min_height}, {self.max_height}")
        _positive("depth.ransac_threshold", self.ransac_threshold)
        if self.ransac_iterations < 1 or self.ransac_points < 3:
            raise ValueError("depth: ransac_iterations >= 1 and ransac_points >= 3 are needed")


@dataclass
class ColorSegmentation:
    """HSV boxes per prompt (OpenCV ranges: H 0-179, S 0-255, V 0-255); a pixel in any box is kept."""
    ranges: dict = field(default_factory=lambda: {
        "cup": [[[0, 120, 60], [6, 255, 255]], [[170, 120, 60], [179, 255, 255]],   # red
                [[100, 120, 60], [130, 255, 255]]],                                # blue
        "bottle": [[[40, 100, 50], [85, 255, 255]]],                                # green
        "bowl": [[[22, 120, 80], [34, 255, 255]]],                                  # yellow
    })
    aliases: dict = field(default_factory=lambda: {"container": ["cup", "bottle", "bowl"]})

    def __post_init__(self) -> None:
        for prompt, boxes in self.ranges.items():
            for box in boxes:
                if len(box) != 2 or any(len(b) != 3 for b in box):
                    raise ValueError(f"color.ranges.{prompt}: each box is [[h, s, v], [h, s, v]], got {box}")
        for alias, names in self.aliases.items():
            missing = [n for n in names if n not in self.ranges]
            if missing:
                raise ValueError(f"color.aliases.{alias}: {missing} have no color.ranges entry")


@dataclass
class MaskSegmentation:
    """Masks from files, one PNG per frame: `<demo>/<dir>/<prompt>/<frame:06d>.png`.

    uint8 masks: foreground = value >= threshold (soft masks are thresholded, seed §4.1);
    uint16 masks: instance ids, 0 = background.  A missing file means an empty mask."""
    dir: str = "masks"
    pattern: str = "{prompt}/{frame:06d}.png"
    threshold: int = 127
    invert: bool = False             # the seed's cv2.threshold keeps I < 127 (dark foreground)


@dataclass
class SegmenterConfig:
    backend: str = "depth"           # a name in lfd.perception.segmentation.SEGMENTERS
    depth: DepthSegmentation = field(default_factory=DepthSegmentation)
    color: ColorSegmentation = field(default_factory=ColorSegmentation)
    mask: MaskSegmentation = field(default_factory=MaskSegmentation)


@dataclass
class ComponentsConfig:
    min_area_px: int = 300           # connected components smaller than this are dropped
    min_area_m2: float = 0.0025      # ... and those covering less than this metric area (25 cm^2):
    #                                  a 40 mm ping-pong ball is 12.6 cm^2, a cup's side >= 60 cm^2
    depth_edge: float = 0.03         # metres: a depth jump this large separates components
    max_color_distance: float = 30.0  # Lab (a, b) distance from the component's median colour;
    #                                  material of another colour is dropped (orange on red: 39).
    #                                  0 = off
    morph_open_px: int = 3           # opening kernel: cuts 1-2 px bridges to balls, specks
    merge_color_distance: float = 30.0  # Lab (a, b): touching pieces this alike are one object
    #                                  (a bowl lit inside vs shaded outside differ by ~22)

    def __post_init__(self) -> None:
        if self.min_area_px < 1:
            raise ValueError(f"components.min_area_px={self.min_area_px} must be >= 1")


@dataclass
class FitConfig:
    depth_min: float = 0.1           # metres: valid depth range for back-projection
    depth_max: float = 5.0
    max_points: int = 1500           # points per surface fit (evenly subsampled): noise averages as 1/sqrt(N)
    max_points_enclosing: int = 6000  # the enclosing fit covers these (a container is ~2-8k pixels)
    max_enclosing_tilt_deg: float = 0.0  # enclosing axis within this of the surface axis; 0 =
    #                                  coaxial: a one-sided view lets a free axis lean towards the
    #                                  camera (5 deg and more in the sim), so it is held fixed
    normal_step: int = 2             # pixels: stencil of depth normals
    min_scale: float = 5e-4          # metres: floor of the robust scale (depth quantisation)
    max_normal_angle_deg: float = 60.0
    taper: bool = True               # surface fit: radius may vary linearly along the axis (bowls)
    snap_margin: float = 0.003       # metres: a base within depth.min_height + this of the table
    #                                  was cut by the segmenter, and is extended down to the table
    max_occluded_boundary: float = 0.12  # share of the outline behind nearer surfaces -> invalid
    min_points: int = 10

    def __post_init__(self) -> None:
        if not 0 < self.depth_min < self.depth_max:
            raise ValueError(f"fit: need 0 < depth_min < depth_max, got {self.depth_min}, {self.depth_max}")
        if self.min_points < 10:
            raise ValueError(f"fit.min_points={self.min_points}: a cylinder fit needs at least 10")


@dataclass
class TrackingConfig:
    max_jump: float = 0.15           # metres a centre may move between frames and keep its identity
    max_missing: int = 30            # frames a track survives unmatched
    min_track_share: float = 0.2     # tracks seen in fewer frames than this share are dropped
    tilt_weight: float = 0.1         # metres per radian when ranking motion to find the source


@dataclass
class SmoothingConfig:
    """Centred Savitzky-Golay on each valid run: zero phase (no time shift), keeps polynomial
    trends up to `polyorder` exactly."""
    window: int = 9                  # frames, odd; 9 at 30 fps = 0.3 s
    polyorder: int = 2

    def __post_init__(self) -> None:
        if self.window < 1 or self.window % 2 == 0:
            raise ValueError(f"smoothing.window={self.window} must be a positive odd number of frames")
        if self.window > 1 and not 0 <= self.polyorder < self.window:
            raise ValueError(f"smoothing.polyorder={self.polyorder} must be < window={self.window}")


@dataclass
class PerceptionConfig:
    prompt: str = "container"
    segmenter: SegmenterConfig = field(default_factory=SegmenterConfig)
    components: ComponentsConfig = field(default_factory=ComponentsConfig)
    fit: FitConfig = field(default_factory=FitConfig)
    tracking: TrackingConfig = field(default_factory=TrackingConfig)
    smoothing: SmoothingConfig = field(default_factory=SmoothingConfig)


def load_perception_config(path: str | Path | None = None, **overrides) -> PerceptionConfig:
    """The config from YAML (or the defaults), with top-level `overrides` applied."""
    cfg = load_yaml(PerceptionConfig, path) if path is not None else PerceptionConfig()
    if overrides:
        from dataclasses import asdict

        cfg = from_dict(PerceptionConfig, {**asdict(cfg), **overrides}, where="overrides")
    return cfg
