"""`lfd augment`: one-shot synthetic training data (seed 003 §3.1) from registered objects.

    lfd augment render-defaults --group oneshot9 --out inputs/oneshot9     # sim: objects alone + empty mat
    lfd augment check --objects inputs/oneshot9/objects.yaml               # masks, grasps, IoU vs sim truth
    lfd augment generate --objects inputs/oneshot9/objects.yaml --n 3000 --seed 0 --out sets/oneshot9
    lfd augment preview sets/oneshot9 --out sets/oneshot9_sheet.png
    lfd augment recipe datasets/oneshot_objects.yaml --out sets/oneshot9_full   # both steps, as recorded
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from lfd.cli.args import MAX_IMAGES, MAX_WORKERS, SEED, integer, out_dir, out_file, real
from lfd.errors import LfdUserError

DESCRIPTION = """\
Turn one image of each object alone on the workspace, one image of the empty workspace and one
grasp per object (a photo of a hand holding it, through MediaPipe's thumb and index tips, or the
grasp given directly) into thousands of training images: each object is cut out by background
subtraction (SSIM, Otsu, clean-up), then placed at random, without overlapping masks, inside the
workspace region with random rotation, reduced scale, flips, brightness and contrast.  Grasp
points move with exactly the same transform as the pixels.

Writes images, YOLO labels + data.yaml (ultralytics layout), grasp labels (X, Y, M, A) in image
pixels, per-object crops (box + margin, square, resized) with grasps in crop pixels, and a
manifest; the registration is copied in.  Same seed and config: the same bytes, whatever
--workers.  Formats: lfd/augment/__init__.py and datasets/README.md.

Examples:
  lfd augment render-defaults --group blocks5 --out inputs/blocks5
  lfd augment generate --objects inputs/blocks5/objects.yaml --n 3000 --seed 0 --out sets/blocks5
  lfd augment preview sets/blocks5 --out blocks5_sheet.png
"""


class _Formatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Keeps the description's line breaks; shows defaults except None ones."""

    def _get_help_string(self, action):
        return action.help if action.default in (None, False) else super()._get_help_string(action)


def _cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def _add_size_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--n", type=integer(1, MAX_IMAGES, "~40 GB and ~10 h here; generate more sets with other seeds"), default=None, help="training images (default: the config's n_train, 30000)")
    p.add_argument("--n-test", type=integer(1, MAX_IMAGES, "~40 GB and ~10 h here"), default=None, help="test images (default: --n / 10 when --n is given, "
                   "else the config's n_test)")
    p.add_argument("--workers", type=integer(1, MAX_WORKERS, "each worker holds its own cut-outs"), default=_cores(), help="worker processes (output does not depend on it)")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("augment", help="one-shot synthetic data: cut-outs, placements, YOLO + grasp labels",
                       description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    s = p.add_subparsers(dest="augment_verb", metavar="AUGMENT_VERB")
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])
    fmt = _Formatter

    r = s.add_parser("render-defaults", formatter_class=fmt,
                     help="render the sim's default objects (each alone on the mat) and write a registration",
                     description="Render the empty workspace mat and each object of a group alone at its centre "
                     "with the top camera (640x480, straight down), and write objects.yaml with the sim's true "
                     "grasp (as thumb/index tips) and the true masks (for `check`).")
    r.add_argument("--group", default="oneshot9", choices=("oneshot9", "blocks5"), help="object group")
    r.add_argument("--out", required=True, type=out_dir, help="new (or empty) folder")
    r.add_argument("--yaw", type=real(-360, 360), default=0.0, help="yaw of every object, degrees")
    r.set_defaults(func=run_render_defaults)

    c = s.add_parser("check", formatter_class=fmt, help="subtract every object and report masks, grasps, IoU",
                     description="Run the subtraction model on each registered object and print its mask area, "
                     "box, grasp and, where the registration has a truth_mask, the IoU with it.")
    c.add_argument("--objects", required=True, type=Path, help="registration YAML")
    c.add_argument("--config", type=Path, default=None, help="AugmentConfig YAML (its 'subtract' block is used)")
    c.add_argument("--json", action="store_true", help="machine-readable output")
    c.set_defaults(func=run_check)

    g = s.add_parser("generate", formatter_class=fmt, help="generate an augmented set from a registration",
                     description=DESCRIPTION)
    g.add_argument("--objects", required=True, type=Path, help="registration YAML (lfd/augment/registration.py)")
    g.add_argument("--out", required=True, type=out_dir, help="new (or empty) output folder")
    g.add_argument("--seed", type=SEED, default=0, help="seed: with the config, fixes every byte written")
    g.add_argument("--config", type=Path, default=None, help="AugmentConfig YAML, e.g. configs/augment.yaml")
    _add_size_flags(g)
    g.add_argument("--resume", action="store_true",
                   help="continue a run that was interrupted (same --objects, --seed, config): finished "
                   "chunks are kept, the result is the same bytes")
    g.set_defaults(func=run_generate)

    v = s.add_parser("preview", formatter_class=fmt, help="contact sheet with boxes, names and grasp arrows")
    v.add_argument("set", type=Path, metavar="SET", help="folder written by `lfd augment generate`")
    v.add_argument("--out", required=True, type=out_file(".png", ".jpg", ".jpeg"), help="PNG to write")
    v.add_argument("--split", default="train", choices=("train", "test"))
    v.add_argument("--n", type=integer(1, 256, "a sheet of 256 images is ~16 000 px tall"), default=12, help="images on the sheet")
    v.add_argument("--columns", type=integer(1, 32, "wider sheets do not fit a screen"), default=4, help="images per row")
    v.set_defaults(func=run_preview)

    e = s.add_parser("recipe", formatter_class=fmt, help="regenerate a recorded dataset (datasets/oneshot_*.yaml)",
                     description="Render a recipe's default objects from the sim and generate its set, with "
                     "the recipe's config and seed.")
    e.add_argument("recipe", type=Path, help="recipe YAML, e.g. datasets/oneshot_objects.yaml")
    e.add_argument("--out", required=True, type=out_dir, help="new (or empty) output folder")
    _add_size_flags(e)
    e.set_defaults(func=run_recipe)


