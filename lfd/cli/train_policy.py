"""`lfd train policy`: a LeRobot policy (ACT, diffusion) trained by lerobot-train on an lfd dataset.

    lfd dataset rollouts --task pour --from-dataset datasets/pour --policy replay --episodes 100 \\
        --env-state --only-successful --out datasets/pour_rollouts
    lfd train policy --dataset datasets/pour_rollouts --config train/policy_pour_state_act.yaml \\
        --out outputs/train/pour_state_act
    lfd eval run --task pour --policy lerobot --dataset datasets/pour \\
        --checkpoint outputs/train/pour_state_act/checkpoints/last/pretrained_model --episodes 50 --seed 1000

Runs LeRobot's own training (`lerobot-train`, no loop of ours) with the recipe's flags plus what
this machine needs: the dataset read with pyav, no pretrained backbone (the ImageNet weights are
not reachable offline), no Hub, no wandb.  Inputs: every feature of the dataset but the action,
unless the recipe names them (policy.input_features): train/policy_pour_state_act.yaml reads
observation.environment_state only (the containers perceived in the first frame and the time
since the episode began), train/policy_pour_joints_act.yaml the joints (observation.state) too.
--episodes N trains on the dataset's first N episodes.  Writes OUT (lerobot's checkpoints),
OUT/loss.png, OUT/lerobot_train.log and OUT/lfd_train.json (command, steps, CPU seconds of the
run, losses).  --resume continues OUT from its last checkpoint.  --processes 2 runs lerobot-train
under `accelerate launch --multi_gpu --num_processes 2` (lerobot's own multi-process training,
gloo on a CPU-only machine; the command is in lfd_train.json).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from lfd.cli.args import SEED, integer, out_dir


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("policy", help="a LeRobot policy (ACT, diffusion) by lerobot-train on an lfd dataset",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--dataset", type=Path, required=True, help="LeRobot dataset root (e.g. from `lfd dataset rollouts`)")
    p.add_argument("--config", type=Path, default=None, help="a recipe YAML (train/policy_*.yaml)")
    p.add_argument("--type", choices=("act", "diffusion"), default=None, help="policy type (default: the recipe's, act)")
    p.add_argument("--steps", type=integer(1, 10_000_000), default=None, help="training steps (default: the recipe's)")
    p.add_argument("--batch-size", type=integer(1, 4096), default=None, help="samples per step")
    p.add_argument("--seed", type=SEED, default=None, help="lerobot-train's seed (default: the recipe's)")
    p.add_argument("--episodes", type=integer(1, 10_000_000), default=None,
                   help="train on the dataset's first N episodes only (default: all; for success vs data size)")
    p.add_argument("--processes", type=integer(1, 64), default=None,
                   help="training processes under `accelerate launch` (default: the recipe's, 1)")
    p.add_argument("--out", type=out_dir, required=True, help="output folder (new or empty, or with --resume)")
    p.add_argument("--resume", action="store_true", help="continue OUT from its last checkpoint to --steps")
    p.add_argument("--quiet", action="store_true", help="do not echo lerobot-train's progress lines")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lfd.config import load_yaml
    from lfd.errors import LfdUserError
    from lfd.models.policy_train import PolicyRecipe, train_policy

    recipe = PolicyRecipe() if args.config is None else load_yaml(PolicyRecipe, args.config)
    flags = {"type": args.type, "steps": args.steps, "batch_size": args.batch_size, "seed": args.seed,
             "processes": args.processes, "episodes": args.episodes}
    try:
        recipe = dataclasses.replace(recipe, **{k: v for k, v in flags.items() if v is not None})
    except ValueError as exc:
        raise LfdUserError(f"flags: {exc}") from None
    s = train_policy(recipe, args.dataset, args.out, resume=args.resume, echo=not args.quiet)
    last = s["losses"][-1][1] if s["losses"] else float("nan")
    print(f"{recipe.type}: {s['steps_done']} steps, final loss {last:.4g}, {s['cpu_s'] / 60:.1f} CPU-min "
          f"({s['wall_s'] / 60:.1f} min wall) -> {s['checkpoint']}; curve {Path(args.out) / 'loss.png'}")
    return 0
