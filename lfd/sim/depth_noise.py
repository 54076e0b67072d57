"""A depth-sensor noise model for the simulator's perfect depth (stereo / structured-light RGB-D:
RealSense D4xx, Kinect v1 style), applied to recorded demos and to the envs' live frames.

    noise = load_depth_noise("configs/depth_noise.yaml")     # or "default"; None: perfect depth
    noisy = noise.apply(depth_m, rgb, fx=K[0, 0], rng=np.random.default_rng([seed, frame]))

What it does to a depth map (metres, 0 = no depth), in this order:
- axial noise of a triangulating sensor: disparity d = fx * baseline / z has Gaussian noise of
  `disparity_sigma_px` and is quantized to `disparity_step_px` (sub-pixel matching), so the error
  grows with z^2 (at fx 525 px, 5 cm baseline, 0.08 px: 1.7 mm at 0.75 m, 6 mm at 1.5 m);
- missing depth at discontinuities: pixels within `edge_px` of a jump of more than `edge_jump_m`
  are lost with probability `edge_drop` (occlusion shadows, mixed pixels);
- missing depth on dark surfaces (luminance below `dark_luma`, 0-1: too little projected-pattern
  return) and on specular highlights (luminance above `bright_luma`), each with its probability;
- random speckle holes (`speckle_drop`) and the sensor's range (`min_range_m`, `max_range_m`).
The parameters are a config (configs/depth_noise.yaml), so a user can match their own sensor.

Opt-in (`lfd sim record-demo --depth-noise default`, the pour env's `depth_noise=`, `lfd eval pour
--suite own --depth-noise default`); the committed results without it were measured on perfect depth.
With it, a source held and tilted in the five sim test demos is seen within 1 cm and 5 deg in 147
of 163 frames (perfect depth: 156).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

P = {"range": (0.0, 1.0)}       # a probability
POS = {"range": (0.0, None)}


@dataclass(frozen=True)
class DepthNoise:
    enabled: bool = True
    baseline_m: float = field(default=0.05, metadata={"range": (1e-3, 1.0)})
    disparity_sigma_px: float = field(default=0.08, metadata=POS)
    disparity_step_px: float = field(default=0.125, metadata=POS)      # 0: no quantization
    edge_jump_m: float = field(default=0.03, metadata={"range": (1e-3, None)})
    edge_px: int = field(default=1, metadata={"range": (0, 20)})
    edge_drop: float = field(default=0.6, metadata=P)
    dark_luma: float = field(default=0.06, metadata=P)
    dark_drop: float = field(default=0.7, metadata=P)
    bright_luma: float = field(default=0.98, metadata=P)
    bright_drop: float = field(default=0.5, metadata=P)
    speckle_drop: float = field(default=0.005, metadata=P)
    min_range_m: float = field(default=0.2, metadata=POS)
    max_range_m: float = field(default=3.0, metadata=POS)

    def apply(self, depth: np.ndarray, rgb: np.ndarray | None, fx: float, rng: np.random.Generator) -> np.ndarray:
        """depth (H, W) metres, 0 invalid; rgb (H, W, 3) uint8 or None; fx of this resolution."""
        z = np.asarray(depth, np.float64)
        if not self.enabled:
            return z.astype(np.float32)
        valid = np.isfinite(z) & (z >= self.min_range_m) & (z <= self.max_range_m)
        fb = fx * self.baseline_m
        d = np.where(valid, fb / np.where(valid, z, 1.0), 0.0) + rng.normal(0.0, self.disparity_sigma_px, z.shape)
        if self.disparity_step_px > 0:
            d = np.round(d / self.disparity_step_px) * self.disparity_step_px
        valid &= d > 0
        out = np.where(valid, fb / np.where(valid, d, 1.0), 0.0)
        lost = self._edges(z, valid) & (rng.random(z.shape) < self.edge_drop)
        if rgb is not None:
            luma = (np.asarray(rgb, np.float64) @ [0.299, 0.587, 0.114]) / 255.0
            lost |= (luma < self.dark_luma) & (rng.random(z.shape) < self.dark_drop)
            lost |= (luma > self.bright_luma) & (rng.random(z.shape) < self.bright_drop)
        lost |= rng.random(z.shape) < self.speckle_drop
        out[lost | ~valid | (out > self.max_range_m)] = 0.0
        return out.astype(np.float32)

    def _edges(self, z: np.ndarray, valid: np.ndarray) -> np.ndarray:
        """Pixels within edge_px of a jump between valid depths (missing depth makes no jump)."""
        import cv2

        if self.edge_px == 0:
            return np.zeros(z.shape, bool)
        zf = np.where(valid, z, 0.0).astype(np.float32)
        k = np.ones((3, 3), np.uint8)
        jump = (cv2.dilate(zf, k) - cv2.erode(np.where(valid, zf, np.float32(1e3)), k)) > self.edge_jump_m
        size = 2 * self.edge_px + 1
        return cv2.dilate(jump.astype(np.uint8), np.ones((size, size), np.uint8)).astype(bool)


def load_depth_noise(path: str | Path | None) -> DepthNoise:
    """The config at `path` (YAML), the model's defaults for "default", no noise for None or "none"."""
    from lfd.config.base import load_yaml

    if path is None or str(path) == "none":
        return DepthNoise(enabled=False)
    if str(path) == "default":
        return DepthNoise()
    return load_yaml(DepthNoise, path)
