"""Hand keypoints from images and videos with MediaPipe's HandLandmarker (Tasks API).

    lfd models fetch hands                               # once: the model file
    lfd hands photo.jpg --out hands.json --overlay hands.png
    lfd hands demo.mp4 --out hands.json --overlay hands.mp4

    >>> from lfd.perception.hands import HandsConfig, detect_image, track_video
    >>> track = detect_image("photo.jpg")               # a HandTrack with one frame
    >>> track.present[0], track.keypoints_px[0, 0, 8]   # (num_hands,) bool; index tip of hand 0 (px)
    >>> track = track_video("demo.mp4", HandsConfig(video_width=640))
    >>> track.save_json("hands.json")

Images run MediaPipe in IMAGE mode.  When it finds no hand, a second pass looks again on
overlapping tiles (2x2 and 3x3, upscaled so the long side is >= 640 px) of the image and of two
brightened copies (gamma 0.5 and 0.35), with a stricter confidence (`rescue_confidence`), because
small or dark hands are the usual misses; overlapping finds are merged by box overlap.
Videos run VIDEO mode (timestamps in ms, landmarks tracked between frames), on frames resized to
`video_width` (keypoints are reported in the original pixels), then keep hand identity across
frames (`hand_identity.SlotAssigner`) and smooth causally (`smoothing.OneEuroFilter`, lag <= 1 frame).
While no hand is in view, MediaPipe looks on every `search_every`-th frame only (default 2; the
frames between report no hand): with nothing to track, a frame's whole cost is the palm detector
(14 ms here), and a hand coming into view is found at most `search_every - 1` frames late.  Once
a hand is found every frame is processed.  On the real hand video (a hand in every frame) 1 and 2
give identical keypoints.

Frame and units: keypoints_px are image pixels, x right, y down, origin at the top-left *corner*
of the image (MediaPipe's normalised coordinate times width / height).  keypoints_world are metres
in MediaPipe's hand-centred frame (origin near the hand's centre, not the camera).  handedness is
MediaPipe's label, which assumes a mirrored (selfie) image: on a world-facing camera it may name
the anatomically opposite hand; lfd uses it only as an identity cue.  score is its confidence.

JSON written by `HandTrack.save_json` (format "lfd.hands", version 1):

    {"format": "lfd.hands", "version": 1, "kind": "image" | "video", "source": str,
     "width": int, "height": int, "fps": float | null, "num_frames": int, "num_hands": int,
     "model": {"file": str, "sha256": str}, "config": {HandsConfig fields},
     "keypoint_names": [21 str],
     "frames": [{"index": int, "time_s": float,
                 "hands": [{"id": int, "present": bool, "handedness": str | null, "score": float | null,
                            "keypoints_px": [[x, y] x 21] | null,       # 3 decimals
                            "keypoints_world": [[x, y, z] x 21] | null, # metres, 5 decimals
                            "grasp": [X, Y, M, A] | null}]}]}           # px, px, px, rad (grasp.py)

Every frame lists all `num_hands` slots; `id` is the slot, stable across a video.  An absent hand
has present false and nulls (in memory: NaN), never zeros.  Video keypoints are the smoothed ones.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import json
import os
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfd.errors import LfdUserError
from lfd.fileio import atomic_write
from lfd.perception.grasp import grasp_from_keypoints
from lfd.perception.hand_identity import SlotAssigner
from lfd.perception.smoothing import OneEuroFilter, min_cutoff_for_lag

KEYPOINT_NAMES: tuple[str, ...] = (
    "wrist", "thumb_cmc", "thumb_mcp", "thumb_ip", "thumb_tip",
    "index_mcp", "index_pip", "index_dip", "index_tip",
    "middle_mcp", "middle_pip", "middle_dip", "middle_tip",
    "ring_mcp", "ring_pip", "ring_dip", "ring_tip",
    "pinky_mcp", "pinky_pip", "pinky_dip", "pinky_tip",
)
WRIST, MIDDLE_MCP = 0, 9
IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".bmp", ".webp", ".tif", ".tiff")
VIDEO_SUFFIXES = (".mp4", ".avi", ".mov", ".mkv", ".webm", ".m4v")
RESCUE_GAMMAS = (0.5, 0.35)   # < 1 brightens shadows, where the dark-hand misses are
RESCUE_GRIDS = (2, 3)         # n x n tiles, each 2/(n+1) of the image side (50 % overlap)
RESCUE_LONG_SIDE = 640        # tiles are upscaled to at least this, so small hands grow


@dataclass
class SmoothingConfig:
    enabled: bool = True
    max_lag_frames: float = 1.0   # sets One-Euro's min_cutoff = fps / (2 pi max_lag_frames)
    beta_px: float = 0.02         # cutoff rise per px/s of keypoint speed (original pixels)
    beta_m: float = 20.0          # same for world keypoints, per m/s
    d_cutoff: float = 1.0         # Hz, low-pass of the speed estimate

    def __post_init__(self) -> None:
        if not self.max_lag_frames > 0:
            raise ValueError(f"smoothing.max_lag_frames={self.max_lag_frames}: must be > 0 (e.g. 1.0)")
        for name in ("beta_px", "beta_m"):
            if getattr(self, name) < 0:
                raise ValueError(f"smoothing.{name}={getattr(self, name)}: must be >= 0")
        if not self.d_cutoff > 0:
            raise ValueError(f"smoothing.d_cutoff={self.d_cutoff}: must be > 0 Hz (e.g. 1.0)")


@dataclass
class HandsConfig:
    model_path: str | None = None          # else $LFD_HAND_MODEL, else the lfd cache
    num_hands: int = 2
    min_detection_confidence: float = 0.5  # MediaPipe's defaults
    min_presence_confidence: float = 0.5
    min_tracking_confidence: float = 0.5
    rescue: bool = True                    # second pass on tiles / brightened copies (images)
    rescue_confidence: float = 0.7         # stricter: tiles see more clutter per hand
    video_width: int = 640                 # frames resized to this width for MediaPipe; 0 = native
    max_gap_frames: int = 15               # a lost hand keeps its id this long
    search_every: int = 2                  # videos: while no hand is in view, look every n-th frame
    smoothing: SmoothingConfig = field(default_factory=SmoothingConfig)

    def __post_init__(self) -> None:
        if not 1 <= self.num_hands <= 4:
            raise ValueError(f"num_hands={self.num_hands}: must be 1..4")
        for name in ("min_detection_confidence", "min_presence_confidence", "min_tracking_confidence",
                     "rescue_confidence"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name}={getattr(self, name)}: must be in [0, 1]")
        if self.video_width != 0 and self.video_width < 64:
            raise ValueError(f"video_width={self.video_width}: use 0 (native) or >= 64 px")
        if self.max_gap_frames < 0:
            raise ValueError(f"max_gap_frames={self.max_gap_frames}: must be >= 0")
        if self.search_every < 1:
            raise ValueError(f"search_every={self.search_every}: must be >= 1 (1 = every frame)")


@dataclass
class Hand:
    """One detection in one frame."""
    keypoints_px: np.ndarray      # (21, 2) px
    keypoints_world: np.ndarray   # (21, 3) m
    handedness: str
    score: float

    @property
    def box(self) -> np.ndarray:
        """(4,) x0, y0, x1, y1 px: the keypoints' bounding box."""
        return np.concatenate([self.keypoints_px.min(0), self.keypoints_px.max(0)])

    @property
    def size_px(self) -> float:
        return float(np.linalg.norm(self.keypoints_px[MIDDLE_MCP] - self.keypoints_px[WRIST]))


