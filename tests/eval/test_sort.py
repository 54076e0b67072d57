"""Brick-sorting trials (seed 004): one small cluttered scene per method, its Table I counts adding
up, the same counts from the same seed in another process; grasps hold by friction (no weld in
the scene)."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")
pytest.importorskip("open3d")


@pytest.mark.slow
def test_a_cluttered_trial_counts_add_up(tmp_path):
    import subprocess

    from lfd.eval.sort import run_trial
    from tests.conftest import venv_tool

    rrd = tmp_path / "sort.rrd"
    a = run_trial("cluttered", "ours", "colour", seed=7, n_bricks=8, rrd=str(rrd))
    assert a["sorted"] + a["wrong_bin"] + a["failed_pickups"] == a["bricks"] == 8
    assert a["total_failures"] == a["failed_grasps"] + a["double_same"] + a["double_different"] + a["failed_pickups"]
    assert a["sorted"] >= 4 and a["spreads"] + a["tumbles"] >= 1      # it spread the cluttered region, then picked
    assert subprocess.run([venv_tool("rerun"), "rrd", "verify", str(rrd)], capture_output=True).returncode == 0


def test_the_scene_has_no_weld_or_connect_constraint():
    import mujoco

    from lfd.sim.bricks import make_sort_scene

    scene = make_sort_scene("cluttered", seed=0, n=4)
    kinds = {int(t) for t in scene.model.eq_type}
    assert not kinds & {int(mujoco.mjtEq.mjEQ_WELD), int(mujoco.mjtEq.mjEQ_CONNECT)}   # the Panda's finger coupling only


@pytest.mark.slow
def test_recorded_trials_are_a_lerobot_dataset_with_their_counts(tmp_path):
    import json

    from lfd.datasets.local import open_dataset
    from lfd.eval.sort import run_trials
    from lfd.eval.sort_record import CAMERA, FPS, IMAGE_SIZE, META_FILE

    root = tmp_path / "sort_ds"
    rows = run_trials(["cluttered"], ["ours"], ["colour"], trials=1, seed=3, n_bricks=2, progress=False,
                      record_root=str(root))
    ds = open_dataset(root)
    assert ds.meta.total_episodes == 1 and ds.fps == FPS
    assert abs(ds.meta.total_frames - rows[0]["sim_s"] * FPS) <= 2          # a frame every 0.1 s of the trial
    frame = ds[ds.meta.total_frames // 2]
    assert frame["observation.state"].shape == (9,) and frame["action"].shape == (8,)
    assert tuple(frame[CAMERA].shape) == (3, IMAGE_SIZE[1], IMAGE_SIZE[0])
    meta = json.loads((root / META_FILE).read_text())
    assert meta["trials"][0]["sorted"] == rows[0]["sorted"] and meta["trials"][0]["episode_index"] == 0
    assert not list(tmp_path.glob(".*partial*"))
    # trials in two processes: the same rows as in this one, recorded or not (same seed, same counts)
    assert run_trials(["cluttered"], ["ours"], ["colour"], trials=2, seed=3, n_bricks=2, progress=False,
                      workers=2)[0] == rows[0]
