"""One short mobile trial through the runner with the embedded detector: the robot starts 0.8 m from
the repository's tag facing it, finds and lifts its block (the same seed giving the same trial is the
runner's contract, tests/eval/test_runner.py, which covers (mobile, mobile_fsm))."""

from __future__ import annotations

import math

from lfd.eval.runner import TASKS, Episode, run_trial

START = (2.0 - 0.3 - 0.115 - 0.5, 1.15, math.radians(10))     # 0.8 m from the tag, 10 deg off its normal


def _trial(rrd=None):
    import lfd.envs
    from lfd.policies import PolicyOptions, make_policy

    env = lfd.envs.make("mobile", n_blocks=1, block="red_cube", max_episode_steps=240)
    try:
        policy = make_policy("mobile_fsm", env.unwrapped.env_info, PolicyOptions())
        env.unwrapped.camera_every = policy.camera_every
        return run_trial(env, policy, "mobile_fsm", Episode(7, (("start", START),)), TASKS.get("mobile"), rrd)
    finally:
        env.close()


def test_a_short_trial_finds_and_lifts_its_block(tmp_path):
    from rerun.chunk import RrdReader

    first = _trial(tmp_path / "trial.rrd")            # the head camera has no world pose: logged per step
    states = [s for s, _ in first.report.transitions]
    assert first.metrics.lifted and states[:2] == ["NAV_REPOSITORY", "NAV_BLOCK"] and "PICK" in states, first.row()
    entities = {str(c.entity_path) for c in RrdReader(tmp_path / "trial.rrd").stream().to_chunks()}
    need = {"/cameras/head/rgb", "/cameras/head/detections", "/cameras/head/tags", "/depth/head", "/phase",
            "/world/truth/base_path", "/world/truth/blocks", "/outcome"}
    assert need <= entities, need - entities
