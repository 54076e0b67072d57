"""`lfd eval run`: any registered policy on any task; bad input is one line and exit 2."""

from __future__ import annotations

import json

import pytest

from lfd.cli.main import main


def test_list_names_every_policy_and_its_tasks(capsys):
    from lfd.policies import POLICIES

    assert main(["eval", "run", "--list"]) == 0
    out = capsys.readouterr().out
    for name in POLICIES.names():
        assert name in out


@pytest.mark.parametrize("argv, fragment", [
    ([], "pass --task and --policy"),
    (["--task", "pour", "--policy", "replai"], "did you mean 'replay'"),
    (["--task", "pick", "--policy", "replay"], "does not do task 'pick'"),
    (["--task", "pick", "--policy", "cvrzs_pick", "--episodes", "0"], "argument --episodes: 0"),
    (["--task", "pick", "--policy", "cvrzs_pick", "--seed", "-1"], "argument --seed: -1"),
    (["--task", "pick", "--policy", "cvrzs_pick", "--target", "mug"], "--target mug"),
    (["--task", "pour", "--policy", "replay", "--dataset", "/nonexistent"], "not a LeRobot dataset"),
    (["--task", "pour", "--policy", "replay"], "--dataset is required"),
    (["--task", "pour", "--policy", "lerobot", "--checkpoint", "/nonexistent"], "not a LeRobot checkpoint"),
])
def test_bad_input_is_one_line_and_exit_2(argv, fragment, capsys, tmp_path):
    assert main(["eval", "run", *argv, "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and len(err.splitlines()) == 1, err
    assert not list(tmp_path.iterdir())                    # nothing written


@pytest.mark.slow
def test_a_learned_policy_on_pour_gets_the_demo_as_its_dtw_reference(pour_dataset, act_checkpoints, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["eval", "run", "--task", "pour", "--policy", "lerobot", "--checkpoint", str(act_checkpoints["pour"]),
                 "--dataset", str(pour_dataset), "--episodes", "2", "--seed", "1000", "--max-steps", "5",
                 "--out", str(out), "--no-progress"]) == 0
    doc = json.loads(out.with_suffix(".json").read_text())
    assert [r["seed"] for r in doc["rows"]] == [1000, 1001] and all(r["steps"] == 5 for r in doc["rows"])
    assert all(r["dtw_m"] is not None and r["dtw_m"] > 0 for r in doc["rows"])
    md = out.with_suffix(".md").read_text()
    assert "Regenerate with:" in md and "**Success: 0/2" in md and "95% Wilson interval" in md


def test_parallel_workers_give_the_single_process_rows(pour_dataset, act_checkpoints, tmp_path):
    """--workers 2: spawned processes, rows in seed order, equal to one process's but for cpu_s."""
    rows = {}
    for workers in ("1", "2"):
        out = tmp_path / f"w{workers}"
        assert main(["eval", "run", "--task", "pour", "--policy", "lerobot", "--checkpoint", str(act_checkpoints["pour"]),
                     "--dataset", str(pour_dataset), "--episodes", "3", "--seed", "1000", "--max-steps", "5",
                     "--workers", workers, "--out", str(out), "--no-progress"]) == 0
        rows[workers] = [{k: v for k, v in r.items() if k != "cpu_s"}
                         for r in json.loads(out.with_suffix(".json").read_text())["rows"]]
    assert [r["seed"] for r in rows["2"]] == [1000, 1001, 1002] and rows["1"] == rows["2"]
