"""Evaluated trials recorded as a LeRobot dataset: two chunks (as two workers write them) merged in trial order."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lfd.eval.runner import Episode


def test_two_chunks_trials_become_one_dataset_in_trial_order(tmp_path):
    """The two chunks run here, in turn, as two workers run them (record_trials: the same calls)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from lfd.datasets.calibration import read_dataset_calibration
    from lfd.datasets.inspect import validate_dataset
    from lfd.eval.runner import _run_chunk
    from lfd.eval.trial_record import TRIALS_FILE, RecordSpec, _merge
    from lfd.fileio import publish
    from lfd.policies import PolicyOptions

    env_kwargs = {"n_blocks": 1, "max_episode_steps": 12}
    spec = RecordSpec.for_env("mobile", "head", (104, 104), **env_kwargs)
    parts, out = tmp_path / ".trials.partial", tmp_path / "trials"
    kwargs = {"env_kwargs": env_kwargs, "record": (spec, parts)}
    trials = [t for i, seed in enumerate((3, 4)) for t in
              _run_chunk(("mobile", "mobile_fsm", [Episode(seed)], PolicyOptions(), kwargs, i))]
    _merge(spec, parts, progress=False)
    publish(parts / "all", out)
    assert [t.seed for t in trials] == [3, 4]
    ds = LeRobotDataset("lfd/mobile_trials", root=out, video_backend="pyav")
    assert ds.meta.total_episodes == 2 and ds.meta.total_frames == sum(t.steps for t in trials) == 24
    assert ds.meta.features["observation.state"]["names"][-2:] == ["wheel_left", "wheel_right"]
    frame = ds[12]                                   # the second trial's first frame
    assert int(frame["episode_index"]) == 1 and tuple(frame["observation.images.head"].shape) == (3, 104, 104)
    assert frame["task"].startswith("move the ")
    rows = json.loads((out / TRIALS_FILE).read_text())["trials"]
    assert [(r["seed"], r["episode_index"], r["steps"]) for r in rows] == [(3, 0, 12), (4, 1, 12)]
    assert np.isfinite(np.asarray(ds.hf_dataset["action"])).all()
    assert validate_dataset(out) == []
    cam = read_dataset_calibration(out, 1)["head"]         # the head camera at the recorded 104 px
    assert (cam.width, cam.height) == (104, 104) and cam.world_from_camera is None
    assert float(cam.K[0, 2]) == pytest.approx((104 - 1) / 2, abs=1.0)
