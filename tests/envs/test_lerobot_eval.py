"""lerobot-eval runs lfd's env through its own plugin discovery, with no patch to lerobot."""

from __future__ import annotations

import json
import os
import subprocess

import pytest

from tests.conftest import venv_tool


@pytest.mark.slow
def test_lerobot_eval_runs_our_pour_env_and_writes_eval_info(act_checkpoints, tmp_path):
    out = tmp_path / "eval"
    cmd = [venv_tool("lerobot-eval"), "--env.discover_packages_path=lfd.envs", "--env.type=lfd", "--env.task=pour",
           "--env.episode_length=4", f"--policy.path={act_checkpoints['pour']}", "--policy.device=cpu",
           "--eval.n_episodes=2", "--eval.batch_size=1", "--seed=1000", f"--output_dir={out}"]
    env = {**os.environ, "HF_HUB_OFFLINE": "1"}
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    info = json.loads((out / "eval_info.json").read_text())
    assert info["overall"]["n_episodes"] == 2
    assert info["per_task"][0]["task_group"] == "lfd" and len(info["per_task"][0]["metrics"]["successes"]) == 2
