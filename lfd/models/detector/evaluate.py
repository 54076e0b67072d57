"""Evaluate a detector folder on a split of a YOLO data.yaml: metrics, plots, a prediction grid.

    from lfd.models.detector.evaluate import evaluate_split
    report, preds = evaluate_split("models/blocks5", "gen/blocks5/data.yaml", split="test", conf_threshold=0.5)
    print(report.summary()["mAP50"])
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .backends import Detector, load_detector
from .data import label_path_for, load_data_yaml, read_image, read_labels
from .metrics import DetectionReport, evaluate_detections

EVAL_CONF = 0.001   # keep nearly every candidate: AP integrates over all confidences


def ground_truth(images: list[Path], nc: int, sizes: list[tuple[int, int]]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per image (boxes xyxy px, classes) from the YOLO labels; sizes are (width, height)."""
    out = []
    for im, (w, h) in zip(images, sizes):
        lab = read_labels(label_path_for(im), nc)
        out.append((lab.xyxy(w, h), lab.cls))
    return out


def predict_paths(det: Detector, images: list[Path], conf: float, iou: float, progress: bool = True,
                  chunk: int = 16) -> tuple[list, list[tuple[int, int]]]:
    """Predictions for image files, read a chunk at a time (a large test split need not fit in memory)."""
    from tqdm import tqdm

    preds, sizes = [], []
    for i in tqdm(range(0, len(images), chunk), desc="predict", disable=not progress, leave=False):
        batch = [read_image(p) for p in images[i:i + chunk]]
        sizes += [(b.shape[1], b.shape[0]) for b in batch]
        preds += det.predict(batch, conf=conf, iou=iou)
    return preds, sizes


def evaluate_split(model_dir: str | Path, data: str | Path, split: str = "test", conf_threshold: float = 0.5,
                   iou: float = 0.5, limit: int = 0, progress: bool = True) -> tuple[DetectionReport, dict]:
    """Metrics at `conf_threshold`; returns the report and what plotting needs (images, gt, preds)."""
    det = load_detector(model_dir)
    card = load_data_yaml(data)
    if card.names != det.names:
        from lfd.errors import LfdUserError

        raise LfdUserError(f"{data}: class names {card.names} differ from the model's {det.names}; "
                           "evaluate on the data set the model was trained for")
    images = card.split(split).images[:limit or None]
    preds, sizes = predict_paths(det, images, EVAL_CONF, iou, progress)
    gt = ground_truth(images, card.nc, sizes)
    report = evaluate_detections(gt, preds, card.nc, conf_threshold, card.names)
    return report, {"images": images, "gt": gt, "preds": preds, "names": card.names}
