"""`lfd dataset`: build LeRobot datasets from demonstrations, and inspect them.

    lfd dataset build demos/s0 demos/s1 --out datasets/pour --repo-id lfd/pour --workers 2
    lfd dataset build clip.mp4 --out datasets/hand --repo-id lfd/hand --task "open the hand"
    lfd dataset build /shared/demos/* --out datasets/pour --repo-id lfd/pour --executor ray --address auto
    lfd dataset rollouts --task pour --from-dataset datasets/pour --policy replay --episodes 100 --seed 0 \
        --env-state --only-successful --out datasets/pour_rollouts
    lfd dataset info datasets/pour
    lfd dataset validate datasets/pour
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from lfd.datasets.features import VIDEO_CODECS
from lfd.errors import LfdUserError
from lfd.cli.args import (HAND_YAW_HELP, MAX_TRIALS, MAX_WORKERS, RIM_SIDE_HELP, SEED,
                          demo_input, hand_yaw, image_size, integer, rim_side,
                          out_dir, real, repo_id)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("dataset", help="build LeRobot datasets from demos; info; validate",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    s = p.add_subparsers(dest="dataset_verb", metavar="DATASET_VERB")
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])
    _register_build(s)
    _register_rollouts(s)
    _register_merge(s)

    i = s.add_parser("info", help="features, episodes, frames, calibration and quality flags")
    i.add_argument("root", type=Path)
    i.add_argument("--json", action="store_true", help="machine-readable output")
    i.set_defaults(func=run_info)

    v = s.add_parser("validate", help="schema, frame counts vs videos, timestamps, finite values, calibration")
    v.add_argument("root", type=Path)
    v.set_defaults(func=run_validate)


def _register_build(s: argparse._SubParsersAction) -> None:
    b = s.add_parser("build", help="demo folders / videos -> one LeRobot v3 dataset",
                     description="Extract container cylinders (RGB-D demo folders) and hand keypoints "
                     "(every input) and write a LeRobot v3 dataset through lerobot's LeRobotDataset, one "
                     "episode per input.  Features and alignment: lfd/datasets/features.py and "
                     "datasets/README.md.", formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    b.add_argument("demos", nargs="+", type=demo_input,
                   help="demo folders (rgb.mp4 + depth/ + camera.json) or videos: paths or file:// URLs")
    b.add_argument("--out", required=True, type=out_dir, help="dataset root to create")
    b.add_argument("--repo-id", required=True, type=repo_id, help="dataset name, e.g. lfd/pour")
    b.add_argument("--task", default=None, help="task text; None: each demo's meta.json task")
    b.add_argument("--workers", type=integer(1, MAX_WORKERS, "each worker holds its own models"), default=1,
                   help="episodes extracted at a time, each part (containers, hands) in its own process; "
                        "with --executor ray and no --address: the CPUs of the local Ray cluster; the result "
                        "does not depend on it")
    b.add_argument("--executor", choices=("local", "ray"), default="local",
                   help="local: this machine's processes; ray: each shard of demos built on a Ray worker, "
                        "merged by lerobot's aggregate_datasets (pip install 'lfd[ray]'; datasets/README.md)")
    b.add_argument("--address", default=None,
                   help="--executor ray: a running cluster, auto or HOST:PORT of its head; None: a local "
                        "cluster of --workers CPUs for this command")
    b.add_argument("--shard-size", type=integer(1, 10_000), default=None,
                   help="--executor ray: demos per shard (one Ray task, retried as a whole); None: two shards per "
                        "CPU of the cluster")
    b.add_argument("--resume", action="store_true", help="reuse episodes extracted by an interrupted build")
    b.add_argument("--no-hands", action="store_true", help="skip MediaPipe hand keypoints")
    b.add_argument("--hand-model", default=None,
                   help="HandLandmarker .task file; None: $LFD_HAND_MODEL, else the lfd cache")
    b.add_argument("--hand-search-every", type=integer(1, 1000), default=2,
                   help="while no hand is in view, MediaPipe looks on every n-th frame (1 = every frame; "
                        "a hand coming into view is found up to n-1 frames late)")
    b.add_argument("--max-hands", type=int, default=2, choices=(1, 2),
                   help="hands to look for; 1 for one-handed demos: with a hand in view MediaPipe then "
                        "stops searching for a second one each frame (13 instead of 25 ms a frame here); the "
                        "feature keeps both slots")
    b.add_argument("--video-codec", default=VIDEO_CODECS[0], choices=VIDEO_CODECS,
                   help="RGB codec.  copy (default): the input's own H.264/HEVC/AV1 stream, not re-encoded, where "
                        "lerobot reads it back frame for frame with key frames <= 30 apart (else av1, and the build "
                        "says why); av1 (lerobot's, GOP 2: the fastest random access); h264 (x264 veryfast, a third "
                        "of AV1's CPU, its bytes not always the same from build to build: eval/README.md)")
    b.add_argument("--min-valid-share", type=real(0, 1), default=0.8,
                   help="flag episodes whose valid-frame share is below this")
    b.set_defaults(func=run_build)


def _register_merge(s: argparse._SubParsersAction) -> None:
    m = s.add_parser("merge", help="rollout datasets (seed ranges, machines) into one",
                     description="Merge rollout datasets of `lfd dataset rollouts` (the same task, --images and "
                                 "--env-state) with lerobot's aggregate_datasets; the calibration and "
                                 "meta/lfd_rollouts.json follow the episodes.\n\n  lfd dataset merge "
                                 "outputs/rollouts/a outputs/rollouts/b --out outputs/rollouts/ab",
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    m.add_argument("roots", nargs="+", type=Path, help="rollout dataset roots, in the order their episodes go")
    m.add_argument("--out", required=True, type=out_dir, help="dataset root to create (new or empty)")
    m.add_argument("--no-progress", action="store_true", help="no progress bar")
    m.set_defaults(func=run_merge)


def _register_rollouts(s: argparse._SubParsersAction) -> None:
    r = s.add_parser("rollouts", help="one human demo -> many robot episodes: a policy over seeded scenes",
                     description=ROLLOUTS_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    r.add_argument("--task", required=True, choices=("pour", "pick"), help="the environment (lfd/Pour-v0, lfd/Pick-v0)")
    r.add_argument("--policy", required=True, help="the demonstrator: replay or dinobot (pour), cvrzs_pick (pick)")
    r.add_argument("--from-dataset", type=Path, default=None,
                   help="pour: the human demo's LeRobot dataset (from `lfd dataset build`); it sets the scene")
    r.add_argument("--episode", type=integer(0, 10**7), default=0, help="the demo episode in --from-dataset")
    r.add_argument("--episodes", type=integer(1, MAX_TRIALS, "~10 s a pour here; split by --seed"), default=10,
                   help="seeded scenes to run (default 10)")
    r.add_argument("--seed", type=SEED, default=0, help="scene i uses seed + i (default 0)")
    r.add_argument("--images", action="store_true", help="record the camera every step (image-based policies)")
    r.add_argument("--image-size", type=image_size, default=None, metavar="WxH",
                   help="with --images: record the camera at this size (e.g. 128x96, area-averaged; "
                        "default the env's); a policy trained on it sees its camera at that size")
    r.add_argument("--env-state", action="store_true",
                   help="pour: record the containers perceived in the first frame and the time since the "
                        "episode began as observation.environment_state")
    r.add_argument("--only-successful", action="store_true", help="keep the successful episodes only")
    r.add_argument("--hand-yaw", type=hand_yaw, default=0, help=HAND_YAW_HELP)
    r.add_argument("--rim-side", type=rim_side, default=0, help=RIM_SIDE_HELP)
    r.add_argument("--max-steps", type=integer(1, 100_000), default=None, help="control steps before a scene is cut")
    r.add_argument("--repo-id", type=repo_id, default="lfd/rollouts", help="dataset name (default lfd/rollouts)")
    r.add_argument("--out", required=True, type=out_dir, help="dataset root to create (new or empty)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.set_defaults(func=run_rollouts)


def run_build(args) -> int:
    from lfd.datasets.build import build_dataset
    from lfd.datasets.extract import ExtractOptions

    opts = ExtractOptions(hands=not args.no_hands, hand_model=args.hand_model,
                          hand_search_every=args.hand_search_every, max_hands=args.max_hands,
                          min_valid_share=args.min_valid_share)
    if args.executor == "ray":
        from lfd.datasets.distributed import build_on_ray

        s = build_on_ray(args.demos, args.out, args.repo_id, task=args.task, resume=args.resume, opts=opts,
                         video_codec=args.video_codec, address=args.address, workers=args.workers,
                         shard_size=args.shard_size)
    elif args.address is not None or args.shard_size is not None:
        raise LfdUserError(f"{'--address' if args.address else '--shard-size'}: only with --executor ray")
    else:
        s = build_dataset(args.demos, args.out, args.repo_id, task=args.task, workers=args.workers,
                          resume=args.resume, opts=opts, video_codec=args.video_codec)
    codec = s.get("rgb_codec", s["plan"]["video_codec"])   # a build from before `copy` does not say
    rgb = {"copy": "the inputs' own stream, copied", "av1": "AV1", "h264": "H.264"}[codec]
    print(f"dataset {args.out}: {s['episodes']} episodes, {s['frames']} frames; RGB video: {rgb}")
    for r in s["report"]:
        flag = "  FLAGGED" if r.get("flagged") else ""
        valid = r.get("source_valid_share")
        hands = r.get("hands_found_share")
        print(f"  episode {r['episode_index']}: {r['frames']} frames"
              + (f", source valid {valid:.0%}" if valid is not None else "")
              + (f", hands in {hands:.0%}" if hands is not None else "") + flag)
    if s["flagged"]:
        print(f"flagged (below --min-valid-share): episodes {s['flagged']} (kept; see meta/lfd_quality.json)")
    return 0


ROLLOUTS_HELP = """\
Run a policy in a task's environment over N seeded scenes (new placements; scene i uses seed + i)
and write the robot's own episodes as a LeRobot v3 dataset through LeRobotDataset:
observation.state (9 joints), action (8: joint targets, gripper), with --env-state the two
containers lfd's perception sees in the first frame and the seconds since the episode began
(observation.environment_state: source and target centre, radius, height, then time_s), with
--images the camera every step.  meta/lfd_rollouts.json
records the human demo the episodes came from and, per scene, its seed, success and reason.
Train on it with `lfd train policy` or an unchanged lerobot-train (datasets/README.md).

  lfd dataset rollouts --task pour --from-dataset datasets/pour --policy replay --episodes 100 \\
      --env-state --only-successful --out datasets/pour_rollouts
