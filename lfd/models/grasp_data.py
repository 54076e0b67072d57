"""Read the per-object grasp crops of an `lfd augment` set into tensors for the grasp regressors.

    >>> from lfd.models.grasp_data import list_objects, load_crops           # doctest: +SKIP
    >>> list_objects("/work/gen/oneshot9")                                    # doctest: +SKIP
    ['nut', 'pen', 'eraser', ...]
    >>> crops = load_crops("/work/gen/oneshot9", "pen", "train", size=64)     # doctest: +SKIP
    >>> crops.images.shape, crops.grasps.shape, crops.crop_size               # doctest: +SKIP
    (torch.Size([2000, 3, 64, 64]), torch.Size([2000, 4]), (128, 128))

The layout read (written by lfd/augment/generate.py, documented in lfd/augment/__init__.py):

    SET/manifest.json                        {"format": "lfd.augment", "classes": [...], ...}
    SET/crops/<split>/<object>/<file>        square RGB crops (jpg or png), all the same size
    SET/crops/<split>/<object>/labels.csv    file, image, X, Y, M, A, crop_x0, crop_y0, crop_side

X, Y, M are crop pixels (continuous, origin at the crop's top-left corner), A radians
(lfd.perception.grasp).  Splits are `train` and `test`.  Images are decoded with torchvision and
resized once (bilinear, antialiased) to the network input size; the labels stay in crop pixels.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path

import torch

from lfd.errors import LfdUserError

LABELS = "labels.csv"
GRASP_FIELDS = ("X", "Y", "M", "A")


@dataclass(frozen=True)
class CropSet:
    images: torch.Tensor          # (N, 3, S, S) uint8 RGB at the network input size
    grasps: torch.Tensor          # (N, 4) float64 X, Y, M (crop px), A (rad)
    files: tuple[str, ...]        # crop file names, in row order of labels.csv
    crop_size: tuple[int, int]    # (W, H) of the crops on disk, the pixels of `grasps`

    def __len__(self) -> int:
        return len(self.files)


def crops_dir(root: str | Path) -> Path:
    root = Path(root)
    if not root.is_dir():
        raise LfdUserError(f"{root}: data folder not found; pass the folder `lfd augment` wrote")
    if not (root / "crops").is_dir():
        raise LfdUserError(f"{root}: no crops/ folder, so no grasp crops or labels; pass a set written "
                           "by `lfd augment` (it writes crops/<split>/<object>/labels.csv)")
    return root / "crops"


def list_objects(root: str | Path) -> list[str]:
    """Object classes with training crops, in the manifest's class order where there is one."""
    base = crops_dir(root) / "train"
    found = sorted(p.name for p in base.iterdir() if p.is_dir()) if base.is_dir() else []
    manifest = Path(root) / "manifest.json"
    if manifest.is_file():
        order = json.loads(manifest.read_text()).get("classes", [])
        found = [n for n in order if n in found] + [n for n in found if n not in order]
    if not found:
        raise LfdUserError(f"{base}: no object folders with training crops; regenerate the set with `lfd augment`")
    return found


def has_split(root: str | Path, name: str, split: str) -> bool:
    return (crops_dir(root) / split / name / LABELS).is_file()


def _rows(folder: Path) -> list[dict]:
    path = folder / LABELS
    if not path.is_file():
        raise LfdUserError(f"{path}: no grasp labels for these crops; regenerate the set with `lfd augment`")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in ("file", *GRASP_FIELDS) if c not in (reader.fieldnames or [])]
        if missing:
            raise LfdUserError(f"{path}: no column {', '.join(missing)}; expected file, X, Y, M, A (crop px, rad)")
        rows = list(reader)
    if not rows:
        raise LfdUserError(f"{path}: no labelled crops; the object never appeared in this split")
    return rows


def _grasp(row: dict, path: Path, line: int) -> list[float]:
    try:
        g = [float(row[c]) for c in GRASP_FIELDS]
    except (TypeError, ValueError):
        raise LfdUserError(f"{path}: line {line} ({row.get('file')}): a grasp value is not a number; "
                           "fix or drop that row") from None
    bad = [c for c, v in zip(GRASP_FIELDS, g) if not math.isfinite(v)]
    if bad:
        raise LfdUserError(f"{path}: line {line} ({row.get('file')}): {', '.join(bad)} is NaN or infinite; "
                           "fix or drop that row")
    return g


def _image(path: Path) -> torch.Tensor:
    from torchvision.io import ImageReadMode, decode_image

    if not path.is_file():
        raise LfdUserError(f"{path}: crop listed in labels.csv is missing; regenerate the set")
    try:
        return decode_image(str(path), mode=ImageReadMode.RGB)          # (3, H, W) uint8
    except RuntimeError as exc:
        raise LfdUserError(f"{path}: cannot decode the crop ({exc}); regenerate the set") from None


def resize_uint8(images: torch.Tensor, size: int) -> torch.Tensor:
    """(N, 3, H, W) uint8 -> (N, 3, size, size) uint8, bilinear with antialiasing."""
    if images.shape[-2:] == (size, size):
        return images
    x = torch.nn.functional.interpolate(images.float(), size=(size, size), mode="bilinear",
                                        antialias=True, align_corners=False)
    return x.round().clamp(0, 255).to(torch.uint8)


def load_crops(root: str | Path, name: str, split: str, size: int, max_crops: int | None = None) -> CropSet:
    """The crops of object `name` in `split`, resized to size x size, with their grasps (crop px, rad)."""
    folder = crops_dir(root) / split / name
    if not folder.is_dir():
        known = ", ".join(list_objects(root))
        raise LfdUserError(f"{folder}: no crops of object '{name}' in split '{split}'; objects: {known}")
    rows = _rows(folder)[:max_crops]
    grasps = torch.tensor([_grasp(r, folder / LABELS, i + 2) for i, r in enumerate(rows)], dtype=torch.float64)
    images, shape = [], None
    for r in rows:
        img = _image(folder / r["file"])
        if shape is None:
            shape = img.shape
        elif img.shape != shape:
            raise LfdUserError(f"{folder / r['file']}: {img.shape[2]}x{img.shape[1]} px, but the first crop is "
                               f"{shape[2]}x{shape[1]}; all crops of a set must have one size")
        images.append(resize_uint8(img[None], size))
    return CropSet(torch.cat(images), grasps, tuple(r["file"] for r in rows), (int(shape[2]), int(shape[1])))
