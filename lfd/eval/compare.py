"""Policies side by side: `lfd eval run` pages (OUT.json) in one table, and a plot of success
against the number of robot episodes a learned policy was trained on.

    from lfd.eval.compare import compare_runs
    md, js, png = compare_runs(["eval/results/policies/pour_replay_yaw.json",
                                "eval/results/policies/pour_state_act.json"], "eval/results/policies")

Per run: success with its 95% Wilson interval, clean pours, mean spillage, median time to success
(pour), CPU seconds per trial, and for a LeRobot checkpoint what trained it (`lfd train policy`'s
record in the run: CPU minutes, steps, episodes).  Runs on different seeds are compared as they
are, with their seeds in the table.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lfd.errors import LfdUserError
from lfd.eval.report import md_table, wilson, write_report


def load_run(path: str | Path) -> dict:
    """An `lfd eval run` page's JSON, or LfdUserError naming the file."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise LfdUserError(f"{path}: not readable as JSON ({type(exc).__name__}); pass the OUT.json "
                           "of `lfd eval run`") from None
    if not isinstance(doc, dict) or not doc.get("rows"):
        raise LfdUserError(f"{path}: no trial rows; pass the OUT.json of `lfd eval run`")
    return doc


def summarize(name: str, doc: dict) -> dict:
    """One run's line: counts, rates, means; None where a task has no such metric."""
    rows = doc["rows"]
    k, n = sum(bool(r["success"]) for r in rows), len(rows)
    lo, hi = wilson(k, n)

    def values(key, where=lambda r: True):
        return [float(r[key]) for r in rows if r.get(key) is not None and where(r)]

    spill, tts, cpu = values("spillage"), values("time_to_success_s", lambda r: r["success"]), values("cpu_s")
    train = doc.get("training") or {}
    return {"name": name, "policy": rows[0]["policy"], "task": rows[0]["task"], "k": k, "n": n, "interval": [lo, hi],
            "seeds": [rows[0]["seed"], rows[-1]["seed"]],
            "clean": sum(bool(r["clean"]) for r in rows) if "clean" in rows[0] else None,
            "spillage_mean": float(np.mean(spill)) if spill else None,
            "time_to_success_median_s": float(np.median(tts)) if tts else None,
            "cpu_s_per_trial": float(np.mean(cpu)) if cpu else None,
            "train_cpu_min": train["cpu_s"] / 60 if train else None, "train_steps": train.get("steps"),
            "episodes_trained": train.get("episodes_trained"), "reasons": doc.get("reasons", {}),
            "recipe_key": json.dumps({"dataset": train.get("dataset"),
                                      **{k: v for k, v in (train.get("recipe") or {}).items() if k != "episodes"}},
                                     sort_keys=True)}


def _cell(v, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def table(lines: list[dict]) -> list[str]:
    header = ["run", "policy", "seeds", "success (95 % interval)", "clean", "spillage (mean)",
              "time to success (median)", "CPU s per trial", "training: CPU-min, steps, episodes", "failures"]
    rows = []
    for s in lines:
        lo, hi = s["interval"]
        train = "-" if s["train_cpu_min"] is None else \
            f"{s['train_cpu_min']:.1f}, {s['train_steps']}, {_cell(s['episodes_trained'], 'd')}"
        fails = ", ".join(f"{c} {r}" for r, c in sorted(s["reasons"].items(), key=lambda x: -x[1]) if r != "ok")
        rows.append([s["name"], s["policy"], f"{s['seeds'][0]}-{s['seeds'][1]}",
                     f"{s['k']}/{s['n']}, {100 * s['k'] / s['n']:.0f} % ({100 * lo:.0f}-{100 * hi:.0f} %)",
                     _cell(s["clean"], "d"), "-" if s["spillage_mean"] is None else f"{100 * s['spillage_mean']:.1f} %",
                     "-" if s["time_to_success_median_s"] is None else f"{s['time_to_success_median_s']:.1f} s",
                     _cell(s["cpu_s_per_trial"], ".1f"), train, fails or "-"])
    return md_table(header, rows)


def plot_success_vs_episodes(lines: list[dict], path: Path) -> bool:
    """Success (with its interval) against the episodes each learned policy was trained on; the
    runs without training (the demonstrator) as horizontal lines.  False when no run was trained."""
    trained = [s for s in lines if s["episodes_trained"]]
    if not trained:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4))
    xs = [s["episodes_trained"] for s in trained]
    ax.set_xscale("log")
    ax.set_xlim(min(xs) / 1.6, max(xs) * 1.6)
    groups: dict[str, list[dict]] = {}     # one line per recipe and dataset (its first N episodes aside)
    for s in trained:
        groups.setdefault(s["recipe_key"], []).append(s)
    for members in groups.values():
        members.sort(key=lambda s: s["episodes_trained"])
        x = [s["episodes_trained"] for s in members]
        p = np.array([s["k"] / s["n"] for s in members])
        lo, hi = np.array([s["interval"][0] for s in members]), np.array([s["interval"][1] for s in members])
        ax.errorbar(x, p, yerr=[p - lo, hi - p], fmt="o-", capsize=4, label=", ".join(s["name"] for s in members))
    untrained = [s for s in lines if not s["episodes_trained"]]
    for s, style in zip(untrained, ["--", ":", "-.", (0, (5, 1))] * len(untrained)):
        ax.axhline(s["k"] / s["n"], ls=style, lw=1, color="grey", label=f"{s['name']} (no training)")
    ticks: list[int] = []
    for x in sorted(set(xs)):
        if not ticks or x / ticks[-1] > 1.15:    # closer ones would print over each other
            ticks.append(x)
    ax.set_xticks(ticks, [str(x) for x in ticks])
    ax.minorticks_off()
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("robot episodes trained on (from one human demo)")
    ax.set_ylabel("success rate (95 % interval)")
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)   # below: clear of the points
    fig.tight_layout()
    tmp = path.with_name(path.stem + ".partial.png")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(path)
    return True


def compare_runs(paths: list[str | Path], out: str | Path, command: str = "", title: str = "Policies side by side"):
    """OUT.md (the table, the plot), OUT.json (the lines) and OUT.png; returns their paths (png None
    when no run was of a trained policy)."""
    if len(paths) < 1:
        raise LfdUserError("RUN.json: pass at least one `lfd eval run` page")
    out = Path(out)
    lines = [summarize(Path(p).stem, load_run(p)) for p in paths]
    png = out.with_name(out.name + ".png")
    has_plot = plot_success_vs_episodes(lines, png)
    body = table(lines)
    if has_plot:
        body += ["", f"![success against the robot episodes trained on]({png.name})"]
    body += ["", "Success is the task's own (pour: >= 75 % of the pieces in the target); clean: no piece spilled. "
             "CPU seconds are this machine's (2 cores); the training minutes are those `lfd train policy` measured."]
    md, js = write_report(out, title, command or "lfd eval compare " + " ".join(map(str, paths)) + f" --out {out}",
                          "\n".join(body), {"runs": lines, "inputs": [str(p) for p in paths]})
    return md, js, png if has_plot else None
