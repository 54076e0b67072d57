"""`lfd eval compare` on the committed policy runs: the table agrees with each run's trials."""

from __future__ import annotations

import json
from pathlib import Path

from lfd.cli.main import main

RESULTS = Path(__file__).parents[2] / "eval" / "results" / "policies"


def test_the_table_and_the_plot_follow_the_runs(tmp_path, capsys):
    runs = [RESULTS / "pour_replay_yaw.json", RESULTS / "pour_joints_act_noclock.json"]
    assert main(["eval", "compare", *map(str, runs), "--out", str(tmp_path / "cmp")]) == 0
    doc = json.loads((tmp_path / "cmp.json").read_text())
    for line, path in zip(doc["runs"], runs):
        rows = json.loads(path.read_text())["rows"]
        assert line["k"] == sum(r["success"] for r in rows) and line["n"] == len(rows) == 50
        assert line["clean"] == sum(r["clean"] for r in rows)
    replay, act = doc["runs"]
    assert replay["episodes_trained"] is None and act["episodes_trained"] == 147 and act["train_cpu_min"] > 1
    md = (tmp_path / "cmp.md").read_text()
    assert f"| pour_replay_yaw | replay | 2000-2049 | {replay['k']}/50" in md and "cmp.png" in md
    assert (tmp_path / "cmp.png").stat().st_size > 5000


def test_a_file_that_is_not_a_run_is_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    for text in ("{not json", '{"rows": []}'):
        bad.write_text(text)
        assert main(["eval", "compare", str(bad), "--out", str(tmp_path / "cmp")]) == 2
        err = capsys.readouterr().err.strip()
        assert "pass the OUT.json of `lfd eval run`" in err and len(err.splitlines()) == 1, err
    assert not (tmp_path / "cmp.md").exists()
