"""`lfd eval mobile`: seed 002's material retrieval on lfd's mobile manipulator (lfd/Mobile-v0):
find the repository by its tag, the requested block by the detector, pick it, carry it to the
deposition zone's tag and put it down; the seed's five-state controller (`mobile_fsm`).

    lfd eval mobile --depth rgbd --trials 50 --seed 3000 --workers 2          # the embedded detector
    lfd eval mobile --depth rgbd --trials 2 --seed 0 --rerun-dir /tmp/mobile_rrd       # look at two
    lfd eval mobile --block red_cube --trials 50 --seed 3000                           # the seed's red cube
    lfd eval mobile --depth mono --trials 50 --seed 4000 --workers 2       # depth from the RGB alone (embedded net)
    lfd eval mobile --arm open --trials 10 --seed 3000 --record datasets/mobile     # the seed's arm, recorded

Trial i resets the testbed with seed S + i: the repository's block classes and places, the
requested class (one of those there), the robot's start.  As in the seed's simulations one block
stands in the repository (`--blocks` for more).  A trial succeeds when a block of the requested
class rests inside the deposition zone and the gripper has let it go; a failure gives what
happened (not picked, dropped, still held) and the seed's mode (navigation, detection, depth).
Writes OUT.md and OUT.json (default eval/results/mobile_<depth>); `--record ROOT` also writes
every trial, success or not, as an episode of a LeRobot dataset (lfd.eval.trial_record).
Develop on seeds below 1000; report on a fresh range you did not tune on.  About 34 CPU-s a
trial here with RGB-D, 60 with the monocular network (2-core CPU).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd.cli.args import MAX_TRIALS, MAX_WORKERS, SEED, check_writable, integer, out_dir, out_stem
from lfd.sim.objects import BLOCKS5

RECORD_SIZE = (208, 208)          # --record: the head camera (416 px) binned 2x2


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("mobile", help="vision-only mobile pick and place: tags, detector, depth, five-state machine "
                       "(seed 002)", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--depth", choices=("rgbd", "mono"), default="rgbd",
                   help="depth: the RGB-D camera's (default), or the monocular network's from the RGB alone")
    p.add_argument("--depth-model", type=Path, default=None,
                   help="--depth mono: an `lfd train depth` folder (default: the embedded one, lfd/assets/mobile/depth, "
                        "trained by train/depth_arena.yaml)")
    p.add_argument("--arm", choices=("open", "closed"), default="closed",
                   help="open: the seed's predetermined arm poses; closed: aimed at the block's 3D position (default)")
    p.add_argument("--trials", type=integer(1, MAX_TRIALS, "about 34 CPU-s a trial (60 with --depth mono); split by --seed"), default=3,
                   help="seeded trials (default 3)")
    p.add_argument("--seed", type=SEED, default=0, help="trial i uses seed + i (default 0)")
    p.add_argument("--block", choices=BLOCKS5, default=None,
                   help="the class to fetch (the repository then holds one; default: drawn per trial from those there)")
    p.add_argument("--blocks", type=integer(1, 6, "the repository holds 1-6"), default=1,
                   help="blocks in the repository (default 1, as in the seed's simulations)")
    p.add_argument("--detector", type=Path, default=None,
                   help="`lfd train detector` folder for the arena's blocks (default: the embedded one, "
                        "lfd/assets/mobile/detector, trained by train/detector_arena.yaml)")
    p.add_argument("--workers", type=integer(1, MAX_WORKERS), default=1, help="trials in parallel processes (default 1)")
    p.add_argument("--max-steps", type=integer(1, 100_000, "hours of sim time"), default=None,
                   help="control steps (0.1 s) before a trial is cut (env default 1800)")
    p.add_argument("--rerun-dir", type=out_dir, help="one .rrd per trial: the head camera with the detector's boxes and "
                   "the tags as the controller saw them, the depth it read, the base's path on a top view, the blocks")
    p.add_argument("--record", type=out_dir, default=None, metavar="ROOT",
                   help="write every trial as an episode of a LeRobot dataset there (new or empty folder; 10 fps: "
                        f"agent_pos, the action, the head camera at {RECORD_SIZE[0]} px; meta/lfd_trials.json: outcomes)")
    p.add_argument("--out", type=out_stem, help="results stem: OUT.md, OUT.json (default eval/results/mobile_<depth>)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lfd.cli.main import command_line
    from lfd.errors import LfdUserError
    from lfd.eval.report import trials_page, write_report
    from lfd.eval.runner import Episode, run_trials_parallel
    from lfd.models.detector.backends import load_detector
    from lfd.policies import PolicyOptions
    from lfd.policies.mobile import EMBEDDED_DEPTH, EMBEDDED_DETECTOR

    if args.record is not None:
        from lfd.fileio import check_out_dir

        check_out_dir(args.record, "--record")
    args.detector = args.detector or EMBEDDED_DETECTOR
    load_detector(args.detector)                      # not a detector folder: one line before any trial
    if args.depth_model is not None and args.depth != "mono":
        raise LfdUserError("--depth-model is the monocular network's: add --depth mono, or leave it out")
    if args.depth == "mono":
        from lfd.models.depth import load_depth_model

        args.depth_model = args.depth_model or EMBEDDED_DEPTH
        load_depth_model(args.depth_model)            # not a depth model folder: one line before any trial
    out = args.out or Path(f"eval/results/mobile_{args.depth}")
    check_writable(out.with_suffix(".md"), "--out (default)", folder=False)
    opts = PolicyOptions(detector=args.detector, depth=args.depth, arm=args.arm, depth_model=args.depth_model)
    env_kwargs = {"n_blocks": args.blocks, "block": args.block}
    if args.max_steps is not None:
        env_kwargs["max_episode_steps"] = args.max_steps
    episodes = [Episode(args.seed + i) for i in range(args.trials)]
    run = dict(workers=args.workers, env_kwargs=env_kwargs, rerun_dir=args.rerun_dir, progress=not args.no_progress)
    if args.record is None:
        trials = run_trials_parallel("mobile", "mobile_fsm", episodes, opts, **run)
    else:
        from lfd.eval.trial_record import RecordSpec, record_trials

        spec = RecordSpec.for_env("mobile", "head", RECORD_SIZE, **env_kwargs)
        trials = record_trials("mobile", "mobile_fsm", episodes, opts, spec, args.record, **run)
    body, payload = trials_page(trials)
    title = f"Mobile pick and place (seed 002), {args.depth} depth, {args.arm}-loop arm"
    md, js = write_report(out, title, command_line(args), body, payload)
    ok = sum(t.success for t in trials)
    print(f"success {ok}/{len(trials)} ({100 * ok / len(trials):.0f}%) -> {md}, {js}")
    return 0
