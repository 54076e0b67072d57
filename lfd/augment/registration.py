"""Object registration: the one-shot inputs (seed 003 §3.1) as a small YAML file plus images.

    # objects.yaml -- paths are relative to this file
    background: background.png        # the empty workspace; the camera of every object image
    workspace: [30, 22, 610, 458]     # x0 y0 x1 y1 px where objects may be placed (default: the image)
    grasp_tolerance_px: 3             # a grasp centre this close outside the mask is moved onto it
    objects:                          # the order is the class order (YOLO class ids 0, 1, ...)
      - name: nut
        image: nut.png                # the object alone on the workspace, same camera
        grasp: [320.0, 240.0, 24.8, -1.5708]   # X, Y, M, A: px, px, px, rad (lfd.perception.grasp)
      - name: pen
        image: pen.png
        tips: [[320.0, 246.6], [320.0, 233.4]] # or: thumb tip, index tip (px)
      - name: spoon
        image: spoon.png
        hand_photo: spoon_hand.jpg    # or: a hand holding it (same camera) -> MediaPipe tips 4 and 8
        background: background2.png   # optional: this object's own empty-workspace image
        truth_mask: spoon_truth.png   # optional, sims only: the true mask, for `lfd augment check`

    >>> from lfd.augment.registration import load_registration, prepare_objects
    >>> reg = load_registration("objects.yaml")
    >>> objs = prepare_objects(reg)           # masks, cut-outs and grasps, every input checked

Pixels: continuous coordinates, origin at the top-left corner of the image (pixel (i, j) covers
[i, i+1) x [j, j+1)), as lfd.perception.grasp and MediaPipe.  Names become folder names, so they
are letters, digits, '_' and '-'.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfd.augment.config import SubtractConfig
from lfd.config import from_dict
from lfd.errors import LfdUserError

NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]*$")


@dataclass(frozen=True)
class ObjectEntry:
    name: str
    image: str
    grasp: tuple[float, ...] | None = None
    tips: tuple[tuple[float, float], ...] | None = None
    hand_photo: str | None = None
    background: str | None = None
    truth_mask: str | None = None

    def __post_init__(self) -> None:
        if not NAME.match(str(self.name)):
            raise ValueError(f"name {self.name!r}: use letters, digits, '_' and '-' (it names folders)")
        given = [k for k in ("grasp", "tips", "hand_photo") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"object '{self.name}': give exactly one of grasp, tips, hand_photo (got "
                             f"{given or 'none'})")
        if self.grasp is not None and (len(self.grasp) != 4 or not np.all(np.isfinite(self.grasp))):
            raise ValueError(f"object '{self.name}': grasp must be 4 finite numbers X, Y, M, A")
        if self.tips is not None and np.shape(self.tips) != (2, 2):
            raise ValueError(f"object '{self.name}': tips must be [[thumb_x, thumb_y], [index_x, index_y]]")


@dataclass(frozen=True)
class Registration:
    objects: tuple[ObjectEntry, ...]
    background: str | None = None
    workspace: tuple[int, int, int, int] | None = None
    grasp_tolerance_px: float = 3.0
    root: Path = field(default=Path("."), compare=False)
    source: str = "registration"

    def path(self, rel: str) -> Path:
        return (self.root / rel).resolve()

    @property
    def names(self) -> list[str]:
        return [o.name for o in self.objects]


def load_registration(path: str | Path) -> Registration:
    """Read and check the YAML (keys, names); images are read by `prepare_objects`."""
    from lfd.config.base import read_yaml

    path = Path(path)
    if not path.is_file():
        raise LfdUserError(f"{path}: registration file not found; pass the objects YAML "
                           "(e.g. written by `lfd augment render-defaults`)")
    data = read_yaml(path) or {}
    raw = data.pop("objects", None) if isinstance(data, dict) else None
    if not raw or not isinstance(raw, list):
        raise LfdUserError(f"{path}: needs a non-empty 'objects' list; see lfd/augment/registration.py")
    entries = tuple(from_dict(ObjectEntry, o, where=f"{path}: objects[{i}]") for i, o in enumerate(raw))
    for key in ("root", "source"):  # runtime fields, not file keys
        if key in data:
            raise LfdUserError(f"{path}: unknown key '{key}' (known: background, workspace, grasp_tolerance_px, objects)")
    reg = from_dict(Registration, {**data, "objects": entries}, where=str(path))
    dup = sorted({n for n in reg.names if reg.names.count(n) > 1})
    if dup:
        raise LfdUserError(f"{path}: object names {dup} appear twice; give every object its own name")
    missing = [o.name for o in entries if o.background is None] if reg.background is None else []
    if missing:
        raise LfdUserError(f"{path}: objects {missing} have no background; add a top-level 'background'")
    return Registration(entries, reg.background, reg.workspace, reg.grasp_tolerance_px, path.parent.resolve(), str(path))


# --- preparation: images -> masks, cut-outs, grasps -------------------------------------------------

@dataclass
class ObjectModel:
    """One registered object, ready for the generator."""
    name: str
    class_id: int
    rgba: np.ndarray                 # (h, w, 4) uint8 cut-out over the mask's box
    origin: tuple[int, int]          # the cut-out's top-left in the object image, px
    tips: np.ndarray                 # (2, 2) thumb, index in cut-out coordinates (corner origin)
    mask: np.ndarray                 # (H, W) bool in the object image
    info: dict                       # subtraction threshold, grasp source, snapping


@dataclass
class PreparedObjects:
    background: np.ndarray           # (H, W, 3) uint8 RGB (BGR if `bgr`): the canvas of every image
    region: tuple[int, int, int, int]
    objects: list[ObjectModel]
    registration: Registration
    bgr: bool = False                # True: background and cut-outs hold BGR (OpenCV's order)

    @property
    def names(self) -> list[str]:
        return [o.name for o in self.objects]

    def for_workers(self) -> PreparedObjects:
        """A BGR copy without the full-image masks: what each worker process needs, no more.

        BGR because every image ends in cv2.imencode, which expects it (one conversion saved per image).
        """
        import dataclasses

        objs = [dataclasses.replace(o, rgba=np.ascontiguousarray(o.rgba[..., [2, 1, 0, 3]]),
                                    mask=np.zeros((1, 1), bool)) for o in self.objects]
        return dataclasses.replace(self, background=np.ascontiguousarray(self.background[..., ::-1]),
                                   objects=objs, bgr=True)


def _fail(reg: Registration, name: str, problem: str) -> LfdUserError:
    return LfdUserError(f"{reg.source}: object '{name}': {problem}")


def read_rgb(path: Path, what: str) -> np.ndarray:
    import cv2

    if not path.is_file():
        raise LfdUserError(f"{path}: {what} not found; fix the path (relative to the registration file)")
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise LfdUserError(f"{path}: {what} is not a readable image; save it as PNG or JPEG")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _region(reg: Registration, shape: tuple[int, ...]) -> tuple[int, int, int, int]:
    h, w = shape[:2]
    if reg.workspace is None:
        return 0, 0, w, h
    try:
        x0, y0, x1, y1 = (int(v) for v in reg.workspace)
    except (TypeError, ValueError):
        raise LfdUserError(f"{reg.source}: workspace {reg.workspace!r}: give four integers x0 y0 x1 y1") from None
    if not (0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h):
        raise LfdUserError(f"{reg.source}: workspace {[x0, y0, x1, y1]} does not lie inside the "
                           f"{w}x{h} background; use 0 <= x0 < x1 <= {w}, 0 <= y0 < y1 <= {h}")
    return x0, y0, x1, y1


def _same_size(reg: Registration, name: str, what: str, img: np.ndarray, bg: np.ndarray) -> None:
    if img.shape != bg.shape:
        raise _fail(reg, name, f"its {what} is {img.shape[1]}x{img.shape[0]} but the background is "
                               f"{bg.shape[1]}x{bg.shape[0]}; take both with the same camera and resolution")


def _hand_tips(reg: Registration, entry: ObjectEntry, bg: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Thumb and index tips of the hand in the hand photo whose grasp centre is nearest the mask."""
    from lfd.perception.grasp import THUMB_TIP, INDEX_TIP
    from lfd.perception.hands import detect_image

    path = reg.path(entry.hand_photo)
    _same_size(reg, entry.name, f"hand photo {entry.hand_photo}", read_rgb(path, "hand photo"), bg)
    track = detect_image(path)
    hands = [track.keypoints_px[0, s] for s in range(track.num_hands) if track.present[0, s]]
    if not hands:
        raise _fail(reg, entry.name, f"no hand found in {entry.hand_photo}; photograph the hand holding the "
                                     "object larger or brighter, or give 'grasp' / 'tips' directly")
    ys, xs = np.nonzero(mask)
    centre = np.array([xs.mean() + 0.5, ys.mean() + 0.5])
    kp = min(hands, key=lambda k: float(np.linalg.norm(0.5 * (k[THUMB_TIP] + k[INDEX_TIP]) - centre)))
    return np.stack([kp[THUMB_TIP], kp[INDEX_TIP]])


