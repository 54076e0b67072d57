"""`lfd train cvrzs`: one CVR-ZS grasp regressor (k members) per object class, from `lfd augment` crops.

    lfd train cvrzs --data /work/gen/oneshot9 --object pen --config train/cvrzs_small.yaml
    lfd train cvrzs --data /work/gen/oneshot9 --all-objects --config train/cvrzs_paper.yaml --out runs/paper
    lfd train cvrzs --data /work/gen/oneshot9 --object pen --object nut --resume --results eval/results/cvrzs

Writes, per object, a model folder OUT/<object>/: config.json (everything that made it),
member_<i>.safetensors + member_<i>.json (weights, epoch history; saved after every learning-rate
stage, so --resume continues from the last finished stage), curves/member_<i>.png and
metrics.json (test L1 of every member alone and of the mean, kmeans and cvrzs combiners).  The
results file RESULTS.{md,json} holds the paper's Table 1 (combiners, pooled over the objects) and
Table 2 (per object), with the command that regenerates them at the top.  Load a model folder with
`lfd.models.grasp_regressor.GraspCVRZS.load(OUT/<object>)`.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import shlex
import time
from pathlib import Path

from lfd.cli.args import MAX_IMAGES, SEED, integer, out_dir, real
from lfd.errors import LfdUserError

DEFAULT_OUT = Path("outputs/cvrzs")


# ---- the job recipe (train/cvrzs_*.yaml) ---------------------------------------------------------

def load_job(path: Path | None):
    """The recipe at `path` (unknown keys fail with a suggestion), or the small defaults."""
    from lfd.config import load_yaml
    from lfd.models.grasp_train import CvrzsJob

    return CvrzsJob() if path is None else load_yaml(CvrzsJob, path)


OVERRIDES = {  # flag dest -> (section, field)
    "backbone": ("model", "backbone"), "input_size": ("model", "input_size"),
    "angle_encoding": ("model", "angle_encoding"), "pretrained_weights": ("model", "pretrained_weights"),
    "k": ("train", "k"), "seed": ("train", "seed"), "lr_stages": ("train", "lr_stages"),
    "epochs": ("train", "epochs"), "patience": ("train", "patience"), "batch_size": ("train", "batch_size"),
    "max_crops": ("data", "max_crops"), "max_test_crops": ("data", "max_test_crops"),
}


def apply_overrides(job, args: argparse.Namespace):
    """Flags given on the command line replace the recipe's values (validated again)."""
    from lfd.models.grasp_train import with_overrides

    sections: dict[str, dict] = {"model": {}, "train": {}, "data": {}}
    for dest, (section, name) in OVERRIDES.items():
        if getattr(args, dest, None) is not None:
            sections[section][name] = getattr(args, dest)
    try:
        job = with_overrides(job, **sections)
        return dataclasses.replace(job, threads=args.threads) if args.threads is not None else job
    except (TypeError, ValueError) as exc:
        raise LfdUserError(f"command line: {exc}; fix the flag") from None


# ---- the parser ---------------------------------------------------------------------------------

