"""LeRobot feature specs for lfd datasets, built from what the inputs provide.

| key | shape | present when | content |
|---|---|---|---|
| `observation.images.front` | (H, W, 3) video | always | the RGB camera: the input's stream copied where it can be (`--video-codec copy`), else AV1 (lerobot's default); AV1 or H.264 on request |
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


VIDEO_CODECS = ("copy", "av1", "h264")
"""RGB video codecs for `--video-codec`.  `copy` (the default): the input's stream as it is, where
lerobot can read it back frame for frame and fast enough to train on, else `av1`
(`lfd.datasets.remux` says when).  The others are lerobot encoder settings (`RGBEncoderConfig`), GOP 2 as
lerobot's default (random access for training).  300 frames, one encoder thread
(`eval/bench/bench_codecs.py`, table in eval/README.md):

- `av1` (lerobot's default): SVT-AV1 preset 12, CRF 30.  640x480 sim: 2.5 CPU-s to encode,
  0.78 MB, PSNR 41.7 dB; 1280x720 real hand video: 8.6 CPU-s, 2.32 MB, 43.4 dB, 2.5 CPU-s to
  decode.
- `h264`: x264 `veryfast`, CRF 23.  Sim: 0.8 CPU-s, 0.64 MB, 40.9 dB; real: 3.0 CPU-s, 2.98 MB,
  43.4 dB, 0.8 CPU-s to decode.  A third of the CPU at about the same fidelity, but not
  reproducible byte for byte here: in 2 of 6 test-suite runs, two builds of the same demos gave
  RGB videos whose I-frames at every 10th frame of one episode differed (pixels by up to 38
  levels), with identical encoder input; the cause is not found (eval/README.md,
  "Determinism").  For builds where speed matters more than same-bytes reproducibility."""


def rgb_encoder(codec: str = "av1"):
    from lerobot.configs.video import RGBEncoderConfig

    if codec == "h264":
        return RGBEncoderConfig(vcodec="h264", preset="veryfast", crf=23, g=2,
                                extra_options={"x264-params": "log=0"})   # errors only: not 11 lines of stats
    if codec == "av1":
        return RGBEncoderConfig(vcodec="libsvtav1")
    raise ValueError(f"video codec {codec!r}: choose one of {VIDEO_CODECS}")


def depth_encoder():
    """lerobot's depth encoder (HEVC, lossless x265 on its 12-bit log quantisation) for 0.05-4 m.

    - preset ultrafast, 16x16 coding tree units (`ctu=16`, x265's default is 64) and no thread
      pool (which also turns off wavefront rows): 1.8 CPU-s for 300 640x480 frames against 8.4 with
      lerobot's x265 settings (3.1 with ultrafast alone), files 2.4x larger, still lossless
      (`eval/bench/bench_codecs.py`);
    - one frame thread and no pool: the bytes do not depend on the machine's cores (x265 writes
      different bytes with a pool of 1 and of 2 threads);
    - errors only in the log (x265's banner is 25 lines per episode)."""
    from lerobot.configs.video import DepthEncoderConfig

    return DepthEncoderConfig(depth_min=0.05, depth_max=4.0, preset="ultrafast", extra_options={
        "x265-params": "lossless=1:ctu=16:pools=none:frame-threads=1:log-level=error"})
