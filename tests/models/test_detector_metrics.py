"""Detection metrics on hand-made boxes, and against pycocotools' COCOeval on random ones."""

from __future__ import annotations

import numpy as np
import pytest

from lfd.models.detector.metrics import (absence_rates, average_precision, box_iou, confusion_matrix,
                                         evaluate_detections, match_image)


def _gt(*boxes_cls):
    return (np.array([b for b, _ in boxes_cls], float).reshape(-1, 4), np.array([c for _, c in boxes_cls], int))


def _pred(*boxes_conf_cls):
    b = np.array([x[0] for x in boxes_conf_cls], float).reshape(-1, 4)
    return b, np.array([x[1] for x in boxes_conf_cls], float), np.array([x[2] for x in boxes_conf_cls], int)


def test_box_iou_by_hand():
    a = np.array([[0, 0, 10, 10]])
    b = np.array([[5, 0, 15, 10], [20, 20, 30, 30], [0, 0, 10, 10]])
    np.testing.assert_allclose(box_iou(a, b), [[50 / 150, 0.0, 1.0]])


def test_ap_of_a_false_positive_ranked_first_is_one_half():
    # 1 truth; ranked FP (0.9) then TP (0.8): precision 1/2 at the only recall reached (1.0)
    tp = np.array([[False], [True]])
    assert average_precision(tp, np.array([0.9, 0.8]), 1)[0] == pytest.approx(0.5)


def test_ap_101_point_interpolation_by_hand():
    # 2 truths; TP .9, FP .8, TP .7 -> (recall, precision) (.5, 1), (.5, .5), (1, 2/3); the envelope is 1
    # for the 51 recall points 0..0.50 and 2/3 for the 50 points 0.51..1.00.
    tp = np.array([[True], [False], [True]])
    ap = average_precision(tp, np.array([0.9, 0.8, 0.7]), 2)[0]
    assert ap == pytest.approx((51 * 1.0 + 50 * 2 / 3) / 101)


def test_map50_95_counts_the_iou_thresholds_a_box_passes():
    # a prediction shifted so that IoU = 0.62 is a hit at 0.50, 0.55 and 0.60 only: mAP50-95 = 3/10
    w = 100.0
    shift = w * (1 - 0.62) / (1 + 0.62)          # IoU of two w-squares offset by s along x: (w - s)/(w + s)
    gt = [_gt(([0, 0, w, w], 0))]
    pred = [_pred(([shift, 0, w + shift, w], 0.9, 0))]
    assert box_iou(gt[0][0], pred[0][0])[0, 0] == pytest.approx(0.62)
    r = evaluate_detections(gt, pred, nc=1)
    assert r.map50 == pytest.approx(1.0)
    assert r.map50_95 == pytest.approx(0.3)


def test_greedy_matching_gives_one_truth_to_one_prediction():
    gt = _gt(([0, 0, 10, 10], 0))
    pred = _pred(([0, 0, 10, 10], 0.9, 0), ([0, 0, 10, 10], 0.8, 0), ([0, 0, 10, 10], 0.7, 1))
    hits = match_image(gt, pred, np.array([0.5]))
    assert hits[:, 0].tolist() == [True, False, False]   # a duplicate and a wrong class are both misses


def test_confusion_matrix_rows_predicted_columns_true():
    gt = [_gt(([0, 0, 10, 10], 0), ([20, 20, 30, 30], 1), ([40, 40, 50, 50], 1))]
    # class-0 box called class 1; first class-1 box found; second missed; one detection of nothing
    pred = [_pred(([0, 0, 10, 10], 0.9, 1), ([20, 20, 30, 30], 0.8, 1), ([60, 60, 70, 70], 0.7, 0),
                  ([40, 40, 50, 50], 0.1, 1))]  # the last is under the threshold: ignored
    cm = confusion_matrix(gt, pred, nc=2, conf_threshold=0.5)
    expected = np.zeros((3, 3), int)
    expected[1, 0] = 1       # true 0 predicted 1
    expected[1, 1] = 1
    expected[2, 1] = 1       # true 1 missed: predicted background
    expected[0, 2] = 1       # predicted 0 on background
    np.testing.assert_array_equal(cm, expected)


