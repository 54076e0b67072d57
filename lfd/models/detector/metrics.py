"""Detection metrics in numpy: COCO-style AP (101-point), PR and F1-confidence curves, confusion, absence.

    >>> import numpy as np
    >>> from lfd.models.detector.metrics import evaluate_detections
    >>> gt = [(np.array([[0, 0, 10, 10.]]), np.array([0]))]                 # per image: (M, 4) xyxy px, (M,)
    >>> pred = [(np.array([[0, 0, 10, 10.]]), np.array([0.9]), np.array([0]))]  # (N, 4), (N,) conf, (N,) cls
    >>> r = evaluate_detections(gt, pred, nc=1, conf_threshold=0.5)
    >>> round(r.map50, 3), round(r.map50_95, 3), r.precision, r.recall
    (1.0, 1.0, 1.0, 1.0)

Conventions (those of pycocotools and of the YOLO papers' tables):
- a prediction is a true positive at IoU threshold t when it overlaps an unmatched ground-truth box of
  its class with IoU >= t; predictions are matched greedily in descending confidence;
- AP is the area under the monotone (right-max) precision envelope sampled at recall 0, 0.01, ..., 1
  (101 points, COCO); mAP50 uses t = 0.5, mAP50-95 averages t = 0.50, 0.55, ..., 0.95;
- classes without ground truth are left out of the mean (as COCO does);
- precision, recall and F1 "at confidence c" count the predictions with conf >= c at IoU 0.5, summed
  over classes (micro average);
- the confusion matrix is (nc + 1) x (nc + 1), rows = predicted, columns = true, the last row/column
  "background" (a missed object / a detection of nothing), as in the construction thesis's Figure 5.1;
- absence (seed 003 §3.2): a class counts as present in an image when any of its predictions has
  conf >= c.  False absence = present in truth but not predicted, over (image, class) pairs present in
  truth; false presence = predicted but absent in truth, over pairs absent in truth.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

IOU_THRESHOLDS = np.linspace(0.5, 0.95, 10)
RECALL_POINTS = np.linspace(0.0, 1.0, 101)
CONF_GRID = np.linspace(0.0, 1.0, 101)

GroundTruth = tuple[np.ndarray, np.ndarray]               # (M, 4) xyxy, (M,) class
Prediction = tuple[np.ndarray, np.ndarray, np.ndarray]    # (N, 4) xyxy, (N,) conf, (N,) class


def box_iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N, 4) x (M, 4) xyxy -> (N, M) intersection over union."""
    a = np.asarray(a, np.float64).reshape(-1, 4)
    b = np.asarray(b, np.float64).reshape(-1, 4)
    lt = np.maximum(a[:, None, :2], b[None, :, :2])
    rb = np.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = np.clip(rb - lt, 0, None).prod(axis=2)
    area_a = np.clip(a[:, 2:] - a[:, :2], 0, None).prod(axis=1)
    area_b = np.clip(b[:, 2:] - b[:, :2], 0, None).prod(axis=1)
    union = area_a[:, None] + area_b[None, :] - inter
    return np.where(union > 0, inter / np.maximum(union, 1e-12), 0.0)


def match_image(gt: GroundTruth, pred: Prediction, thresholds: np.ndarray = IOU_THRESHOLDS) -> np.ndarray:
    """(N, T) bool: is prediction n a true positive at IoU threshold t (greedy by confidence, per class)."""
    gt_boxes, gt_cls = gt
    boxes, conf, cls = pred
    tp = np.zeros((len(conf), len(thresholds)), bool)
    if len(conf) == 0 or len(gt_cls) == 0:
        return tp
    iou = box_iou(boxes, gt_boxes)
    iou[cls[:, None] != gt_cls[None, :]] = 0.0
    order = np.argsort(-conf, kind="stable")
    for t, thr in enumerate(thresholds):
        taken = np.zeros(len(gt_cls), bool)
        for n in order:
            cand = np.where(~taken & (iou[n] >= thr), iou[n], -1.0)
            m = int(np.argmax(cand))
            if cand[m] >= 0:
                taken[m] = True
                tp[n, t] = True
    return tp


