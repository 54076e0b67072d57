"""Typed config of `lfd train detector` (YAML recipes under train/ are instances of it).

    from lfd.config import load_yaml
    from lfd.models.detector.config import DetectorConfig
    cfg = load_yaml(DetectorConfig, "train/detector_blocks5.yaml")   # unknown keys fail with a suggestion
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class DetectorConfig:
    data: str = ""                   # a YOLO data.yaml (ultralytics' layout or `lfd augment`'s)
    backend: str = "libreyolo"       # registry BACKENDS: libreyolo (MIT) or tiny (lfd's own, CPU-sized)
    model: str = ""                  # backend architecture; "" = the backend's default (see `lfd train detector --help`)
    imgsz: int = 416                 # square network input, px (the construction thesis used 416 x 416)
    epochs: int = 30
    batch: int = 16
    lr: float = 0.002                # tiny: AdamW peak rate; libreyolo: its lr0 (SGD)
    cpu_budget_min: float = 0.0      # tiny: stop and anneal after this much process CPU time (0 = no limit)
    time_budget_min: float = 0.0     # tiny: ... or after this much wall-clock time (0 = no limit)
    rect: bool = True                # tiny: input imgsz wide, as high as the data's aspect needs (640x480 -> 416x320)
    max_train_images: int = 0        # 0 = all; else a seeded random subset (a 30 000-image set on a CPU)
    conf_threshold: float = 0.5      # below it a detection counts as "not present" (seed 003 §3.2)
    iou_nms: float = 0.5             # non-maximum suppression IoU
    seed: int = 0
    device: str = "cpu"
    threads: int = 0                 # torch CPU threads; 0 = torch's default

    def __post_init__(self) -> None:
        if self.imgsz < 32 or self.imgsz % 32:
            raise ValueError(f"imgsz={self.imgsz}: must be a multiple of 32 and >= 32 (416 is the paper's)")
        if self.epochs < 1 or self.batch < 1:
            raise ValueError(f"epochs={self.epochs}, batch={self.batch}: both must be >= 1")
        if not 0 < self.lr < 1:
            raise ValueError(f"lr={self.lr}: must be in (0, 1)")
        if min(self.cpu_budget_min, self.time_budget_min, self.max_train_images, self.threads) < 0:
            raise ValueError("cpu_budget_min, time_budget_min, max_train_images and threads must be >= 0")
        for name in ("conf_threshold", "iou_nms"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name}={getattr(self, name)}: must be in [0, 1]")
