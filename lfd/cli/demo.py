"""`lfd demo`: the whole pipeline that exists today, on the embedded default (a simulated pour).

    lfd demo                 # writes ./lfd-demo/
    lfd demo --out /tmp/d --seed 3

Now: records a scripted pouring demo and prints where it is and what it contains.  Later stages
(dataset build, rerun file, pick and pour evaluations) join as they land.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from lfd.errors import LfdUserError

MARKER = ".lfd-demo"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run the pipeline end to end on the embedded default",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, default=Path("lfd-demo"),
                   help="output folder (replaced if an earlier `lfd demo` made it)")
    p.add_argument("--seed", type=int, default=0, help="demo seed")
    p.set_defaults(func=run)


def _prepare(out: Path) -> None:
    if out.exists():
        if not (out / MARKER).exists() and any(out.iterdir()):
            raise LfdUserError(f"{out}: exists and was not made by `lfd demo`; pass another --out")
        shutil.rmtree(out)
    out.mkdir(parents=True)
    (out / MARKER).write_text("made by lfd demo; safe to delete\n")


def run(args) -> int:
    from lfd.sim.record import record_demo

    out: Path = args.out
    _prepare(out)
    print(f"[1/1] recording a scripted pour (seed {args.seed}) ...")
    summary = record_demo(out / "demo", seed=args.seed, progress=True)
    print(json.dumps(summary, indent=1))
    files = sorted(p.relative_to(out) for p in (out / "demo").iterdir())
    print(f"\ndemo folder: {(out / 'demo').resolve()}")
    for f in files:
        print(f"  {f}")
    print("format: datasets/README.md; ground truth in groundtruth.json (for tests, not policies)")
    return 0
