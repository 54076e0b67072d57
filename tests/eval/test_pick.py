"""Pick evaluation: seeded scenes, the executor with true grasps, failure reasons, one full trial."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from lfd.eval import pick as E
from lfd.policies.cvrzs_pick import CvrzsPick, PickReport
from lfd.policies.pick import Perception, PickPolicy, default_models
from lfd.sim.scenes.pick import _corners, _footprint, rectangles_overlap, random_placements
from lfd.sim.scenes.workspace import WORKSPACE_CENTRE, WORKSPACE_HALF


def _rects(placements):
    out = []
    for p in placements:
        offset, half = _footprint(p.name)
        c, s = np.cos(p.yaw), np.sin(p.yaw)
        out.append(_corners(np.array(p.xy) + np.array([[c, -s], [s, c]]) @ offset, half, p.yaw))
    return out


@pytest.mark.parametrize("seed", range(5))
def test_placements_are_seeded_on_the_mat_and_apart(seed):
    a = random_placements(np.random.default_rng(seed), "screwdriver", 4)
    assert a == random_placements(np.random.default_rng(seed), "screwdriver", 4)
    assert a[0].name == "screwdriver" and len({p.name for p in a}) == 4
    rects = _rects(a)
    lo, hi = np.subtract(WORKSPACE_CENTRE, WORKSPACE_HALF), np.add(WORKSPACE_CENTRE, WORKSPACE_HALF)
    for i, r in enumerate(rects):
        assert np.all(r >= lo) and np.all(r <= hi)
        assert not any(rectangles_overlap(r, q) for q in rects[i + 1:])


def test_rectangle_overlap_test():
    sq = _corners(np.zeros(2), (1.0, 1.0), 0.0)
    assert rectangles_overlap(sq, _corners(np.array([1.9, 0.0]), (1.0, 1.0), 0.0))
    assert not rectangles_overlap(sq, _corners(np.array([2.1, 0.0]), (1.0, 1.0), 0.0))
    # a diamond whose corner would poke into the square only if its axes were ignored
    assert not rectangles_overlap(sq, _corners(np.array([2.3, 2.3]), (1.0, 1.0), np.pi / 4))


class _Oracle(CvrzsPick):
    """The pick executor fed the sim's true grasp and camera: executor and gripper physics alone."""

    def __init__(self, env_info, placements):
        super().__init__(env_info, None)
        self.placements = placements

    def _perceive(self, obs, task):
        from lfd.perception.grasp import tips_to_grasp
        from lfd.sim.scenes import TABLE_HEIGHT
        from lfd.sim.scenes.workspace import Placement, _world_tips, project_px, top_camera

        target = self.placements[0]
        tips = project_px(top_camera(), _world_tips(Placement(target[0], target[1:3], target[3])))
        self.policy = PickPolicy(None, top_camera().camera(), TABLE_HEIGHT)
        return Perception("oracle", "ok", target[0], 1.0, grasp_px=np.array(tips_to_grasp(tips[0], tips[1]), float))


@pytest.mark.parametrize("target", ["pen", "nut", "screwdriver"])
def test_true_grasp_puts_the_object_in_the_bin(target):
    """Executor and gripper physics on their own: the true grasp, exact camera, must succeed."""
    import lfd.envs

    from lfd.eval.runner import TASKS, Episode, run_trial

    env = lfd.envs.make("pick", camera_every=0)
    seed = E.trial_seed(0, target, 0)
    _, info = env.reset(seed=seed, options={"target": target})
    trial = run_trial(env, _Oracle(env.unwrapped.env_info, info["placements"]), "oracle",
                      Episode(seed, {"target": target}), TASKS.get("pick"))
    env.close()
    assert not trial.report.unreachable and trial.metrics.lifted
    assert trial.success and trial.reason == "ok"


def test_failure_reasons_in_order():
    mask = np.full((4, 4), -1, np.int16)
    info = {"target": "pen", "objects": ["pen", "spoon"], "object_mask": mask, "target_pos": np.zeros(3),
            "placements": [("pen", 0.4, 0.0, 0.0), ("spoon", 0.5, 0.0, 0.0)]}
    meter = E.PickMeter(info)

    def reason(status, seen="pen", owner=None, **kw):
        return meter._reason(PickReport("p", status, seen, **kw), owner, "pen")

    assert reason("rejected_prompt", None) == "prompt rejected"
    assert reason("ok", "spoon", "spoon") == "wrong object"
    assert reason("ok", "pen", "spoon") == "wrong object"
    assert reason("not_detected") == "not detected"
    assert reason("refused", owner="pen") == "refused"
    assert reason("ok", owner="pen", unreachable=True) == "unreachable"
    assert reason("ok", owner="pen") == "grasp missed"
    meter.lifted = True
    assert reason("ok", owner="pen") == "slipped"


def test_box_owner_counts_the_truth_mask():
    mask = np.full((10, 10), -1, np.int16)
    mask[2:5, 2:5], mask[6:9, 6:9] = 0, 1
    assert E.box_owner(mask, np.array([0, 0, 5, 5]), ["pen", "nut"]) == "pen"
    assert E.box_owner(mask, np.array([5, 5, 10, 10]), ["pen", "nut"]) == "nut"
    assert E.box_owner(mask, np.array([0, 6, 4, 10]), ["pen", "nut"]) is None


@pytest.mark.slow
def test_one_full_trial_with_the_default_models(tmp_path):
    """prompt -> detector -> CVR-ZS -> calibrated camera -> Panda -> bin, logged to a valid .rrd."""
    from tests.conftest import venv_tool

    models = default_models()
    result = E.evaluate_pick(["pen"], trials=1, seed=0, prompt_dir=models["prompt"],
                             detector_dir=models["detector"], cvrzs_root=models["cvrzs"], rerun_dir=tmp_path)
    row = result["rows"][0]
    assert row["seen"] == "pen"                               # the prompt classifier named the object
    assert row["success"] and row["reason"] == "ok", row      # seed 0: the embedded models pick it
    err = result["calibration"]["errors"]
    assert err["focal_rel_error"] < 0.01 and err["position_error_m"] < 0.005   # the calibration bar
    rrd = list(tmp_path.glob("pick_*pen_*.rrd"))
    assert len(rrd) == 1
    subprocess.run([venv_tool("rerun"), "rrd", "verify", str(rrd[0])], check=True, capture_output=True)
    md, js = E.write_results(result, tmp_path / "pick", "lfd eval pick --default-models --trials 1")
    assert "| pen |" in md.read_text() and js.is_file()


def test_embedded_models_load_and_name_what_they_lack(capsys):
    """The package carries the default chain; asking for an object it has no grasp model for is a
    user error (exit 2, one line), not a traceback."""
    import json

    from lfd.cli.main import main
    from lfd.models.grasp_regressor import GraspCVRZS

    m = default_models()
    assert json.loads((m["detector"] / "config.json").read_text())["backend"] == "tiny"
    assert len(GraspCVRZS.load(m["cvrzs"] / "pen").ensemble.members) == 5
    assert main(["eval", "pick", "--default-models", "--objects", "nut", "--trials", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "no embedded model for nut" in err and "embedded: pen" in err and len(err.splitlines()) == 1
