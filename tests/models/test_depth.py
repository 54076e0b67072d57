"""The mobile robot's monocular depth network: its floor prior, a few training steps end to end
(views -> `lfd train depth` -> a folder that loads and predicts), determinism, and the policy
running on it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lfd.cli.main import main

SIZE = 96


@pytest.fixture(scope="module")
def views(tmp_path_factory):
    out = tmp_path_factory.mktemp("depth") / "views"
    assert main(["sim", "arena-views", "--depth", "--images", "6", "--size", str(SIZE), "--test-share", "0.34",
                 "--seed", "7", "--out", str(out), "--no-progress"]) == 0
    return out


def test_the_floor_prior_is_the_floor_the_camera_sees(views):
    """Where the renderer's depth is the floor's, the prior from K and the mount equals it within 0.5 %."""
    from lfd.cli.train_depth import camera
    from lfd.models.depth import FAR, floor_prior, load_views

    K, mount = camera(SIZE)
    prior = floor_prior(K, mount, SIZE, SIZE)
    _, rgb, depth = load_views(views, "train")
    assert rgb.shape == (4, SIZE, SIZE, 3) and depth.dtype == np.float32
    ratio = depth / prior
    floor = np.abs(np.log(ratio)) < 0.02
    assert floor.mean() > 0.3 and abs(np.median(ratio[floor]) - 1) < 0.005
    assert (prior[0] == FAR).all() and (prior[-1] < 0.25).all()        # the top row sees the sky, the bottom the floor


def test_a_few_steps_train_a_model_that_loads_predicts_and_repeats(views, tmp_path, capsys):
    from lfd.cli.train_depth import camera
    from lfd.models.depth import load_depth_model

    args = ["train", "depth", "--data", str(views), "--steps", "3", "--batch", "2", "--crop", "32", "--width", "4",
            "--levels", "2", "--threads", "1", "--no-progress"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert "median |error|" in capsys.readouterr().out
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    a, b = ((tmp_path / n / "weights.safetensors").read_bytes() for n in "ab")
    assert a == b                                                      # same seed, same bytes
    meta = json.loads((tmp_path / "a" / "config.json").read_text())
    assert meta["train"]["steps_run"] == 3 and meta["test"]["band_m"] == [0.3, 1.5]
    assert (tmp_path / "a" / "eval.md").is_file() and (tmp_path / "a" / "eval.png").is_file()
    model = load_depth_model(tmp_path / "a")
    K, mount = camera(SIZE)
    rgb = np.zeros((SIZE, SIZE, 3), np.uint8)
    d = model.predict(rgb, K, mount)
    assert d.shape == (SIZE, SIZE) and d.dtype == np.float32 and np.isfinite(d).all()
    assert (d[0] == 0).all() and (d[-1] > 0).all()     # the sky is no return, as for the RGB-D camera
    from lfd.eval.depth_accuracy import main as score

    capsys.readouterr()
    assert score([str(tmp_path / "a"), str(views)]) == 0                # every split of the views, as fresh renders
    doc = json.loads(capsys.readouterr().out)
    n = sum(len(f.read_text().splitlines()) for f in (views / "labels").glob("*/*.txt"))     # labelled blocks
    assert doc["splits"] == ["train", "test"] and sum(b["blocks"] for b in doc["by_distance"].values()) <= n
    assert score([str(tmp_path), str(views)]) == 2 and "not a depth model folder" in capsys.readouterr().err


def test_the_policy_reads_depth_from_the_network(views, tmp_path):
    """--depth mono: the controller's depth frame is the network's, never the sensor's."""
    import gymnasium as gym

    import lfd.envs  # noqa: F401 - registers lfd/Mobile-v0
    from lfd.envs import spec as S
    from lfd.policies import PolicyOptions, make_policy

    assert main(["train", "depth", "--data", str(views), "--steps", "1", "--batch", "1", "--crop", "32", "--width", "4",
                 "--levels", "2", "--threads", "1", "--no-progress", "--out", str(tmp_path / "m")]) == 0
    env = gym.make("lfd/Mobile-v0", camera_size=SIZE)
    obs, _ = env.reset(seed=3)
    policy = make_policy("mobile_fsm", env.unwrapped.env_info, PolicyOptions(depth="mono", depth_model=tmp_path / "m"))
    policy.reset(obs, env.unwrapped.task_description)
    sensed = obs[S.DEPTH]["head"]
    depth = policy._depth(obs)
    assert depth.shape == sensed.shape and not np.array_equal(depth, sensed)
    assert np.array_equal(depth, policy.depth_model.predict(obs[S.PIXELS]["head"], policy.K, policy.base_from_camera))
    assert policy.act(obs).shape == (7,)
    env.close()
