"""`lfd eval pour`: pour from one demonstration on the simulated Panda and measure it (§3.3 metrics).

    lfd eval pour --dataset outputs/pour/ds_beads --trials 3 --seed 0 --rerun-dir eval/results/pour_rrd

Each trial places the demo's containers at seeded new positions, renders one RGB-D frame, fits
cylinders with lfd.perception, aligns the source to the target as in the demo's first frame and
replays the demo's displacements and rotations through IK on the Panda.  Success: at least 75%
of the pieces end in the target.  Writes JSON to --out (default eval/results/pour_cli.json).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("pour", help="pour from one demo on the simulated Panda (success, spillage, DTW)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--dataset", type=Path, required=True, help="LeRobot dataset root from `lfd dataset build`")
    p.add_argument("--episode", type=int, default=0, help="episode to replay")
    p.add_argument("--trials", type=int, default=3, help="seeded trials")
    p.add_argument("--seed", type=int, default=0, help="first placement seed")
    p.add_argument("--baseline", action="store_true", help="run the DINOBot-style baseline instead")
    p.add_argument("--rerun-dir", type=Path, default=None, help="write one .rrd per trial here")
    p.add_argument("--out", type=Path, default=Path("eval/results/pour_cli.json"), help="results JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from lfd.errors import LfdUserError
    from lfd.eval.pour import evaluate_pour

    if not (args.dataset / "meta" / "info.json").exists():
        raise LfdUserError(f"{args.dataset}: not a LeRobot dataset root (no meta/info.json); build one with lfd dataset build")
    if args.trials < 1:
        raise LfdUserError(f"--trials {args.trials}: must be at least 1")
    res = evaluate_pour(args.dataset, trials=args.trials, seed=args.seed, rerun_dir=args.rerun_dir,
                        episode=args.episode, baseline=args.baseline, progress=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=1, default=str) + "\n")
    s = res["summary"]
    print(f"success {s['success_rate']:.0%} over {s['trials']} trials; poured {s['poured_fraction'].get('mean', 0):.2f}, "
          f"spilled {s['spillage'].get('mean', 0):.2f}, DTW {s['dtw_m'].get('mean', float('nan')):.3f} m -> {args.out}")
    return 0