def average_precision(tp: np.ndarray, conf: np.ndarray, n_gt: int) -> np.ndarray:
    """(N, T) hits, (N,) conf, ground-truth count -> (T,) AP with 101-point interpolation."""
    if n_gt == 0:
        return np.full(tp.shape[1], np.nan)
    if len(conf) == 0:
        return np.zeros(tp.shape[1])
    order = np.argsort(-conf, kind="stable")
    hits = tp[order].astype(np.float64)
    ctp = np.cumsum(hits, axis=0)
    recall = ctp / n_gt
    precision = ctp / np.arange(1, len(conf) + 1)[:, None]
    ap = np.zeros(tp.shape[1])
    for t in range(tp.shape[1]):
        envelope = np.maximum.accumulate(precision[::-1, t])[::-1]   # monotone non-increasing
        idx = np.searchsorted(recall[:, t], RECALL_POINTS, side="left")
        sampled = np.where(idx < len(envelope), envelope[np.minimum(idx, len(envelope) - 1)], 0.0)
        ap[t] = sampled.mean()
    return ap


@dataclass
class DetectionReport:
    names: list[str]
    conf_threshold: float
    ap: np.ndarray                      # (nc, T) per class and IoU threshold (nan: no ground truth)
    map50: float
    map50_95: float
    precision: float                    # at conf_threshold, IoU 0.5, micro average
    recall: float
    f1: float
    false_absence: float
    false_presence: float
    confusion: np.ndarray               # (nc + 1, nc + 1) rows predicted, columns true
    pr_curves: list[tuple[np.ndarray, np.ndarray]]   # per class: recall, precision at IoU 0.5
    f1_curve: np.ndarray                # (nc, len(CONF_GRID)) per class F1 at each confidence
    best_conf: float                    # confidence that maximises the all-class mean F1
    counts: dict = field(default_factory=dict)

    def summary(self) -> dict:
        per_class = {n: {"ap50": _num(self.ap[i, 0]), "ap50_95": _num(np.nanmean(self.ap[i]) if np.isfinite(self.ap[i]).any() else np.nan)}
                     for i, n in enumerate(self.names)}
        return {"mAP50": self.map50, "mAP50-95": self.map50_95, "precision": self.precision,
                "recall": self.recall, "f1": self.f1, "conf_threshold": self.conf_threshold,
                "false_absence_rate": self.false_absence, "false_presence_rate": self.false_presence,
                "best_f1_conf": self.best_conf, "per_class": per_class, "counts": self.counts}


def _num(x: float) -> float | None:
    return None if not np.isfinite(x) else float(x)


def _gather(gt: Sequence[GroundTruth], pred: Sequence[Prediction]):
    """Concatenate per-image matches: (P, T) hits, (P,) conf, (P,) class, (nc?) gt classes."""
    if len(gt) != len(pred):
        raise ValueError(f"{len(gt)} ground-truth images but {len(pred)} prediction images")
    hits = [match_image(g, p) for g, p in zip(gt, pred)]
    tp = np.concatenate(hits) if hits else np.zeros((0, len(IOU_THRESHOLDS)), bool)
    conf = np.concatenate([p[1] for p in pred]) if pred else np.zeros(0)
    cls = np.concatenate([p[2] for p in pred]).astype(np.int64) if pred else np.zeros(0, np.int64)
    gt_cls = np.concatenate([g[1] for g in gt]).astype(np.int64) if gt else np.zeros(0, np.int64)
    return tp, conf, cls, gt_cls


