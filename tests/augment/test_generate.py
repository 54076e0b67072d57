"""The generator's contracts: determinism across worker counts, masks that never overlap, labels a
YOLO trainer and the CVR-ZS regressor can read, crops that agree with the image labels."""

from __future__ import annotations

import csv
import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from lfd.errors import LfdUserError
from tests.augment.conftest import SMALL


def _tree(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


def test_same_seed_gives_the_same_bytes_whatever_the_workers(tmp_path, oneshot9, small_set):
    from lfd.augment.generate import generate

    generate(oneshot9, tmp_path / "w2", SMALL, seed=7, workers=2)
    a, b = _tree(small_set), _tree(tmp_path / "w2")
    assert a.keys() == b.keys()
    assert [k for k in a if a[k] != b[k]] == []


def test_an_interrupted_run_resumes_to_the_same_bytes(tmp_path, oneshot9, small_set, monkeypatch, capsys):
    import lfd.augment.generate as G

    work, calls = G._work, []

    def interrupted(task):
        calls.append(task)
        if len(calls) == 2:            # the first chunk is done and recorded, then Ctrl-C
            raise KeyboardInterrupt
        return work(task)

    monkeypatch.setattr(G, "_work", interrupted)
    with pytest.raises(KeyboardInterrupt):
        G.generate(oneshot9, tmp_path / "r", SMALL, seed=7, workers=1)
    partial = tmp_path / ".r.partial"
    assert not (tmp_path / "r").exists() and len(list((partial / G.DONE_DIR).glob("*.json"))) == 1
    monkeypatch.setattr(G, "_work", work)
    with pytest.raises(LfdUserError, match="another seed"):
        G.generate(oneshot9, tmp_path / "r", SMALL, seed=8, workers=1, resume=True)
    G.generate(oneshot9, tmp_path / "r", SMALL, seed=7, workers=1, resume=True)
    assert "resuming" in capsys.readouterr().err
    a, b = _tree(small_set), _tree(tmp_path / "r")
    assert a.keys() == b.keys() and [k for k in a if a[k] != b[k]] == []
    assert not partial.exists()


def test_a_rerun_without_resume_names_and_removes_what_a_killed_run_left(tmp_path, oneshot9, small_set, capsys):
    from lfd.augment.generate import generate

    for stale in (tmp_path / ".r.partial", tmp_path / ".r.partial-x1y2"):   # a kill -9 runs no cleanup
        (stale / "images").mkdir(parents=True)
    generate(oneshot9, tmp_path / "r", SMALL, seed=7, workers=1)
    err = capsys.readouterr().err
    assert err.count("left by an interrupted run") == 2 and "--resume" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_another_seed_gives_other_images_and_labels(tmp_path, oneshot9, small_set):
    from lfd.augment.generate import generate

    generate(oneshot9, tmp_path / "s8", SMALL, seed=8, workers=1)
    a, b = _tree(small_set), _tree(tmp_path / "s8")
    for f in ("labels/train/000000.txt", "images/train/000000.jpg", "grasps/train.csv"):
        assert a[f] != b[f], f


def test_placed_masks_never_share_a_pixel_and_stay_in_the_workspace(prepared9):
    from dataclasses import replace

    from lfd.augment.compose import compose_image
    from lfd.augment.generate import image_rng

    cfg = replace(SMALL, objects_per_image=(9, 9))   # all nine at once: crowded, so overlaps would show
    x0, y0, x1, y1 = prepared9.region
    placed_total = 0
    for i in range(40):
        _, instances, _ = compose_image(prepared9, cfg, image_rng(1, "train", i))
        owner = np.zeros(prepared9.background.shape[:2], np.int32)
        for k, inst in enumerate(instances, 1):
            x, y, foot = inst.footprint
            h, w = foot.shape
            assert x0 <= x and y0 <= y and x + w <= x1 and y + h <= y1
            assert not np.any(owner[y:y + h, x:x + w][foot]), f"image {i}: {inst.name} overlaps"
            owner[y:y + h, x:x + w][foot] = k
        placed_total += len(instances)
    assert placed_total > 40 * 6, f"only {placed_total} of {40 * 9} objects found room"


def test_yolo_labels_and_data_yaml_follow_the_ultralytics_layout(small_set):
    import yaml

    data = yaml.safe_load((small_set / "data.yaml").read_text())
    names = json.loads((small_set / "manifest.json").read_text())["classes"]
    assert data["names"] == dict(enumerate(names)) and data["nc"] == 9
    for key in ("train", "val"):
        assert (small_set / data[key]).is_dir()
    for split, n in (("train", 20), ("test", 4)):
        images = sorted((small_set / "images" / split).iterdir())
        labels = sorted((small_set / "labels" / split).iterdir())
        assert [p.stem for p in images] == [p.stem for p in labels] == [f"{i:06d}" for i in range(n)]
        for lab in labels:
            for line in lab.read_text().splitlines():
                c, *box = line.split()
                cx, cy, w, h = map(float, box)
                assert 0 <= int(c) < 9 and 0 < w <= 1 and 0 < h <= 1
                assert 0 <= cx - w / 2 and cx + w / 2 <= 1 + 1e-6 and 0 <= cy - h / 2 and cy + h / 2 <= 1 + 1e-6


def test_yolo_boxes_equal_the_grasp_table_boxes(small_set):
    rows = list(csv.DictReader(open(small_set / "grasps" / "train.csv")))
    by_image: dict[str, list] = {}
    for r in rows:
        by_image.setdefault(r["image"], []).append(r)
    for stem, rs in by_image.items():
        lines = (small_set / "labels" / "train" / f"{stem}.txt").read_text().splitlines()
        assert len(lines) == len(rs)
        for line, r in zip(lines, rs):
            c, cx, cy, w, h = line.split()
            x0, y0, x1, y1 = (int(r[k]) for k in ("box_x0", "box_y0", "box_x1", "box_y1"))
            assert int(c) == int(r["class"])
            assert abs(float(cx) * 640 - (x0 + x1) / 2) < 1e-3 and abs(float(w) * 640 - (x1 - x0)) < 1e-3


def test_crop_labels_map_back_to_the_image_labels(small_set):
    """crop px = (image px - crop origin) * size / side: the crop grasp maps back onto the image grasp."""
    import cv2

    from lfd.perception.grasp import angle_diff

    image_rows = {(r["image"], r["object"]): r for r in csv.DictReader(open(small_set / "grasps" / "train.csv"))}
    seen = 0
    for labels in sorted((small_set / "crops" / "train").glob("*/labels.csv")):
        for r in csv.DictReader(open(labels)):
            img = image_rows[(r["image"], labels.parent.name)]
            crop = cv2.imread(str(labels.parent / r["file"]))
            assert crop.shape == (128, 128, 3)
            s = int(r["crop_side"]) / 128
            assert abs(float(r["X"]) * s + int(r["crop_x0"]) - float(img["X"])) < 1e-3
            assert abs(float(r["Y"]) * s + int(r["crop_y0"]) - float(img["Y"])) < 1e-3
            assert abs(float(r["M"]) * s - float(img["M"])) < 1e-3
            assert abs(angle_diff(float(r["A"]), float(img["A"]))) < 1e-5   # square crops keep angles
            assert 0 < float(r["X"]) < 128 and 0 < float(r["Y"]) < 128
            seen += 1
    assert seen == len(image_rows)


def test_manifest_counts_match_the_files(small_set):
    m = json.loads((small_set / "manifest.json").read_text())
    assert m["format"] == "lfd.augment" and m["seed"] == 7 and m["config"]["n_train"] == 20
    for split in ("train", "test"):
        rows = list(csv.DictReader(open(small_set / "grasps" / f"{split}.csv")))
        assert m["counts"][split]["instances"] == len(rows)
        for name, n in m["counts"][split]["per_object"].items():
            assert n == len(list((small_set / "crops" / split / name).glob("*.jpg")))
    assert (small_set / "objects" / "objects.yaml").is_file()
    assert len(list((small_set / "objects" / "cutouts").glob("*.png"))) == 9


def test_every_image_differs_from_the_background_by_its_jitter_and_objects(small_set, shots):
    import cv2

    bg = shots.background.astype(float)
    for p in sorted((small_set / "images" / "train").iterdir())[:5]:
        img = cv2.imread(str(p))[..., ::-1].astype(float)
        assert img.shape == bg.shape and np.abs(img - bg).mean() > 1.0
