"""`lfd train detector`: train a YOLO-style detector from scratch on a YOLO-format data.yaml.

    lfd train detector --config train/detector_blocks5.yaml
    lfd train detector --data datasets/coco8/data.yaml --backend tiny --epochs 3 --imgsz 320 --out outputs/coco8
    lfd train detector --data gen/oneshot9/data.yaml --backend libreyolo --model yolox-n --device cuda

Writes the model folder OUT: weights.safetensors and config.json (backend, class names, the whole
config, training time).  Flags override the recipe's fields.  Then `lfd eval detector --model OUT`.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from lfd.cli.args import MAX_IMAGES, SEED, device, integer, out_dir, real

BACKEND_HELP = """\
backends (--backend, registry lfd.models.detector.backends.BACKENDS):
  libreyolo  LibreYOLO 1.6 (MIT): --model yolox-n (default), yolox-t, yolox-s, yolo9-t, yolo9-s,
             picodet-s, rtmdet-t.  Full-size YOLO families; on a CPU they train at 1-2 s per
             416 px image, so use them with --device cuda.
  tiny       lfd's own single-stride YOLOX-style network (Apache-2.0, torch only): --model tiny-s
             (default) or tiny-n.  Trains from scratch in minutes on 2 CPU cores; the recipes in
             train/ use it.
Everything runs offline: no pretrained weights are fetched, nothing is downloaded.
"""

FLAGS = {  # flag dest -> DetectorConfig field
    "data": "data", "backend": "backend", "model": "model", "imgsz": "imgsz", "epochs": "epochs",
    "batch": "batch", "lr": "lr", "cpu_budget_min": "cpu_budget_min", "time_budget_min": "time_budget_min", "max_train_images": "max_train_images",
    "conf": "conf_threshold", "seed": "seed", "device": "device", "threads": "threads",
}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("detector", help="YOLO-style detector from scratch on a YOLO data.yaml",
                       description=__doc__, epilog=BACKEND_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", type=Path, default=None, help="a recipe YAML (train/detector_*.yaml)")
    p.add_argument("--data", default=None, help="YOLO data.yaml (names + train/val|test folders)")
    p.add_argument("--backend", default=None, help="libreyolo (default) or tiny; see below")
    p.add_argument("--model", default=None, help="architecture of the backend (see below)")
    p.add_argument("--imgsz", type=integer(32, 2048), default=None, help="square input size, multiple of 32 (default 416)")
    p.add_argument("--epochs", type=integer(1, 100_000), default=None, help="passes over the training images (default 30)")
    p.add_argument("--batch", type=integer(1, 4096), default=None, help="images per step (default 16)")
    p.add_argument("--lr", type=real(0, 1, lo_open=True), default=None, help="peak learning rate (default 0.002)")
    p.add_argument("--cpu-budget-min", type=real(0, 100_000, lo_open=True), default=None,
                   help="tiny: stop after this many minutes of process CPU time (all threads), annealing the "
                   "rate to fit (default: none, epochs only)")
    p.add_argument("--time-budget-min", type=real(0, 100_000, lo_open=True), default=None,
                   help="tiny: the same for wall-clock minutes (on a shared machine; default: none)")
    p.add_argument("--max-train-images", type=integer(1, MAX_IMAGES), default=None, help="train on a seeded random subset")
    p.add_argument("--conf", type=real(0, 1), default=None, help="absence threshold stored with the model (default 0.5)")
    p.add_argument("--seed", type=SEED, default=None, help="random seed (default 0)")
    p.add_argument("--device", type=device, default=None, help="cpu (default) or cuda")
    p.add_argument("--threads", type=integer(1, 256), default=None, help="torch CPU threads (default: torch's)")
    p.add_argument("--out", type=out_dir, default=None, help="model folder (default outputs/detector/<data folder>)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=run)


def build_config(args: argparse.Namespace):
    from lfd.config import load_yaml
    from lfd.errors import LfdUserError
    from lfd.models.detector.config import DetectorConfig

    cfg = DetectorConfig() if args.config is None else load_yaml(DetectorConfig, args.config)
    changes = {field: getattr(args, dest) for dest, field in FLAGS.items() if getattr(args, dest) is not None}
    try:
        cfg = dataclasses.replace(cfg, **changes)
    except ValueError as exc:
        raise LfdUserError(f"flags: {exc}") from None
    if not cfg.data:
        raise LfdUserError("no data set: pass --data path/to/data.yaml (or `data:` in --config)")
    if args.device is None and cfg.device != "cpu":   # the recipe's device, checked as the flag's is
        try:
            device(cfg.device)
        except argparse.ArgumentTypeError as exc:
            raise LfdUserError(f"{args.config}: device: {exc}") from None
    return cfg


def run(args: argparse.Namespace) -> int:
    import resource
    import time

    from lfd.models.detector.backends import train_detector

    cfg = build_config(args)
    out = args.out or Path("outputs/detector") / Path(cfg.data).resolve().parent.name
    t0, cpu0 = time.monotonic(), resource.getrusage(resource.RUSAGE_SELF)
    train_detector(cfg, out, progress=not args.no_progress)
    cpu1 = resource.getrusage(resource.RUSAGE_SELF)
    cpu_s = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    _record_time(out, time.monotonic() - t0, cpu_s)
    print(f"model folder: {out}  ({(time.monotonic() - t0) / 60:.1f} min wall, {cpu_s / 60:.1f} min CPU)")
    print(f"next: lfd eval detector --model {out} --data {cfg.data}")
    return 0


def _record_time(out: Path, wall_s: float, cpu_s: float) -> None:
    """Add wall-clock and CPU seconds (all threads) to config.json, for the results' budget line."""
    import json

    meta_path = out / "config.json"
    meta = json.loads(meta_path.read_text())
    meta["timing"] = {"wall_seconds": round(wall_s, 1), "cpu_seconds": round(cpu_s, 1)}
    meta_path.write_text(json.dumps(meta, indent=2))