def pr_at(tp50: np.ndarray, conf: np.ndarray, n_gt: int, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Precision and recall when keeping conf >= c, for each c in `grid` (IoU 0.5 hits)."""
    keep = conf[None, :] >= grid[:, None]                       # (G, P)
    n_tp = (keep & tp50[None, :]).sum(axis=1)
    n_pred = keep.sum(axis=1)
    precision = np.where(n_pred > 0, n_tp / np.maximum(n_pred, 1), 1.0)   # no prediction: no false one
    recall = n_tp / n_gt if n_gt else np.zeros(len(grid))
    return precision, recall


def confusion_matrix(gt: Sequence[GroundTruth], pred: Sequence[Prediction], nc: int,
                     conf_threshold: float, iou_threshold: float = 0.5) -> np.ndarray:
    """(nc + 1, nc + 1), rows predicted, columns true; class-agnostic greedy matching by IoU."""
    cm = np.zeros((nc + 1, nc + 1), np.int64)
    for (gb, gc), (pb, pconf, pc) in zip(gt, pred):
        keep = pconf >= conf_threshold
        pb, pc = pb[keep], pc[keep]
        iou = box_iou(pb, gb)
        pairs = sorted(((iou[i, j], i, j) for i, j in zip(*np.nonzero(iou >= iou_threshold))), reverse=True)
        used_p, used_g = set(), set()
        for _, i, j in pairs:
            if i not in used_p and j not in used_g:
                used_p.add(i)
                used_g.add(j)
                cm[int(pc[i]), int(gc[j])] += 1
        for j in set(range(len(gc))) - used_g:
            cm[nc, int(gc[j])] += 1                            # missed: predicted background
        for i in set(range(len(pc))) - used_p:
            cm[int(pc[i]), nc] += 1                            # a detection of nothing
    return cm


def absence_rates(gt: Sequence[GroundTruth], pred: Sequence[Prediction], nc: int,
                  conf_threshold: float) -> tuple[float, float, dict]:
    """False-absence and false-presence rates over (image, class) pairs (see the module docstring)."""
    truth = np.zeros((len(gt), nc), bool)
    said = np.zeros((len(gt), nc), bool)
    for i, ((_, gc), (_, pconf, pc)) in enumerate(zip(gt, pred)):
        truth[i, np.asarray(gc, np.int64)] = True
        said[i, np.asarray(pc[pconf >= conf_threshold], np.int64)] = True
    n_present, n_absent = int(truth.sum()), int((~truth).sum())
    fa = float((truth & ~said).sum() / n_present) if n_present else 0.0
    fp = float((~truth & said).sum() / n_absent) if n_absent else 0.0
    return fa, fp, {"present_pairs": n_present, "absent_pairs": n_absent,
                    "false_absent": int((truth & ~said).sum()), "false_present": int((~truth & said).sum())}


def evaluate_detections(gt: Sequence[GroundTruth], pred: Sequence[Prediction], nc: int,
                        conf_threshold: float = 0.25, names: list[str] | None = None) -> DetectionReport:
    """All metrics of the module docstring for one split."""
    names = names or [str(i) for i in range(nc)]
    tp, conf, cls, gt_cls = _gather(gt, pred)
    ap = np.full((nc, len(IOU_THRESHOLDS)), np.nan)
    pr_curves, f1 = [], np.zeros((nc, len(CONF_GRID)))
    for c in range(nc):
        sel, n_gt = cls == c, int((gt_cls == c).sum())
        ap[c] = average_precision(tp[sel], conf[sel], n_gt)
        order = np.argsort(-conf[sel], kind="stable")
        ctp = np.cumsum(tp[sel][order, 0])
        pr_curves.append((ctp / max(n_gt, 1), ctp / np.arange(1, len(order) + 1)))
        p, r = pr_at(tp[sel, 0], conf[sel], n_gt, CONF_GRID)
        f1[c] = np.where(p + r > 0, 2 * p * r / np.maximum(p + r, 1e-12), 0.0)
    has_gt = np.isfinite(ap[:, 0])
    p, r = pr_at(tp[:, 0], conf, len(gt_cls), np.array([conf_threshold]))
    fa, fp, counts = absence_rates(gt, pred, nc, conf_threshold)
    counts.update(images=len(gt), ground_truth_boxes=int(len(gt_cls)), predictions=int(len(conf)))
    mean_f1 = f1[has_gt].mean(axis=0) if has_gt.any() else np.zeros(len(CONF_GRID))
    return DetectionReport(
        names=names, conf_threshold=conf_threshold, ap=ap,
        map50=float(ap[has_gt, 0].mean()) if has_gt.any() else 0.0,
        map50_95=float(ap[has_gt].mean()) if has_gt.any() else 0.0,
        precision=float(p[0]), recall=float(r[0]),
        f1=float(2 * p[0] * r[0] / (p[0] + r[0])) if p[0] + r[0] > 0 else 0.0,
        false_absence=fa, false_presence=fp,
        confusion=confusion_matrix(gt, pred, nc, conf_threshold),
        pr_curves=pr_curves, f1_curve=f1, best_conf=float(CONF_GRID[int(np.argmax(mean_f1))]), counts=counts)
