"""YOLO data.yaml / label reading: both layouts, and bad input naming file and line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lfd.errors import LfdUserError
from lfd.models.detector.data import check_split, label_path_for, letterbox, load_data_yaml, read_labels

NAMES = ("red_square", "green_disc", "blue_triangle")
COLOURS = ((40, 40, 230), (40, 200, 40), (230, 60, 40))  # BGR


def draw_scene(rng: np.random.Generator, w: int, h: int) -> tuple[np.ndarray, list[str]]:
    """Noise with 1-3 filled shapes; returns the BGR image and its exact YOLO label lines."""
    import cv2

    img = rng.integers(0, 110, (h, w, 3), dtype=np.uint8)
    lines = []
    for _ in range(rng.integers(1, 4)):
        c = int(rng.integers(0, 3))
        s = int(rng.integers(min(w, h) // 6, min(w, h) // 3))
        x, y = int(rng.integers(0, w - s)), int(rng.integers(0, h - s))
        if c == 0:
            cv2.rectangle(img, (x, y), (x + s - 1, y + s - 1), COLOURS[c], -1)
        elif c == 1:
            cv2.circle(img, (x + s // 2, y + s // 2), s // 2, COLOURS[c], -1)
        else:
            cv2.fillPoly(img, [np.array([[x, y + s - 1], [x + s - 1, y + s - 1], [x + s // 2, y]])], COLOURS[c])
        lines.append(f"{c} {(x + s / 2) / w:.6f} {(y + s / 2) / h:.6f} {s / w:.6f} {s / h:.6f}")
    return img, lines


def write_yolo_set(root: Path, n_train: int = 8, n_val: int = 4, w: int = 128, h: int = 96, seed: int = 0,
                   layout: str = "coco8") -> Path:
    """A tiny detection set: 'coco8' = ultralytics' (path, train/val, names list), 'augment' = lfd's
    (images/{train,test}, names as a mapping, data.yaml without `path`)."""
    import cv2

    rng = np.random.default_rng(seed)
    val = "val" if layout == "coco8" else "test"
    for split, n in (("train", n_train), (val, n_val)):
        (root / "images" / split).mkdir(parents=True)
        (root / "labels" / split).mkdir(parents=True)
        for i in range(n):
            img, lines = draw_scene(rng, w, h)
            cv2.imwrite(str(root / "images" / split / f"{i:06d}.jpg"), img)
            (root / "labels" / split / f"{i:06d}.txt").write_text("\n".join(lines) + "\n")
    if layout == "coco8":
        text = f"path: {root}\ntrain: images/train\nval: images/val\nnames:\n" + "".join(f"  - {n}\n" for n in NAMES)
    else:
        text = "train: images/train\nval: images/test\ntest: images/test\nnc: 3\nnames:\n" + "".join(
            f"  {i}: {n}\n" for i, n in enumerate(NAMES))
    (root / "data.yaml").write_text(text)
    return root / "data.yaml"


@pytest.mark.parametrize("layout", ["coco8", "augment"])
def test_both_layouts_parse(tmp_path, layout):
    card = load_data_yaml(write_yolo_set(tmp_path / "set", layout=layout))
    assert card.names == list(NAMES)
    assert len(card.split("train").images) == 8 and len(card.split("val").images) == 4
    assert len(card.split("test").images) == 4            # val <-> test alias
    assert check_split(card, "train") > 0


def test_a_relative_path_to_an_augment_set_is_not_joined_twice(tmp_path, monkeypatch):
    """`lfd train detector --data sets/x/data.yaml` from the set's parent folder (its --help example)."""
    write_yolo_set(tmp_path / "sets" / "x", layout="augment")
    monkeypatch.chdir(tmp_path)
    card = load_data_yaml("sets/x/data.yaml")
    assert card.root == (tmp_path / "sets" / "x").resolve() and len(card.split("train").images) == 8


def test_label_path_swaps_the_last_images_folder():
    assert label_path_for(Path("/d/images/x/images/train/a.jpg")) == Path("/d/images/x/labels/train/a.txt")


