"""Contact sheet of an augmented set: boxes, class names and grasp arrows drawn on its images.

    from lfd.augment.preview import contact_sheet
    contact_sheet("out/set", "sheet.png", split="train", n=12, columns=4)

The arrow runs from the thumb tip to the index tip (the grasp's A points along it); the ring marks
the grasp centre (X, Y).  Drawn from the files on disk (labels/, grasps/), so the sheet checks what
a trainer will read, not what the generator meant to write.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from lfd.errors import LfdUserError

PALETTE = [(230, 25, 75), (60, 180, 75), (255, 225, 25), (0, 130, 200), (245, 130, 48), (145, 30, 180),
           (70, 240, 240), (240, 50, 230), (210, 245, 60), (0, 128, 128), (170, 110, 40), (128, 0, 0),
           (0, 0, 128), (128, 128, 0)]


def _grasps(root: Path, split: str) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    with open(root / "grasps" / f"{split}.csv", newline="") as f:
        for row in csv.DictReader(f):
            out.setdefault(row["image"], []).append(row)
    return out


def _yolo_boxes(path: Path, w: int, h: int) -> list[tuple[int, tuple[int, int, int, int]]]:
    boxes = []
    for line in path.read_text().splitlines():
        c, cx, cy, bw, bh = line.split()
        cx, cy, bw, bh = float(cx) * w, float(cy) * h, float(bw) * w, float(bh) * h
        boxes.append((int(c), (round(cx - bw / 2), round(cy - bh / 2), round(cx + bw / 2), round(cy + bh / 2))))
    return boxes


def draw_labels(bgr: np.ndarray, boxes, grasps: list[dict], names: list[str]) -> np.ndarray:
    """Boxes with names (from YOLO labels) and grasp arrows (from grasps/<split>.csv) on a BGR image."""
    import cv2

    img = bgr.copy()
    for c, (x0, y0, x1, y1) in boxes:
        col = PALETTE[c % len(PALETTE)][::-1]
        cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), col, 1)
        cv2.putText(img, names[c], (x0, max(10, y0 - 3)), cv2.FONT_HERSHEY_SIMPLEX, 0.4, col, 1, cv2.LINE_AA)
    for g in grasps:
        t = (float(g["thumb_x"]) - 0.5, float(g["thumb_y"]) - 0.5)   # corner origin -> OpenCV pixel centres
        i = (float(g["index_x"]) - 0.5, float(g["index_y"]) - 0.5)
        c = (float(g["X"]) - 0.5, float(g["Y"]) - 0.5)
        sub = lambda p: (int(round(p[0] * 16)), int(round(p[1] * 16)))  # noqa: E731 - 1/16 px drawing
        cv2.arrowedLine(img, sub(t), sub(i), (255, 255, 255), 1, cv2.LINE_AA, shift=4, tipLength=0.3)
        cv2.circle(img, sub(c), 3 * 16, (0, 0, 0), 1, cv2.LINE_AA, shift=4)
    return img


def contact_sheet(root: str | Path, out: str | Path, split: str = "train", n: int = 12, columns: int = 4,
                  width: int = 480) -> Path:
    """Draw the first `n` images of `split` in a grid of `columns`, each scaled to `width` px."""
    import cv2

    root, out = Path(root), Path(out)
    manifest = root / "manifest.json"
    if not manifest.is_file():
        raise LfdUserError(f"{root}: not an augmented set (no manifest.json); pass the --out of `lfd augment generate`")
    names = json.loads(manifest.read_text())["classes"]
    images = sorted((root / "images" / split).glob("*.*"))[:n]
    if not images:
        raise LfdUserError(f"{root}: split '{split}' has no images; choose train or test")
    grasps = _grasps(root, split)
    tiles = []
    for path in images:
        bgr = cv2.imread(str(path))
        h, w = bgr.shape[:2]
        boxes = _yolo_boxes(root / "labels" / split / f"{path.stem}.txt", w, h)
        tile = draw_labels(bgr, boxes, grasps.get(path.stem, []), names)
        cv2.putText(tile, f"{split}/{path.name}", (6, h - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
        tiles.append(cv2.resize(tile, (width, round(h * width / w)), interpolation=cv2.INTER_AREA))
    while len(tiles) % columns:
        tiles.append(np.zeros_like(tiles[0]))
    sheet = np.vstack([np.hstack(tiles[r:r + columns]) for r in range(0, len(tiles), columns)])
    out.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(out), sheet)
    return out
