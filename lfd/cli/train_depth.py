"""`lfd train depth`: the mobile robot's monocular depth network (seed 002's second simulation), from
scratch on simulated head-camera views with their true depth.

    lfd sim arena-views --depth --images 2000 --seed 60000 --out outputs/mobile/depth_views
    lfd sim arena-views --depth --images 1000 --seed 62000 --out outputs/mobile/depth_views_b
    lfd train depth --config train/depth_arena.yaml --data outputs/mobile/depth_views outputs/mobile/depth_views_b \
        --out outputs/mobile/depth
    lfd eval mobile --depth mono --depth-model outputs/mobile/depth --trials 50 --seed 4000

Writes the model folder OUT (weights.safetensors, config.json with the recipe, the training record
and the held-out scores) and the scores' page RESULTS.md / .json / .png (default OUT/eval): the
median absolute error of the depth at each block's box, as the controller reads it, over the test
views' blocks 0.3-1.5 m away (issue #20's bar: <= 2 cm), by distance, and the wall-ahead error.
The network reads the calibrated camera (K, its mount) besides the image: lfd.models.depth.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from lfd.cli.args import SEED, integer, out_dir, out_stem, real

FLAGS = {"steps": "steps", "batch": "batch", "lr": "lr", "width": "width", "levels": "levels", "crop": "crop", "seed": "seed",
         "threads": "threads", "cpu_budget_min": "cpu_budget_min"}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("depth", help="monocular depth for the mobile robot's head camera (from scratch, sim views)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, nargs="+", required=True,
                   help="folders of `lfd sim arena-views --depth` (their train splits train, their test splits score)")
    p.add_argument("--config", type=Path, default=None, help="a recipe YAML (train/depth_*.yaml)")
    p.add_argument("--steps", type=integer(1, 10_000_000), default=None, help="optimiser steps (default 3000)")
    p.add_argument("--batch", type=integer(1, 4096), default=None, help="views per step (default 8)")
    p.add_argument("--lr", type=real(0, 1, lo_open=True), default=None, help="peak learning rate, one-cycle (default 0.002)")
    p.add_argument("--width", type=integer(4, 256), default=None, help="channels of the U-Net's first level (default 16)")
    p.add_argument("--levels", type=integer(1, 6), default=None, help="U-Net down-samplings (default 4)")
    p.add_argument("--crop", type=integer(0, 4096), default=None,
                   help="train on random square crops this side of the network's input (default 128; 0: whole views)")
    p.add_argument("--seed", type=SEED, default=None, help="random seed (default 0)")
    p.add_argument("--threads", type=integer(1, 256), default=None, help="torch CPU threads (default: torch's)")
    p.add_argument("--cpu-budget-min", type=real(0, 100_000, lo_open=True), default=None,
                   help="stop after this many minutes of process CPU time (default: none, --steps only)")
    p.add_argument("--out", type=out_dir, default=Path("outputs/mobile/depth"), help="model folder (default outputs/mobile/depth)")
    p.add_argument("--results", type=out_stem, default=None, help="scores page stem (default OUT/eval)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=run)


def build_config(args: argparse.Namespace):
    from lfd.config import load_yaml
    from lfd.errors import LfdUserError
    from lfd.models.depth import DepthConfig

    cfg = DepthConfig() if args.config is None else load_yaml(DepthConfig, args.config)
    try:
        return dataclasses.replace(cfg, **{f: getattr(args, d) for d, f in FLAGS.items() if getattr(args, d) is not None})
    except ValueError as exc:
        raise LfdUserError(f"flags: {exc}") from None


def camera(size: int):
    """The calibrated K of the head camera streaming `size` px and its mount: what the robot knows."""
    from dataclasses import replace

    from lfd.envs.mobile import head_calibration
    from lfd.sim.mobile_robot import ROBOT, base_from_camera

    return head_calibration(size)["K"], base_from_camera(replace(ROBOT, camera_size=size))


def run(args: argparse.Namespace) -> int:
    import json

    import cv2

    from lfd.cli.main import command_line
    from lfd.errors import LfdUserError
    from lfd.fileio import check_out_dir, partial_path, publish
    from lfd.eval.depth_accuracy import evaluate_depth
    from lfd.models.depth import save_depth_model, train_depth

    cfg = build_config(args)
    sizes = set()
    for folder in args.data:
        for split in ("train", "test"):
            if not any((folder / "depth" / split).glob("*.png")):
                raise LfdUserError(f"--data {folder}: no depth/{split}/*.png; write the views with "
                                   f"`lfd sim arena-views --depth --out {folder}`")
        sizes.add(cv2.imread(str(next((folder / "images" / "train").glob("*.png")))).shape[0])
    if len(sizes) != 1:
        raise LfdUserError(f"--data: the folders' views are {sorted(sizes)} px; give folders of one --size")
    check_out_dir(args.out)
    size = sizes.pop()
    K, mount = camera(size)
    model, record = train_depth(args.data, cfg, K, mount, progress=not args.no_progress)
    scores = evaluate_depth(model, args.data, "test", K, mount, progress=not args.no_progress)
    summary = scores.summary()
    model.meta = {"data": [str(d) for d in args.data], "image_size": size, "train": record, "test": summary,
                  "command": command_line(args)}
    tmp = partial_path(args.out)
    save_depth_model(model, tmp)
    publish(tmp, args.out)
    stem = args.results or args.out / "eval"
    write_page(stem, summary, scores, record, cfg, command_line(args))
    print(f"{args.out}: blocks 0.3-1.5 m: median |error| {summary['median_abs_error_cm']} cm over "
          f"{summary['blocks_in_band']} blocks (bar 2 cm); {record['cpu_min']} CPU-min; page {stem}.md")
    print(json.dumps({k: summary[k] for k in ("median_abs_error_cm", "p90_abs_error_cm", "wall_ahead")}))
    return 0


def write_page(stem: Path, summary: dict, scores, record: dict, cfg, command: str) -> None:
    """STEM.md, STEM.json and STEM.png (predicted vs true block depth; error by distance)."""
    import json

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from lfd.fileio import atomic_write

    b = scores.pairs()
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].scatter(b[:, 0], b[:, 1], s=5)
    lim = [0, max(2.0, float(b.max()) if b.size else 2.0)]
    ax[0].plot(lim, lim, "k--", lw=0.8)
    ax[0].set(xlabel="true depth at the block (m)", ylabel="predicted (m)", title="blocks in the test views")
    ax[1].scatter(b[:, 0], np.abs(b[:, 1] - b[:, 0]) * 100, s=5)
    ax[1].axhline(2.0, color="r", lw=0.8, label="bar 2 cm")
    ax[1].axvspan(0.3, 1.5, color="g", alpha=0.08, label="0.3-1.5 m")
    ax[1].set(xlabel="true depth (m)", ylabel="|error| (cm)", yscale="log", title="error vs distance")
    ax[1].legend()
    fig.tight_layout()
    stem.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(stem.with_suffix(".png"), dpi=110)
    plt.close(fig)
    rows = "\n".join(f"| {k} m | {v['blocks']} | {v['median_cm']} | {v['p90_cm']} |" for k, v in summary["by_distance"].items())
    w = summary["wall_ahead"]
    md = (f"# Monocular depth at the blocks (issue #20)\n\n`{command}`\n\n"
          f"Held-out test views of `lfd sim arena-views --depth`; the depth at each labelled block is read as the "
          f"controller reads it (lfd.policies.mobile_percepts.block_depth in its box), from the network's depth and "
          f"from the renderer's true depth.\n\n"
          f"**Blocks 0.3-1.5 m: median |error| {summary['median_abs_error_cm']} cm** (90th percentile "
          f"{summary['p90_abs_error_cm']} cm) over {summary['blocks_in_band']} blocks; the bar is 2 cm.\n\n"
          f"| true depth | blocks | median (cm) | 90th pct (cm) |\n|---|---|---|---|\n{rows}\n\n"
          f"Wall ahead (lfd.policies.mobile_percepts.wall_ahead): median |error| {w['median_abs_error_cm']} cm over "
          f"{w['views']} views, {w['missed']} missed. Mean relative error over all pixels: {summary['pixel_abs_rel']}.\n\n"
          f"Training: {record['steps_run']} steps of batch {cfg.batch} on {record['train_views']} views at "
          f"{record['input_hw'][1]} x {record['input_hw'][0]} px, U-Net width {cfg.width}, {cfg.levels} levels; "
          f"{record['cpu_min']} CPU-min ({record['wall_min']} min wall, {record['threads']} threads, "
          f"a 2-core CPU, no GPU).\n\n![predicted vs true]({stem.name}.png)\n")
    atomic_write(stem.with_suffix(".md"), md)
    atomic_write(stem.with_suffix(".json"), json.dumps({"command": command, **summary, "train": record,
                                                             "config": dataclasses.asdict(cfg)}, indent=1) + "\n")
