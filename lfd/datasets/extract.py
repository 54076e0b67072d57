"""Per-episode extraction: one demo (or video) -> arrays for the LeRobot features + a quality report.

Extraction has independent parts, each a pass over the episode's frames: `containers` (RGB-D
perception -> state and action, demo folders only) and `hands` (MediaPipe -> hand features).  The
builder runs each part in its own processes (the containers part in two, each observing half of
the frames) while its main process encodes the frames, and caches each part's result as an .npz
so an interrupted build resumes without redoing finished parts.

    from lfd.datasets.extract import ExtractOptions, extract_episode
    ep = extract_episode("demos/seed3", ExtractOptions())
    ep.state.shape, ep.action.shape, ep.hands.shape   # (T, 18), (T, 6), (T, 94)
"""

from __future__ import annotations

import io
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from lfd import constants as C
from lfd.datasets.sources import Source, open_source
from lfd.fileio import atomic_write
from lfd.perception.frames import decode_rgb

PARTS = ("containers", "hands")
CONTAINER_CHUNKS = 2    # see container_chunks
MIN_CHUNK_FRAMES = 30


@dataclass(frozen=True)
class ExtractOptions:
    hands: bool = True             # run MediaPipe over the frames
    hand_model: str | None = None  # HandLandmarker .task path (else $LFD_HAND_MODEL / the lfd cache)
    hand_search_every: int = 2     # with no hand in view, MediaPipe looks every n-th frame (HandsConfig)
    max_hands: int = C.NUM_HANDS   # hands MediaPipe looks for (the feature keeps NUM_HANDS slots)
    prompt: str = "container"      # text prompt passed to the segmenter
    min_valid_share: float = 0.8   # quality gate: share of frames with a valid source cylinder


@dataclass
class PartResult:
    """One part's arrays (`hands`, or `state` and `action`) and its quality entries."""

    arrays: dict[str, np.ndarray]
    quality: dict

    def save(self, path: Path) -> None:
        """Atomic: write beside, then rename, so a killed worker never leaves a torn cache file."""
        buf = io.BytesIO()
        np.savez(buf, quality=np.array(json.dumps(self.quality, sort_keys=True)), **self.arrays)
        atomic_write(path, buf.getvalue())

    @classmethod
    def load(cls, path: Path) -> "PartResult":
        with np.load(path) as z:
            return cls({k: z[k] for k in z.files if k != "quality"}, json.loads(str(z["quality"])))


@dataclass
class EpisodeData:
    n_frames: int
    hands: np.ndarray                      # (T, 94) float32, see features.py
    state: np.ndarray | None = None        # (T, 18) float32
    action: np.ndarray | None = None       # (T, 6) float32
    quality: dict = field(default_factory=dict)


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


def episode_parts(src: Source, opts: ExtractOptions) -> list[str]:
    """The parts this episode needs, in PARTS order."""
    return [p for p in PARTS if (p == "containers" and src.has_depth) or (p == "hands" and opts.hands)]


def _extract_hands(src: Source, opts: ExtractOptions) -> PartResult:
    from lfd.perception.hands import HandsConfig, VideoHandTracker

    rows = []
    with VideoHandTracker(HandsConfig(model_path=opts.hand_model, num_hands=opts.max_hands,
                                       search_every=opts.hand_search_every), src.fps) as tracker:
        for i, rgb in enumerate(decode_rgb(src.video)):  # RGB only: no depth decoding
            rows.append(_hands_row(tracker.step(rgb, i, rgb=True)))
    hands = np.stack(rows)
    present = hands[:, [h * len(C.HAND_FIELDS) for h in range(C.NUM_HANDS)]] > 0
    return PartResult({"hands": hands}, {"hands_found_share": float(present.any(axis=1).mean())})


def container_chunks(src: Source) -> int:
    """Processes a build observes an episode's containers in, each a consecutive chunk of its
    frames (perception is per frame; tracking, in `containers_result`, is not): the containers
    part costs ~2x the hands part, so two chunks keep both cores busy to the end."""
    return max(1, min(CONTAINER_CHUNKS, src.n_frames // MIN_CHUNK_FRAMES))


def containers_result(src: Source, opts: ExtractOptions, chunks: list) -> PartResult:
    """The containers part from all its chunks (`containers.observe_containers`), in order."""
    from lfd.datasets.containers import container_arrays

    state, action, quality = container_arrays(src, opts, chunks)
    return PartResult({"state": state, "action": action}, quality)


def _extract_containers(src: Source, opts: ExtractOptions) -> PartResult:
    from lfd.datasets.containers import observe_containers

    return containers_result(src, opts, [observe_containers(src, opts)])


def extract_part(src: Source, opts: ExtractOptions, part: str) -> PartResult:
    if part == "hands":
        return _extract_hands(src, opts)
    if part == "containers":
        return _extract_containers(src, opts)
    raise ValueError(f"unknown extraction part {part!r}; one of {PARTS}")


def assemble(src: Source, opts: ExtractOptions, parts: dict[str, PartResult]) -> EpisodeData:
    """The episode from its parts' results (cheap: no frame is touched)."""
    quality = {"frames": src.n_frames, "kind": src.kind, "hands_run": "hands" in parts,
               "hands_found_share": None, "options": asdict(opts)}
    hands = np.zeros((src.n_frames, len(C.HANDS_NAMES)), np.float32)
    if "hands" in parts:
        hands = parts["hands"].arrays["hands"]
        quality |= parts["hands"].quality
    if "containers" not in parts:
        quality["flagged"] = "hands" in parts and quality["hands_found_share"] < opts.min_valid_share
        return EpisodeData(src.n_frames, hands, quality=quality)
    cont = parts["containers"]
    quality |= cont.quality
    quality["flagged"] = cont.quality["source_valid_share"] < opts.min_valid_share
    return EpisodeData(src.n_frames, hands, cont.arrays["state"], cont.arrays["action"], quality)


def extract_episode(path: str | Path | Source, opts: ExtractOptions) -> EpisodeData:
    """Extract one episode in this process (the builder runs the parts in parallel instead)."""
    src = path if isinstance(path, Source) else open_source(path)
    return assemble(src, opts, {p: extract_part(src, opts, p) for p in episode_parts(src, opts)})
