"""Ingest throughput: many short demos through `lfd dataset build`, locally with 1 and 2 workers
and on a local 2-CPU Ray cluster (`--executor ray --workers 2`), as commands (Python's start,
the imports and, for Ray, the cluster's start included), interleaved per run.

    MUJOCO_GL=egl .venv/bin/python eval/bench/bench_ingest.py --demos 20 --runs 2 --rss-demos 100

Reports demos per minute (median and range over the runs) and the ratio of each to the local
`--workers 2` path of the same runs, then the memory ceiling: the peak summed RSS of the command's
whole process tree (main process, extraction processes, or the Ray driver, raylet, GCS and
workers), sampled every 0.1 s, building `--rss-demos` demos of 1 s each.  The demos are seeded
sim demos (640x480 RGB-D, 30 fps, no hand in view; MediaPipe hands on, the build's default),
recorded once into `--work` and reused.  Every build is checked to hold all its episodes.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

LFD = str(Path(sys.executable).with_name("lfd"))
CONFIGS = {"local, 1 worker": ["--workers", "1"], "local, 2 workers": ["--workers", "2"],
           "ray, local 2-CPU cluster": ["--executor", "ray", "--workers", "2"]}
BASE = "local, 2 workers"


def record(root: Path, n: int, duration: float, seed0: int) -> list[Path]:
    from lfd.sim.record import record_demo

    out = []
    for i in range(n):
        d = root / f"d{duration:g}s_{seed0 + i:04d}"
        if not (d / "groundtruth.json").is_file():
            record_demo(d, seed=seed0 + i, duration=duration)
        out.append(d)
    return out


def _tree_rss(root_pid: int) -> int:
    """Summed VmRSS (bytes) of `root_pid` and all its descendants."""
    children: dict[int, list[int]] = {}
    rss: dict[int, int] = {}
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            fields = dict(line.split(":", 1) for line in status.read_text().splitlines() if ":" in line)
        except OSError:
            continue
        pid, ppid = int(fields["Pid"]), int(fields["PPid"])
        children.setdefault(ppid, []).append(pid)
        rss[pid] = int(fields.get("VmRSS", "0 kB").split()[0]) * 1024
    total, todo = 0, [root_pid]
    while todo:
        p = todo.pop()
        total += rss.get(p, 0)
        todo += children.get(p, [])
    return total


def run(demos: list[Path], out: Path, extra: list[str]) -> tuple[float, int]:
    """(wall seconds, peak tree RSS bytes) of one build command."""
    cmd = [LFD, "dataset", "build", *map(str, demos), "--out", str(out), "--repo-id", "bench/ingest", *extra]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    peak, done = [0], threading.Event()

    def sample():
        while not done.wait(0.1):
            peak[0] = max(peak[0], _tree_rss(proc.pid))

    t = threading.Thread(target=sample, daemon=True)
    t.start()
    _, err = proc.communicate()
    wall = time.perf_counter() - t0
    done.set()
    t.join()
    if proc.returncode != 0:
        sys.exit(f"bench: {' '.join(extra)} failed: {err.strip().splitlines()[-1] if err.strip() else proc.returncode}")
    episodes = json.loads((out / "meta" / "info.json").read_text())["total_episodes"]
    assert episodes == len(demos), (episodes, len(demos))
    return wall, peak[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--demos", type=int, default=20, help="demos per throughput build")
    ap.add_argument("--duration", type=float, default=2.0, help="seconds per throughput demo")
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--rss-demos", type=int, default=100, help="1 s demos for the memory ceiling (0: skip)")
    ap.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "lfd_bench_ingest")
    a = ap.parse_args()
    os.environ.setdefault("MUJOCO_GL", "egl")
    demos = record(a.work / "demos", a.demos, a.duration, 2000)
    walls: dict[str, list[float]] = {k: [] for k in CONFIGS}
    for r in range(a.runs):
        for name, extra in CONFIGS.items():
            out = Path(tempfile.mkdtemp(dir=a.work)) / "ds"
            walls[name].append(run(demos, out, extra)[0])
            print(f"run {r}: {name}: {walls[name][-1]:.1f} s", flush=True)
    base = statistics.median(walls[BASE])
    print(f"\n{a.demos} demos of {a.duration:g} s (640x480 RGB-D, 30 fps, hands on), {a.runs} runs, "
          f"{os.cpu_count()} CPUs")
    print("| how | demos/min | wall s | vs local, 2 workers |\n|---|---|---|---|")
    for name, w in walls.items():
        m = statistics.median(w)
        print(f"| {name} | {60 * a.demos / m:.1f} [{60 * a.demos / max(w):.1f}-{60 * a.demos / min(w):.1f}] "
              f"| {m:.1f} | {base / m:.2f}x |")
    if a.rss_demos:
        many = record(a.work / "demos", a.rss_demos, 1.0, 5000)
        print(f"\nmemory ceiling, {a.rss_demos} demos of 1 s:\n| how | wall s | peak RSS of the process tree |\n|---|---|---|")
        for name in (BASE, "ray, local 2-CPU cluster"):
            out = Path(tempfile.mkdtemp(dir=a.work)) / "ds"
            wall, peak = run(many, out, CONFIGS[name])
            print(f"| {name} | {wall:.1f} | {peak / 2**30:.2f} GiB |", flush=True)


if __name__ == "__main__":
    main()
