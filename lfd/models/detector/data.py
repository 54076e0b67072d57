"""YOLO-format datasets: `data.yaml` + images/ + `class cx cy w h` labels, validated line by line.

    >>> from lfd.models.detector.data import load_data_yaml
    >>> card = load_data_yaml("datasets/coco8/data.yaml")        # doctest: +SKIP
    >>> card.names, len(card.split("train").images)              # doctest: +SKIP
    (['person', ...], 4)

Both layouts seen in the wild are read: ultralytics' (`path`, `train`, `val`, `test`, `names` as a
list or an {id: name} mapping; labels found by swapping the last `images` folder for `labels`) and
`lfd augment`'s (`images/{train,test}`).  A split may name a folder, a list of folders, or a .txt
file listing images.  Every label line is checked: 5 numbers, an integer class id in [0, nc), centre
and size in [0, 1] and the box inside the image (to a 1e-3 tolerance for rounding); an error names
`<file>:<line>`.  Boxes are returned in pixels, xyxy.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfd.errors import LfdUserError

IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".bmp", ".webp", ".tif", ".tiff")
EDGE_TOL = 1e-3   # labels written with 6 decimals may overshoot [0, 1] by rounding


@dataclass(frozen=True)
class Labels:
    """One image's ground truth: class ids (N,) and normalised cx, cy, w, h (N, 4)."""
    cls: np.ndarray
    cxcywh: np.ndarray

    def xyxy(self, width: int, height: int) -> np.ndarray:
        """(N, 4) pixel boxes x1, y1, x2, y2."""
        c = self.cxcywh
        scale = np.array([width, height, width, height], dtype=np.float64)
        return np.stack([c[:, 0] - c[:, 2] / 2, c[:, 1] - c[:, 3] / 2,
                         c[:, 0] + c[:, 2] / 2, c[:, 1] + c[:, 3] / 2], axis=1) * scale


@dataclass(frozen=True)
class Split:
    name: str
    images: list[Path]

    def label_path(self, image: Path) -> Path:
        return label_path_for(image)


@dataclass(frozen=True)
class DataCard:
    """A parsed data.yaml: where it is, its class names and its splits."""
    yaml_path: Path
    root: Path
    names: list[str]
    splits: dict[str, Split]

    @property
    def nc(self) -> int:
        return len(self.names)

    def split(self, name: str) -> Split:
        """`name` or its usual alias (val <-> test), else a clear error."""
        for key in (name, {"val": "test", "test": "val"}.get(name, name)):
            if key in self.splits:
                return self.splits[key]
        raise LfdUserError(f"{self.yaml_path}: no '{name}' split; add `{name}: images/{name}` "
                           f"(it has: {', '.join(self.splits) or 'none'})")


def label_path_for(image: Path) -> Path:
    """images/<split>/x.jpg -> labels/<split>/x.txt (the last 'images' folder is swapped)."""
    parts = list(image.parts)
    for i in range(len(parts) - 2, -1, -1):
        if parts[i] == "images":
            parts[i] = "labels"
            return Path(*parts).with_suffix(".txt")
    return image.with_suffix(".txt")   # labels beside the image: a flat layout


def _yaml_line(text: str, key: str) -> int:
    """1-based line of `key:` in the YAML text, for error messages (1 if not found)."""
    for i, line in enumerate(text.splitlines(), 1):
        if line.lstrip().startswith(f"{key}:"):
            return i
    return 1


def _parse_names(raw, where: str) -> list[str]:
    if isinstance(raw, dict):
        ids = sorted(int(k) for k in raw)
        if ids != list(range(len(ids))):
            raise LfdUserError(f"{where}: names ids {ids} are not 0..{len(ids) - 1}; number classes from 0")
        return [str(raw[k] if k in raw else raw[str(k)]) for k in ids]
    if isinstance(raw, list) and raw:
        return [str(n) for n in raw]
    raise LfdUserError(f"{where}: `names` must be a non-empty list or an {{id: name}} mapping")


def _list_images(entry: str, root: Path, where: str) -> list[Path]:
    target = Path(entry) if Path(entry).is_absolute() else root / entry
    if target.is_file() and target.suffix == ".txt":
        lines = [ln.strip() for ln in target.read_text().splitlines() if ln.strip()]
        return [Path(ln) if Path(ln).is_absolute() else (target.parent / ln).resolve() for ln in lines]
    if not target.is_dir():
        raise LfdUserError(f"{where}: '{entry}' resolves to {target}, which does not exist; "
                           "fix `path:` or the split entry, or generate the data first")
    images = sorted(p for p in target.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES)
    if not images:
        raise LfdUserError(f"{where}: {target} holds no images ({', '.join(IMAGE_SUFFIXES)})")
    return images


