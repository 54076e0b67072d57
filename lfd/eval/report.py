"""One results writer: a markdown page with the command that regenerates it at the top, the same
results as JSON beside it, both written whole or not at all; and the table and interval helpers
the results pages share.

    from lfd.eval.report import md_table, paired_bootstrap, write_report
    body = "\n".join(md_table(["object", "success"], [["pen", "0.95"]]))
    write_report("eval/results/pick", "Pick-and-place", "lfd eval pick ...", body, {"rows": rows})
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from lfd.fileio import atomic_write


def md_table(header: Sequence, rows: Sequence[Sequence]) -> list[str]:
    """Markdown table lines (header, rule, one line per row); cells are str()-ed."""
    return ["| " + " | ".join(map(str, header)) + " |", "|" + "---|" * len(header),
            *("| " + " | ".join(map(str, r)) + " |" for r in rows)]


def write_report(stem: str | Path, title: str, command: str, body: str, payload: dict) -> tuple[Path, Path]:
    """STEM.md (title, the regenerate command, body) and STEM.json (payload + the command)."""
    stem = Path(stem)
    md, js = stem.with_name(stem.name + ".md"), stem.with_name(stem.name + ".json")
    atomic_write(md, f"# {title}\n\nRegenerate with:\n\n    {command}\n\n{body.rstrip()}\n")
    atomic_write(js, json.dumps({**payload, "command": command}, indent=1, default=_json_default) + "\n")
    return md, js


def _json_default(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.floating, np.integer, np.bool_)):
        return v.item()
    return str(v)


def paired_bootstrap(errors: dict[str, np.ndarray], pairs: dict[str, tuple[str, str]], n: int = 2000,
                     seed: int = 0) -> dict[str, list[float]]:
    """95% intervals (percent) of how much lower the mean error of one method is than another's,
    resampling the test samples, paired: every method on the same resample.

    errors: method -> (N,) per-sample errors on the same N samples; pairs: name -> (base, method),
    the gain being 100 * (mean[base] - mean[method]) / mean[base]."""
    n_samples = len(next(iter(errors.values())))
    idx = np.random.default_rng(seed).integers(0, n_samples, (n, n_samples))
    mean = {c: np.asarray(e)[idx].mean(1) for c, e in errors.items()}       # (n,) per method
    out = {}
    for name, (base, c) in pairs.items():
        gain = 100 * (mean[base] - mean[c]) / mean[base]
        out[name] = [round(float(v), 2) for v in np.percentile(gain, [2.5, 97.5])]
    return out


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a success rate k / n."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre, half = p + z * z / (2 * n), z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, (centre - half) / (1 + z * z / n)), min(1.0, (centre + half) / (1 + z * z / n))


def trials_page(trials: list) -> tuple[str, dict]:
    """A results page for runner trials (lfd.eval.runner.Trial): the success rate with its 95%
    interval, failure reasons, and one row per trial (its scalar metrics)."""
    rows = [t.row() for t in trials]
    k, n = sum(r["success"] for r in rows), len(rows)
    lo, hi = wilson(k, n)
    reasons: dict[str, int] = {}
    for r in rows:
        reasons[r["reason"]] = reasons.get(r["reason"], 0) + 1
    cols = ["seed", "success", "reason", "steps", "cpu_s"]
    extra = [c for c in rows[0] if c not in cols and isinstance(rows[0][c], (float, int, str, bool))
             and c not in ("task", "policy", "rrd")][:8] if rows else []
    lines = [f"**Success: {k}/{n} ({100 * k / max(n, 1):.0f}%, 95% Wilson interval {100 * lo:.0f}-{100 * hi:.0f}%)**, "
             f"seeds {rows[0]['seed']}..{rows[-1]['seed']}." if rows else "No trials.", "",
             "Failure reasons: " + (", ".join(f"{r}: {c}" for r, c in sorted(reasons.items())) or "none"), ""]
    fmt = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    lines += md_table(cols + extra, [[fmt(r.get(c)) for c in cols + extra] for r in rows])
    payload = {"success_rate": k / max(n, 1), "success_interval_95": [lo, hi], "reasons": reasons, "rows": rows}
    return "\n".join(lines), payload
