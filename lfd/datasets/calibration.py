"""Camera calibration stored in and read back from a dataset.

The calibration lives in `meta/lfd_calibration.json` beside lerobot's own `meta/info.json`:
`{"cameras": {"front": CAL}, "episodes": {"0": {"front": CAL}, ...}}` with CAL the fields of a demo's
camera.json (`K`, `width`, `height`, `fps`, `depth_scale`, `depth_max`, `world_from_camera`;
datasets/README.md); "cameras" is episode 0's, and each episode keeps its own (a camera may move
between demos).

    from lfd.datasets.calibration import read_dataset_calibration
    cam = read_dataset_calibration("datasets/pour", episode=3)["front"]; print(cam.K)
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from lfd.errors import LfdUserError
from lfd.geometry.camera import Camera
from lfd.perception.frames import camera_from_dict

CALIBRATION_FILE = "meta/lfd_calibration.json"


def camera_to_dict(cam: Camera) -> dict:
    return {"K": cam.K.tolist(), "width": cam.width, "height": cam.height, "fps": cam.fps,
            "depth_scale": cam.depth_scale, "depth_max": None if math.isinf(cam.depth_max) else cam.depth_max,
            "world_from_camera": None if cam.world_from_camera is None else cam.world_from_camera.tolist()}


def write_dataset_calibration(root: str | Path, episodes: list[dict[str, Camera]]) -> None:
    """One {camera name: Camera} per episode, in episode order."""
    path = Path(root) / CALIBRATION_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    as_json = [{k: camera_to_dict(c) for k, c in cams.items()} for cams in episodes]
    doc = {"cameras": as_json[0] if as_json else {}, "episodes": {str(i): c for i, c in enumerate(as_json)}}
    path.write_text(json.dumps(doc, indent=1) + "\n")


def read_dataset_calibration(root: str | Path, episode: int | None = None) -> dict[str, Camera]:
    path = Path(root) / CALIBRATION_FILE
    if not path.is_file():
        raise LfdUserError(f"{path}: no calibration in this dataset; build it with `lfd dataset build`")
    data = json.loads(path.read_text())
    cams = data["cameras"] if episode is None else data["episodes"].get(str(episode))
    if cams is None:
        raise LfdUserError(f"{path}: no calibration for episode {episode}")
    out = {}
    for k, v in cams.items():
        v = {**v, "depth_max": v.get("depth_max") or math.inf}
        out[k] = camera_from_dict({kk: vv for kk, vv in v.items() if vv is not None}, f"{path}:{k}")
    return out
