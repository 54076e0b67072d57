"""One human demo -> robot episodes as a LeRobot dataset -> lerobot-train -> closed-loop trials, on
lfd's runner and through lerobot-eval.  Small: a few steps of each, to test the loop, not the skill."""

from __future__ import annotations

import json
import os
import subprocess

import numpy as np
import pytest

from lfd.cli.main import main
from tests.conftest import made_once, venv_tool

TINY_ACT = ("policy.chunk_size: 5\n  policy.n_action_steps: 5\n  policy.dim_model: 32\n  policy.n_heads: 2\n"
            "  policy.dim_feedforward: 64\n  policy.n_encoder_layers: 1\n  policy.n_decoder_layers: 1\n"
            "  policy.latent_dim: 8\n  policy.n_vae_encoder_layers: 1\n")


@pytest.fixture(scope="module")
def rollouts(pour_dataset, tmp_path_factory):
    """Two replayed pours cut at 40 steps (failures, kept), with the camera and the scene state."""
    def make(root):
        assert main(["dataset", "rollouts", "--task", "pour", "--from-dataset", str(pour_dataset), "--policy", "replay",
                     "--episodes", "2", "--seed", "3", "--max-steps", "40", "--images", "--env-state",
                     "--out", str(root / "ro"), "--no-progress"]) == 0

    return made_once(tmp_path_factory, "rollouts", make) / "ro"


def _recipe(tmp_path, extra: str = "") -> str:
    path = tmp_path / "recipe.yaml"
    path.write_text(f"type: act\nsteps: 2\nbatch_size: 2\nlog_freq: 1\nsave_freq: 2\nlerobot:\n  {TINY_ACT}{extra}")
    return str(path)


def test_rollouts_are_a_lerobot_dataset_with_their_origin(rollouts, pour_dataset):
    from lfd.datasets.local import open_dataset

    ds = open_dataset(rollouts)
    feats = ds.meta.features
    assert {"observation.state", "action", "observation.environment_state", "observation.images.front"} <= set(feats)
    assert ds.meta.total_episodes == 2 and ds.meta.total_frames == 80
    doc = json.loads((rollouts / "meta" / "lfd_rollouts.json").read_text())
    assert [e["seed"] for e in doc["episodes"]] == [3, 4] and doc["human_demo"]["dataset"] == str(pour_dataset.resolve())
    assert all(e["kept"] and not e["success"] for e in doc["episodes"])     # cut at 40 steps: failures, kept
    scene = ds.hf_dataset.with_format("numpy")["observation.environment_state"][:]
    assert scene[0][3] > 0.02 and scene[0][8] > 0.02          # both containers seen (radii in metres)
    frames = ds.hf_dataset.with_format("numpy")["frame_index"][:]
    import lfd.envs

    dt = lfd.envs.make("pour", **doc["env_kwargs"]).unwrapped.env_info.control_dt      # 17 x 2 ms
    assert np.allclose(scene[:, -1], frames * dt, atol=1e-5)       # time_s: the robot's own clock
    assert np.allclose(scene[:40, :-1], scene[0, :-1])             # the containers of the first frame
    assert main(["dataset", "validate", str(rollouts)]) == 0


def test_only_successful_refuses_a_set_with_none(pour_dataset, tmp_path, capsys):
    out = tmp_path / "none"
    assert main(["dataset", "rollouts", "--task", "pour", "--from-dataset", str(pour_dataset), "--policy", "replay",
                 "--episodes", "1", "--max-steps", "5", "--only-successful", "--out", str(out), "--no-progress"]) == 2
    assert "no episode kept" in capsys.readouterr().err and not out.exists() and list(tmp_path.iterdir()) == []


def test_rollouts_record_the_camera_at_the_size_asked(pour_dataset, tmp_path):
    from lfd.datasets.local import open_dataset

    out = tmp_path / "small"
    assert main(["dataset", "rollouts", "--task", "pour", "--from-dataset", str(pour_dataset), "--policy", "replay",
                 "--episodes", "1", "--max-steps", "3", "--images", "--image-size", "64x48", "--out", str(out),
                 "--no-progress"]) == 0
    ds = open_dataset(out)
    assert tuple(ds.meta.features["observation.images.front"]["shape"]) == (48, 64, 3)
    assert tuple(ds[0]["observation.images.front"].shape) == (3, 48, 64)


