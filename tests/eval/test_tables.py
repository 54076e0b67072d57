"""The thesis's tables page: every cell enumerated once, cells showing the thesis's (clean) success
beside the 75 % rule's, the run's conditions stated."""

from lfd.eval.tables import _cells, markdown

DEMOS = {"beads": {"source": "cup_small", "target": "cup_large", "material": "beads"},
         "pingpong": {"source": "cup_small", "target": "cup_large", "material": "pingpong"}}


def _row(table, policy, source, target, material, success, clean, seed=0):
    return {"table": table, "policy": policy, "demo_material": "beads", "source": source, "target": target,
            "material": material, "success": success, "clean": clean, "reason": "ok" if success else "missed target",
            "seed": seed, "poured_fraction": 1.0 if success else 0.0, "spillage": 0.0 if clean else 0.05,
            "deviation": 0.0, "dtw_m": 0.01, "cpu_s": 9.0, "grasp": "rim side+ yaw+1", "demo": "ds_beads#0"}


def test_every_cell_once_and_the_own_cell_not_twice():
    cells = list(_cells(DEMOS, "beads"))
    assert len(cells) == 16 + 3 + 4                       # 4 x 4 containers, materials (own cell in 9.1), baseline
    assert len({(t, dm, c) for t, dm, c, _ in cells}) == len(cells)
    assert ("9.2", "beads", ("cup_small", "cup_large", "beads"), False) not in cells


def test_cells_show_clean_successes_then_the_75_percent_rule():
    rows = [_row("9.1", "ours", "cup_small", "cup_large", "beads", True, True, 0),
            _row("9.1", "ours", "cup_small", "cup_large", "beads", True, False, 1),
            _row("9.1", "ours", "bowl", "bottle", "beads", False, False, 0),
            _row("baseline", "dinobot", "cup_small", "cup_large", "beads", False, False, 0)]
    res = {"own_cell": ["cup_small", "cup_large", "beads"], "datasets": {"beads": "ds_beads", "pingpong": "ds_pp"},
           "trials_per_cell": 2, "seed": 7000, "success_share": 0.75, "cpu_s": 36.0, "rows": rows,
           "depth_noise": "default"}
    page = markdown(res)
    own = next(line for line in page.splitlines() if line.startswith("| cup_small |"))
    assert own.split(" | ")[3] == "50% (1/2) · 100%"      # cup_large column: 1 of 2 clean, both by the rule
    assert "placement seeds 7000..7001" in page and "sensor's noise (`default`)" in page
    assert "no weld" in page and "missed target: 1" in page
