"""`lfd sim`: the MuJoCo world.  Record scripted pouring demos and list what the world holds.

    lfd sim scenes
    lfd sim record-demo --scene pour --seed 3 --out demos/seed3
    lfd sim record-demo --seed 4 --out demos/s4 --source cup_small --target bowl --material beads --duration 8
    lfd sim arena-views --images 2000 --seed 0 --out outputs/arena_views     # blocks5 from the mobile robot
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from lfd.cli.args import MAX_SECONDS, SEED, integer, out_dir, real
from lfd.errors import LfdUserError

RECORDABLE = ("pour", "panda_pour")  # scenes with a source and a target container for the demonstrator


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sim", help="MuJoCo world: record scripted demos, list scenes",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    s = p.add_subparsers(dest="sim_verb", metavar="SIM_VERB")
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])

    sc = s.add_parser("scenes", help="list scenes, containers and materials")
    sc.add_argument("--json", action="store_true", help="machine-readable output")
    sc.set_defaults(func=run_scenes)

    r = s.add_parser(
        "record-demo", help="record a scripted, human-like pour into a demo folder",
        description="Record a seeded, scripted pour (lift, tilt to 110-150 deg, hold, return) of the "
        "source container into the target as a demo folder: rgb.mp4, depth/*.png (uint16, metres = "
        "value * depth_scale), camera.json, meta.json and groundtruth.json (per-frame container poses "
        "and material counts).  Format: datasets/README.md.  Choices not given are drawn from --seed.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    r.add_argument("--scene", default="pour", help="scene name (see `lfd sim scenes`)")
    r.add_argument("--seed", type=SEED, default=0, help="seed for container pair, placement, speed, tilt, count")
    r.add_argument("--out", required=True, type=out_dir, help="new (or empty) output folder")
    r.add_argument("--duration", type=real(0.0, MAX_SECONDS, lo_open=True, why="10 min at 30 fps is ~6 GB of depth frames"),
                   default=None, help="seconds of demo (default: 9-11 s from the seed)")
    r.add_argument("--source", default=None, help="source container (default: from the seed)")
    r.add_argument("--target", default=None, help="target container (default: from the seed)")
    r.add_argument("--material", default=None, help="pouring material (default: from the seed)")
    r.add_argument("--n-material", type=integer(1, 500, "more pieces than a cup holds"), default=None, help="number of material pieces")
    r.add_argument("--width", type=integer(16, 4096), default=None, help="image width in pixels (default: the "
                   "camera config's, else 640)")
    r.add_argument("--height", type=integer(16, 4096), default=None, help="image height in pixels (default: the "
                   "camera config's, else 480)")
    r.add_argument("--fps", type=integer(1, 240), default=None, help="frames per second (default: the camera "
                   "config's, else 30)")
    r.add_argument("--camera-config", type=Path, default=None,
                   help="YAML with CameraConfig fields (width, height, fovy_deg, position, lookat, fps, "
                   "depth_max); flags above override it")
    r.add_argument("--depth-noise", default=None, metavar="default|YAML",
                   help="give the depth a stereo sensor's noise: 'default' for lfd's model (configs/depth_noise.yaml), "
                   "or a YAML of lfd.sim.depth_noise.DepthNoise fields (default: the simulator's perfect depth)")
    r.set_defaults(func=run_record)

    v = s.add_parser("arena-views", help="labelled head-camera views of the mobile testbed (a YOLO set)",
                     description="Render the mobile robot's head camera in seeded testbeds (blocks5 blocks in "
                     "the repository, the robot 0.3-2.6 m away facing it) and write a YOLO detection set: "
                     "images/{train,test}/*.png, labels/{train,test}/*.txt from the blocks' visible pixels, "
                     "data.yaml with the five class names.  Train on it with `lfd train detector --data "
                     "OUT/data.yaml`.", formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    v.add_argument("--images", type=integer(1, 200_000, "~1 s a view"), default=200, help="views to render")
    v.add_argument("--seed", type=SEED, default=0, help="view i uses seed + i")
    v.add_argument("--size", type=integer(64, 2048), default=416, help="square image side, px")
    v.add_argument("--test-share", type=real(0.0, 0.5), default=0.1, help="share of views in the test split")
    v.add_argument("--depth", action="store_true",
                   help="also write the true depth, depth/{train,test}/*.png (uint16 mm), from the poses a trial "
                   "sees (facing the repository, close behind a block, anywhere): the set `lfd train depth` reads")
    v.add_argument("--out", required=True, type=out_dir, help="new (or empty) output folder")
    v.add_argument("--no-progress", action="store_true", help="no progress bar")
    v.set_defaults(func=run_arena_views)


def _camera(args):
    from dataclasses import replace

    from lfd.config import load_yaml
    from lfd.sim.camera import CameraConfig

    base = load_yaml(CameraConfig, args.camera_config) if args.camera_config else CameraConfig()
    flags = {k: getattr(args, k) for k in ("width", "height", "fps") if getattr(args, k) is not None}
    try:
        return replace(base, **flags)
    except ValueError as exc:
        raise LfdUserError(str(exc)) from None


def run_record(args) -> int:
    from lfd.sim.containers import CONTAINERS, MATERIALS
    from lfd.fileio import check_out_dir
    from lfd.sim.record import record_demo
    from lfd.sim.scenes import SCENES

    SCENES.get(args.scene)
    if args.scene not in RECORDABLE:
        raise LfdUserError(f"--scene {args.scene}: has no scripted pour to record; use one of {', '.join(RECORDABLE)}")
    for name, reg in ((args.source, CONTAINERS), (args.target, CONTAINERS), (args.material, MATERIALS)):
        if name is not None:
            reg.get(name)
    check_out_dir(args.out)
    from lfd.sim.depth_noise import load_depth_noise

    camera, noise = _camera(args), load_depth_noise(args.depth_noise)
    try:
        summary = record_demo(args.out, scene=args.scene, seed=args.seed, duration=args.duration,
                              source=args.source, target=args.target, material=args.material,
                              n_material=args.n_material, camera=camera, depth_noise=noise, progress=True)
    except ValueError as exc:  # config validation (positions, counts)
        raise LfdUserError(str(exc)) from None
    print(json.dumps(summary, indent=1))
    return 0


def run_arena_views(args) -> int:
    import cv2
    import numpy as np
    from tqdm import tqdm

    from lfd.augment.writers import data_yaml, yolo_line
    from lfd.fileio import check_out_dir, partial_path, publish
    from lfd.sim.arena_views import arena_view, depth_view
    from lfd.sim.objects import BLOCKS5

    check_out_dir(args.out)
    tmp = partial_path(args.out)
    n_test = min(args.images - 1, max(1, int(round(args.images * args.test_share)))) if args.test_share > 0 else 0
    counts = {"train": 0, "test": 0, "boxes": 0}
    for split in ("train", "test"):
        for sub in ("images", "labels", "depth") if args.depth else ("images", "labels"):
            (tmp / sub / split).mkdir(parents=True, exist_ok=True)
    for i in tqdm(range(args.images), desc="views", unit="view", disable=args.no_progress):
        split = "test" if i >= args.images - n_test else "train"
        stem = f"view_{args.seed + i:06d}"
        if args.depth:
            rgb, depth, boxes = depth_view(args.seed + i, args.size)
            mm = np.clip(np.round(depth * 1000), 0, 65535).astype(np.uint16)
            cv2.imwrite(str(tmp / "depth" / split / f"{stem}.png"), mm)
        else:
            rgb, boxes = arena_view(args.seed + i, args.size)
        cv2.imwrite(str(tmp / "images" / split / f"{stem}.png"), rgb[:, :, ::-1])
        lines = [yolo_line(BLOCKS5.index(cls), box, args.size, args.size) for cls, box in boxes]
        (tmp / "labels" / split / f"{stem}.txt").write_text("".join(f"{ln}\n" for ln in lines))
        counts[split] += 1
        counts["boxes"] += len(boxes)
    (tmp / "data.yaml").write_text(data_yaml(list(BLOCKS5), "lfd sim arena-views (the mobile robot's head camera)"))
    publish(tmp, args.out)
    then = f"lfd train depth --data {args.out}" if args.depth else f"lfd train detector --data {args.out / 'data.yaml'}"
    print(f"{args.out}: {counts['train']} train and {counts['test']} test views, {counts['boxes']} blocks labelled; "
          f"train with `{then}`")
    return 0


def run_scenes(args) -> int:
    from lfd.sim.containers import CONTAINERS, MATERIALS, container_spec, material_spec
    from lfd.sim.scenes import SCENES

    scenes = {n: (SCENES.get(n).__doc__ or "").strip().splitlines()[0] for n in SCENES}
    conts = {n: {"kind": (c := container_spec(n)).kind, "outer_radius_m": c.outer_radius, "height_m": c.height,
                 "opening_radius_m": c.opening_radius} for n in CONTAINERS}
    mats = {n: {"radius_m": (m := material_spec(n)).radius, "mass_kg": m.mass, "count_range": m.count_range}
            for n in MATERIALS}
    if args.json:
        print(json.dumps({"scenes": scenes, "containers": conts, "materials": mats}, indent=1))
        return 0
    print("scenes:")
    for n, doc in scenes.items():
        print(f"  {n:12s} {doc}")
    print("containers:")
    for n, c in conts.items():
        print(f"  {n:12s} {c['kind']:7s} r={c['outer_radius_m'] * 100:.1f} cm  h={c['height_m'] * 100:.1f} cm  "
              f"opening r={c['opening_radius_m'] * 100:.1f} cm")
    print("materials:")
    for n, m in mats.items():
        print(f"  {n:12s} r={m['radius_m'] * 1000:.1f} mm  {m['mass_kg'] * 1000:.1f} g  "
              f"{m['count_range'][0]}-{m['count_range'][1]} pieces")
    return 0
