"""The detector backend interface and its registry: switch libraries without touching callers.

    >>> from lfd.models.detector.backends import BACKENDS
    >>> BACKENDS.names()
    ['libreyolo', 'tiny']

A backend is a class with two class methods:
- `train(cfg, card, out_dir, progress) -> Detector`: train from scratch on a parsed data.yaml, write
  the model folder `out_dir` (weights.safetensors + config.json) and return the loaded detector;
- `load(model_dir, meta) -> Detector`: rebuild it from such a folder (`meta` = config.json).
A `Detector` maps BGR uint8 images to per-image (boxes xyxy px (N, 4), conf (N,), class (N,)).
Backends import their library inside these methods, so listing them costs nothing.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import Protocol

import numpy as np

from lfd.errors import LfdUserError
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


def load_detector(model_dir: str | Path) -> Detector:
    """Open a model folder written by `lfd train detector`."""
    model_dir = Path(model_dir)
    meta_path = model_dir / META_FILE
    if not meta_path.is_file() or not (model_dir / WEIGHTS_FILE).is_file():
        raise LfdUserError(f"{model_dir}: not a detector folder (needs {META_FILE} and {WEIGHTS_FILE}); "
                           "train one with `lfd train detector --data DATA --out DIR`")
    meta = json.loads(meta_path.read_text())
    return BACKENDS.get(meta["backend"]).load(model_dir, meta)


def train_detector(cfg: DetectorConfig, out_dir: str | Path, progress: bool = True) -> Detector:
    """Parse `cfg.data`, check every training label, then train with `cfg.backend`."""
    from .data import check_split, load_data_yaml

    backend = BACKENDS.get(cfg.backend)
    card = load_data_yaml(cfg.data)
    check_split(card, "train")
    if any(k in card.splits for k in ("val", "test")):
        check_split(card, "val")
    return backend.train(cfg, card, Path(out_dir), progress)


# Importing the implementations registers them (each registers itself with the decorator).
from . import libre, tiny  # noqa: E402,F401