@dataclass
class HandTrack:
    """Hands over T frames and S slots; NaN (and present False) where a slot has no hand."""
    kind: str
    source: str
    width: int
    height: int
    fps: float | None
    time_s: np.ndarray            # (T,)
    keypoints_px: np.ndarray      # (T, S, 21, 2) smoothed in videos
    keypoints_world: np.ndarray   # (T, S, 21, 3)
    keypoints_px_raw: np.ndarray  # (T, S, 21, 2) as MediaPipe returned them
    handedness: list[list[str | None]]
    score: np.ndarray             # (T, S)
    present: np.ndarray           # (T, S) bool
    model: dict = field(default_factory=dict)
    config: dict = field(default_factory=dict)

    @property
    def num_frames(self) -> int:
        return len(self.time_s)

    @property
    def num_hands(self) -> int:
        return self.present.shape[1]

    @property
    def grasp(self) -> np.ndarray:
        """(T, S, 4) X, Y, M, A from the thumb and index tips (grasp.py)."""
        return grasp_from_keypoints(self.keypoints_px)

    def to_json(self) -> dict:
        frames = [{"index": t, "time_s": round(float(self.time_s[t]), 6),
                   "hands": [self._hand_json(t, s) for s in range(self.num_hands)]}
                  for t in range(self.num_frames)]
        return {"format": "lfd.hands", "version": 1, "kind": self.kind, "source": self.source,
                "width": self.width, "height": self.height, "fps": self.fps,
                "num_frames": self.num_frames, "num_hands": self.num_hands, "model": self.model,
                "config": self.config, "keypoint_names": list(KEYPOINT_NAMES), "frames": frames}

    def _hand_json(self, t: int, s: int) -> dict:
        if not self.present[t, s]:
            return {"id": s, "present": False, "handedness": None, "score": None,
                    "keypoints_px": None, "keypoints_world": None, "grasp": None}
        g = self.grasp[t, s]
        return {"id": s, "present": True, "handedness": self.handedness[t][s],
                "score": round(float(self.score[t, s]), 4),
                "keypoints_px": np.round(self.keypoints_px[t, s], 3).tolist(),
                "keypoints_world": np.round(self.keypoints_world[t, s], 5).tolist(),
                "grasp": [round(float(v), 3) for v in g[:3]] + [round(float(g[3]), 6)]}

    def save_json(self, path: str | Path) -> None:
        atomic_write(path, json.dumps(self.to_json(), separators=(",", ":")) + "\n")


