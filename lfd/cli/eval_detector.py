"""`lfd eval detector`: mAP50, mAP50-95, precision, recall, absence rates and plots on a held-out split.

    lfd eval detector --model outputs/detector/blocks5 --data /work/gen/blocks5/data.yaml --out eval/results/detector_blocks5
    lfd eval detector --model outputs/coco8 --data datasets/coco8/data.yaml --split val --conf 0.25

Writes to OUT: metrics.json, metrics.md (the command that regenerates it at the top),
confusion_matrix.png, pr_curve.png, f1_curve.png (the construction thesis's Figures 5.1-5.3) and
predictions.jpg (a grid of test images with the detections at --conf drawn).  AP is COCO-style
(101-point interpolation) computed by lfd.models.detector.metrics; precision, recall, F1 and the
false-absence/false-presence rates are taken at --conf, the absence threshold (seed 003 §3.2).
"""

from __future__ import annotations

import argparse
import json
import shlex
from pathlib import Path

from lfd.cli.args import MAX_IMAGES, integer, out_dir, real


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("detector", help="detector metrics and plots on a YOLO data.yaml split",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", type=Path, required=True, help="model folder from `lfd train detector`")
    p.add_argument("--data", default=None, help="YOLO data.yaml (default: the one the model was trained on)")
    p.add_argument("--split", default="test", help="split to evaluate: test (default; val if absent) or val")
    p.add_argument("--conf", type=real(0, 1), default=None,
                   help="absence threshold: detections below it count as not present (default: the model's, 0.5)")
    p.add_argument("--iou", type=real(0, 1), default=0.5, help="NMS IoU (default 0.5)")
    p.add_argument("--limit", type=integer(0, MAX_IMAGES), default=0, help="evaluate the first N images only (0: all)")
    p.add_argument("--out", type=out_dir, default=None, help="results folder (default MODEL/eval)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lfd.errors import LfdUserError
    from lfd.models.detector.evaluate import evaluate_split
    from lfd.models.detector.plots import write_plots

    meta_path = args.model / "config.json"
    if not meta_path.is_file():
        raise LfdUserError(f"{args.model}: no config.json; pass a folder written by `lfd train detector`")
    meta = json.loads(meta_path.read_text())
    data = args.data or meta["config"]["data"]
    conf = meta["config"]["conf_threshold"] if args.conf is None else args.conf
    if not 0.0 <= conf <= 1.0:
        raise LfdUserError(f"--conf {conf}: must be in [0, 1]")
    report, extras = evaluate_split(args.model, data, args.split, conf, args.iou, args.limit, not args.no_progress)
    out = args.out or args.model / "eval"
    plots = write_plots(report, extras, out)
    summary = {**report.summary(), "data": str(data), "split": args.split, "model": str(args.model),
               "backend": meta["backend"], "model_name": meta.get("model_name"), "imgsz": meta["imgsz"],
               "input_wh": meta.get("input_wh", [meta["imgsz"], meta["imgsz"]]),
               "budget": {k: meta["config"].get(k) for k in ("cpu_budget_min", "time_budget_min", "threads")},
               "training": {**meta.get("timing", {}), **{k: v for k, v in meta.get("train", {}).items() if k != "history"}},
               "confusion_matrix": report.confusion.tolist(), "plots": {k: p.name for k, p in plots.items()}}
    from lfd.eval.report import write_report

    write_report(out / "metrics", f"Detector evaluation: {Path(summary['data']).parent.name} ({summary['split']} split)",
                 _command(args, data, conf, out), markdown(summary, report.names), summary)
    print(f"mAP50 {report.map50:.4f}  mAP50-95 {report.map50_95:.4f}  P {report.precision:.4f}  "
          f"R {report.recall:.4f}  false absence {report.false_absence:.4f}  false presence "
          f"{report.false_presence:.4f} (conf {conf:g})  -> {out}")
    return 0


def _command(args: argparse.Namespace, data, conf: float, out: Path) -> str:
    """The full command that rewrites these results (every default spelled out)."""
    parts = ["lfd", "eval", "detector", "--model", str(args.model), "--data", str(data), "--split", args.split,
             "--conf", f"{conf:g}", "--iou", f"{args.iou:g}", "--out", str(out)]
    if args.limit:
        parts += ["--limit", str(args.limit)]
    return " ".join(shlex.quote(p) for p in parts)


def markdown(s: dict, names: list[str]) -> str:
    t = s["training"]
    budget = (f"{t.get('cpu_seconds', 0) / 60:.1f} CPU-minutes ({t.get('wall_seconds', 0) / 60:.1f} min wall), "
              f"{t.get('train_images', '?')} training images, {t.get('steps', '?')} steps") if t else "not recorded"
    rows = "\n".join(f"| {n} | {_f(s['per_class'][n]['ap50'])} | {_f(s['per_class'][n]['ap50_95'])} |" for n in names)
    c = s["counts"]
    return f"""Model `{s['model']}` (backend `{s['backend']}`, {s['model_name']}, input {s['input_wh'][0]}x{s['input_wh'][1]} px);
training from scratch: {budget}; budget {_budget(s['budget'])}.

| metric | value |
|---|---|
| mAP50 | {s['mAP50']:.4f} |
| mAP50-95 | {s['mAP50-95']:.4f} |
| precision @ conf {s['conf_threshold']:g} | {s['precision']:.4f} |
| recall @ conf {s['conf_threshold']:g} | {s['recall']:.4f} |
| F1 @ conf {s['conf_threshold']:g} | {s['f1']:.4f} |
| false-absence rate @ conf {s['conf_threshold']:g} | {s['false_absence_rate']:.4f} ({c['false_absent']} of {c['present_pairs']} present (image, class) pairs) |
| false-presence rate @ conf {s['conf_threshold']:g} | {s['false_presence_rate']:.4f} ({c['false_present']} of {c['absent_pairs']} absent pairs) |
| best-F1 confidence | {s['best_f1_conf']:.2f} |

{c['images']} images, {c['ground_truth_boxes']} ground-truth boxes.  AP: COCO-style, 101-point interpolation.

| class | AP50 | AP50-95 |
|---|---|---|
{rows}

![confusion matrix](confusion_matrix.png) ![PR curve](pr_curve.png) ![F1 curve](f1_curve.png)

![predictions](predictions.jpg)
"""


def _budget(b: dict) -> str:
    parts = [f"{b['cpu_budget_min']:g} CPU-minutes" if b.get("cpu_budget_min") else "",
             f"{b['time_budget_min']:g} wall-clock minutes" if b.get("time_budget_min") else ""]
    text = " or ".join(p for p in parts if p) or "epochs only"
    return text + (f", {b['threads']} torch thread(s)" if b.get("threads") else "")


def _f(x) -> str:
    return "n/a" if x is None else f"{x:.4f}"