def test_labels_to_pixels_round_trip(tmp_path):
    f = tmp_path / "a.txt"
    f.write_text("1 0.5 0.25 0.2 0.1\n\n")
    lab = read_labels(f, nc=3)
    np.testing.assert_allclose(lab.xyxy(200, 100), [[80, 20, 120, 30]])
    assert read_labels(tmp_path / "missing.txt", 3).cls.shape == (0,)   # no file: no objects


@pytest.mark.parametrize("line, needle", [
    ("3 0.5 0.5 0.1 0.1", "class id 3 out of range [0, 3)"),
    ("-1 0.5 0.5 0.1 0.1", "class id -1 out of range"),
    ("0.5 0.5 0.5 0.1 0.1", "class id 0.5 out of range"),
    ("0 0.95 0.5 0.2 0.1", "not inside [0, 1]"),
    ("0 0.5 1.2 0.1 0.1", "not inside [0, 1]"),
    ("0 0.5 0.5 0 0.1", "not inside [0, 1]"),
    ("0 0.5 0.5 0.1", "5 numbers"),
    ("0 a 0.5 0.1 0.1", "is not 5 numbers"),
])
def test_bad_label_lines_name_file_and_line(tmp_path, line, needle):
    f = tmp_path / "bad.txt"
    f.write_text(f"0 0.5 0.5 0.1 0.1\n{line}\n")
    with pytest.raises(LfdUserError) as err:
        read_labels(f, nc=3)
    assert f"{f}:2: " in str(err.value) and needle in str(err.value)


def test_bad_label_in_a_set_is_found_before_training(tmp_path):
    data = write_yolo_set(tmp_path / "set")
    bad = data.parent / "labels" / "train" / "000003.txt"
    bad.write_text(bad.read_text() + "7 0.5 0.5 0.1 0.1\n")
    with pytest.raises(LfdUserError, match=rf"{bad}:\d+: class id 7 out of range"):
        check_split(load_data_yaml(data), "train")


def test_missing_folder_names_the_yaml_line(tmp_path):
    data = write_yolo_set(tmp_path / "set")
    data.write_text(data.read_text().replace("val: images/val", "val: images/nowhere"))
    with pytest.raises(LfdUserError, match=rf"{data}:3: 'images/nowhere' resolves to .* does not exist"):
        load_data_yaml(data)


@pytest.mark.parametrize("text, needle", [
    ("train: images/train\n", ":1: no `names`"),
    ("path: /no/such/dir\ntrain: images/train\nnames: [a]\n", ":1: path '/no/such/dir'"),
    ("train: images/train\nnc: 2\nnames: [a]\n", ":2: nc=2 but 1 names"),
])
def test_bad_data_yaml(tmp_path, text, needle):
    f = tmp_path / "data.yaml"
    f.write_text(text)
    with pytest.raises(LfdUserError, match=needle.replace("[", r"\[")):
        load_data_yaml(f)
    with pytest.raises(LfdUserError, match="data.yaml not found"):
        load_data_yaml(tmp_path / "none.yaml")


def test_letterbox_maps_pixels_by_scale_and_pad():
    img = np.zeros((50, 100, 3), np.uint8)
    img[8:13, 18:23] = 255                                     # a 5 px square centred on (20, 10)
    out, scale, (px, py) = letterbox(img, 64, pad_value=0)
    assert out.shape == (64, 64, 3) and scale == pytest.approx(0.64) and (px, py) == (0, 16)
    ys, xs = np.nonzero(out[..., 0] > 0)
    w = out[ys, xs, 0].astype(float)
    # the centroid moves like a pixel centre: (x + 0.5) * scale - 0.5 + pad
    assert np.average(xs, weights=w) == pytest.approx(20.5 * scale - 0.5 + px, abs=0.3)
    assert np.average(ys, weights=w) == pytest.approx(10.5 * scale - 0.5 + py, abs=0.3)
