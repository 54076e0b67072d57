"""Label formats of an augmented set (the folder layout is in lfd/augment/__init__.py).

    from lfd.augment.writers import yolo_line
    yolo_line(2, (100, 50, 160, 80), 640, 480)   # '2 0.203125 0.135417 0.093750 0.062500'

All pixel values are continuous coordinates with the origin at the image's top-left corner.  Crops
are cut by lfd.geometry.crop.
"""

from __future__ import annotations

GRASP_COLUMNS = ("image", "object", "class", "X", "Y", "M", "A", "thumb_x", "thumb_y", "index_x", "index_y",
                 "box_x0", "box_y0", "box_x1", "box_y1")
CROP_COLUMNS = ("file", "image", "X", "Y", "M", "A", "crop_x0", "crop_y0", "crop_side")


def px(v: float) -> str:
    return f"{v:.4f}"


def rad(v: float) -> str:
    return f"{v:.6f}"


def yolo_line(class_id: int, box: tuple[int, int, int, int], width: int, height: int) -> str:
    """`class cx cy w h`, normalised by the image size (ultralytics' detection format)."""
    x0, y0, x1, y1 = box
    return (f"{class_id} {(x0 + x1) / 2 / width:.6f} {(y0 + y1) / 2 / height:.6f} "
            f"{(x1 - x0) / width:.6f} {(y1 - y0) / height:.6f}")


def data_yaml(names: list[str], made_by: str = "lfd augment (lfd/augment/__init__.py documents all files)") -> str:
    """ultralytics' dataset card.  No `path:` key: ultralytics then takes the folder of data.yaml,
    so the set can move (pass data.yaml by its absolute path)."""
    lines = [f"# ultralytics detection dataset: {made_by}",
             "train: images/train", "val: images/test", "test: images/test", f"nc: {len(names)}", "names:"]
    return "\n".join(lines + [f"  {i}: {n}" for i, n in enumerate(names)]) + "\n"


def csv_text(columns: tuple[str, ...], rows: list[list[str]]) -> str:
    return "\n".join([",".join(columns)] + [",".join(r) for r in rows]) + "\n"
