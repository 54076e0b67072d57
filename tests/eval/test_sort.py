"""Brick-sorting trials (seed 004): one small cluttered scene per method, its Table I counts adding
up, the same counts from the same seed in another process; grasps hold by friction (no weld in
the scene); the choice rules of `ours` on hand-made seen scenes."""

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


def _seen(bricks, state="cluttered"):
    """A perceived scene of seen bricks in one region (no points: every grasp has room)."""
    import numpy as np

    from lfd.perception.bricks import BrickScene
    from tests.policies.test_sort_primitives import _region

    for b in bricks:
        b.region = 0
    region = _region(bricks)
    region.state = state
    return BrickScene(None, np.zeros((0, 3)), np.zeros(0, int), bricks, [region])


def _seen_brick(xy, studs=2, neighbours=0, top=0.024):
    """A flat brick on the table (`_brick` of the primitives' tests); studs 0: two seen as one."""
    from dataclasses import replace

    from tests.policies.test_sort_primitives import _brick

    b = replace(_brick(xy, studs=studs or 2, top=top), neighbours=neighbours)
    return replace(b, studs=0, size=(0.1, b.size[1])) if not studs else b


def test_ours_picks_a_brick_the_fingers_have_room_for_before_a_higher_one():
    """After MAX_PUSHES at a region, bricks are picked as seen: one with room for both fingers and
    a known length before a higher one without."""
    from lfd.eval.sort import MAX_PUSHES, _choose, _Memory

    low, high = _seen_brick((0.50, 0.0), neighbours=1), _seen_brick((0.53, 0.0), neighbours=1, top=0.04)
    seen = _seen([low, high])
    memory = _Memory()
    memory.add(seen.regions[0].box[0], pushes=MAX_PUSHES)
    assert _choose(seen, "ours", memory, {0: (0.0, 0.0), 1: None}) == ("pick", low)
    assert _choose(seen, "ours", memory, {0: None, 1: None}) == ("pick", high)


def test_bricks_given_up_are_spread_then_tried_again_and_the_robot_stops():
    """Every brick left was tried MAX_TRIES times where it lies: their region is spread MAX_LOOSEN
    times at that place, then the robot stops."""
    from lfd.eval.sort import MAX_LOOSEN, MAX_TRIES, _choose, _Memory

    b = _seen_brick((0.50, 0.0), studs=0)
    seen = _seen([b])
    memory = _Memory()
    memory.add(b.centre, picks=MAX_TRIES)
    actions = [_choose(seen, "ours", memory, {0: None})[0] for _ in range(MAX_LOOSEN + 1)]
    assert actions == ["spread"] * MAX_LOOSEN + ["none"]


def test_a_retry_starts_from_the_next_grasp_place():
    import numpy as np

    from lfd.policies.sort_primitives import grasp_pose

    b = _seen_brick((0.50, 0.0))
    assert grasp_pose(b, np.zeros((0, 3)), 0.75) == (0.0, 0.0)
    assert grasp_pose(b, np.zeros((0, 3)), 0.75, first=1) == (np.pi / 2, 0.0)     # a 2x2 turned a quarter
    assert grasp_pose(b, np.zeros((0, 3)), 0.75, first=2) == (0.0, 0.0)


def test_a_brick_lying_on_others_waits_for_the_tumbles():
    """A brick on top of a pile, with room for the fingers, is not picked while its region may
    still be tumbled: the pile is tumbled first."""
    import numpy as np

    from lfd.eval.sort import _choose, _Memory

    below, on_top = _seen_brick((0.50, 0.0), neighbours=1), _seen_brick((0.51, 0.0), neighbours=1, top=0.043)
    on_top.centre = np.array([0.51, 0.0, 0.75 + 0.0195 + 0.0192])
    seen = _seen([below, on_top], state="piled")
    assert _choose(seen, "ours", _Memory(), {0: None, 1: (0.0, 0.0)}) == ("tumble", seen.regions[0])