# --- MediaPipe --------------------------------------------------------------------------------------

@contextlib.contextmanager
def _quiet_native_stderr() -> Iterator[None]:
    """Hide MediaPipe's C++ start-up chatter (TFLite INFO, glog W lines) unless something fails."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield
        except LfdUserError:  # our one-line message is enough
            raise
        except BaseException:
            os.dup2(saved, 2)
            sink.seek(0)
            sys.stderr.write(sink.read().decode(errors="replace"))
            raise
        finally:
            os.dup2(saved, 2)
            os.close(saved)


class HandLandmarker:
    """Context manager around mediapipe's HandLandmarker in IMAGE or VIDEO mode; returns `Hand`s."""

    def __init__(self, model: Path, mode: str, num_hands: int, detection: float, presence: float,
                 tracking: float) -> None:
        self.model, self.mode = model, mode
        self._args = (num_hands, detection, presence, tracking)
        self._lm = None
        self._warm = False

    def __enter__(self) -> HandLandmarker:
        from mediapipe.tasks.python import BaseOptions, vision

        num_hands, detection, presence, tracking = self._args
        running = vision.RunningMode.VIDEO if self.mode == "video" else vision.RunningMode.IMAGE
        opts = vision.HandLandmarkerOptions(
            base_options=BaseOptions(model_asset_path=str(self.model)), running_mode=running,
            num_hands=num_hands, min_hand_detection_confidence=detection,
            min_hand_presence_confidence=presence, min_tracking_confidence=tracking)
        with _quiet_native_stderr():
            try:
                self._lm = vision.HandLandmarker.create_from_options(opts)
            except (RuntimeError, ValueError) as exc:  # mediapipe reports a bad bundle as ValueError
                raise LfdUserError(f"{self.model}: MediaPipe cannot load this hand model ({exc}); "
                                   "run `lfd models fetch hands --force`") from None
        return self

    def __exit__(self, *exc) -> None:
        if self._lm is not None:
            self._lm.close()  # explicit: mediapipe's __del__ fails at interpreter exit
            self._lm = None

    def detect(self, rgb: np.ndarray, timestamp_ms: int | None = None) -> list[Hand]:
        """(H, W, 3) uint8 RGB -> hands, keypoints in that image's pixels."""
        import mediapipe as mp

        image = mp.Image(image_format=mp.ImageFormat.SRGB, data=np.ascontiguousarray(rgb))
        quiet = contextlib.nullcontext() if self._warm else _quiet_native_stderr()
        with quiet:  # the first inference logs a harmless projection warning
            if self.mode == "video":
                result = self._lm.detect_for_video(image, int(timestamp_ms))
            else:
                result = self._lm.detect(image)
        self._warm = True
        h, w = rgb.shape[:2]
        return [_hand_from_mediapipe(lms, world, cats, w, h) for lms, world, cats in
                zip(result.hand_landmarks, result.hand_world_landmarks, result.handedness)]


