"""Plain videos (RGB only) become LeRobot datasets with hand features, loadable by lerobot."""

from __future__ import annotations

import numpy as np
import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from lfd import constants as C
from lfd.datasets.build import build_dataset
from lfd.datasets.extract import ExtractOptions, extract_episode
from lfd.datasets.inspect import validate_dataset
from tests.conftest import venv_tool


def _column(ds, key):
    return np.asarray(ds.hf_dataset.with_format("numpy")[key][:])


def test_short_video_values_equal_extraction(short_video, tmp_path):
    out = tmp_path / "ds"
    build_dataset([short_video], out, "t/hand20", task="open the hand", progress=False)
    ds = LeRobotDataset("t/hand20", root=out, video_backend="pyav")
    assert len(ds) == 20 and ds.meta.total_episodes == 1
    np.testing.assert_allclose(_column(ds, "timestamp").ravel(), _column(ds, "frame_index").ravel() / ds.fps, atol=1e-6)
    expected = extract_episode(short_video, ExtractOptions()).hands
    np.testing.assert_array_equal(np.stack(_column(ds, C.OBS_HANDS)), expected)
    assert expected[:, 0].mean() > 0.9  # a hand in (nearly) every frame of this clip
    item = ds[5]
    assert item[C.OBS_IMAGE].shape == (3, 360, 640) and item["task"] == "open the hand"
    assert C.OBS_STATE not in ds.meta.features  # no depth: no container state
    assert ds.meta.features[C.OBS_IMAGE]["info"]["video.codec"] == "h264"   # the clip's own stream, copied
    assert validate_dataset(out) == []


def test_max_hands_1_keeps_both_slots_and_fills_the_first(short_video):
    two = extract_episode(short_video, ExtractOptions()).hands
    one = extract_episode(short_video, ExtractOptions(max_hands=1)).hands
    width = len(C.HAND_FIELDS)
    assert one.shape == two.shape and not one[:, width:].any()          # slot 1: absent, zeros
    assert one[:, 0].mean() > 0.9 and np.array_equal(one[:, 0], two[:, 0])
    # the one hand tracked alike (identical here; a px of slack for another CPU's MediaPipe kernels)
    np.testing.assert_allclose(one[:, 1:width], two[:, 1:width], atol=1.0)


@pytest.mark.slow
def test_real_hand_video_and_its_rerun_file(real_clip, tmp_path):
    import subprocess

    from rerun.chunk import RrdReader

    from lfd.viz.episode import log_episode

    import av

    with av.open(str(real_clip)) as clip:
        n = sum(1 for _ in clip.decode(video=0))
    assert 140 <= n <= 150                         # 5 s of the phone video at its own 1280x720
    out = tmp_path / "ds"
    s = build_dataset([real_clip], out, "t/hand", progress=False)
    assert s["frames"] == n and s["report"][0]["hands_found_share"] >= 0.95
    # its first 150 packets in decoding order leave gaps in the frame times (B-frames): encoded, and said
    assert s["rgb_codec"] == "av1" and "off the constant frame rate" in s["rgb_not_copied"]
    rrd = tmp_path / "ep0.rrd"
    assert log_episode(out, 0, save=rrd) == n
    rerun = subprocess.run([venv_tool("rerun"), "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert rerun.returncode == 0, rerun.stderr
    entities = {str(c.entity_path) for c in RrdReader(rrd).stream().to_chunks()}
    assert {"/world/camera/image", "/world/camera/image/hands/0/keypoints", "/world/camera/image/hands/0/grasp"} <= entities
