"""The detector backends, all registered: switch libraries without touching callers.

    >>> from lfd.models.detector.backends import BACKENDS
    >>> BACKENDS.names()
    ['libreyolo', 'tiny']

The interface (`Detector`, `Backend`) and the registry live in base.py; importing this module
imports every backend, so `BACKENDS` is complete here.  Backends import their training library
inside their methods (tiny.py needs torch for its network classes).
"""

from __future__ import annotations

import json
from pathlib import Path

from lfd.errors import LfdUserError

from . import libre, tiny  # noqa: F401  each registers its backend in BACKENDS
from .base import BACKENDS, META_FILE, WEIGHTS_FILE, Backend, Detector, write_meta
from .config import DetectorConfig

__all__ = ["BACKENDS", "META_FILE", "WEIGHTS_FILE", "Backend", "Detector", "load_detector", "train_detector",
           "write_meta"]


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