def _entry_tips(reg: Registration, entry: ObjectEntry, bg: np.ndarray, mask: np.ndarray) -> np.ndarray:
    from lfd.perception.grasp import grasp_to_tips

    if entry.grasp is not None:
        thumb, index = grasp_to_tips(np.asarray(entry.grasp, float))
        return np.stack([thumb, index])
    if entry.tips is not None:
        return np.asarray(entry.tips, float)
    return _hand_tips(reg, entry, bg, mask)


def _check_grasp(reg: Registration, name: str, tips: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, float]:
    """Tips whose centre lies on a mask pixel: moved there (by at most the tolerance), or an error."""
    import cv2

    centre = tips.mean(axis=0)
    h, w = mask.shape
    dist = cv2.distanceTransform((~mask).astype(np.uint8), cv2.DIST_L2, 5)  # px to the nearest mask pixel
    i, j = int(np.floor(centre[1])), int(np.floor(centre[0]))
    d = float(dist[i, j]) if 0 <= i < h and 0 <= j < w else float("inf")
    if d > reg.grasp_tolerance_px:
        where = f"{d:.1f} px outside" if np.isfinite(d) else "outside the image, and so outside"
        raise _fail(reg, name, f"the grasp centre ({centre[0]:.1f}, {centre[1]:.1f}) px is {where} the object's "
                               f"mask (tolerance {reg.grasp_tolerance_px} px); fix the grasp or the images")
    if d == 0:
        return tips, 0.0
    ys, xs = np.nonzero(mask)
    k = int(np.argmin((xs + 0.5 - centre[0]) ** 2 + (ys + 0.5 - centre[1]) ** 2))
    shift = np.array([xs[k] + 0.5, ys[k] + 0.5]) - centre
    return tips + shift, float(np.hypot(*shift))