def load_data_yaml(path: str | Path) -> DataCard:
    """Parse and check a data.yaml; folders must exist (labels are checked when read)."""
    from lfd.config.base import read_yaml

    path = Path(path)
    if not path.is_file():
        raise LfdUserError(f"{path}: data.yaml not found; pass --data pointing at a YOLO data.yaml")
    raw = read_yaml(path) or {}
    text = path.read_text()
    if not isinstance(raw, dict):
        raise LfdUserError(f"{path}:1: expected a mapping with names and train/val/test")
    if "names" not in raw:
        raise LfdUserError(f"{path}:1: no `names`; list the class names (id order)")
    names = _parse_names(raw["names"], f"{path}:{_yaml_line(text, 'names')}")
    if "nc" in raw and int(raw["nc"]) != len(names):
        raise LfdUserError(f"{path}:{_yaml_line(text, 'nc')}: nc={raw['nc']} but {len(names)} names; make them agree")
    # no `path:` key: the folder of data.yaml (ultralytics' rule); a relative one is relative to it
    root = Path(raw["path"]) if raw.get("path") else Path(".")
    root = root if root.is_absolute() else (path.parent / root).resolve()
    if not root.is_dir():
        raise LfdUserError(f"{path}:{_yaml_line(text, 'path')}: path '{raw.get('path')}' -> {root} does not exist")
    splits = {}
    for key in ("train", "val", "test"):
        entry = raw.get(key)
        if not entry:
            continue
        where = f"{path}:{_yaml_line(text, key)}"
        entries = entry if isinstance(entry, list) else [entry]
        splits[key] = Split(key, [im for e in entries for im in _list_images(str(e), root, where)])
    if not splits:
        raise LfdUserError(f"{path}:1: no train/val/test entries; add e.g. `train: images/train`")
    return DataCard(path, root, names, splits)


def read_labels(label_file: Path, nc: int) -> Labels:
    """Parse one label file; a missing file means an image with no objects (YOLO convention)."""
    if not label_file.is_file():
        return Labels(np.zeros(0, np.int64), np.zeros((0, 4), np.float64))
    cls, boxes = [], []
    for lineno, line in enumerate(label_file.read_text().splitlines(), 1):
        if not line.strip():
            continue
        c, box = _parse_label_line(line, nc, f"{label_file}:{lineno}")
        cls.append(c)
        boxes.append(box)
    return Labels(np.array(cls, np.int64), np.array(boxes, np.float64).reshape(-1, 4))


def _parse_label_line(line: str, nc: int, where: str) -> tuple[int, list[float]]:
    fields = line.split()
    if len(fields) != 5:
        raise LfdUserError(f"{where}: expected 'class cx cy w h' (5 numbers), got {len(fields)} fields; "
                           "segmentation polygons are not supported, convert them to boxes")
    try:
        values = [float(f) for f in fields]
    except ValueError:
        raise LfdUserError(f"{where}: '{line.strip()}' is not 5 numbers") from None
    c = values[0]
    if c != int(c) or not 0 <= c < nc:
        raise LfdUserError(f"{where}: class id {fields[0]} out of range [0, {nc}); "
                           f"data.yaml names {nc} classes, fix the label or add the name")
    cx, cy, w, h = values[1:]
    lo, hi = -EDGE_TOL, 1 + EDGE_TOL
    inside = all(lo <= v <= hi for v in (cx, cy, w, h)) and w > 0 and h > 0
    inside = inside and cx - w / 2 >= lo and cx + w / 2 <= hi and cy - h / 2 >= lo and cy + h / 2 <= hi
    if not inside:
        raise LfdUserError(f"{where}: box cx={cx} cy={cy} w={w} h={h} is not inside [0, 1]; "
                           "labels are normalised by image width/height, clip the box to the image")
    return int(c), [cx, cy, w, h]


def check_split(card: DataCard, split: str) -> int:
    """Read every label of a split (raises on the first bad line); returns the number of boxes."""
    s = card.split(split)
    return sum(len(read_labels(label_path_for(im), card.nc).cls) for im in s.images)


def read_image(path: Path) -> np.ndarray:
    """BGR uint8 (H, W, 3); a clear error for a missing or unreadable file."""
    import cv2

    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise LfdUserError(f"{path}: cannot read the image (missing or not an image file)")
    return img


def letterbox(img: np.ndarray, size: int | tuple[int, int], pad_value: int = 114) -> tuple[np.ndarray, float, tuple[int, int]]:
    """Fit inside `size` (an int: square; else (width, height)) keeping the aspect, pad the rest, centred.

    Returns the image, the scale and (pad_x, pad_y).

    A pixel (x, y) of the original maps to (x * scale + pad_x, y * scale + pad_y).
    """
    import cv2

    h, w = img.shape[:2]
    out_w, out_h = (size, size) if isinstance(size, int) else size
    scale = min(out_w / w, out_h / h)
    nw, nh = max(1, round(w * scale)), max(1, round(h * scale))
    resized = cv2.resize(img, (nw, nh), interpolation=cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR)
    out = np.full((out_h, out_w, 3), pad_value, np.uint8)
    px, py = (out_w - nw) // 2, (out_h - nh) // 2
    out[py:py + nh, px:px + nw] = resized
    return out, scale, (px, py)