def _hand_from_mediapipe(lms, world, cats, w: int, h: int) -> Hand:
    px = np.array([[p.x * w, p.y * h] for p in lms], dtype=np.float64)
    xyz = np.array([[p.x, p.y, p.z] for p in world], dtype=np.float64)
    return Hand(px, xyz, cats[0].category_name, float(cats[0].score))


def open_landmarker(config: HandsConfig, mode: str, strict: bool = False) -> HandLandmarker:
    from lfd.perception.hand_model import resolve_hand_model

    det = config.rescue_confidence if strict else config.min_detection_confidence
    pres = config.rescue_confidence if strict else config.min_presence_confidence
    return HandLandmarker(resolve_hand_model(config.model_path), mode, config.num_hands, det, pres,
                          config.min_tracking_confidence)


def _model_info(config: HandsConfig) -> dict:
    from lfd.perception.hand_model import resolve_hand_model

    path = resolve_hand_model(config.model_path)
    st = path.stat()
    return {"file": path.name, "sha256": _sha256_cached(str(path), st.st_size, st.st_mtime_ns)}


@functools.lru_cache(maxsize=4)
def _sha256_cached(path: str, size: int, mtime_ns: int) -> str:  # size, mtime: a new file rehashes
    from lfd.perception.hand_model import sha256

    return sha256(Path(path))


# --- images ---------------------------------------------------------------------------------------

def read_image(path: str | Path) -> np.ndarray:
    """(H, W, 3) uint8 BGR, or LfdUserError naming the file."""
    import cv2

    path = Path(path)
    if not path.is_file():
        raise LfdUserError(f"{path}: no such file; pass an existing image or video")
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise LfdUserError(f"{path}: cannot decode as an image (corrupt or not an image); pass a JPEG or PNG")
    return img


def _gamma(rgb: np.ndarray, g: float) -> np.ndarray:
    lut = np.round(255.0 * (np.arange(256) / 255.0) ** g).astype(np.uint8)
    return lut[rgb]


def _tiles(w: int, h: int) -> list[tuple[int, int, int, int]]:
    """Full image, then n x n overlapping tiles (x0, y0, x1, y1) for each n in RESCUE_GRIDS."""
    out = [(0, 0, w, h)]
    for n in RESCUE_GRIDS:
        tw, th = round(2 * w / (n + 1)), round(2 * h / (n + 1))
        for i in range(n):
            for j in range(n):
                x0, y0 = round(j * (w - tw) / (n - 1)), round(i * (h - th) / (n - 1))
                out.append((x0, y0, x0 + tw, y0 + th))
    return out


def _box_iou(a: np.ndarray, b: np.ndarray) -> float:
    iw = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    ih = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - iw * ih
    return float(iw * ih / union) if union > 0 else 0.0


