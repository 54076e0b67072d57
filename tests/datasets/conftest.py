"""Small real inputs for dataset tests, made once per session."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from lfd import constants as C
from lfd.datasets.extract import ExtractOptions
from tests.conftest import made_once, real_data


@pytest.fixture(scope="session")
def short_video(tmp_path_factory):
    """The first 20 frames of the real hand video, re-encoded at 640x360 (H.264)."""
    import av

    src = real_data("hand_video") / "human_hand_video.mp4"
    out = tmp_path_factory.mktemp("video") / "hand20.mp4"
    with av.open(str(src)) as inp, av.open(str(out), "w") as dst:
        stream = dst.add_stream("libx264", rate=30)
        stream.width, stream.height, stream.pix_fmt = 640, 360, "yuv420p"
        for i, frame in enumerate(inp.decode(video=0)):
            if i == 20:
                break
            for packet in stream.encode(frame.reformat(width=640, height=360, format="yuv420p")):
                dst.mux(packet)
        for packet in stream.encode():
            dst.mux(packet)
    return out


@pytest.fixture(scope="session")
def real_clip(tmp_path_factory):
    """The real hand video's first 150 packets, stream-copied: its own 1280x720 H.264, not re-encoded."""
    import av

    src = real_data("hand_video") / "human_hand_video.mp4"
    out = tmp_path_factory.mktemp("clip") / "hand_clip.mp4"
    with av.open(str(src)) as inp, av.open(str(out), "w") as dst:
        stream = dst.add_stream_from_template(inp.streams.video[0])
        for i, packet in enumerate(inp.demux(inp.streams.video[0])):
            if i == 150:
                break
            if packet.dts is not None:
                packet.stream = stream
                dst.mux(packet)
    return out


@pytest.fixture(scope="session")
def sim_demo(tmp_path_factory):
    from lfd.sim.record import record_demo

    out = tmp_path_factory.mktemp("simdemo") / "seed1"
    record_demo(out, seed=1, duration=1.0)
    return out


SMALL_SEEDS = (1, 4, 5)


@pytest.fixture(scope="session")
def small_demos(tmp_path_factory):
    """Three 3 s demos at 320x240 (seeds 1, 4, 5: cup sources): small enough for many builds.

    (Shorter demos squeeze the whole pour into a few frames, faster than any person pours.)
    """
    from lfd.sim.camera import CameraConfig
    from lfd.sim.record import record_demo

    def make(root):
        for seed in SMALL_SEEDS:
            record_demo(root / f"seed{seed}", seed=seed, duration=3.0, camera=CameraConfig(width=320, height=240))

    root = made_once(tmp_path_factory, "small_demos", make)
    return [root / f"seed{seed}" for seed in SMALL_SEEDS]


NO_HANDS = ExtractOptions(hands=False)


def col(ds, key) -> np.ndarray:
    return np.stack(np.asarray(ds.hf_dataset.with_format("numpy")[key][:]))


def video_hashes(root) -> dict:
    return {p.relative_to(root): hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(root.glob("videos/**/*.mp4"))}


def parquet_hash(root) -> str:
    """Hash of the data columns (not file bytes: parquet embeds writer metadata)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("t/x", root=root, video_backend="pyav")
    h = hashlib.sha256()
    for key in (C.OBS_STATE, C.ACTION, C.OBS_HANDS, "timestamp", "frame_index", "episode_index", "index"):
        h.update(np.ascontiguousarray(col(ds, key)).tobytes())
    return h.hexdigest()


@pytest.fixture(scope="session")
def built(small_demos, tmp_path_factory):
    """`small_demos` built by the local executor (no hands): (root, summary)."""
    from lfd.datasets.build import build_dataset

    def make(root):
        summary = build_dataset(small_demos, root / "ds", "t/pour", opts=NO_HANDS, progress=False)
        (root / "summary.json").write_text(json.dumps(summary, default=str))

    root = made_once(tmp_path_factory, "built", make)
    return root / "ds", json.loads((root / "summary.json").read_text())
