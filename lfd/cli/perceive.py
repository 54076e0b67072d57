"""`lfd perceive`: a demo folder's containers as tracked cylinders, written as a tracks file.

    lfd sim record-demo --seed 3 --out demos/seed3
    lfd perceive --demo demos/seed3 --out demos/seed3/tracks.parquet
    lfd perceive --demo demos/seed3 --out tracks.json --config configs/perception.yaml --segmenter color
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd.cli.args import MAX_FRAMES, integer, out_file

DESCRIPTION = """\
Extract the containers of an RGB-D demo folder (rgb.mp4, depth/*.png, camera.json): segment
each frame (--segmenter: depth = objects standing on the RANSAC table plane, color = HSV ranges,
mask = masks from files), split connected components, back-project to 3D, fit per container a
surface (least-squares) cylinder and a minimal enclosing cylinder, track identities, find the
source (moves and tilts most) and the target, and smooth the trajectories (velocity, rotation).

The tracks file has one row per frame and container: id, role, the cylinder (centre, axis,
radius, height) of both fits, valid and the reason when not; format in
lfd/perception/tracks_io.py and datasets/README.md.  .parquet or .json by suffix.  Example:

  lfd perceive --demo demos/seed3 --out demos/seed3/tracks.parquet
"""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("perceive", help="containers of a demo folder -> tracked cylinders (tracks file)",
                       description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--demo", required=True, type=Path, help="demo folder (see datasets/README.md)")
    p.add_argument("--out", required=True, type=out_file(".parquet", ".json"), help="tracks file to write: .parquet or .json")
    p.add_argument("--config", type=Path, default=None, help="YAML with PerceptionConfig fields "
                   "(configs/perception.yaml)")
    p.add_argument("--segmenter", default=None, help="segmenter backend: depth, color or mask "
                   "(default: the config's, depth)")
    p.add_argument("--prompt", default=None, help="text prompt for the segmenter (default: container)")
    p.add_argument("--max-frames", type=integer(1, MAX_FRAMES), default=None, help="stop after this many frames")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lfd.perception.config import load_perception_config
    from lfd.perception.pipeline import perceive_demo
    from lfd.perception.segmentation import SEGMENTERS
    from lfd.perception.tracks_io import write_tracks

    cfg = load_perception_config(args.config)
    if args.segmenter is not None:
        SEGMENTERS.get(args.segmenter)   # unknown names fail here with a suggestion
        cfg.segmenter.backend = args.segmenter
    if args.prompt is not None:
        cfg.prompt = args.prompt
    tracks = perceive_demo(args.demo, cfg, progress=not args.quiet, limit=args.max_frames)
    write_tracks(tracks, args.out, demo=args.demo, cfg=cfg)
    if not args.quiet:
        for t in tracks.tracks:
            print(f"track {t.id} ({t.role}): valid in {int(t.valid.sum())}/{len(t.valid)} frames")
        print(f"wrote {args.out}")
    return 0
