"""Per-episode extraction: one demo (or video) -> arrays for the LeRobot features + a quality report.

Runs in worker processes; the result is cached as an .npz so an interrupted build resumes
without redoing finished episodes.

    from lfd.datasets.extract import ExtractOptions, extract_episode
    ep = extract_episode("demos/seed3", ExtractOptions())
    ep.state.shape, ep.action.shape, ep.hands.shape   # (T, 18), (T, 6), (T, 94)
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from lfd import constants as C
from lfd.datasets.sources import Source, open_source


@dataclass(frozen=True)
class ExtractOptions:
    hands: bool = True             # run MediaPipe on every frame
    hand_model: str | None = None  # HandLandmarker .task path (else $LFD_HAND_MODEL / the lfd cache)
    prompt: str = "container"      # text prompt passed to the segmenter
    min_valid_share: float = 0.8   # quality gate: share of frames with a valid source cylinder


@dataclass
class EpisodeData:
    n_frames: int
    hands: np.ndarray                      # (T, 94) float32, see features.py
    state: np.ndarray | None = None        # (T, 18) float32
    action: np.ndarray | None = None       # (T, 6) float32
    quality: dict = field(default_factory=dict)

    def save(self, path: Path) -> None:
        """Atomic: write beside, then rename, so a killed worker never leaves a torn cache file."""
        buf = io.BytesIO()
        arrays = {"hands": self.hands}
        if self.state is not None:
            arrays |= {"state": self.state, "action": self.action}
        np.savez(buf, quality=np.array(json.dumps(self.quality, sort_keys=True)), **arrays)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_bytes(buf.getvalue())
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: Path) -> "EpisodeData":
        with np.load(path) as z:
            state = z["state"] if "state" in z else None
            action = z["action"] if "action" in z else None
            return cls(len(z["hands"]), z["hands"], state, action, json.loads(str(z["quality"])))


def _hands_row(fh) -> np.ndarray:
    """FrameHands -> (94,) with zeros (and present 0) for an absent slot."""
    from lfd.perception.grasp import grasp_from_keypoints

    rows = []
    for s in range(C.NUM_HANDS):
        if s < len(fh.present) and fh.present[s]:
            kp = fh.keypoints_px[s]
            rows.append(np.concatenate([[1.0], grasp_from_keypoints(kp[None])[0], kp.reshape(-1)]))
        else:
            rows.append(np.zeros(len(C.HAND_FIELDS)))
    return np.concatenate(rows).astype(np.float32)


class _Hands:
    def __init__(self, src: Source, opts: ExtractOptions) -> None:
        from lfd.perception.hands import HandsConfig, VideoHandTracker

        self._t = VideoHandTracker(HandsConfig(model_path=opts.hand_model, num_hands=C.NUM_HANDS), src.fps)
        self._t.__enter__()
        self.rows: list[np.ndarray] = []

    def step(self, i: int, rgb: np.ndarray) -> None:
        self.rows.append(_hands_row(self._t.step(np.ascontiguousarray(rgb[:, :, ::-1]), i)))

    def close(self) -> np.ndarray:
        self._t.__exit__(None, None, None)
        return np.stack(self.rows)


def extract_episode(path: str | Path, opts: ExtractOptions, keep: list | None = None) -> EpisodeData:
    """Extract one episode; with `keep` (a list), its decoded (rgb, depth) frames are appended to it."""
    src = open_source(path)
    hands = _Hands(src, opts) if opts.hands else None
    cont = None
    if src.has_depth:
        from lfd.datasets.containers import ContainerExtractor

        cont = ContainerExtractor(src, opts)
    try:
        for i, (rgb, depth) in enumerate(src.frames()):
            if keep is not None:
                keep.append((rgb, depth))
            if hands:
                hands.step(i, rgb)
            if cont:
                cont.step(i, rgb, depth)
    finally:
        hand_rows = hands.close() if hands else np.zeros((src.n_frames, len(C.HANDS_NAMES)), np.float32)
    present = hand_rows[:, [h * len(C.HAND_FIELDS) for h in range(C.NUM_HANDS)]] > 0
    quality = {"frames": src.n_frames, "kind": src.kind, "hands_run": bool(hands),
               "hands_found_share": float(present.any(axis=1).mean()) if hands else None,
               "options": asdict(opts)}
    if cont is None:
        quality["flagged"] = bool(hands) and quality["hands_found_share"] < opts.min_valid_share
        return EpisodeData(src.n_frames, hand_rows, quality=quality)
    state, action, cq = cont.finish()
    quality |= cq
    quality["flagged"] = cq["source_valid_share"] < opts.min_valid_share
    return EpisodeData(src.n_frames, hand_rows, state, action, quality)
