"""The detector backend interface and its registry, `BACKENDS`, which the backends (libre.py,
tiny.py) fill when they are imported; lfd.models.detector.backends imports them all.

A backend is a class with two class methods:
- `train(cfg, card, out_dir, progress) -> Detector`: train from scratch on a parsed data.yaml, write
  the model folder `out_dir` (weights.safetensors + config.json) and return the loaded detector;
- `load(model_dir, meta) -> Detector`: rebuild it from such a folder (`meta` = config.json).
A `Detector` maps BGR uint8 images to per-image (boxes xyxy px (N, 4), conf (N,), class (N,)).

    from lfd.models.detector.base import BACKENDS, WEIGHTS_FILE, write_meta   # in a backend module
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import Protocol

import numpy as np

from lfd.registry import Registry

from .config import DetectorConfig
from .data import DataCard

META_FILE = "config.json"
WEIGHTS_FILE = "weights.safetensors"


class Detector(Protocol):
    names: list[str]

    def predict(self, images: list[np.ndarray], conf: float = 0.001,
                iou: float = 0.5) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]: ...


class Backend(Protocol):
    @classmethod
    def train(cls, cfg: DetectorConfig, card: DataCard, out_dir: Path, progress: bool = True) -> Detector: ...

    @classmethod
    def load(cls, model_dir: Path, meta: dict) -> Detector: ...


BACKENDS: Registry[type] = Registry("detector backend")


def write_meta(out_dir: Path, cfg: DetectorConfig, names: list[str], **extra) -> dict:
    """config.json: the backend, the class names and the config that made the weights."""
    meta = {"format": "lfd-detector/1", "backend": cfg.backend, "model": cfg.model, "names": names,
            "imgsz": cfg.imgsz, "config": asdict(cfg), **extra}
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / META_FILE).write_text(json.dumps(meta, indent=2))
    return meta