def _prepare_one(reg: Registration, k: int, entry: ObjectEntry, bg_default: np.ndarray,
                 cfg: SubtractConfig) -> ObjectModel:
    from lfd.augment.subtract import EmptyMask, cut_out, object_mask

    img = read_rgb(reg.path(entry.image), f"image of object '{entry.name}'")
    bg = bg_default if entry.background is None else read_rgb(reg.path(entry.background), "background")
    _same_size(reg, entry.name, f"image {entry.image}", img, bg)
    _same_size(reg, entry.name, "background", bg, bg_default)
    try:
        mask, info = object_mask(bg, img, cfg)
    except EmptyMask as exc:
        raise _fail(reg, entry.name, f"empty mask: {exc}; the object image must show the object on the "
                                     "workspace, the background the same view without it") from None
    tips, snapped = _check_grasp(reg, entry.name, _entry_tips(reg, entry, bg, mask), mask)
    if not np.all(np.isfinite(tips)) or np.linalg.norm(tips[1] - tips[0]) <= 0:
        raise _fail(reg, entry.name, "the grasp's two tips coincide (M = 0); give two distinct fingertips")
    cut = cut_out(img, mask)
    source = "grasp" if entry.grasp is not None else "tips" if entry.tips is not None else "hand_photo"
    info = {**info, "grasp_source": source, "grasp_snapped_px": round(snapped, 3)}
    return ObjectModel(entry.name, k, cut.rgba, cut.origin, cut.to_patch(tips), mask, info)


def prepare_objects(reg: Registration, cfg: SubtractConfig = SubtractConfig()) -> PreparedObjects:
    """Read every image, subtract, resolve every grasp; any bad input raises naming the object."""
    first = reg.background or reg.objects[0].background
    bg = read_rgb(reg.path(first), "background")
    region = _region(reg, bg.shape)
    objects = [_prepare_one(reg, k, e, bg, cfg) for k, e in enumerate(reg.objects)]
    return PreparedObjects(bg, region, objects, reg)


# --- writing (render-defaults) --------------------------------------------------------------------

def write_registration(out: Path, background: np.ndarray, objects: dict[str, dict],
                       workspace: tuple[int, int, int, int] | None, header: str = "") -> Path:
    """Write background.png, <name>.png (+ <name>_truth.png) and objects.yaml into the folder `out`.

    `objects`: name -> {"rgb": (H, W, 3) uint8, "tips": (2, 2) px, "truth_mask": (H, W) bool or None}.
    The grasp is written as `tips`, rounded to 1/1000 px.
    """
    import cv2
    import yaml

    out.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(out / "background.png"), cv2.cvtColor(background, cv2.COLOR_RGB2BGR))
    entries = []
    for name, o in objects.items():
        cv2.imwrite(str(out / f"{name}.png"), cv2.cvtColor(o["rgb"], cv2.COLOR_RGB2BGR))
        e = {"name": name, "image": f"{name}.png",
             "tips": [[round(float(v), 3) for v in p] for p in np.asarray(o["tips"], float)]}
        if o.get("truth_mask") is not None:
            cv2.imwrite(str(out / f"{name}_truth.png"), o["truth_mask"].astype(np.uint8) * 255)
            e["truth_mask"] = f"{name}_truth.png"
        entries.append(e)
    doc = {"background": "background.png", "workspace": list(workspace) if workspace else None, "objects": entries}
    text = yaml.safe_dump({k: v for k, v in doc.items() if v is not None}, sort_keys=False, default_flow_style=None)
    path = out / "objects.yaml"
    path.write_text(header + text)
    return path


def read_truth_mask(reg: Registration, entry: ObjectEntry) -> np.ndarray | None:
    import cv2

    if entry.truth_mask is None:
        return None
    m = cv2.imread(str(reg.path(entry.truth_mask)), cv2.IMREAD_GRAYSCALE)
    if m is None:
        raise LfdUserError(f"{reg.path(entry.truth_mask)}: truth mask of '{entry.name}' not readable")
    return m > 127
