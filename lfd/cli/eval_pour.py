"""`lfd eval pour`: pour from one demonstration on the simulated Panda and measure it (§3.3 metrics).

    lfd eval pour --dataset outputs/pour/ds_beads outputs/pour/ds_pingpong --trials 3 --seed 0 \\
        --rerun-dir outputs/pour/rrd          # Tables 9.1-9.3 + baseline -> eval/results/pour.{md,json}
    lfd eval pour --dataset outputs/pour/ds_beads --suite own --trials 5   # the demo's own containers only
    lfd eval pour --dataset outputs/pour/ds_beads outputs/pour/ds_pingpong --trials 10 --seed 7000 --workers 2

Each trial places the containers at seeded new positions, renders one RGB-D frame, fits cylinders
with lfd.perception (never the sim's truth), takes the source and the target the task names ("pour
the beads from the bowl into the small cup": a bottle has a neck or is much taller than wide, a
bowl is wider than tall, small and large tell two of a kind apart; by size where the task names
none), aligns it to the target as in the demo's first frame (§6.2) and replays the demo's
per-frame displacements and rotations (§6.3) through damped-least-squares IK on the Panda.
Success: at least 75% of the pieces end in the target; clean (the thesis's success): that, with
no piece spilled.  The first --dataset is the main demo (Table 9.1); one dataset per material fills
Table 9.2; the DINOBot-style baseline retrieves among all of them.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd.cli.args import MAX_TRIALS, MAX_WORKERS, SEED, integer, out_dir


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("pour", help="pour from one demo on the simulated Panda: tables 9.1-9.3, baseline, DTW",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--dataset", type=Path, nargs="+", required=True,
                   help="LeRobot dataset root(s) from `lfd dataset build`, one per demo material; the first is the main demo")
    p.add_argument("--trials", type=integer(1, MAX_TRIALS, "~1 trial/s at best; split the run by --seed"), default=3, help="seeded trials per table cell")
    p.add_argument("--seed", type=SEED, default=0, help="first placement seed (trial i uses seed + i)")
    p.add_argument("--suite", choices=("tables", "own"), default="tables",
                   help="tables: Tables 9.1-9.3 and the baseline; own: the demo's own containers only")
    p.add_argument("--baseline", action="store_true", help="with --suite own: run the DINOBot-style baseline")
    p.add_argument("--depth-noise", default=None, metavar="default|YAML",
                   help="the live depth with a stereo sensor's noise ('default': configs/depth_noise.yaml's "
                   "model; default: perfect depth); give it demos recorded with the same noise")
    p.add_argument("--workers", type=integer(1, MAX_WORKERS), default=1,
                   help="processes to run the trials in (the tables: a cell each at a time; the same rows, "
                   "but for CPU time); one per core, each holds its own sim (~0.5 GB)")
    p.add_argument("--rerun-dir", type=out_dir, default=None, help="one .rrd per trial of the demo's own cell")
    p.add_argument("--out-dir", type=out_dir, default="eval/results", help="where pour.md / pour.json go")
    p.set_defaults(func=run)


def _materials(roots: list[Path]) -> dict[str, Path]:
    from lfd.errors import LfdUserError
    from lfd.datasets.local import check_local
    from lfd.eval.pour import demo_choice

    out = {}
    for root in roots:
        check_local(root)   # not a dataset, or damaged: one line before any trial
        mat = demo_choice(root, 0)[2]
        if mat in out:
            raise LfdUserError(f"{root}: a second demo of material {mat} ({out[mat]}); give one dataset per material")
        out[mat] = root
    return out


def run(args) -> int:
    from lfd.cli.main import command_line

    if args.depth_noise is not None:
        from lfd.sim.depth_noise import load_depth_noise

        load_depth_noise(args.depth_noise)            # a bad YAML fails before any trial
    datasets = _materials(args.dataset)
    if args.suite == "own":
        from lfd.eval.pour import evaluate_pour, own_page
        from lfd.eval.report import write_report

        res = evaluate_pour(args.dataset[0], trials=args.trials, seed=args.seed, rerun_dir=args.rerun_dir,
                            baseline=args.baseline, progress=True, depth_noise=args.depth_noise,
                            workers=args.workers)
        stem = args.out_dir / f"pour_own{'_baseline' if args.baseline else ''}"
        md, js = write_report(stem, f"Pour: the demo's own containers ({'DINOBot-style baseline' if args.baseline else 'align + replay'})",
                              command_line(args), own_page(res), res)
        s = res["summary"]
        print(f"success {s['success_rate']:.0%} over {s['trials']} trials -> {md}, {js}")
        return 0
    from lfd.eval.tables import run_tables

    command = command_line(args)
    res = run_tables(datasets, trials=args.trials, seed=args.seed, out_dir=args.out_dir,
                     rerun_dir=args.rerun_dir, command=command, workers=args.workers, depth_noise=args.depth_noise)
    print(f"{len(res['rows'])} trials, CPU {res['cpu_s'] / 60:.1f} min -> {args.out_dir / 'pour.md'}")
    return 0