"""


def run_rollouts(args) -> int:
    from lfd.eval.rollouts import RolloutJob, write_rollouts

    job = RolloutJob(args.task, args.policy, args.episodes, args.seed,
                     None if args.from_dataset is None else str(args.from_dataset), args.episode, args.images,
                     args.env_state, args.only_successful, args.repo_id, args.max_steps, args.hand_yaw,
                     args.image_size, args.rim_side)
    doc = write_rollouts(job, args.out, progress=not args.no_progress)
    print(f"dataset {args.out}: {doc['kept']} episodes kept of {len(doc['episodes'])} scenes "
          f"({doc['success_rate']:.0%} successful)")
    return 0


def run_merge(args) -> int:
    from lfd.datasets.merge import merge_rollouts

    doc = merge_rollouts(args.roots, args.out, progress=not args.no_progress)
    print(f"dataset {args.out}: {doc['kept']} episodes from {len(args.roots)} rollout datasets "
          f"({len(doc['episodes'])} scenes, {doc['success_rate']:.0%} successful)")
    return 0


def run_info(args) -> int:
    from lfd.datasets.inspect import dataset_info

    info = dataset_info(args.root)
    if args.json:
        print(json.dumps(info, indent=1, default=str))
        return 0
    print(f"{info['root']} ({info['repo_id']}): {info['episodes']} episodes, {info['frames']} frames at {info['fps']} fps")
    for k, v in info["features"].items():
        kind = f"{v['dtype']} ({v['codec']})" if v.get("codec") else v["dtype"]
        print(f"  {k:28s} {kind:13s} {tuple(v['shape'])}")
    print(f"  calibration: {'meta/lfd_calibration.json' if info['calibration'] else 'missing'}")
    print(f"  flagged episodes: {info['flagged_episodes'] or 'none'}")
    return 0


def run_validate(args) -> int:
    from lfd.datasets.inspect import validate_dataset

    problems = validate_dataset(args.root)
    for p in problems:
        print(f"  problem: {p}")
    print(f"{args.root}: {'valid' if not problems else f'{len(problems)} problem(s)'}")
    return 0 if not problems else 1