def _detect_in_tile(lm: HandLandmarker, img: np.ndarray, tile: tuple[int, int, int, int]) -> list[Hand]:
    import cv2

    x0, y0, x1, y1 = tile
    crop = img[y0:y1, x0:x1]
    s = RESCUE_LONG_SIDE / max(crop.shape[:2])
    up = cv2.resize(crop, None, fx=s, fy=s, interpolation=cv2.INTER_CUBIC) if s > 1 else crop
    hands = lm.detect(up)
    ratio = np.array([up.shape[1] / crop.shape[1], up.shape[0] / crop.shape[0]])
    for hand in hands:
        hand.keypoints_px = hand.keypoints_px / ratio + (x0, y0)
    return hands


def rescue_hands(lm: HandLandmarker, rgb: np.ndarray, num_hands: int) -> list[Hand]:
    """Second pass for an image with no hand found: tiles x tone variants, merged (module doc)."""
    h, w = rgb.shape[:2]
    found: list[tuple[bool, float, Hand]] = []
    for v, img in enumerate([rgb] + [_gamma(rgb, g) for g in RESCUE_GAMMAS]):
        for k, tile in enumerate(_tiles(w, h)):
            if v == 0 and k == 0:
                continue  # the first pass already saw the plain full image
            for hand in _detect_in_tile(lm, img, tile):
                lo, hi = np.array(tile[:2]), np.array(tile[2:])
                inside = bool(((hand.keypoints_px >= lo) & (hand.keypoints_px <= hi)).all())
                found.append((inside, hand.score, hand))
    # a hand cut by a tile edge is a worse view than the same hand seen whole in another tile
    found.sort(key=lambda f: (f[0], f[1]), reverse=True)  # stable, so ties keep scan order
    kept: list[Hand] = []
    for _, _, hand in found:
        if len(kept) < num_hands and all(_box_iou(hand.box, k.box) < 0.3 for k in kept):
            kept.append(hand)
    return kept


class ImageHandDetector:
    """IMAGE-mode detector with the rescue pass; reuse one for many images.

        with ImageHandDetector(HandsConfig()) as det:
            hands = det(rgb)              # list[Hand], left to right
    """

    def __init__(self, config: HandsConfig | None = None) -> None:
        self.config = config or HandsConfig()
        self._lm = open_landmarker(self.config, "image")
        self._strict: HandLandmarker | None = None

    def __enter__(self) -> ImageHandDetector:
        self._lm.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        self._lm.__exit__()
        if self._strict is not None:
            self._strict.__exit__()

    def __call__(self, rgb: np.ndarray) -> list[Hand]:
        hands = self._lm.detect(rgb)
        if not hands and self.config.rescue:
            if self._strict is None:  # built on first need: most images never need it
                self._strict = open_landmarker(self.config, "image", strict=True).__enter__()
            hands = rescue_hands(self._strict, rgb, self.config.num_hands)
        return sorted(hands, key=lambda hand: hand.keypoints_px[WRIST, 0])


