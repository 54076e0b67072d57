"""LeRobot feature specs for lfd datasets, built from what the inputs provide.

| key | shape | present when | content |
|---|---|---|---|
| `observation.images.front` | (H, W, 3) video | always | the RGB camera |
| `observation.depth.front` | (H, W, 1) video, `info.is_depth_map` | demo folders | depth, through lerobot's depth encoder (12-bit log quantisation, HEVC lossless); lerobot reads it back in millimetres |
| `observation.state` | (18,) | demo folders | source then target cylinder: centre (m, world), axis (unit, world), radius (m), height (m), valid (0/1) |
| `action` | (6,) | demo folders | source motion from frame t to t+1: displacement (m) and rotation vector (rad), world frame |
| `observation.hands` | (94,) | always | per hand slot (2): present (0/1), grasp X, Y, M (px), A (rad), 21 keypoints x, y (px) |

Alignment: `action[t]` takes `observation.state[t]` (source part) to `observation.state[t + 1]`.  The
last frame's action is zero (the demonstration ends there).  Where the source is invalid at t or
t + 1 the action is zero too and `source.valid` says why.  Absent hands and invalid containers are
written as zeros with their flag at 0 (LeRobot training needs finite values): read the flag.
"""

from __future__ import annotations

from lfd import constants as C


def build_features(width: int, height: int, has_depth: bool) -> dict:
    feats = {
        C.OBS_IMAGE: {"dtype": "video", "shape": (height, width, 3), "names": ["height", "width", "channels"]},
        C.OBS_HANDS: {"dtype": "float32", "shape": (len(C.HANDS_NAMES),), "names": list(C.HANDS_NAMES)},
    }
    if has_depth:
        feats[C.OBS_DEPTH] = {"dtype": "video", "shape": (height, width, 1),
                              "names": ["height", "width", "channels"], "info": {"is_depth_map": True}}
        feats[C.OBS_STATE] = {"dtype": "float32", "shape": (len(C.STATE_NAMES),), "names": list(C.STATE_NAMES)}
        feats[C.ACTION] = {"dtype": "float32", "shape": (len(C.ACTION_NAMES),), "names": list(C.ACTION_NAMES)}
    return feats


def depth_encoder():
    """lerobot's depth encoder (HEVC, lossless x265 on its 12-bit log quantisation) for 0.05-4 m;
    preset ultrafast: about 3x faster than x265's default here, still lossless, files about 2.7x
    larger.  x265 logs errors only (its banner is 25 lines per episode)."""
    from lerobot.configs.video import DepthEncoderConfig

    return DepthEncoderConfig(depth_min=0.05, depth_max=4.0, preset="ultrafast",
                              extra_options={"x265-params": "lossless=1:log-level=error"})
