"""Figures of a detection report: confusion matrix, PR and F1-confidence curves (PNG), prediction grid (JPEG).

    from lfd.models.detector.plots import write_plots
    paths = write_plots(report, extras, "eval/results/detector_blocks5")   # the thesis's Figures 5.1-5.3

Matplotlib (Agg, no display) and OpenCV are imported inside the functions.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .data import read_image
from .metrics import CONF_GRID, DetectionReport

PALETTE = [(56, 56, 255), (151, 157, 255), (31, 112, 255), (29, 178, 255), (49, 210, 207), (10, 249, 72),
           (23, 204, 146), (134, 219, 61), (52, 147, 26), (187, 212, 0), (168, 153, 44), (255, 194, 0)]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_confusion(report: DetectionReport, path: Path) -> Path:
    """Column-normalised (each true class sums to 1), counts in the cells; last row/column = background."""
    plt = _plt()
    cm = report.confusion.astype(np.float64)
    norm = cm / np.maximum(cm.sum(0, keepdims=True), 1)
    labels = report.names + ["background"]
    n = len(labels)
    fig, ax = plt.subplots(figsize=(1.2 + 0.7 * n, 1.0 + 0.6 * n), dpi=110)
    im = ax.imshow(norm, cmap="Blues", vmin=0, vmax=1)
    for i in range(n):
        for j in range(n):
            if cm[i, j]:
                ax.text(j, i, f"{norm[i, j]:.2f}\n({int(cm[i, j])})", ha="center", va="center", fontsize=7,
                        color="white" if norm[i, j] > 0.5 else "black")
    ax.set_xticks(range(n), labels, rotation=45, ha="right", fontsize=8)
    ax.set_yticks(range(n), labels, fontsize=8)
    ax.set_xlabel("true")
    ax.set_ylabel("predicted")
    ax.set_title(f"confusion matrix (conf >= {report.conf_threshold:g}, IoU 0.5)")
    fig.colorbar(im, ax=ax, fraction=0.046)
    return _save(fig, path)


def plot_pr(report: DetectionReport, path: Path) -> Path:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 5), dpi=110)
    for i, (r, p) in enumerate(report.pr_curves):
        if np.isfinite(report.ap[i, 0]):
            env = np.maximum.accumulate(p[::-1])[::-1] if len(p) else p
            ax.plot(np.r_[0, r], np.r_[1, env], lw=1, label=f"{report.names[i]} {report.ap[i, 0]:.3f}")
    ax.set_title(f"precision-recall (IoU 0.5), all classes mAP50 = {report.map50:.3f}")
    return _finish(ax, fig, path, "recall", "precision")


def plot_f1(report: DetectionReport, path: Path) -> Path:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 5), dpi=110)
    has = np.isfinite(report.ap[:, 0])
    for i in np.nonzero(has)[0]:
        ax.plot(CONF_GRID, report.f1_curve[i], lw=1, label=report.names[i])
    mean = report.f1_curve[has].mean(0) if has.any() else np.zeros_like(CONF_GRID)
    best = int(np.argmax(mean))
    ax.plot(CONF_GRID, mean, lw=3, color="tab:blue", label=f"all classes {mean[best]:.2f} at {CONF_GRID[best]:.2f}")
    ax.axvline(report.conf_threshold, color="grey", ls="--", lw=1, label=f"absence threshold {report.conf_threshold:g}")
    ax.set_title("F1-confidence curve")
    return _finish(ax, fig, path, "confidence", "F1")


def _finish(ax, fig, path: Path, xlabel: str, ylabel: str) -> Path:
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    return _save(fig, path)


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path)
    _plt().close(fig)
    return path


def draw_detections(img: np.ndarray, pred, names: list[str], conf: float = 0.0) -> np.ndarray:
    """A copy of the BGR image with the boxes of conf >= `conf` drawn and labelled."""
    import cv2

    out = img.copy()
    boxes, scores, cls = pred
    thick = max(1, round(max(img.shape[:2]) / 300))
    for b, s, c in zip(boxes, scores, cls):
        if s < conf:
            continue
        color = PALETTE[int(c) % len(PALETTE)]
        x1, y1, x2, y2 = (int(round(v)) for v in b)
        cv2.rectangle(out, (x1, y1), (x2, y2), color, thick)
        text = f"{names[int(c)]} {s:.2f}"
        (tw, th), _ = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, 0.4, 1)
        cv2.rectangle(out, (x1, max(0, y1 - th - 4)), (x1 + tw + 2, max(th + 4, y1)), color, -1)
        cv2.putText(out, text, (x1 + 1, max(th + 1, y1 - 3)), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1)
    return out


def prediction_grid(images: list[Path], preds: list, names: list[str], conf: float, path: Path,
                    n: int = 12, cols: int = 4, tile_w: int = 320) -> Path:
    """The first `n` test images with their detections at conf >= `conf`, tiled (JPEG: photos
    compress ~10x better than in PNG, and results are committed)."""
    import cv2

    tiles, tile_h = [], None
    for im, p in list(zip(images, preds))[:n]:
        drawn = draw_detections(read_image(im), p, names, conf)
        tile_h = tile_h or max(1, round(tile_w * drawn.shape[0] / drawn.shape[1]))
        tiles.append(cv2.resize(drawn, (tile_w, tile_h), interpolation=cv2.INTER_AREA))
    while len(tiles) % cols or not tiles:
        tiles.append(np.full((tile_h or tile_w, tile_w, 3), 255, np.uint8))
    rows = [np.hstack(tiles[i:i + cols]) for i in range(0, len(tiles), cols)]
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.vstack(rows), [cv2.IMWRITE_JPEG_QUALITY, 85])
    return path


def write_plots(report: DetectionReport, extras: dict, out_dir: str | Path) -> dict[str, Path]:
    out_dir = Path(out_dir)
    return {
        "confusion_matrix": plot_confusion(report, out_dir / "confusion_matrix.png"),
        "pr_curve": plot_pr(report, out_dir / "pr_curve.png"),
        "f1_curve": plot_f1(report, out_dir / "f1_curve.png"),
        "predictions": prediction_grid(extras["images"], extras["preds"], extras["names"],
                                       report.conf_threshold, out_dir / "predictions.jpg"),
    }
