"""RGB-D demo folders -> LeRobot datasets: loadable, faithful to perception and to the sim's truth,
independent of the worker count, resumable after kill -9, trainable with lerobot-train."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from lfd import constants as C
from lfd.cli.main import main
from lfd.datasets.build import build_dataset
from lfd.datasets.extract import extract_episode
from lfd.datasets.inspect import validate_dataset
from tests.conftest import venv_tool
from tests.datasets.conftest import NO_HANDS, col as _col, parquet_hash as _parquet_hash, video_hashes as _video_hashes

def test_loads_with_lerobot_and_matches_perception(built, small_demos):
    out, summary = built
    ds = LeRobotDataset("t/pour", root=out, video_backend="pyav")
    n = [json.loads((d / "groundtruth.json").read_text())["n_frames"] for d in small_demos]
    assert ds.meta.total_episodes == 3 and len(ds) == sum(n)
    np.testing.assert_allclose(_col(ds, "timestamp").ravel(), _col(ds, "frame_index").ravel() / ds.fps, atol=1e-6)
    ep = _col(ds, "episode_index").ravel()
    expected = extract_episode(small_demos[1], NO_HANDS)
    np.testing.assert_array_equal(_col(ds, C.OBS_STATE)[ep == 1], expected.state)
    np.testing.assert_array_equal(_col(ds, C.ACTION)[ep == 1], expected.action)
    item = ds[0]
    assert item[C.OBS_DEPTH].shape == (1, 240, 320) and item["task"].startswith("pour the")
    assert validate_dataset(out) == []
    from lfd.datasets.calibration import read_dataset_calibration

    cam = read_dataset_calibration(out, episode=2)[C.CAMERA_NAME]
    demo_cam = json.loads((small_demos[2] / "camera.json").read_text())
    np.testing.assert_allclose(cam.K, demo_cam["K"])
    np.testing.assert_allclose(cam.world_from_camera, demo_cam["world_from_camera"])


def _quat_axis(q):
    w, x, y, z = q
    return np.array([2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)])


def test_source_centre_track_matches_ground_truth(built, small_demos):
    out, _ = built
    ds = LeRobotDataset("t/pour", root=out, video_backend="pyav")
    state, ep = _col(ds, C.OBS_STATE), _col(ds, "episode_index").ravel()
    for e, demo in enumerate(small_demos):
        gt = json.loads((demo / "groundtruth.json").read_text())
        s = state[ep == e][:, :9]
        valid = s[:, 8] > 0.5
        pos = np.array(gt["poses"]["source"]["pos"])
        axis = np.array([_quat_axis(q) for q in gt["poses"]["source"]["quat_wxyz"]])
        centre = pos + axis * gt["containers"]["source"]["height"] / 2
        err = np.linalg.norm(s[valid, :3] - centre[valid], axis=1)
        assert valid.mean() > 0.8 and np.median(err) <= 0.005, (e, valid.mean(), np.median(err))


def test_workers_do_not_change_the_dataset(built, small_demos, tmp_path, capfd):
    out2 = tmp_path / "w2"
    build_dataset(small_demos, out2, "t/pour", workers=2, opts=NO_HANDS, progress=False)
    assert "moov" not in capfd.readouterr().err   # FFmpeg's chatter while lerobot joins the episodes' videos
    assert _parquet_hash(out2) == _parquet_hash(built[0])
    assert len(_video_hashes(out2)) == 2 and _video_hashes(out2) == _video_hashes(built[0])   # byte for byte
    h1 = [r["hash"] for r in built[1]["report"]]
    assert h1 == [r["hash"] for r in json.loads((out2 / "meta" / "lfd_build.json").read_text())["report"]]


def _psnr(a: np.ndarray, b: np.ndarray) -> float:
    return float(10 * np.log10(255.0**2 / np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)))


def test_video_codecs_keep_the_frames(built, small_demos, tmp_path):
    """RGB: the demo's own H.264 stream copied by default (every frame as the demo decodes it),
    AV1 (lerobot's default) and H.264 encoded on request, close to the demo's frames; the same
    extracted features and stats whatever the codec; depth: lossless on lerobot's 12-bit quantisation."""
    from lerobot.datasets.depth_utils import dequantize_depth, quantize_depth

    from lfd.datasets.features import depth_encoder
    from lfd.datasets.inspect import dataset_info
    from lfd.datasets.sources import open_source

    roots = {"copy": built[0]}
    for codec in ("av1", "h264"):
        roots[codec] = tmp_path / codec
        build_dataset(small_demos[:1], roots[codec], "t/pour", opts=NO_HANDS, progress=False, video_codec=codec)
    src = list(open_source(small_demos[0]).frames())
    de = depth_encoder()
    q = dict(depth_min=de.depth_min, depth_max=de.depth_max, shift=de.shift, use_log=de.use_log)
    for codec, root in roots.items():
        ds = LeRobotDataset("t/pour", root=root, video_backend="pyav")
        assert ds.meta.features[C.OBS_IMAGE]["info"]["video.codec"] == ("h264" if codec == "copy" else codec)
        assert dataset_info(root)["features"][C.OBS_IMAGE]["codec"] == ("h264" if codec == "copy" else codec)
        for i in (0, 7, len(src) - 1):
            item = ds[i]
            rgb = (item[C.OBS_IMAGE].permute(1, 2, 0).numpy() * 255).round()
            if codec == "copy":
                np.testing.assert_array_equal(rgb, src[i][0])
            else:
                assert _psnr(rgb, src[i][0]) > 35.0, (codec, i)
            want = dequantize_depth(quantize_depth(src[i][1][..., None], video_backend=None, **q), **q,
                                    output_tensor=False, output_channel_last=True)
            np.testing.assert_array_equal(item[C.OBS_DEPTH].numpy()[0], want[..., 0])
        ep = _col(ds, C.OBS_STATE)
        np.testing.assert_array_equal(ep, _col(LeRobotDataset("t/pour", root=built[0], video_backend="pyav"),
                                               C.OBS_STATE)[:len(ep)])
    assert built[1]["rgb_codec"] == "copy" and built[1]["rgb_not_copied"] is None
    from lfd.datasets.remux import check_same_streams
    from lfd.errors import LfdUserError

    with pytest.raises(LfdUserError, match="rebuild both with the same --video-codec"):
        check_same_streams([built[0], roots["av1"]])   # one file cannot hold H.264 and AV1 episodes


@pytest.mark.slow
def test_resume_after_kill_9_equals_uninterrupted(built, small_demos, tmp_path):
    out = tmp_path / "ds"
    cmd = [sys.executable, "-m", "lfd.cli.main", "dataset", "build", *map(str, small_demos),
           "--out", str(out), "--repo-id", "t/pour", "--no-hands"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    cache = tmp_path / "ds.lfd-build"
    deadline = time.time() + 300
    # killed as the first episode's part lands: the chunks of the next are running by then, the last's not yet
    while not list(cache.glob("episode_000000.*.npz")) and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not out.exists(), "killed mid-build yet the dataset root exists"
    done = sorted(p.name for p in cache.glob("episode_*.containers.npz"))
    assert 1 <= len(done) < 3, done
    assert main([*cmd[3:], "--resume"]) == 0                             # resumed in this process
    assert _parquet_hash(out) == _parquet_hash(built[0])
    report = json.loads((out / "meta" / "lfd_build.json").read_text())["report"]
    assert [r["hash"] for r in report] == [r["hash"] for r in built[1]["report"]]
    assert LeRobotDataset("t/pour", root=out, video_backend="pyav").meta.total_frames == built[1]["frames"]


@pytest.mark.slow
def test_lerobot_train_act_runs_on_a_built_dataset(built, tmp_path):
    out, _ = built
    features = {C.OBS_IMAGE: {"type": "VISUAL", "shape": [3, 240, 320]},
                C.OBS_STATE: {"type": "STATE", "shape": [len(C.STATE_NAMES)]}}
    cmd = [venv_tool("lerobot-train"), "--dataset.repo_id=t/pour", f"--dataset.root={out}",
           "--dataset.video_backend=pyav", "--policy.type=act", "--policy.pretrained_backbone_weights=null",
           "--policy.device=cpu", "--policy.push_to_hub=false", "--steps=4", "--batch_size=2",
           "--policy.dim_model=32", "--policy.n_heads=2", "--policy.dim_feedforward=64", "--policy.n_encoder_layers=1",
           "--policy.n_decoder_layers=1", "--policy.n_vae_encoder_layers=1", "--policy.chunk_size=5",
           "--policy.n_action_steps=5", "--num_workers=0", "--save_checkpoint=false", "--wandb.enable=false",
           f"--output_dir={tmp_path / 'train'}", "--log_freq=2", f"--policy.input_features={json.dumps(features)}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "End of training" in proc.stdout + proc.stderr


@pytest.mark.slow
def test_rerun_file_of_a_demo_episode(built, tmp_path):
    from rerun.chunk import RrdReader

    from lfd.viz.episode import log_episode

    rrd = tmp_path / "ep.rrd"
    log_episode(built[0], 1, save=rrd)
    proc = subprocess.run([venv_tool("rerun"), "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    entities = {str(c.entity_path) for c in RrdReader(rrd).stream().to_chunks()}
    need = {"/world/camera/image", "/world/camera/image/depth", "/world/cylinders/source",
            "/world/cylinders/target", "/world/points/source", "/state/source.cx", "/action/dx"}
    assert need <= entities, need - entities
