"""`libreyolo`: the MIT-licensed LibreYOLO families (YOLOX, YOLOv9, PicoDet, RTMDet), trained from scratch.

    lfd train detector --data data.yaml --backend libreyolo --model yolox-n --epochs 100 --device cuda

Offline by construction: the model is built with `_from_scratch` (no pretrained download), and the
library reads a data.yaml that lfd writes itself (absolute image lists, no `download:` key), so its
dataset auto-download never has anything to fetch.  The weights are saved as safetensors beside
lfd's config.json and reloaded into a scratch-built architecture.  On a 2-core CPU these networks
train at 1-2 s per 416 px image: use a GPU (`--device cuda`) or the `tiny` backend.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np

from lfd.errors import LfdUserError

from .base import BACKENDS, WEIGHTS_FILE, write_meta
from .config import DetectorConfig
from .data import DataCard

# lfd name -> (libreyolo module, class, size letter)
MODELS = {
    "yolox-n": ("libreyolo.models.yolox.model", "LibreYOLOX", "n"),
    "yolox-t": ("libreyolo.models.yolox.model", "LibreYOLOX", "t"),
    "yolox-s": ("libreyolo.models.yolox.model", "LibreYOLOX", "s"),
    "yolo9-t": ("libreyolo.models.yolo9.model", "LibreYOLO9", "t"),
    "yolo9-s": ("libreyolo.models.yolo9.model", "LibreYOLO9", "s"),
    "picodet-s": ("libreyolo.models.picodet.model", "LibrePICODET", "s"),
    "rtmdet-t": ("libreyolo.models.rtmdet.model", "LibreRTMDet", "t"),
}
DEFAULT_MODEL = "yolox-n"


def _model_class(name: str):
    import importlib

    if name not in MODELS:
        raise LfdUserError(f"model '{name}' is not a libreyolo model here; choose one of: {', '.join(MODELS)}")
    module, cls, size = MODELS[name]
    try:
        return getattr(importlib.import_module(module), cls), size
    except ImportError as exc:
        raise LfdUserError(f"the libreyolo backend needs `pip install libreyolo==1.6.0` ({exc})") from None


def write_library_yaml(card: DataCard, out_dir: Path) -> Path:
    """A data.yaml with absolute image lists only: nothing the library could try to download."""
    import yaml

    out_dir.mkdir(parents=True, exist_ok=True)
    entries = {}
    for split in ("train", "val"):
        lst = out_dir / f"{split}.txt"
        lst.write_text("\n".join(str(p.resolve()) for p in card.split(split).images) + "\n")
        entries[split] = str(lst)
    path = out_dir / "libreyolo_data.yaml"
    path.write_text(yaml.safe_dump({"path": str(out_dir), **entries, "nc": card.nc,
                                    "names": dict(enumerate(card.names))}, sort_keys=False))
    return path


class LibreDetector:
    def __init__(self, model, names: list[str], imgsz: int) -> None:
        self.model, self.names, self.imgsz = model, names, imgsz

    def predict(self, images: list[np.ndarray], conf: float = 0.001, iou: float = 0.5):
        out = []
        for im in images:
            with contextlib.redirect_stdout(io.StringIO()):
                r = self.model(im, conf=conf, iou=iou, imgsz=self.imgsz)
            r = r[0] if isinstance(r, list) else r
            b = r.boxes
            out.append((np.asarray(b.xyxy, np.float64).reshape(-1, 4),
                        np.asarray(b.conf, np.float64).reshape(-1), np.asarray(b.cls).astype(np.int64).reshape(-1)))
        return out


@BACKENDS.register("libreyolo")
class LibreBackend:
    """LibreYOLO (MIT), pinned in pyproject.toml."""

    models = tuple(MODELS)

    @classmethod
    def train(cls, cfg: DetectorConfig, card: DataCard, out_dir: Path, progress: bool = True) -> LibreDetector:
        from safetensors.torch import save_file

        name = cfg.model or DEFAULT_MODEL
        model_cls, size = _model_class(name)
        model = model_cls._from_scratch(size=size, nb_classes=card.nc, device=cfg.device, seed=cfg.seed)
        data_yaml = write_library_yaml(card, out_dir / "libreyolo")
        result = model.train(data=str(data_yaml), epochs=cfg.epochs, batch=cfg.batch, imgsz=cfg.imgsz,
                             lr0=cfg.lr, device=cfg.device, workers=0, seed=cfg.seed,
                             project=str(out_dir / "libreyolo"), name="run", exist_ok=True)
        state = {k: v.detach().cpu().contiguous() for k, v in model.model.state_dict().items()}
        save_file(state, str(out_dir / WEIGHTS_FILE))
        write_meta(out_dir, cfg, card.names, model_name=name,
                   train={k: result.get(k) for k in ("final_loss", "best_mAP50", "best_epoch")})
        return LibreDetector(model, card.names, cfg.imgsz)

    @classmethod
    def load(cls, model_dir: Path, meta: dict) -> LibreDetector:
        from safetensors.torch import load_file

        model_cls, size = _model_class(meta["model_name"])
        device = meta["config"].get("device", "cpu")
        model = model_cls._from_scratch(size=size, nb_classes=len(meta["names"]), device=device)
        model.model.load_state_dict(load_file(str(model_dir / WEIGHTS_FILE)))
        model.model.eval()
        model.names = dict(enumerate(meta["names"]))
        return LibreDetector(model, list(meta["names"]), int(meta["imgsz"]))
