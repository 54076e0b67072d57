"""Camera calibration: read from a demo's camera.json, stored in and read back from a dataset.

In a dataset the calibration lives in `meta/lfd_calibration.json` beside lerobot's own
`meta/info.json`:
`{"cameras": {"front": CAL}, "episodes": {"0": {"front": CAL}, ...}}` with
CAL = `{K, width, height, fps, depth_scale, world_from_camera}`; "cameras" is episode 0's, each
episode keeps its own (a camera may move between demos).

    from lfd.datasets.calibration import read_dataset_calibration
    cal = read_dataset_calibration("datasets/pour", episode=3)["front"]; print(cal.K)
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfd.errors import LfdUserError

CALIBRATION_FILE = "meta/lfd_calibration.json"


@dataclass(frozen=True)
class Calibration:
    K: np.ndarray                   # (3, 3) OpenCV intrinsics, pixels
    width: int
    height: int
    fps: float
    depth_scale: float | None       # metres per depth unit; None without depth
    world_from_camera: np.ndarray   # (4, 4), OpenCV camera frame in the world

    def to_json(self) -> dict:
        return {"K": self.K.tolist(), "width": self.width, "height": self.height, "fps": self.fps,
                "depth_scale": self.depth_scale, "world_from_camera": self.world_from_camera.tolist()}

    @classmethod
    def from_json(cls, d: dict, where: str) -> "Calibration":
        def need(key):
            if key not in d:
                raise LfdUserError(f"{where}: missing field '{key}'; see datasets/README.md (camera.json)")
            return d[key]

        K = np.asarray(need("K"), float)
        if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
            raise LfdUserError(f"{where}: field 'K' must be a 3x3 matrix with positive focal lengths")
        T = np.asarray(d.get("world_from_camera", np.eye(4)), float)
        if T.shape != (4, 4) or not np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-4):
            raise LfdUserError(f"{where}: field 'world_from_camera' must be a rigid 4x4 transform")
        w, h, fps = int(need("width")), int(need("height")), float(need("fps"))
        if w <= 0 or h <= 0 or fps <= 0:
            raise LfdUserError(f"{where}: width, height and fps must be positive")
        scale = d.get("depth_scale")
        return cls(K, w, h, fps, None if scale is None else float(scale), T)


def read_camera_json(path: str | Path) -> Calibration:
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise LfdUserError(f"{path}: not found; a demo folder needs camera.json (datasets/README.md)") from None
    except json.JSONDecodeError as exc:
        raise LfdUserError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    return Calibration.from_json(data, str(path))


def write_dataset_calibration(root: str | Path, episodes: list[dict[str, Calibration]]) -> None:
    """One {camera: Calibration} per episode, in episode order."""
    path = Path(root) / CALIBRATION_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    as_json = [{k: c.to_json() for k, c in cams.items()} for cams in episodes]
    doc = {"cameras": as_json[0] if as_json else {}, "episodes": {str(i): c for i, c in enumerate(as_json)}}
    path.write_text(json.dumps(doc, indent=1) + "\n")


def read_dataset_calibration(root: str | Path, episode: int | None = None) -> dict[str, Calibration]:
    path = Path(root) / CALIBRATION_FILE
    if not path.is_file():
        raise LfdUserError(f"{path}: no calibration in this dataset; build it with `lfd dataset build`")
    data = json.loads(path.read_text())
    cams = data["cameras"] if episode is None else data["episodes"].get(str(episode))
    if cams is None:
        raise LfdUserError(f"{path}: no calibration for episode {episode}")
    return {k: Calibration.from_json(v, f"{path}:{k}") for k, v in cams.items()}
