"""seed 002's two simulations beside lfd's mobile runs: one page from `lfd eval mobile` pages.

    python -m lfd.eval.mobile_summary eval/results/mobile_rgbd.json eval/results/mobile_mono.json \\
        eval/results/mobile_rgbd_open.json --out eval/results/mobile

Per run (its depth and arm from its command): the seeds, success with its 95% Wilson interval,
the seed's own success for that depth (papers.MOBILE_SEED002; its arm was open-loop), the
failures by the seed's modes (navigation, detection, depth: the reason's bracket; dropped and
still held), success by block shape and CPU seconds a trial.  Writes OUT.md and OUT.json, each
run's command at the top.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from collections import Counter
from pathlib import Path

from lfd.errors import LfdUserError
from lfd.eval.compare import load_run
from lfd.eval.papers import MOBILE_SEED002
from lfd.eval.report import md_table, wilson, write_report

SHAPES = ("cube", "sphere", "cylinder")


def _flag(cmd: list[str], name: str, default: str) -> str:
    return cmd[cmd.index(name) + 1] if name in cmd[:-1] else default


def _mode(reason: str) -> str:
    if reason == "ok":
        return "ok"
    if "(" in reason and ":" in reason:
        return reason[reason.index("(") + 1:reason.index(":")]       # navigation | detection | depth
    return reason.split(" (")[0]                                      # dropped | still held | not picked


def summarize(path: str | Path) -> dict:
    """One run's line of the page."""
    doc = load_run(path)
    rows, cmd = doc["rows"], shlex.split(doc.get("command", ""))
    k, n = sum(r["success"] for r in rows), len(rows)
    seeds = sorted(r["seed"] for r in rows)
    shapes = {s: (sum(r["success"] for r in rows if r["target_class"].endswith(s)),
                  sum(r["target_class"].endswith(s) for r in rows)) for s in SHAPES}
    return {"run": str(path), "command": doc.get("command", ""), "depth": _flag(cmd, "--depth", "rgbd"),
            "arm": _flag(cmd, "--arm", "closed"), "seeds": [seeds[0], seeds[-1]], "success": k, "trials": n,
            "interval_95": list(wilson(k, n)), "modes": dict(Counter(_mode(r["reason"]) for r in rows if not r["success"])),
            "by_shape": shapes, "cpu_s": round(sum(r["cpu_s"] for r in rows) / max(n, 1), 1)}


def page(runs: list[dict]) -> str:
    head = ["run", "depth", "arm", "seeds", "success (95 % interval)", "seed 002 (Gazebo)", "failures by mode",
            "cubes / spheres / bars", "CPU s a trial"]
    lines = []
    for r in runs:
        lo, hi = r["interval_95"]
        sk, sn = MOBILE_SEED002[r["depth"]]
        modes = ", ".join(f"{v} {m}" for m, v in sorted(r["modes"].items(), key=lambda x: -x[1])) or "-"
        shapes = " / ".join(f"{k}/{n}" for k, n in r["by_shape"].values())
        lines.append([Path(r["run"]).stem, r["depth"], f"{r['arm']}-loop", f"{r['seeds'][0]}-{r['seeds'][1]}",
                      f"**{r['success']}/{r['trials']}, {100 * r['success'] / r['trials']:.0f} %** "
                      f"({100 * lo:.0f}-{100 * hi:.0f} %)", f"{sk}/{sn}, {100 * sk / sn:.0f} % (open-loop arm)",
                      modes, shapes, r["cpu_s"]])
    cmds = "\n".join(f"    {r['command']}" for r in runs)
    return ("Each run's own command (its page beside it has every trial):\n\n" + cmds + "\n\n" +
            "\n".join(md_table(head, lines)) + "\n\nThe seed's arm is open-loop (predetermined joint poses); its "
            "Simulation 1 reads an RGB-D camera, Simulation 2 MiDaS on the RGB image (a red cube only, in Gazebo). "
            "lfd's monocular network is trained from scratch on arena renders (`lfd train depth`).  Modes: "
            "navigation (a tag not reached), detection (the block not found or lost), depth (the arm went for "
            "the block and lifted nothing), dropped (lifted, not in the zone), still held.\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m lfd.eval.mobile_summary", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="`lfd eval mobile` OUT.json pages")
    ap.add_argument("--out", default="eval/results/mobile", help="page stem (default eval/results/mobile)")
    args = ap.parse_args(argv)
    try:
        runs = [summarize(p) for p in args.runs]
    except LfdUserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    cmd = shlex.join(["python", "-m", "lfd.eval.mobile_summary", *args.runs, "--out", args.out])
    md, _ = write_report(args.out, "Mobile pick and place (seed 002): lfd beside the seed's simulations", cmd,
                         page(runs), {"runs": runs})
    print(f"-> {md}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