def _slot_arrays(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.full((n, 21, 2), np.nan), np.full((n, 21, 3), np.nan), np.full(n, np.nan)


def detect_image(path: str | Path, config: HandsConfig | None = None,
                 detector: ImageHandDetector | None = None) -> HandTrack:
    """One image -> a one-frame HandTrack (slots ordered left to right by wrist)."""
    import cv2

    config = detector.config if detector else (config or HandsConfig())
    bgr = read_image(path)
    rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    with contextlib.ExitStack() as stack:
        det = detector or stack.enter_context(ImageHandDetector(config))
        hands = det(rgb)
    px, world, score = _slot_arrays(config.num_hands)
    labels: list[str | None] = [None] * config.num_hands
    for s, hand in enumerate(hands):
        px[s], world[s], score[s], labels[s] = hand.keypoints_px, hand.keypoints_world, hand.score, hand.handedness
    return HandTrack("image", str(path), bgr.shape[1], bgr.shape[0], None, np.zeros(1), px[None],
                     world[None], px[None].copy(), [labels], score[None], ~np.isnan(score)[None],
                     _model_info(config), dataclasses.asdict(config))


# --- videos ---------------------------------------------------------------------------------------

@dataclass
class VideoInfo:
    fps: float
    width: int
    height: int
    frame_count: int   # from the container; may be approximate


def open_video(path: str | Path):
    """(cv2.VideoCapture positioned at frame 0, VideoInfo), or LfdUserError naming the file."""
    import cv2

    path = Path(path)
    if not path.is_file():
        raise LfdUserError(f"{path}: no such file; pass an existing image or video")
    if path.stat().st_size == 0:
        raise LfdUserError(f"{path}: empty file (0 bytes); pass a readable video")
    with _quiet_native_stderr():  # ffmpeg prints its own complaints about a bad file
        cap = cv2.VideoCapture(str(path))
        ok, first = cap.read() if cap.isOpened() else (False, None)
    if not ok:
        cap.release()
        raise LfdUserError(f"{path}: cannot decode any video frame (corrupt, truncated or unsupported codec); "
                           "pass an H.264 MP4 or another video ffmpeg reads")
    fps = cap.get(cv2.CAP_PROP_FPS)
    fps = fps if 1.0 <= fps <= 1000.0 else 30.0  # some containers report 0 or nonsense; assume 30
    cap.set(cv2.CAP_PROP_POS_FRAMES, 0)
    info = VideoInfo(float(fps), first.shape[1], first.shape[0], int(cap.get(cv2.CAP_PROP_FRAME_COUNT)))
    return cap, info


def iter_frames(cap) -> Iterator[np.ndarray]:
    while True:
        ok, frame = cap.read()
        if not ok:
            return
        yield frame


@dataclass
class FrameHands:
    """Hands of one video frame over the S slots."""
    keypoints_px: np.ndarray      # (S, 21, 2) smoothed
    keypoints_world: np.ndarray   # (S, 21, 3) smoothed
    keypoints_px_raw: np.ndarray  # (S, 21, 2)
    handedness: list[str | None]
    score: np.ndarray             # (S,)
    present: np.ndarray           # (S,) bool


class VideoHandTracker:
    """Online VIDEO-mode tracking: detect, keep identities, smooth; feed frames in order.

        with VideoHandTracker(HandsConfig(), fps=30.0) as tracker:
            for i, bgr in enumerate(frames):
                hands = tracker.step(bgr, i)     # FrameHands
    """

    def __init__(self, config: HandsConfig, fps: float) -> None:
        self.config, self.fps = config, fps
        self._lm = open_landmarker(config, "video")
        self._assigner = SlotAssigner(config.num_hands, config.max_gap_frames)
        sm = config.smoothing
        cutoff = min_cutoff_for_lag(sm.max_lag_frames, fps)
        self._f_px = OneEuroFilter(cutoff, sm.beta_px, sm.d_cutoff)
        self._f_world = OneEuroFilter(cutoff, sm.beta_m, sm.d_cutoff)
        self._last_ms = -1
        self._seen = False          # the last processed frame had a hand
        self.searched = 0           # frames given to MediaPipe

    def __enter__(self) -> VideoHandTracker:
        self._lm.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        self._lm.__exit__()

    def _detect(self, image: np.ndarray, index: int, rgb: bool) -> list[Hand]:
        import cv2

        h, w = image.shape[:2]
        target = self.config.video_width
        small = image if not target or w <= target else cv2.resize(
            image, (target, round(h * target / w)), interpolation=cv2.INTER_AREA)
        ms = max(round(index * 1000.0 / self.fps), self._last_ms + 1)  # MediaPipe needs increasing ms
        self._last_ms = ms
        hands = self._lm.detect(np.ascontiguousarray(small) if rgb else cv2.cvtColor(small, cv2.COLOR_BGR2RGB), ms)
        ratio = np.array([w / small.shape[1], h / small.shape[0]])
        for hand in hands:
            hand.keypoints_px = hand.keypoints_px * ratio  # back to the original pixels
        return hands

    def step(self, image: np.ndarray, index: int, rgb: bool = False) -> FrameHands:
        """Frame `index` (BGR, OpenCV's order; RGB with `rgb=True`)."""
        if self._seen or index % self.config.search_every == 0:
            hands = self._detect(image, index, rgb)
            self._seen, self.searched = bool(hands), self.searched + 1
        else:
            hands = []   # nothing in view at the last look: skip the palm search on this frame
        slots = self._assigner.assign(np.array([hd.keypoints_px[WRIST] for hd in hands]).reshape(-1, 2),
                                      np.array([hd.size_px for hd in hands]), [hd.handedness for hd in hands])
        px, world, score = _slot_arrays(self.config.num_hands)
        labels: list[str | None] = [None] * self.config.num_hands
        for s, hand in zip(slots, hands):
            px[s], world[s], score[s], labels[s] = hand.keypoints_px, hand.keypoints_world, hand.score, hand.handedness
        t = index / self.fps
        if self.config.smoothing.enabled:
            px_s, world_s = self._f_px(px, t), self._f_world(world, t)
        else:
            px_s, world_s = px.copy(), world
        return FrameHands(px_s, world_s, px, labels, score, ~np.isnan(score))


class _VideoWriter:
    def __init__(self, path: Path, fps: float, size: tuple[int, int]) -> None:
        import cv2

        if path.suffix.lower() not in (".mp4", ".avi"):
            raise LfdUserError(f"{path}: video overlays are written as .mp4 or .avi; change the suffix")
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path, self.part = path, path.with_name(f".{path.stem}.part{path.suffix}")
        fourcc = cv2.VideoWriter_fourcc(*("mp4v" if path.suffix.lower() == ".mp4" else "MJPG"))
        self._w = cv2.VideoWriter(str(self.part), fourcc, fps, size)
        if not self._w.isOpened():
            raise LfdUserError(f"{path}: cannot open a video writer here; check the folder is writable")

    def write(self, bgr: np.ndarray) -> None:
        self._w.write(bgr)

    def close(self, keep: bool) -> None:
        self._w.release()
        if keep:
            os.replace(self.part, self.path)
        else:
            self.part.unlink(missing_ok=True)


def _stack(frames: list[FrameHands], name: str) -> np.ndarray:
    return np.stack([getattr(f, name) for f in frames])


def track_video(path: str | Path, config: HandsConfig | None = None, overlay: str | Path | None = None,
                progress: bool = True, max_frames: int | None = None) -> HandTrack:
    """A video -> HandTrack over its frames; optionally writes an overlay video beside."""
    from tqdm import tqdm

    from lfd.perception.hand_draw import draw_hands

    config = config or HandsConfig()
    cap, info = open_video(path)
    frames: list[FrameHands] = []
    writer, done = None, False
    try:
        with VideoHandTracker(config, info.fps) as tracker:
            writer = _VideoWriter(Path(overlay), info.fps, (info.width, info.height)) if overlay else None
            total = min(info.frame_count, max_frames) if max_frames else info.frame_count
            bar = tqdm(total=total or None, unit="frame", desc=Path(path).name, disable=not progress)
            for i, bgr in enumerate(iter_frames(cap)):
                if max_frames is not None and i >= max_frames:
                    break
                fh = tracker.step(bgr, i)
                frames.append(fh)
                if writer:
                    writer.write(draw_hands(bgr, fh.keypoints_px, fh.present, fh.handedness, fh.score))
                bar.update()
            bar.close()
        done = True
    finally:
        cap.release()
        if writer:
            writer.close(keep=done)  # no half-written overlay left behind
    return HandTrack("video", str(path), info.width, info.height, info.fps,
                     np.arange(len(frames)) / info.fps, _stack(frames, "keypoints_px"),
                     _stack(frames, "keypoints_world"), _stack(frames, "keypoints_px_raw"),
                     [f.handedness for f in frames], _stack(frames, "score"), _stack(frames, "present"),
                     _model_info(config), dataclasses.asdict(config))
