"""The thesis's Tables 9.1-9.3, filled from seeded trials, with the DINOBot-style baseline beside.

    from lfd.eval.tables import run_tables
    run_tables({"beads": "outputs/pour/ds_beads", "pingpong": "outputs/pour/ds_pingpong"},
               trials=3, seed=0, out_dir="eval/results")

- Table 9.1: one demo (its first dataset: cup_small -> cup_large, beads), live source x target
  over every registered container, live material = the demo's.
- Table 9.2: demo material (one dataset per material) x live material, live containers = the demo's.
- Table 9.3: Table 9.1's trials grouped by container kind (cups vs bottles; bowls left out).
- Baseline: the demo's own cell and Table 9.2's cells, retrieval over all datasets' demos.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lfd.eval import metrics as M
from lfd.eval.pour import summary
from lfd.eval.report import write_report
from lfd.fileio import atomic_write

TITLE = "Pour evaluation: one demonstration, simulated Panda"


def _cells(demos: dict, main: str):
    """(table, demo material, (source, target, material), baseline?) of every cell."""
    from lfd.sim.containers import CONTAINERS

    d0 = demos[main]
    own = (d0["source"], d0["target"])
    for s in CONTAINERS.names():
        for t in CONTAINERS.names():
            yield "9.1", main, (s, t, d0["material"]), False
    for dm in demos:
        for lm in demos:
            if (dm, lm) != (main, d0["material"]):   # that cell is Table 9.1's own cell: not run twice
                yield "9.2", dm, (*own, lm), False
            yield "baseline", dm, (*own, lm), True


def _run_cell(job: tuple) -> list[dict]:
    """One cell's trials, in this process or a pool's: the env and the policy made from the
    datasets as `lfd eval run` makes them (replay of the cell's demo, or retrieval among all)."""
    from lfd.eval.pour import env_kwargs_for
    from lfd.eval.runner import Episode, run_trials
    from lfd.policies import PolicyOptions
    from lfd.policies.pour import load_demo

    datasets, (table, dm, cell, base), trials, seed, rrd, depth_noise = job
    roots = tuple(Path(r) for r in datasets.values()) if base else (Path(datasets[dm]),)  # retrieval: all, in order
    name = "dinobot" if base else "replay"
    episodes = [Episode(seed + i, name=f"{table}_{'_'.join(cell)}_{seed + i}") for i in range(trials)]
    env_kwargs = {**env_kwargs_for(load_demo(datasets[dm]), *cell), "depth_noise": depth_noise}
    return [{**t.row(), "table": table, "demo_material": dm, "policy": "dinobot" if base else "ours"}
            for t in run_trials("pour", name, episodes, PolicyOptions(datasets=roots), env_kwargs=env_kwargs,
                                rerun_dir=rrd)]


def _in_order(jobs: list[tuple], workers: int):
    """`_run_cell` of each job, yielded in job order: in this process, or over `workers` spawned
    processes (each trial is seeded, so the rows are the same either way; only cpu_s differs)."""
    if workers <= 1:
        yield from map(_run_cell, jobs)
        return
    import concurrent.futures as cf
    import multiprocessing as mp

    from lfd.eval.runner import _worker_init

    with cf.ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=_worker_init,
                                initargs=(1,)) as pool:
        yield from pool.map(_run_cell, jobs)


