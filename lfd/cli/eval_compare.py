"""`lfd eval compare`: `lfd eval run` pages side by side, and success against the training data.

    lfd eval compare eval/results/policies/pour_replay_yaw.json eval/results/policies/pour_state_act*.json \\
        --out eval/results/policies

One line per run: success with its 95% Wilson interval, clean pours, mean spillage, median time
to success, CPU seconds per trial, and for a LeRobot checkpoint trained by `lfd train policy`
its training CPU minutes, steps and episodes (recorded in the run's JSON by `lfd eval run`).
Writes OUT.md, OUT.json and OUT.png (success against the robot episodes each learned policy was
trained on, the untrained runs as horizontal lines; `lfd train policy --episodes N` trains on
the first N).
"""

from __future__ import annotations

import argparse

from lfd.cli.args import in_file, out_stem


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compare", help="`lfd eval run` pages side by side; success vs training episodes",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", type=in_file, metavar="RUN.json", help="OUT.json files of `lfd eval run`")
    p.add_argument("--out", type=out_stem, required=True, help="results stem: OUT.md, OUT.json, OUT.png")
    p.add_argument("--title", default="Policies side by side", help="the page's title")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lfd.cli.main import command_line
    from lfd.eval.compare import compare_runs

    md, js, png = compare_runs(args.runs, args.out, command_line(args), args.title)
    print(f"{len(args.runs)} runs -> {md}, {js}" + (f", {png}" if png else ""))
    return 0