def _config(path: Path | None, n: int | None, n_test: int | None):
    from dataclasses import replace

    from lfd.augment.config import AugmentConfig
    from lfd.config import load_yaml

    cfg = load_yaml(AugmentConfig, path) if path else AugmentConfig()
    changes = {}
    if n is not None:
        changes = {"n_train": n, "n_test": max(1, n // 10) if n_test is None else n_test}
    elif n_test is not None:
        changes = {"n_test": n_test}
    try:
        return replace(cfg, **changes)
    except ValueError as exc:
        raise LfdUserError(f"--n {n} / --n-test {n_test}: {exc}") from None


def _report(manifest: dict, out: Path, seconds: float) -> None:
    for split, c in manifest["counts"].items():
        skipped = sum(c["skipped_no_room"].values())
        print(f"{split}: {c['images']} images, {c['instances']} objects ({skipped} skipped for room)")
    n = sum(c["images"] for c in manifest["counts"].values())
    print(f"wrote {out} in {seconds:.1f} s ({n / max(seconds, 1e-9):.0f} images/s)")


def render_defaults(group: str, out: Path, yaw_deg: float) -> Path:
    """Sim renders of a group's objects -> a registration folder (grasp = the sim's true tips)."""
    import math

    from lfd.augment.registration import write_registration
    from lfd.sim.objects import group_names
    from lfd.sim.scenes.workspace import render_oneshot

    shots = render_oneshot(group_names(group), yaw=math.radians(yaw_deg))
    header = (f"# One-shot registration of the sim's '{group}' objects (lfd augment render-defaults).\n"
              "# Images: top camera, 640x480, straight down; tips = the sim's true grasp (thumb, index), px.\n"
              "# Format: lfd/augment/registration.py\n")
    objects = {n: {"rgb": o.rgb, "tips": o.tips_px, "truth_mask": o.mask} for n, o in shots.objects.items()}
    return write_registration(out, shots.background, objects, shots.workspace_px, header)


def run_render_defaults(args) -> int:
    from lfd.fileio import check_out_dir

    check_out_dir(args.out)
    path = render_defaults(args.group, args.out, args.yaw)
    print(f"wrote {path}")
    return 0


def run_check(args) -> int:
    import json

    from lfd.augment.registration import load_registration, prepare_objects, read_truth_mask
    from lfd.augment.subtract import iou

    cfg = _config(args.config, None, None)
    reg = load_registration(args.objects)
    prep = prepare_objects(reg, cfg.subtract)
    rows = []
    for entry, obj in zip(reg.objects, prep.objects):
        truth = read_truth_mask(reg, entry)
        h, w = obj.rgba.shape[:2]
        rows.append({"name": obj.name, "mask_area_px": int(obj.mask.sum()), "box_wh": [w, h],
                     "iou": None if truth is None else round(iou(obj.mask, truth), 4),
                     "grasp_source": obj.info["grasp_source"], "grasp_snapped_px": obj.info["grasp_snapped_px"]})
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print(f"{'object':16s} {'area px':>8s} {'box w x h':>10s} {'IoU':>6s}  grasp")
    for r in rows:
        iou_s = "-" if r["iou"] is None else f"{r['iou']:.3f}"
        print(f"{r['name']:16s} {r['mask_area_px']:8d} {r['box_wh'][0]:>4d} x {r['box_wh'][1]:<3d} {iou_s:>6s}  "
              f"{r['grasp_source']}" + (f" (moved {r['grasp_snapped_px']} px onto the mask)" if r["grasp_snapped_px"] else ""))
    return 0


def run_generate(args) -> int:
    import time

    from lfd.augment.generate import generate

    cfg = _config(args.config, args.n, args.n_test)
    t0 = time.perf_counter()
    manifest = generate(args.objects, args.out, cfg, seed=args.seed, workers=args.workers, progress=True,
                        resume=args.resume)
    _report(manifest, args.out, time.perf_counter() - t0)
    return 0


def run_preview(args) -> int:
    from lfd.augment.preview import contact_sheet

    print(f"wrote {contact_sheet(args.set, args.out, args.split, args.n, args.columns)}")
    return 0


def run_recipe(args) -> int:
    import tempfile
    import time

    from lfd.augment.config import Recipe
    from lfd.augment.generate import generate
    from lfd.config import load_yaml
    from lfd.fileio import check_out_dir

    check_out_dir(args.out)
    recipe = load_yaml(Recipe, args.recipe)
    cfg = _config(args.recipe.parent / recipe.config, args.n if args.n is not None else recipe.n_train,
                  args.n_test if args.n_test is not None else recipe.n_test)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="lfd-augment-inputs-") as tmp:
        objects = render_defaults(recipe.group, Path(tmp) / "inputs", 0.0)
        manifest = generate(objects, args.out, cfg, seed=recipe.seed, workers=args.workers, progress=True)
    _report(manifest, args.out, time.perf_counter() - t0)
    return 0