@pytest.mark.parametrize("argv, fragment", [
    (["--task", "pour", "--policy", "cvrzs_pick"], "does not do task 'pour'"),
    (["--task", "pick", "--policy", "cvrzs_pick", "--env-state"], "only the pour has a perceived scene state"),
    (["--task", "pour", "--policy", "replay"], "--from-dataset"),
    (["--task", "stir", "--policy", "replay"], "invalid choice: 'stir'"),
    (["--task", "pour", "--policy", "replay", "--from-dataset", "x", "--image-size", "64x48"], "only with --images"),
    (["--task", "pour", "--policy", "replay", "--image-size", "64"], "give WIDTHxHEIGHT"),
])
def test_bad_rollout_jobs_are_one_line(argv, fragment, tmp_path, capsys):
    assert main(["dataset", "rollouts", *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and len(err.splitlines()) == 1, err


def test_train_policy_refuses_a_dataset_without_what_it_needs(pour_dataset, rollouts, tmp_path, capsys):
    """Joints and actions only (no image, no scene state): nothing tells the policy where the cups are."""
    blind = tmp_path / "blind"
    assert main(["dataset", "rollouts", "--task", "pour", "--from-dataset", str(pour_dataset), "--policy", "replay",
                 "--episodes", "1", "--max-steps", "5", "--out", str(blind), "--no-progress"]) == 0
    capsys.readouterr()
    for argv, fragment in ((["--dataset", str(blind)], "make one with `lfd dataset rollouts --env-state`"),
                           (["--dataset", str(tmp_path / "none")], "not a LeRobot dataset"),
                           (["--dataset", str(rollouts), "--episodes", "3"], "has 2 episodes; pass at most that")):
        assert main(["train", "policy", *argv, "--out", str(tmp_path / "t")]) == 2
        err = capsys.readouterr().err.strip()
        assert fragment in err and len(err.splitlines()) == 1, err
    assert not (tmp_path / "t").exists()


@pytest.mark.slow
def test_a_state_based_act_trains_and_runs_closed_loop(rollouts, pour_dataset, tmp_path, capsys):
    """Trained on joints + the perceived containers and the clock (images dropped) of its first episode, run on
    lfd's runner."""
    recipe = _recipe(tmp_path, '  policy.input_features: {"observation.state": {"type": "STATE", "shape": [9]}, '
                     '"observation.environment_state": {"type": "ENV", "shape": [11]}}\n')
    out = tmp_path / "state_act"
    assert main(["train", "policy", "--dataset", str(rollouts), "--config", recipe, "--out", str(out), "--quiet",
                 "--episodes", "1"]) == 0
    summary = json.loads((out / "lfd_train.json").read_text())
    assert summary["steps_done"] == 2 and len(summary["losses"]) == 2 and (out / "loss.png").is_file()
    assert "--dataset.episodes=[0]" in summary["command"]          # the first episode only
    assert main(["train", "policy", "--dataset", str(rollouts), "--config", recipe, "--out", str(out), "--resume",
                 "--steps", "3", "--quiet"]) == 0                     # continues from its last checkpoint
    resumed = json.loads((out / "lfd_train.json").read_text())
    assert resumed["steps_done"] == 3 and [p[0] for p in resumed["losses"]] == [1, 2, 3]
    assert resumed["command"] == summary["command"] and len(resumed["resumed"]) == 1
    ckpt = out / "checkpoints" / "last" / "pretrained_model"
    assert main(["eval", "run", "--task", "pour", "--policy", "lerobot", "--checkpoint", str(ckpt), "--dataset",
                 str(pour_dataset), "--episodes", "1", "--seed", "1000", "--max-steps", "5", "--out",
                 str(tmp_path / "run"), "--no-progress"]) == 0
    row = json.loads((tmp_path / "run.json").read_text())["rows"][0]
    assert row["steps"] == 5 and row["policy_type"] == "act"
    capsys.readouterr()
    assert main(["eval", "run", "--task", "pick", "--policy", "lerobot", "--checkpoint", str(ckpt),
                 "--episodes", "1", "--out", str(tmp_path / "pick")]) == 2          # a checkpoint of another task
    assert "pass a checkpoint trained for this task" in capsys.readouterr().err


@pytest.mark.slow
def test_an_image_act_trained_on_rollouts_runs_in_lerobot_eval(rollouts, tmp_path):
    """lerobot's own evaluation path: lerobot-eval finds lfd's env through its plugin discovery (no
    patch to lerobot) and runs the checkpoint lerobot-train wrote."""
    recipe = _recipe(tmp_path, '  policy.input_features: {"observation.state": {"type": "STATE", "shape": [9]}, '
                     '"observation.images.front": {"type": "VISUAL", "shape": [3, 240, 320]}}\n')
    out = tmp_path / "image_act"
    assert main(["train", "policy", "--dataset", str(rollouts), "--config", recipe, "--out", str(out), "--quiet"]) == 0
    ev = tmp_path / "eval"
    cmd = [venv_tool("lerobot-eval"), "--env.discover_packages_path=lfd.envs", "--env.type=lfd", "--env.task=pour",
           "--env.episode_length=4", f"--policy.path={out / 'checkpoints' / 'last' / 'pretrained_model'}",
           "--policy.device=cpu", "--eval.n_episodes=2", "--eval.batch_size=1", "--seed=1000", f"--output_dir={ev}"]
    res = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "HF_HUB_OFFLINE": "1"}, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    info = json.loads((ev / "eval_info.json").read_text())
    assert info["overall"]["n_episodes"] == 2
    assert info["per_task"][0]["task_group"] == "lfd" and len(info["per_task"][0]["metrics"]["successes"]) == 2


def test_merged_rollouts_keep_every_episode_and_its_origin(rollouts, pour_dataset, tmp_path, capsys):
    """Another seed range (one hand yaw) merged after the fixture's: lerobot's aggregation, the
    episodes' frames unchanged, lfd's record and calibration in the new episode order."""
    import numpy as np

    from lfd.datasets.calibration import read_dataset_calibration
    from lfd.datasets.local import open_dataset

    more = tmp_path / "more"
    assert main(["dataset", "rollouts", "--task", "pour", "--from-dataset", str(pour_dataset), "--policy", "replay",
                 "--hand-yaw", "+1", "--rim-side", "+1", "--episodes", "1", "--seed", "5", "--max-steps", "40", "--images",
                 "--env-state",
                 "--out", str(more), "--no-progress"]) == 0
    merged = tmp_path / "merged"
    assert main(["dataset", "merge", str(rollouts), str(more), "--out", str(merged), "--no-progress"]) == 0
    ds, a, b = open_dataset(merged), open_dataset(rollouts), open_dataset(more)
    assert ds.meta.total_episodes == 3 and ds.meta.total_frames == 120
    col = lambda d, k: np.asarray(d.hf_dataset.with_format("numpy")[k][:])  # noqa: E731
    for key in ("observation.state", "action", "observation.environment_state"):
        assert np.array_equal(col(ds, key), np.concatenate([col(a, key), col(b, key)]))
    assert list(col(ds, "episode_index")) == [0] * 40 + [1] * 40 + [2] * 40
    doc = json.loads((merged / "meta" / "lfd_rollouts.json").read_text())
    assert [(e["seed"], e["episode_index"], e["source"]) for e in doc["episodes"]] == [(3, 0, 0), (4, 1, 0), (5, 2, 1)]
    assert [m["job"]["hand_yaw"] for m in doc["merged_from"]] == [0, 1] and doc["kept"] == 3
    assert [m["job"]["rim_side"] for m in doc["merged_from"]] == [0, 1]
    assert doc["episodes"][2]["grasp"] == "rim side+ yaw+1"     # the one grasp the flags leave
    assert read_dataset_calibration(merged, 2)["front"].width == read_dataset_calibration(more, 0)["front"].width
    assert main(["dataset", "validate", str(merged)]) == 0
    blind = tmp_path / "blind"
    assert main(["dataset", "rollouts", "--task", "pour", "--from-dataset", str(pour_dataset), "--policy", "replay",
                 "--episodes", "1", "--max-steps", "5", "--out", str(blind), "--no-progress"]) == 0
    capsys.readouterr()
    for argv, fragment in (([str(rollouts), str(blind)], "features differs from"),
                           ([str(rollouts), str(rollouts)], "named twice"),
                           ([str(rollouts), str(pour_dataset)], "not a rollout dataset")):
        assert main(["dataset", "merge", *argv, "--out", str(tmp_path / "m2")]) == 2
        err = capsys.readouterr().err.strip()
        assert fragment in err and len(err.splitlines()) == 1, err
    assert not (tmp_path / "m2").exists()


@pytest.mark.slow
def test_two_training_processes_through_accelerate(rollouts, tmp_path):
    """lerobot's own multi-process training on CPU: `accelerate launch --num_processes 2` of lerobot-train."""
    recipe = _recipe(tmp_path, '  policy.input_features: {"observation.state": {"type": "STATE", "shape": [9]}, '
                     '"observation.environment_state": {"type": "ENV", "shape": [11]}}\n')
    out = tmp_path / "two"
    assert main(["train", "policy", "--dataset", str(rollouts), "--config", recipe, "--out", str(out), "--processes", "2",
                 "--quiet"]) == 0
    summary = json.loads((out / "lfd_train.json").read_text())
    assert "accelerate launch" in summary["command"] and "--num_processes=2" in summary["command"]
    log = (out / "lerobot_train.log").read_text()
    assert "Effective batch size: 2 x 2 = 4" in log, log[-2000:]
    assert summary["steps_done"] == 2 and (out / "checkpoints" / "last" / "pretrained_model" / "model.safetensors").is_file()
