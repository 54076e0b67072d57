"""CVR-ZS results (seed 003 Tables 1 and 2): pooled L1 of the combiners with paired-bootstrap
intervals, per-object tables, pixel and angle errors, the spread's value as an uncertainty, a plot.

    from lfd.eval.cvrzs import write_results
    write_results(Path("eval/results/cvrzs"), metrics, job, "lfd train cvrzs ...", clock)   # .md, .json, .png

`metrics` is per object what `lfd train cvrzs` measured (lfd.models.grasp_train).
"""

from __future__ import annotations

from pathlib import Path

from lfd.eval.papers import CVRZS_TABLE1, CVRZS_TABLE2
from lfd.eval.report import paired_bootstrap, write_report

COMBINER_ROWS = (("mean", "mean of k"), ("kmeans", "K-Means, 2 clusters (majority centroid)"), ("cvrzs", "CVR-ZS"))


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
    return paired_bootstrap(err, {"mean": ("single", "mean"), "kmeans": ("single", "kmeans"),
                                  "cvrzs": ("single", "cvrzs"), "cvrzs_vs_mean": ("mean", "cvrzs")}, n, seed)


def _gain(single: float, value: float) -> str:
    return f"{100 * (single - value) / single:+.1f}%"


def table1(p: dict, ci: dict, k: int, s: int) -> list[str]:
    paper = CVRZS_TABLE1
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
        ref = CVRZS_TABLE2.get(o)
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
    from datetime import date

    p, ci = pooled(metrics), bootstrap(metrics)
    k, s = job.train.k, job.train.n_selected
    md = [f"Measured {date.today().isoformat()}.", "", *setup_text(job, metrics, clock), "",
          f"## Table 1: combiners, pooled over {len(metrics)} objects ({p['n_test']} test crops)", "",
          *table1(p, ci, k, s), "", f"![L1 per object and combiner]({prefix.name}.png)", "",
          "## Table 2: per object (L1)", "", *table2(metrics), "",
          "## The same, in crop pixels and degrees", "", *table_px(metrics), "",
          "## Uncertainty: the spread of the selected models", "", *table_uncertainty(metrics), ""]
    prefix.parent.mkdir(parents=True, exist_ok=True)
    results_plot(Path(f"{prefix}.png"), metrics, p)
    doc = {"date": date.today().isoformat(), **clock, "job": job.to_dict(), "table1": p, "bootstrap_95ci_percent": ci,
           "paper": {"table1": CVRZS_TABLE1, "table2": CVRZS_TABLE2}, "objects": metrics}
    write_report(prefix, "CVR-ZS grasp regressors: combiners (seed 003 Table 1) and objects (Table 2)", command,
                 "\n".join(md), doc)
