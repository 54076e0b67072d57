"""The seed-002 summary page: each run's depth and arm from its command, failures by the seed's modes."""

from __future__ import annotations

import json

from lfd.eval.mobile_summary import main, summarize


def _run(tmp_path, name, command, reasons):
    rows = [{"seed": 100 + i, "success": r == "ok", "reason": r, "target_class": c, "cpu_s": 10.0}
            for i, (r, c) in enumerate(reasons)]
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps({"rows": rows, "command": command}))
    return path


def test_a_run_is_summarised_by_its_command_and_the_seeds_modes(tmp_path):
    path = _run(tmp_path, "mono_open", "lfd eval mobile --depth mono --arm open --trials 4 --seed 100",
                [("ok", "red_cube"), ("dropped", "green_cylinder"),
                 ("not picked (detection: the block not found or lost)", "red_cylinder"),
                 ("not picked (depth: the arm closed beside the block)", "red_cube")])
    s = summarize(path)
    assert (s["depth"], s["arm"], s["seeds"], s["success"], s["trials"]) == ("mono", "open", [100, 103], 1, 4)
    assert s["modes"] == {"dropped": 1, "detection": 1, "depth": 1}
    assert s["by_shape"] == {"cube": (1, 2), "sphere": (0, 0), "cylinder": (0, 2)}
    assert main([str(path), "--out", str(tmp_path / "page")]) == 0
    md = (tmp_path / "page.md").read_text()
    assert "23/50, 46 %" in md and "**1/4, 25 %**" in md and "--arm open" in md


def test_a_file_that_is_not_a_run_page_is_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "notes.json"
    bad.write_text("{}")
    assert main([str(bad), "--out", str(tmp_path / "page")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "notes.json" in err[0] and not (tmp_path / "page.md").exists()