def test_absence_rates_over_image_class_pairs():
    gt = [_gt(([0, 0, 10, 10], 0)), _gt(([0, 0, 10, 10], 1)), _gt()]
    pred = [_pred(([0, 0, 10, 10], 0.9, 0)),          # present, found
            _pred(([0, 0, 10, 10], 0.3, 1)),          # present, under threshold: a false absence
            _pred(([0, 0, 10, 10], 0.8, 1))]          # absent, said present: a false presence
    fa, fp, counts = absence_rates(gt, pred, nc=2, conf_threshold=0.5)
    assert counts["present_pairs"] == 2 and counts["absent_pairs"] == 4
    assert fa == pytest.approx(1 / 2) and fp == pytest.approx(1 / 4)


def test_precision_recall_at_the_threshold():
    gt = [_gt(([0, 0, 10, 10], 0), ([20, 0, 30, 10], 0))]
    pred = [_pred(([0, 0, 10, 10], 0.9, 0), ([50, 50, 60, 60], 0.8, 0), ([20, 0, 30, 10], 0.2, 0))]
    r = evaluate_detections(gt, pred, nc=1, conf_threshold=0.5)
    assert (r.precision, r.recall) == (pytest.approx(0.5), pytest.approx(0.5))


def _random_case(rng, n_images=30, nc=3):
    gt, pred = [], []
    for _ in range(n_images):
        m = rng.integers(0, 5)
        xy = rng.uniform(0, 300, (m, 2))
        wh = rng.uniform(10, 80, (m, 2))
        boxes = np.hstack([xy, xy + wh])
        cls = rng.integers(0, nc, m)
        keep = rng.random(m) < 0.8                                     # some truths missed
        jitter = rng.normal(0, 6, (m, 4))
        pb = (boxes + jitter)[keep]
        pc = np.where(rng.random(m) < 0.9, cls, rng.integers(0, nc, m))[keep]   # some wrong classes
        fxy = rng.uniform(0, 300, (3, 2))
        pb = np.vstack([pb, np.hstack([fxy, fxy + rng.uniform(10, 80, (3, 2))])])  # false positives
        pc = np.concatenate([pc, rng.integers(0, nc, 3)])
        gt.append((boxes, cls))
        pred.append((pb, rng.uniform(0.05, 1, len(pc)), pc))
    return gt, pred


def test_map_matches_pycocotools_on_random_boxes():
    pytest.importorskip("pycocotools")
    from pycocotools.coco import COCO
    from pycocotools.cocoeval import COCOeval

    gt, pred = _random_case(np.random.default_rng(0))
    ours = evaluate_detections(gt, pred, nc=3)
    coco = COCO()
    images, anns, dets = [], [], []
    for i, ((gb, gc), (pb, ps, pc)) in enumerate(zip(gt, pred)):
        images.append({"id": i, "width": 400, "height": 400})
        for b, c in zip(gb, gc):
            anns.append({"id": len(anns) + 1, "image_id": i, "category_id": int(c), "iscrowd": 0,
                         "bbox": [b[0], b[1], b[2] - b[0], b[3] - b[1]], "area": float((b[2] - b[0]) * (b[3] - b[1]))})
        dets += [{"image_id": i, "category_id": int(c), "score": float(s), "bbox": [b[0], b[1], b[2] - b[0], b[3] - b[1]]}
                 for b, s, c in zip(pb, ps, pc)]
    coco.dataset = {"images": images, "annotations": anns, "categories": [{"id": c} for c in range(3)]}
    coco.createIndex()
    ev = COCOeval(coco, coco.loadRes(dets), "bbox")
    ev.evaluate()
    ev.accumulate()
    ev.summarize()
    assert ours.map50_95 == pytest.approx(ev.stats[0], abs=1e-6)
    assert ours.map50 == pytest.approx(ev.stats[1], abs=1e-6)
