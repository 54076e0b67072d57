"""`lfd demo`: the whole pipeline that exists today, on the embedded default (a simulated pour).

    lfd demo                 # writes ./lfd-demo/
    lfd demo --out /tmp/d --seed 3

Records a scripted pouring demo, builds a LeRobot dataset from it (container cylinders, hand
keypoints, state and action), writes the episode as a rerun recording, then pours once with the
simulated Panda from that dataset (alignment from a live RGB-D frame, replay of the demo's actions),
picks the pen into the bin once from a text prompt with the models embedded in lfd (prompt
classifier -> detector -> CVR-ZS grasp -> calibrated camera -> Panda), and finally closes the
learning loop in miniature: robot rollouts of the demo, a tiny state-based ACT trained on them by
lerobot-train, one closed-loop trial of it (lfd.eval.policy_demo; its result printed as it is).
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

from lfd.cli.args import MAX_SECONDS, SEED, out_dir, real
from lfd.errors import LfdUserError

MARKER = ".lfd-demo"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run the pipeline end to end on the embedded default",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=out_dir, default="lfd-demo",
                   help="output folder (replaced if an earlier `lfd demo` made it)")
    p.add_argument("--seed", type=SEED, default=4, help="demo seed (placements, motion, material count)")
    p.add_argument("--source", default="cup_small", help="container poured from (see `lfd sim scenes`)")
    p.add_argument("--target", default="cup_large", help="container poured into")
    p.add_argument("--material", default="beads", help="pouring material of the demo (see `lfd sim scenes`)")
    p.add_argument("--duration", type=real(2.0, MAX_SECONDS, why="~6 GB of depth frames at 10 min"), default=8.0,
                   help="demo length in seconds (2-600; the pour itself takes about 6)")
    p.set_defaults(func=run)


def _prepare(out: Path) -> None:
    if out.exists():
        if not (out / MARKER).exists() and any(out.iterdir()):
            raise LfdUserError(f"{out}: exists and was not made by `lfd demo`; pass another --out")
        shutil.rmtree(out)
    out.mkdir(parents=True)
    (out / MARKER).write_text("made by lfd demo; safe to delete\n")


def _tidy(out: Path) -> None:
    """After a failure: no folder holding nothing but the marker stays behind."""
    if out.is_dir() and {p.name for p in out.iterdir()} <= {MARKER}:
        shutil.rmtree(out)


def run(args) -> int:
    from lfd.sim.containers import CONTAINERS, MATERIALS

    for name in (args.source, args.target):
        CONTAINERS.get(name)            # a bad name fails here, before anything is written
    MATERIALS.get(args.material)
    from lfd.perception.hand_model import resolve_hand_model
    from lfd.sim.robots import panda_xml_path

    panda_xml_path()   # steps 4 and 5 need the Panda: say so now, not after recording and building
    resolve_hand_model()   # and step 2 the hand model
    out: Path = args.out
    _prepare(out)
    try:
        return _pipeline(args, out)
    except BaseException:
        _tidy(out)
        raise


def _pipeline(args, out: Path) -> int:
    from lfd.datasets.build import build_dataset
    from lfd.sim.record import record_demo
    from lfd.viz.episode import log_episode

    demo, ds, rrd = out / "demo", out / "dataset", out / "episode_0.rrd"
    print(f"[1/6] recording a scripted pour (seed {args.seed}) ...")
    summary = record_demo(demo, seed=args.seed, duration=args.duration, source=args.source, target=args.target,
                          material=args.material, progress=True)
    print(f"      {summary['frames']} frames, '{summary['task']}', material in target at the end: "
          f"{summary['final_counts']['target']}/{summary['n_material']}")
    print("[2/6] building a LeRobot dataset from it ...")
    built = build_dataset([demo], ds, repo_id="lfd/demo")
    q = built["report"][0]
    print(f"      {built['frames']} frames; source cylinder valid in {q['source_valid_share']:.0%} of frames, "
          f"target in {q['target_valid_share']:.0%}")
    print("[3/6] writing the episode as a rerun recording ...")
    log_episode(ds, 0, save=rrd)
    print("[4/6] pouring it with the simulated Panda (one seeded trial, perception on a live frame) ...")
    from lfd.eval.pour import evaluate_pour

    t = evaluate_pour(ds, trials=1, seed=args.seed, rerun_dir=out / "pour")["trials"][0]
    print(f"      {'success' if t['success'] else 'failure'}: poured {t['poured_fraction']:.0%}, "
          f"spilled {t['spillage']:.0%}, DTW {1000 * (t['dtw_m'] or 0):.0f} mm ({t['reason']})")
    print("[5/6] picking the pen into the bin from a text prompt (embedded models, one seeded trial) ...")
    from lfd.eval.pick import demo_pick

    row = demo_pick(out / "pick", seed=args.seed)
    print(f"      '{row['prompt']}' -> {row['seen']}: {'success' if row['success'] else 'failure'} ({row['reason']})")
    _learn(ds, out, args.seed)
    print(f"\noutputs in {out.resolve()}:")
    print(f"  {demo}/      demo folder (format: datasets/README.md)")
    print(f"  {ds}/   LeRobot v3 dataset: lfd dataset info {ds}")
    print(f"  {rrd}  view it with: rerun {rrd}")
    print(f"  {out / 'pour'}/      the robot's pour as a rerun recording")
    print(f"  {out / 'pick'}/      the pick: pick.md and its rerun recording")
    print(f"  {out / 'policy'}/    rollouts, the tiny policy's checkpoint and its trial's rerun recording")
    return 0


def _learn(ds: Path, out: Path, seed: int) -> None:
    from lfd.eval.policy_demo import ROLLOUTS, STEPS, demo_policy

    print(f"[6/6] learning from the demo: {ROLLOUTS} robot rollouts of it, a tiny state-based ACT trained "
          f"{STEPS} steps by lerobot-train, one closed-loop trial ...")
    r = demo_policy(ds, out / "policy", seed=seed)
    print(f"      {r['rollouts_ok']}/{r['rollouts']} rollouts successful, {r['train_cpu_s']:.0f} CPU-s of training "
          f"(final loss {r['final_loss']:.3g}); the trial: {'success' if r['success'] else 'failure'}, poured "
          f"{r['poured_fraction']:.0%} ({r['reason']}).  Far too little to learn the pour: the sized-up recipe "
          "and its results are in eval/README.md")
