"""One complete pour: record a demo, build its dataset, align, execute on the Panda, measure."""

import json
import subprocess

import pytest

from tests.conftest import venv_tool


@pytest.mark.slow
def test_one_pour_end_to_end(tmp_path):
    from lfd.datasets.build import build_dataset
    from lfd.datasets.extract import ExtractOptions
    from lfd.eval.pour import evaluate_pour
    from lfd.sim.camera import CameraConfig
    from lfd.sim.record import record_demo

    demo = tmp_path / "demo"
    record_demo(demo, seed=4, duration=6.0, source="cup_small", target="cup_large", material="beads",
                camera=CameraConfig(width=320, height=240))
    build_dataset([demo], tmp_path / "ds", repo_id="lfd/ds", opts=ExtractOptions(hands=False))
    res = evaluate_pour(tmp_path / "ds", trials=1, seed=0, rerun_dir=tmp_path / "rrd")
    t = res["trials"][0]
    n = t["n_material"]
    assert sum(t["final"].values()) == n                      # every piece accounted for
    assert 0.0 <= t["poured_fraction"] <= 1.0 and 0.0 <= t["spillage"] <= 1.0
    assert t["final"]["source"] < n                           # the robot did pour something out
    assert t["dtw_m"] is not None and 0.0 <= t["dtw_m"] < 0.2
    rrd = tmp_path / "rrd" / "pour_0.rrd"
    subprocess.run([venv_tool("rerun"), "rrd", "verify", str(rrd)], check=True, capture_output=True)
    json.dumps(res, default=str)