def _lr_stages(text: str) -> tuple[float, ...]:
    rate = real(0.0, 1.0, lo_open=True)
    try:
        stages = tuple(rate(v) for v in text.split(","))
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"'{text}': give learning rates in (0, 1] separated by commas, "
                                         "e.g. 0.006,0.001") from None
    if len(stages) > 10:
        raise argparse.ArgumentTypeError(f"'{text}': at most 10 stages")
    return stages


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("cvrzs", help="per-object CVR-ZS grasp regressors from `lfd augment` crops",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", required=True, type=Path, help="an `lfd augment` set (holds crops/)")
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--object", action="append", dest="objects", metavar="NAME", help="object class (repeat)")
    which.add_argument("--all-objects", action="store_true", help="every object class of the set")
    p.add_argument("--config", type=Path, default=None, help="job recipe YAML (default: the small CPU recipe)")
    p.add_argument("--out", type=out_dir, default=None, help=f"model folders go to OUT/<object> (default {DEFAULT_OUT}/<set>)")
    p.add_argument("--results", type=out_dir, default=None, help="write RESULTS.md and RESULTS.json (default OUT/results)")
    p.add_argument("--resume", action="store_true", help="continue model folders that exist (same settings)")
    g = p.add_argument_group("recipe overrides")
    g.add_argument("--backbone", help="backbone name (lfd.models.backbones: resnet34, resnet_tiny, ...)")
    g.add_argument("--input-size", type=integer(32, 1024), help="network input size, px")
    g.add_argument("--angle-encoding", choices=("doubled", "scaled"), help="A as (cos 2A, sin 2A) or (A mod pi)/pi")
    g.add_argument("--pretrained-weights", help="local state dict of the full torchvision backbone")
    g.add_argument("--k", type=integer(1, 100), help="members = folds")
    g.add_argument("--seed", type=SEED, help="folds, initialisation, batch order")
    g.add_argument("--lr-stages", type=_lr_stages, help="Adam learning rates, e.g. 0.006,0.001,0.0001")
    g.add_argument("--epochs", type=integer(1, 100_000), help="at most, per learning-rate stage")
    g.add_argument("--patience", type=integer(1, 100_000), help="epochs without a better validation loss")
    g.add_argument("--batch-size", type=integer(1, 4096))
    g.add_argument("--max-crops", type=integer(1, MAX_IMAGES), help="training crops per object")
    g.add_argument("--max-test-crops", type=integer(1, MAX_IMAGES), help="test crops per object")
    g.add_argument("--threads", type=integer(1, 256), help="torch CPU threads")
    p.set_defaults(func=run)


def command_line(args: argparse.Namespace) -> str:
    """The `lfd train cvrzs` command that reproduces `args`."""
    parts = ["lfd", "train", "cvrzs", "--data", str(args.data)]
    parts += ["--all-objects"] if args.all_objects else [w for o in args.objects for w in ("--object", o)]
    for dest in ("config", "out", "results", *OVERRIDES, "threads"):
        v = getattr(args, dest, None)
        if v is not None:
            parts += [f"--{dest.replace('_', '-')}", ",".join(map(str, v)) if isinstance(v, tuple) else str(v)]
    return shlex.join(parts)


# ---- the run ------------------------------------------------------------------------------------

def run(args: argparse.Namespace) -> int:
    from lfd.eval.cvrzs import write_results

    import torch

    from lfd.models.grasp_data import list_objects

    job = apply_overrides(load_job(args.config), args)
    torch.set_num_threads(job.threads)
    known = list_objects(args.data)
    objects = known if args.all_objects else args.objects
    for name in objects:
        if name not in known:
            raise LfdUserError(f"--object {name}: not in {args.data}; objects: {', '.join(known)}")
    out = args.out or DEFAULT_OUT / args.data.resolve().name
    t0, c0, load = time.perf_counter(), time.process_time(), os.getloadavg()[0]
    metrics = {name: _train_one(args, name, job, out / name) for name in objects}
    results = args.results or out / "results"
    clock = {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0, "load_average_at_start": load}
    write_results(results, metrics, job, command_line(args), clock)
    print(f"results: {results}.md, {results}.json")
    return 0


def _train_one(args: argparse.Namespace, name: str, job, folder: Path) -> dict:
    from lfd.models.grasp_train import train_object

    with Progress(name, job.train) as progress:
        metrics = train_object(args.data, name, job, folder, args.resume, progress.epoch)
    learning_curves(folder)
    l1 = metrics["l1"]
    print(f"{name}: L1 single {l1['single']['mean']:.4f} +- {l1['single']['std']:.4f}, mean {l1['mean']:.4f}, "
          f"kmeans {l1['kmeans']:.4f}, cvrzs {l1['cvrzs']:.4f}  ({folder})")
    return metrics


class Progress:
    """One tqdm bar per member: epochs run out of the most the stages allow, and the last losses."""

    def __init__(self, name: str, cfg) -> None:
        self.name, self.cfg, self.bar, self.member = name, cfg, None, None

    def epoch(self, member: int, row: dict) -> None:
        from tqdm import tqdm

        if member != self.member:
            self.close()
            self.member = member
            self.bar = tqdm(total=self.cfg.epochs * len(self.cfg.lr_stages), unit="ep", leave=False,
                            desc=f"{self.name} member {member + 1}/{self.cfg.k}")
        self.bar.set_postfix(stage=row["stage"], train=f"{row['train_loss']:.4f}", val=f"{row['val_loss']:.4f}",
                             refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def learning_curves(folder: Path) -> None:
    """curves/member_<i>.png: training and validation L1 per epoch, stage boundaries dashed."""
    import json

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    (folder / "curves").mkdir(exist_ok=True)
    for meta in sorted(folder.glob("member_*.json")):
        hist = json.loads(meta.read_text())["history"]
        fig, ax = plt.subplots(figsize=(6, 3.5), dpi=100)
        ax.plot([h["train_loss"] for h in hist], label="train (T_i)")
        ax.plot([h["val_loss"] for h in hist], label="validation (V_i)")
        for e, (a, b) in enumerate(zip(hist, hist[1:]), start=1):
            if a["stage"] != b["stage"]:
                ax.axvline(e - 0.5, color="grey", ls="--", lw=0.8)
        ax.set(yscale="log", xlabel="epoch (all stages)", ylabel="L1, normalised outputs",
               title=f"{folder.name} {meta.stem}: lr {', '.join(str(h) for h in _lrs(hist))}")
        ax.legend()
        fig.tight_layout()
        fig.savefig(folder / "curves" / f"{meta.stem}.png")
        plt.close(fig)


def _lrs(hist: list[dict]) -> list[float]:
    return list(dict.fromkeys(h["lr"] for h in hist))