def run_tables(datasets: dict[str, str | Path], trials: int = 3, seed: int = 0, out_dir="eval/results",
               rerun_dir=None, progress: bool = True, command: str = "", workers: int = 1,
               depth_noise: str | None = None) -> dict:
    """Run every cell `trials` times (placement seeds seed..seed+trials-1), the cells over
    `workers` processes, the live depth with `depth_noise`'s sensor model (None: perfect); write
    pour.{json,md} + PNGs."""
    from tqdm import tqdm

    from lfd.eval.pour import demo_choice

    demos = {m: dict(zip(("source", "target", "material"), demo_choice(root, 0))) for m, root in datasets.items()}
    main = next(iter(datasets))
    cells = list(_cells(demos, main))
    out_dir = Path(out_dir)   # made when the tables are written (a failure leaves no empty folder)
    own_cell = (demos[main]["source"], demos[main]["target"], demos[main]["material"])
    plain = {m: str(r) for m, r in datasets.items()}
    jobs = [(plain, c, trials, seed, rerun_dir if c[1] == main and c[2] == own_cell else None, depth_noise)
            for c in cells]
    rows = []
    bar = tqdm(total=len(cells) * trials, desc=f"eval pour tables ({workers} workers)" if workers > 1 else
               "eval pour tables", disable=not progress)
    for cell_rows in _in_order(jobs, workers):
        rows += cell_rows
        bar.update(len(cell_rows))
        cpu = sum(r["cpu_s"] for r in rows)   # the trials' own, whichever process ran them
        # after each cell, pour.json holds the rows so far: a run cut short keeps what it measured
        res = _result(rows, datasets, trials, seed, cpu, own_cell) | {"depth_noise": depth_noise}
        atomic_write(out_dir / "pour.json", json.dumps({**res, "command": command}, indent=1, default=str) + "\n")
    bar.close()
    plot_curves(rows, demos[main], out_dir / "pour_curves.png")
    write_report(out_dir / "pour", TITLE, command, markdown(res), res)
    return {**res, "command": command}


def _result(rows, datasets, trials, seed, cpu, own) -> dict:
    return {"own_cell": list(own), "datasets": {k: str(v) for k, v in datasets.items()}, "trials_per_cell": trials,
            "seed": seed, "success_share": M.SUCCESS_SHARE, "cpu_s": cpu, "rows": rows}


def _rate(rows) -> str:
    """A cell: the thesis's success (clean: no piece spilled), then the 75 % rule's."""
    if not rows:
        return "-"
    k, c = sum(r["success"] for r in rows), sum(r["clean"] for r in rows)
    return f"{100 * c / len(rows):.0f}% ({c}/{len(rows)}) · {100 * k / len(rows):.0f}%"


def _grid(rows, rkey, ckey, rvals, cvals, title, rname, cname) -> list[str]:
    out = [f"**{title}**", "", f"| {rname} \\ {cname} | " + " | ".join(cvals) + " |",
           "|---|" + "---|" * len(cvals)]
    for rv in rvals:
        cells = [_rate([r for r in rows if rkey(r) == rv and ckey(r) == cv]) for cv in cvals]
        out.append(f"| {rv} | " + " | ".join(cells) + " |")
    return out + [""]


def _metrics_line(name, rows) -> str:
    s = summary(rows)
    f = lambda d: f"{d['mean']:.2f} ± {d['std']:.2f}" if d.get("n") else "-"  # noqa: E731
    return (f"| {name} | {s['trials']} | {100 * s['success_rate']:.0f}% | {100 * s['clean_rate']:.0f}% | "
            f"{f(s['poured_fraction'])} | {f(s['deviation'])} | {f(s['spillage'])} | "
            f"{1000 * s['dtw_m']['mean']:.0f} ± {1000 * s['dtw_m']['std']:.0f} |" if s["dtw_m"].get("n") else
            f"| {name} | {s['trials']} | {100 * s['success_rate']:.0f}% | - | - | - | - | - |")


