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

from lfd.errors import LfdUserError

DEFAULT_OUT = Path("outputs/cvrzs")
PAPER = {  # seed 003, Table 1 (L1 on normalised outputs) and Table 2 (without, with CVR-ZS)
    "table1": {"single": 0.0578, "mean": 0.0505, "kmeans": 0.0490, "cvrzs": 0.0482},
    "table2": {"nut": (0.0788, 0.0694), "pen": (0.0476, 0.0370), "eraser": (0.0700, 0.0611),
               "screw": (0.0592, 0.0522), "screwdriver": (0.0655, 0.0372), "spoon": (0.0397, 0.0328),
               "glue_stick": (0.0523, 0.0473), "usb_stick": (0.0517, 0.0475), "lip_corrector": (0.0552, 0.0499)},
}
COMBINER_ROWS = (("mean", "mean of k"), ("kmeans", "K-Means, 2 clusters (majority centroid)"), ("cvrzs", "CVR-ZS"))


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
    try:
        return tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': give learning rates separated by commas, e.g. 0.006,0.001") from None


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("cvrzs", help="per-object CVR-ZS grasp regressors from `lfd augment` crops",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", required=True, type=Path, help="an `lfd augment` set (holds crops/)")
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--object", action="append", dest="objects", metavar="NAME", help="object class (repeat)")
    which.add_argument("--all-objects", action="store_true", help="every object class of the set")
    p.add_argument("--config", type=Path, default=None, help="job recipe YAML (default: the small CPU recipe)")
    p.add_argument("--out", type=Path, default=None, help=f"model folders go to OUT/<object> (default {DEFAULT_OUT}/<set>)")
    p.add_argument("--results", type=Path, default=None, help="write RESULTS.md and RESULTS.json (default OUT/results)")
    p.add_argument("--resume", action="store_true", help="continue model folders that exist (same settings)")
    g = p.add_argument_group("recipe overrides")
    g.add_argument("--backbone", help="backbone name (lfd.models.backbones: resnet34, resnet_tiny, ...)")
    g.add_argument("--input-size", type=int, help="network input size, px")
    g.add_argument("--angle-encoding", choices=("doubled", "scaled"), help="A as (cos 2A, sin 2A) or (A mod pi)/pi")
    g.add_argument("--pretrained-weights", help="local state dict of the full torchvision backbone")
    g.add_argument("--k", type=int, help="members = folds")
    g.add_argument("--seed", type=int, help="folds, initialisation, batch order")
    g.add_argument("--lr-stages", type=_lr_stages, help="Adam learning rates, e.g. 0.006,0.001,0.0001")
    g.add_argument("--epochs", type=int, help="at most, per learning-rate stage")
    g.add_argument("--patience", type=int, help="epochs without a better validation loss")
    g.add_argument("--batch-size", type=int)
    g.add_argument("--max-crops", type=int, help="training crops per object")
    g.add_argument("--max-test-crops", type=int, help="test crops per object")
    g.add_argument("--threads", type=int, help="torch CPU threads")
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


# ---- results (the paper's Tables 1 and 2) --------------------------------------------------------

def pooled(metrics: dict[str, dict]) -> dict:
    """Table 1 over all objects: every L1 weighted by the object's test crops (= L1 of the pooled test set)."""
    n = {o: m["n_test"] for o, m in metrics.items()}
    total = sum(n.values())

    def avg(get) -> float:
        return sum(get(m) * n[o] for o, m in metrics.items()) / total

    k = len(next(iter(metrics.values()))["l1"]["single"]["members"])
    members = [avg(lambda m, i=i: m["l1"]["single"]["members"][i]) for i in range(k)]
    mean = sum(members) / k
    std = (sum((v - mean) ** 2 for v in members) / (k - 1)) ** 0.5
    out = {"single": {"mean": mean, "std": std, "members": members}, "n_test": total}
    out.update({c: avg(lambda m, c=c: m["l1"][c]) for c, _ in COMBINER_ROWS})
    return out


def bootstrap(metrics: dict[str, dict], n: int = 2000, seed: int = 0) -> dict[str, list[float]]:
    """95% intervals of the pooled improvements, resampling test crops (paired: every combiner on the
    same resample).  Keys: '<combiner>' = % better than single, 'cvrzs_vs_mean' = % better than mean of k."""
    import numpy as np

    err = {c: np.concatenate([m["per_sample_l1"][c] for m in metrics.values()])
           for c in ("single", "mean", "kmeans", "cvrzs")}
    idx = np.random.default_rng(seed).integers(0, len(err["single"]), (n, len(err["single"])))
    mean = {c: e[idx].mean(1) for c, e in err.items()}                      # (n,) per combiner

    def ci(base: str, c: str) -> list[float]:
        gain = 100 * (mean[base] - mean[c]) / mean[base]
        return [round(float(v), 2) for v in np.percentile(gain, [2.5, 97.5])]

    return {"mean": ci("single", "mean"), "kmeans": ci("single", "kmeans"), "cvrzs": ci("single", "cvrzs"),
            "cvrzs_vs_mean": ci("mean", "cvrzs")}


def _gain(single: float, value: float) -> str:
    return f"{100 * (single - value) / single:+.1f}%"


def table1(p: dict, ci: dict, k: int, s: int) -> list[str]:
    paper = PAPER["table1"]
    lines = ["| model | L1 (ours) | better than single by [95% CI] | paper L1 | paper: better by |",
             "|---|---|---|---|---|",
             f"| single regressor (the k = {k} members alone, mean +- std) | {p['single']['mean']:.4f} +- "
             f"{p['single']['std']:.4f} | | {paper['single']:.4f} | |"]
    for key, label in COMBINER_ROWS:
        label = f"{label} (s = {s})" if key == "cvrzs" else label
        lines.append(f"| {label} | {p[key]:.4f} | {_gain(p['single']['mean'], p[key])} [{ci[key][0]:+.1f}, "
                     f"{ci[key][1]:+.1f}] | {paper[key]:.4f} | {_gain(paper['single'], paper[key])} |")
    lo, hi = ci["cvrzs_vs_mean"]
    return lines + ["", f"CVR-ZS vs mean of k: {_gain(p['mean'], p['cvrzs'])} [95% CI {lo:+.1f}, {hi:+.1f}] "
                        f"(paper: {_gain(paper['mean'], paper['cvrzs'])}).  Intervals: paired bootstrap over "
                        "the pooled test crops (2,000 resamples)."]


def table2(metrics: dict[str, dict]) -> list[str]:
    lines = ["| object | train / test crops | single (mean +- std) | mean of k | K-Means | CVR-ZS | CVR-ZS vs single "
             "| paper: single -> CVR-ZS |", "|---|---|---|---|---|---|---|---|"]
    for o, m in metrics.items():
        l1 = m["l1"]
        ref = PAPER["table2"].get(o)
        paper = f"{ref[0]:.4f} -> {ref[1]:.4f} ({_gain(*ref)})" if ref else "(not in the paper)"
        lines.append(f"| {o} | {m['n_train']} / {m['n_test']} | {l1['single']['mean']:.4f} +- {l1['single']['std']:.4f} "
                     f"| {l1['mean']:.4f} | {l1['kmeans']:.4f} | {l1['cvrzs']:.4f} | "
                     f"{_gain(l1['single']['mean'], l1['cvrzs'])} | {paper} |")
    return lines


def table_px(metrics: dict[str, dict]) -> list[str]:
    lines = ["| object | model | centre error, crop px | M error, crop px | angle error, deg (mod 180) |",
             "|---|---|---|---|---|"]
    for o, m in metrics.items():
        for key in ("single", "mean", "kmeans", "cvrzs"):
            e = m["errors"][key]
            lines.append(f"| {o} | {key} | {e['centre_px']:.2f} | {e['m_px']:.2f} | {e['angle_deg']:.1f} |")
    return lines


def table_uncertainty(metrics: dict[str, dict]) -> list[str]:
    lines = ["| object | CVR-ZS L1, lower-spread half | higher-spread half | after refusing the 10% most spread "
             "| Spearman(spread, error) |", "|---|---|---|---|---|"]
    for o, m in metrics.items():
        u = m["uncertainty"]
        lines.append(f"| {o} | {u['l1_low_spread_half']:.4f} | {u['l1_high_spread_half']:.4f} | "
                     f"{u['l1_refuse_top10pct_spread']:.4f} | {u['spearman_spread_error']:.2f} |")
    return lines


def setup_text(job, metrics: dict[str, dict], clock: dict) -> list[str]:
    m, t, d = job.model, job.train, job.data
    train_s = sum(x["seconds"] for mm in metrics.values() for x in mm["members"])
    epochs = [x["epochs"] for mm in metrics.values() for x in mm["members"]]
    return [f"- Model: {m.backbone} ({'weights ' + m.pretrained_weights if m.pretrained_weights else 'random init'}),"
            f" input {m.input_size}x{m.input_size}, head ReLU -> average pool -> BatchNorm -> dense; "
            f"angle encoding `{m.angle_encoding}`.",
            f"- CVR-ZS: k = {t.k}, s = {t.n_selected}; Adam, lr stages {', '.join(map(str, t.lr_stages))}, at most "
            f"{t.epochs} epochs per stage, patience {t.patience}, batch {t.batch_size}, {t.loss} loss, seed {t.seed}.",
            f"- Data: at most {d.max_crops} training and {d.max_test_crops} test crops per object; "
            f"epochs run per member {min(epochs)}-{max(epochs)}; training wall time {train_s / 60:.1f} min "
            f"({job.threads} torch threads); this run: {clock['wall_s'] / 60:.1f} min wall, {clock['cpu_s'] / 60:.1f} "
            f"min CPU, load average {clock['load_average_at_start']:.1f} at its start (2 shared cores).",
            "- L1 units: the mean absolute difference over the normalised outputs X/W, Y/H, M/max(W, H) and "
            + ("(1 + cos 2A)/2, (1 + sin 2A)/2" if m.angle_encoding == "doubled" else "(A mod pi)/pi")
            + ", each in [0, 1] (lfd/models/grasp_regressor.py); the paper's L1 is on its own normalised outputs, "
            "so compare the relative improvements, not the absolute values."]


def results_plot(path: Path, metrics: dict[str, dict], p: dict) -> None:
    """Grouped bars: the four L1s per object and pooled, single with its std over the k members."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = {**{o: m["l1"] for o, m in metrics.items()}, "pooled": p}
    keys = ("single", "mean", "kmeans", "cvrzs")
    fig, ax = plt.subplots(figsize=(1.6 + 1.3 * len(rows), 3.6), dpi=100)
    for j, key in enumerate(keys):
        xs = [i + (j - 1.5) * 0.2 for i in range(len(rows))]
        ys = [r[key]["mean"] if key == "single" else r[key] for r in rows.values()]
        err = [r["single"]["std"] for r in rows.values()] if key == "single" else None
        ax.bar(xs, ys, 0.2, yerr=err, capsize=2, label="single (k alone)" if key == "single" else key)
    ax.set_xticks(range(len(rows)), list(rows))
    ax.set(ylabel="test L1, normalised outputs", title="CVR-ZS combiners (seed 003 Tables 1-2)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def write_results(prefix: Path, metrics: dict[str, dict], job, command: str, clock: dict) -> None:
    import json
    from datetime import date

    p, ci = pooled(metrics), bootstrap(metrics)
    k, s = job.train.k, job.train.n_selected
    md = ["# CVR-ZS grasp regressors: combiners (seed 003 Table 1) and objects (Table 2)", "",
          "Regenerate with", "", f"    {command}", "", f"Measured {date.today().isoformat()}.", "",
          *setup_text(job, metrics, clock), "",
          f"## Table 1: combiners, pooled over {len(metrics)} objects ({p['n_test']} test crops)", "",
          *table1(p, ci, k, s), "", f"![L1 per object and combiner]({prefix.name}.png)", "",
          "## Table 2: per object (L1)", "", *table2(metrics), "",
          "## The same, in crop pixels and degrees", "", *table_px(metrics), "",
          "## Uncertainty: the spread of the selected models", "", *table_uncertainty(metrics), ""]
    prefix.parent.mkdir(parents=True, exist_ok=True)
    results_plot(Path(f"{prefix}.png"), metrics, p)
    Path(f"{prefix}.md").write_text("\n".join(md))
    doc = {"command": command, "date": date.today().isoformat(), **clock, "job": job.to_dict(),
           "table1": p, "bootstrap_95ci_percent": ci, "paper": PAPER, "objects": metrics}
    Path(f"{prefix}.json").write_text(json.dumps(doc, indent=1) + "\n")
