"""Sim benchmark: physics steps per second, RGB+depth renders per second at 640x480, and the wall
time of recording a 10 s, 30 fps demo, each as a ratio to real time.

    MUJOCO_GL=egl .venv/bin/python eval/bench/bench_sim.py
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")


def main() -> None:
    from lfd.sim.record import prepare_demo, record_demo, simulate
    from lfd.sim.render import CameraRenderer
    from lfd.sim.scenes import CAMERA_NAME

    sc, model, data, script, n, sub = prepare_demo("pour", seed=1, duration=10.0)  # 35 beads
    t0 = time.perf_counter()
    simulate(model, data, script, range(n), sub, lambda k: None)
    physics = time.perf_counter() - t0
    steps = n * sub
    print(f"physics: {steps} steps in {physics:.2f} s = {steps / physics:,.0f} steps/s "
          f"= {steps * model.opt.timestep / physics:.1f}x real time ({sc.config.n_material} pieces)")

    cam = sc.config.camera
    with CameraRenderer(model, CAMERA_NAME, cam.width, cam.height) as r:
        r.rgb(data), r.depth(data)
        k = 100
        t0 = time.perf_counter()
        for _ in range(k):
            r.rgb(data)
            r.depth(data)
        render = time.perf_counter() - t0
    print(f"render: {k / render:.1f} RGB+depth frames/s at {cam.width}x{cam.height} "
          f"= {k / render / cam.fps:.2f}x real time at {cam.fps} fps")

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        s = record_demo(Path(tmp) / "demo", seed=1, duration=10.0)
        rec = time.perf_counter() - t0
    print(f"record-demo: {s['frames']} frames ({s['duration']:.1f} s of demo) in {rec:.1f} s "
          f"= {s['duration'] / rec:.2f}x real time (budget: 60 s)")


if __name__ == "__main__":
    main()