def markdown(res: dict) -> str:
    """The results page's body: headline, Tables 9.1-9.3, the baseline, reasons, per-trial rows."""
    from lfd.sim.containers import CONTAINERS, container_spec

    rows = res["rows"]
    ours = [r for r in rows if r["policy"] == "ours"]
    t91 = [r for r in ours if r["table"] == "9.1"]
    r0 = tuple(res["own_cell"])
    t92 = [r for r in ours if r["table"] == "9.2" or (r["table"] == "9.1" and _is_own(r, r0))]
    base = [r for r in rows if r["policy"] == "dinobot"]
    names = CONTAINERS.names()
    mats = list(res["datasets"])
    main = mats[0]
    kind = lambda n: container_spec(n).kind  # noqa: E731
    noise = res.get("depth_noise")
    lines = [f"N = {res['trials_per_cell']} trials per cell, placement seeds {res['seed']}..{res['seed'] + res['trials_per_cell'] - 1}; "
             f"total CPU {res['cpu_s'] / 60:.1f} min ({len(rows)} trials).  The policy sees the front camera as "
             "calibrated (never the simulator's) and the live depth "
             + (f"with the depth sensor's noise (`{noise}`)" if noise else "without sensor noise")
             + "; the grasp holds by contact and friction alone (no weld).", "",
             "Table cells: **clean** successes (the thesis's success: no piece spilled), then successes by the "
             f"{100 * res['success_share']:.0f}% rule.", "",
             f"**Success**: at least {100 * res['success_share']:.0f}% of the pieces end in the target "
             "(`lfd.eval.metrics.is_success`). *Clean*: success with no piece spilled. Spillage: share of pieces "
             "outside both containers. Deviation: poured fraction minus the demo's task (all pieces poured). "
             "DTW: mean distance (mm) of the dynamic-time-warped executed source-centre path vs the demo's, both "
             "relative to their target.", ""]
    lines += ["## Headline: the demo's own containers and material", "",
              "| policy | trials | success | clean | poured | deviation | spillage | DTW (mm) |",
              "|---|---|---|---|---|---|---|---|",
              _metrics_line("ours (align + replay)", [r for r in ours if _is_own(r, r0) and r["demo_material"] == main]),
              _metrics_line("DINOBot-style baseline", [r for r in base if _is_own(r, r0) and r["demo_material"] == main]), ""]
    lines += _grid(t91, lambda r: r["source"], lambda r: r["target"], names, names,
                   f"Table 9.1: success per source x target container (demo: {r0[0]} -> {r0[1]}, {r0[2]})",
                   "source", "target")
    both = [r for r in rows if r["table"] in ("9.2", "baseline")]
    lines += _grid(t92, lambda r: r["material"], lambda r: r["demo_material"], mats, mats,
                   "Table 9.2: success per live material (rows) x demo material (columns), ours", "live", "demo")
    bl = [r for r in both if r["policy"] == "dinobot" and r["demo_material"] == main]
    demos_hit = sorted({r.get("demo", "-") for r in bl})
    lines += _grid(bl, lambda r: r["material"], lambda r: r.get("demo", "-"), mats, demos_hit,
                   "Table 9.2, DINOBot-style baseline: live material (rows) x the demo it retrieved from all "
                   "datasets (columns)", "live", "retrieved")
    cat = [r for r in t91 if kind(r["source"]) in ("cup", "bottle") and kind(r["target"]) in ("cup", "bottle")]
    lines += _grid(cat, lambda r: kind(r["source"]) + "s", lambda r: kind(r["target"]) + "s", ["cups", "bottles"],
                   ["cups", "bottles"], "Table 9.3: success per container category (from Table 9.1's trials)",
                   "source", "target")
    reasons = {}
    for r in ours:
        reasons[r["reason"]] = reasons.get(r["reason"], 0) + 1
    lines += ["## Failure reasons (ours, all tables)", "", ", ".join(f"{k}: {v}" for k, v in sorted(reasons.items())), "",
              "## Per-trial DTW and poured fraction (the demo's own cell)", "",
              "| policy | seed | grasp | poured | spilled | DTW (mm) | reason |", "|---|---|---|---|---|---|---|"]
    for r in [r for r in rows if _is_own(r, r0) and r["demo_material"] == main]:
        d = "-" if r["dtw_m"] is None else f"{1000 * r['dtw_m']:.0f}"
        lines.append(f"| {r['policy']} ({r['table']}) | {r['seed']} | {r.get('grasp', '-')} | {r['poured_fraction']:.2f} | "
                     f"{r['spillage']:.2f} | {d} | {r['reason']} |")
    lines += ["", "![pouring curves](pour_curves.png)", ""]
    return "\n".join(lines)


def _is_own(r, own) -> bool:
    return (r["source"], r["target"], r["material"]) == own


def plot_curves(rows, demo: dict, path: Path) -> None:
    """Fraction in the target over time for every trial of the demo's own cell (§3.3.2 pouring curve)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    own = (demo["source"], demo["target"], demo["material"])
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for r in rows:
        if _is_own(r, own) and r.get("curve") and r["table"] in ("9.1", "baseline") and r["demo_material"] == demo["material"]:
            t = np.arange(len(r["curve"])) * r["curve_dt"]
            ax.plot(t, r["curve"], color="tab:blue" if r["policy"] == "ours" else "tab:red", alpha=0.7,
                    label=f"{r['policy']} seed {r['seed']}")
    ax.set_xlabel("time since the trial started (s)")
    ax.set_ylabel("fraction in target")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(f"pouring curves: {own[0]} -> {own[1]}, {own[2]}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
