"""`lfd eval sort`: brick sorting in clutter (seed 004, Table I) on the simulated Panda.

    lfd eval sort --scene cluttered --method ours --by colour --trials 10 --seed 1000 --out eval/results/sort
    lfd eval sort --scene cluttered --method ours --trials 2 --bricks 8 --record datasets/sort_ours --out /tmp/sort
    lfd eval sort --scene uncluttered cluttered piled --by colour length --trials 10 --seed 5000 --workers 2

Each trial settles a seeded scene of 24 Duplo bricks, then the Panda sorts them into the bins of
their colour or length, perceiving the table (Open3D, the calibrated head camera, depth noise)
again after every action.  `--method naive` picks every brick as seen; `ours` first spreads
cluttered regions and tumbles piled ones (lfd.eval.sort has the counts' definitions).  Writes
OUT.md (the command, means per scene and method beside the seed's Table I) and OUT.json (every
trial).  Scenes and methods may be lists: `--scene uncluttered cluttered piled --method ours naive`.
`--record ROOT` writes every trial as one episode of a LeRobot dataset (joints, commands, the
head camera at 10 fps; meta/lfd_sort.json has each episode's counts).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd.cli.args import MAX_TRIALS, MAX_WORKERS, SEED, integer, out_dir, out_stem

LEVELS = ("uncluttered", "cluttered", "piled")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sort", help="brick sorting in clutter: spread/tumble vs naive (seed 004 Table I)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scene", nargs="+", choices=LEVELS, default=["cluttered"], help="clutter level(s)")
    p.add_argument("--method", nargs="+", choices=("ours", "naive"), default=["ours", "naive"], help="method(s)")
    p.add_argument("--by", nargs="+", choices=("colour", "length"), default=["colour"], help="sort key(s)")
    p.add_argument("--trials", type=integer(1, MAX_TRIALS, "~60 s of CPU a trial of 24 bricks here; split by --seed"), default=3,
                   help="seeded scenes per (scene, method, key); both methods get the same scenes")
    p.add_argument("--seed", type=SEED, default=1000, help="scene i uses seed + i (default 1000)")
    p.add_argument("--bricks", type=integer(2, 24, "the seed's scenes hold 24"), default=24, help="bricks per scene")
    p.add_argument("--rerun-dir", type=out_dir, default=None,
                   help="one .rrd per trial: each perception (points coloured by region state, bricks) and action")
    p.add_argument("--record", type=out_dir, default=None, metavar="ROOT",
                   help="write the robot's episodes there as a LeRobot dataset (new or empty folder; 10 fps, head camera)")
    p.add_argument("--workers", type=integer(1, MAX_WORKERS), default=1,
                   help="trials in parallel processes (default 1; the same results; not with --record)")
    p.add_argument("--out", type=out_stem, default=Path("eval/results/sort"), help="report stem (default eval/results/sort)")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import shlex

    from lfd.eval.report import write_report
    from lfd.eval.sort import markdown, run_trials
    from lfd.fileio import check_out_dir

    if args.record is not None:
        check_out_dir(args.record, "--record")

    rows = run_trials(args.scene, args.method, args.by, args.trials, args.seed, args.bricks, progress=not args.no_progress,
                      rerun_dir=None if args.rerun_dir is None else str(args.rerun_dir),
                      record_root=None if args.record is None else str(args.record), workers=args.workers)
    cmd = shlex.join(["lfd", "eval", "sort", "--scene", *args.scene, "--method", *args.method, "--by", *args.by,
                      "--trials", str(args.trials), "--seed", str(args.seed), "--bricks", str(args.bricks),
                      *(["--workers", str(args.workers)] if args.workers > 1 else []), "--out", str(args.out)])
    md, _ = write_report(args.out, "Brick sorting in clutter (seed 004, Table I)", cmd, markdown(rows), {"rows": rows})
    for r in rows:
        print(f"{r['level']} {r['method']} by {r['by']} seed {r['seed']}: {r['total_failures']} failures, "
              f"{r['sorted']}/{r['bricks']} sorted")
    print(f"-> {md}")
    return 0
