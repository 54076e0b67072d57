"""`lfd eval run`: any registered policy on any task's environment, seeded trials, one results page.

    lfd eval run --task pour --policy replay --dataset outputs/pour/ds_beads --episodes 10 --seed 1000
    lfd eval run --task pour --policy dinobot --dataset outputs/pour/ds_beads outputs/pour/ds_pingpong --episodes 5
    lfd eval run --task pick --policy cvrzs_pick --episodes 9 --seed 1000          # embedded models, targets drawn
    lfd eval run --task pour --policy lerobot --checkpoint outputs/train/act/checkpoints/last/pretrained_model \\
        --dataset outputs/pour/ds_beads --episodes 10 --max-steps 600
    lfd eval run --list                                                           # tasks and their policies

Trial i resets the env with seed S + i (the scene: placements, the pick's target when --target is
not given, the prompt's phrasing).  For pour, the first --dataset also sets the scene (its
containers, material, camera size, frame rate, which side the target stands).  Writes OUT.md and
OUT.json (default eval/results/run_<task>_<policy>), with every trial's success, reason and
metrics, and one .rrd per trial with --rerun-dir.  Develop on seeds below 1000; report on a fresh
range you did not tune on.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd.cli.args import (HAND_YAW_HELP, MAX_TRIALS, MAX_WORKERS, RIM_SIDE_HELP, SEED,
                          check_writable, device, hand_yaw, integer, rim_side,
                          out_dir, out_stem)

MAX_EPISODES = MAX_TRIALS


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="any registered policy on a task's env: seeded trials, success and reasons",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", choices=("pour", "pick"), help="the environment (lfd/Pour-v0, lfd/Pick-v0)")
    p.add_argument("--policy", help="a registered policy (see --list)")
    p.add_argument("--episodes", type=integer(1, MAX_EPISODES, "~1 trial/s at best; split the run by --seed"), default=3, help=f"trials, 1..{MAX_EPISODES} (default 3)")
    p.add_argument("--seed", type=SEED, default=0, help="first env seed; trial i uses seed + i (default 0)")
    p.add_argument("--dataset", type=Path, nargs="+", default=(), help="pour: LeRobot dataset root(s) of demos")
    p.add_argument("--episode", type=integer(0, 10**7), default=0, help="pour: the demo episode in each dataset (default 0)")
    p.add_argument("--prompt-model", type=Path, help="pick: `lfd train prompt` folder (default: embedded)")
    p.add_argument("--detector", type=Path, help="pick: `lfd train detector` folder (default: embedded)")
    p.add_argument("--cvrzs", type=Path, help="pick: root of `lfd train cvrzs` folders (default: embedded)")
    p.add_argument("--target", help="pick: the object to ask for (default: drawn from each trial's seed)")
    p.add_argument("--checkpoint", type=Path, help="lerobot: a pretrained_model folder of lerobot-train")
    p.add_argument("--device", type=device, default="cpu", help="lerobot: torch device (default cpu)")
    p.add_argument("--workers", type=integer(1, MAX_WORKERS), default=1,
                   help="trials in parallel processes (each its own env and policy; default 1)")
    p.add_argument("--hand-yaw", type=hand_yaw, default=0, help=HAND_YAW_HELP)
    p.add_argument("--rim-side", type=rim_side, default=0, help=RIM_SIDE_HELP)
    p.add_argument("--max-steps", type=integer(1, 100_000, "hours of sim time"), default=None, help="control steps before a trial is cut (env default)")
    p.add_argument("--rerun-dir", type=out_dir, help="one .rrd per trial: DIR/<task>_<policy>_<seed>.rrd")
    p.add_argument("--out", type=out_stem, help="results stem: OUT.md, OUT.json (default eval/results/run_<task>_<policy>)")
    p.add_argument("--list", action="store_true", help="list the tasks and the policies each can run, then exit")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _list() -> int:
    from lfd.policies import POLICIES

    for name in POLICIES.names():
        e = POLICIES.get(name)
        print(f"{name:11s} tasks: {', '.join(e.tasks):10s} {e.summary}")
    return 0


def _check(args) -> None:
    from lfd.errors import LfdUserError
    from lfd.policies import POLICIES

    if args.task is None or args.policy is None:
        raise LfdUserError("pass --task and --policy (see `lfd eval run --list`)")
    POLICIES.get(args.policy)
    from lfd.datasets.local import check_local

    for root in args.dataset:
        check_local(root)   # not a dataset, or damaged: one line before any trial


def scene(args) -> tuple[dict, dict]:
    """(env kwargs, meter kwargs) of a run: pour's scene from its first demo, whose source path is
    also the DTW reference of every policy; pick's target from --target."""
    from lfd.errors import LfdUserError

    out: dict = {} if args.max_steps is None else {"max_episode_steps": args.max_steps}
    if args.task == "pick":
        from lfd.sim.objects import ONESHOT9

        if args.target is not None and args.target not in ONESHOT9:
            raise LfdUserError(f"--target {args.target}: choose one of {', '.join(ONESHOT9)}")
        return {**out, "target": args.target}, {}
    if not args.dataset:
        return out, {}
    from lfd.eval.pour import demo_scene

    env_kwargs, meter_kwargs, _ = demo_scene(args.dataset[0], args.episode)
    return {**env_kwargs, **out}, meter_kwargs


def run(args: argparse.Namespace) -> int:
    if args.list:
        return _list()
    _check(args)
    from lfd.cli.main import command_line
    from lfd.eval.report import trials_page, write_report
    from lfd.eval.runner import Episode, run_trials_parallel
    from lfd.policies import PolicyOptions

    opts = PolicyOptions(tuple(args.dataset), args.episode, args.prompt_model, args.detector, args.cvrzs,
                         args.checkpoint, args.device, args.hand_yaw,
                         rim_side=args.rim_side)
    out = args.out or Path(f"eval/results/run_{args.task}_{args.policy}")
    check_writable(out.with_suffix(".md"), "--out (default)", folder=False)
    env_kwargs, meter_kwargs = scene(args)
    episodes = [Episode(args.seed + i) for i in range(args.episodes)]
    trials = run_trials_parallel(args.task, args.policy, episodes, opts, workers=args.workers, env_kwargs=env_kwargs,
                                 rerun_dir=args.rerun_dir, progress=not args.no_progress, meter_kwargs=meter_kwargs)
    body, payload = trials_page(trials)
    if args.policy == "lerobot":
        from lfd.models.policy_train import training_record

        payload["training"] = training_record(args.checkpoint)     # its steps, CPU time, episodes
    md, js = write_report(out, f"lfd eval run: {args.policy} on {args.task}", command_line(args), body, payload)
    ok = sum(t.success for t in trials)
    print(f"success {ok}/{len(trials)} ({100 * ok / len(trials):.0f}%) -> {md}, {js}")
    return 0
