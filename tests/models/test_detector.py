"""Detector training and evaluation end to end: both backends, offline, on coco8- and augment-style sets."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from lfd.models.detector.backends import BACKENDS, load_detector, train_detector
from lfd.models.detector.config import DetectorConfig
from lfd.models.detector.evaluate import evaluate_split
from tests.models.test_detector_data import NAMES, write_yolo_set


@pytest.fixture(scope="module")
def coco8(tmp_path_factory):
    return write_yolo_set(tmp_path_factory.mktemp("coco8") / "coco8", n_train=8, n_val=4, layout="coco8")


def _tiny_cfg(data, **kw):
    return DetectorConfig(**{"data": str(data), "backend": "tiny", "model": "tiny-n", "imgsz": 96, "epochs": 2,
                             "batch": 4, "seed": 0, **kw})


def test_registry_lists_both_backends_and_rejects_unknown():
    assert set(BACKENDS.names()) == {"libreyolo", "tiny"}
    from lfd.errors import LfdUserError

    with pytest.raises(LfdUserError, match="did you mean 'tiny'"):
        BACKENDS.get("tinyy")


def test_tiny_trains_offline_reloads_and_evaluates(coco8, tmp_path, no_network):
    det = train_detector(_tiny_cfg(coco8), tmp_path / "m", progress=False)
    meta = json.loads((tmp_path / "m" / "config.json").read_text())
    assert meta["backend"] == "tiny" and meta["names"] == list(NAMES) and meta["train"]["steps"] == 4
    img = np.full((96, 128, 3), 90, np.uint8)
    again = load_detector(tmp_path / "m")
    a, b = det.predict([img], conf=0.0)[0], again.predict([img], conf=0.0)[0]
    assert len(a[0]) > 0
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)                       # the folder holds the whole model
    assert (a[0][:, [0, 2]] <= 128).all() and (a[0][:, [1, 3]] <= 96).all()   # boxes in original pixels
    report, extras = evaluate_split(tmp_path / "m", coco8, "val", conf_threshold=0.5, progress=False)
    assert report.counts["images"] == 4 and 0.0 <= report.map50 <= 1.0
    assert no_network == []


def test_tiny_is_deterministic_under_a_seed(coco8, tmp_path):
    from safetensors.torch import load_file

    train_detector(_tiny_cfg(coco8, epochs=1), tmp_path / "a", progress=False)
    train_detector(_tiny_cfg(coco8, epochs=1), tmp_path / "b", progress=False)
    wa, wb = load_file(str(tmp_path / "a/weights.safetensors")), load_file(str(tmp_path / "b/weights.safetensors"))
    assert all(torch.equal(wa[k], wb[k]) for k in wa)


def test_libreyolo_trains_offline_on_a_coco8_layout(coco8, tmp_path, no_network):
    pytest.importorskip("libreyolo")
    cfg = DetectorConfig(data=str(coco8), backend="libreyolo", model="yolox-n", imgsz=64, epochs=1, batch=4)
    train_detector(cfg, tmp_path / "lib", progress=False)
    det = load_detector(tmp_path / "lib")
    boxes, conf, cls = det.predict([np.zeros((96, 128, 3), np.uint8)], conf=0.0)[0]
    assert boxes.shape[1:] == (4,) and len(conf) == len(cls)
    report, _ = evaluate_split(tmp_path / "lib", coco8, "val", progress=False)
    assert report.counts["ground_truth_boxes"] > 0
    assert no_network == []


def test_augment_layout_trains_with_a_test_split(tmp_path):
    data = write_yolo_set(tmp_path / "aug", n_train=4, n_val=2, layout="augment")
    train_detector(_tiny_cfg(data, epochs=1), tmp_path / "m", progress=False)
    report, _ = evaluate_split(tmp_path / "m", data, "test", progress=False)
    assert report.counts["images"] == 2


def test_training_refuses_a_bad_label_before_starting(tmp_path):
    from lfd.errors import LfdUserError

    data = write_yolo_set(tmp_path / "set", n_train=2, n_val=1)
    (data.parent / "labels/train/000001.txt").write_text("0 0.5 0.5 1.5 0.2\n")
    with pytest.raises(LfdUserError, match=r"000001.txt:1: box .* not inside \[0, 1\]"):
        train_detector(_tiny_cfg(data), tmp_path / "m", progress=False)
    assert not (tmp_path / "m").exists()


@pytest.mark.slow
def test_tiny_learns_shapes(tmp_path):
    """Seconds of training separate three coloured shapes on noise (a contract, not the benchmark)."""
    data = write_yolo_set(tmp_path / "set", n_train=48, n_val=16, w=128, h=128, seed=1)
    train_detector(_tiny_cfg(data, imgsz=128, epochs=20, batch=8, lr=0.006, model="tiny-s"), tmp_path / "m",
                   progress=False)
    report, _ = evaluate_split(tmp_path / "m", data, "val", conf_threshold=0.3, progress=False)
    assert report.map50 > 0.8                      # chance is ~0; the benchmark sets reach 0.99
