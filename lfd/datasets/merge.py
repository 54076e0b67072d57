"""Rollout datasets (`lfd dataset rollouts`) merged into one: seed ranges run as separate
processes or on separate machines become one training set.

    from lfd.datasets.merge import merge_rollouts
    doc = merge_rollouts(["outputs/rollouts/a", "outputs/rollouts/b"], "outputs/rollouts/ab")

The episodes go through lerobot's own `aggregate_datasets` (same fps, robot type and features, or a
one-line refusal first), then meta/stats.json is aggregated again from the episodes' own stats
(lfd.datasets.distributed.restat), and lfd's metadata follows the episodes: the calibration per
episode and `meta/lfd_rollouts.json` (every scene of every source in order, with its source and
its new episode index; the sources' jobs in `merged_from`).  The merge is written in
`.NAME.partial` and renamed when complete.
"""

from __future__ import annotations

import json
from pathlib import Path

from lfd.errors import LfdUserError


def _info(root: Path) -> dict:
    from lfd.eval.rollouts import ROLLOUTS_FILE

    if not (root / ROLLOUTS_FILE).is_file():
        raise LfdUserError(f"{root}: not a rollout dataset (no {ROLLOUTS_FILE}); merge the outputs of "
                           "`lfd dataset rollouts`")
    info = json.loads((root / "meta" / "info.json").read_text())
    return {"fps": info["fps"], "robot_type": info.get("robot_type"), "features": info["features"]}


def _check(roots: list[Path]) -> None:
    from lfd.datasets.local import check_local

    if len(roots) < 2:
        raise LfdUserError("pass two or more rollout datasets to merge")
    if len({r.resolve() for r in roots}) < len(roots):
        raise LfdUserError("a dataset is named twice; pass each rollout dataset once")
    first = None
    for r in roots:
        check_local(r)
        info = _info(r)
        if first is None:
            first = (r, info)
        elif info != first[1]:
            what = next(k for k in ("fps", "robot_type", "features") if info[k] != first[1][k])
            raise LfdUserError(f"{r}: its {what} differs from {first[0]}'s; merge rollouts of one task and recording "
                               "(the same --images and --env-state)")


def _calibration(roots: list[Path]) -> list[dict]:
    from lfd.datasets.calibration import read_dataset_calibration

    cams = []
    for r in roots:
        n = json.loads((r / "meta" / "info.json").read_text())["total_episodes"]
        cams += [read_dataset_calibration(r, i) for i in range(n)]
    return cams


def _record(roots: list[Path]) -> dict:
    from lfd.eval.rollouts import ROLLOUTS_FILE

    docs = [json.loads((r / ROLLOUTS_FILE).read_text()) for r in roots]
    episodes, shift = [], 0
    for i, d in enumerate(docs):
        for e in d["episodes"]:
            idx = e["episode_index"]
            episodes.append({**e, "source": i, "episode_index": None if idx is None else idx + shift})
        shift += d["kept"]
    humans = {json.dumps(d["human_demo"], sort_keys=True) for d in docs}
    return {"job": docs[0]["job"], "human_demo": docs[0]["human_demo"] if len(humans) == 1 else None,
            "merged_from": [{"root": str(r.resolve()), "job": d["job"], "human_demo": d["human_demo"]}
                            for r, d in zip(roots, docs)],
            "fps": docs[0]["fps"], "env_kwargs": docs[0]["env_kwargs"], "episodes": episodes,
            "kept": sum(d["kept"] for d in docs),
            "success_rate": sum(e["success"] for e in episodes) / max(1, len(episodes))}


def merge_rollouts(roots: list[str | Path], out: str | Path, progress: bool = True) -> dict:
    """Merge the rollout datasets `roots` into `out` (new or empty); returns the merged record."""
    import shutil

    from lfd.datasets.calibration import write_dataset_calibration
    from lfd.datasets.distributed import aggregate
    from lfd.datasets.local import repo_id_of
    from lfd.eval.rollouts import ROLLOUTS_FILE
    from lfd.fileio import check_out_dir, partial_path, publish

    roots, out = [Path(r) for r in roots], Path(out)
    _check(roots)
    check_out_dir(out)
    doc, cams = _record(roots), _calibration(roots)
    repo = repo_id_of(roots[0])
    tmp = partial_path(out)
    try:
        aggregate(roots, [repo_id_of(r) for r in roots], repo, tmp, progress)
        (tmp / ROLLOUTS_FILE).write_text(json.dumps(doc, indent=1) + "\n")
        write_dataset_calibration(tmp, cams)
    except Exception:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    publish(tmp, out)
    return doc
