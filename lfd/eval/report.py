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
