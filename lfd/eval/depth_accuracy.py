"""The monocular depth network (lfd.models.depth) scored on held-out views of `lfd sim
arena-views --depth` the way the mobile controller reads depth: the depth at each labelled block's
box (lfd.policies.mobile_percepts.block_depth) and the wall ahead (wall_ahead), from the network's
depth and from the renderer's true depth.

    from lfd.eval.depth_accuracy import evaluate_depth
    scores = evaluate_depth(model, [views], "test", K, base_from_camera)
    scores.summary()["median_abs_error_cm"]        # blocks 0.3-1.5 m away (issue #20's band)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd.models.depth import FAR, MonoDepth, load_views


@dataclass
class DepthScores:
    blocks: list            # [(true near-face depth, predicted, class)] per block box
    pixel_abs_rel: float    # mean over the views of |pred - true| / true on the pixels nearer than FAR
    walls: list             # [(true wall-ahead, predicted)] per view (None: no wall ahead in that depth)

    def pairs(self) -> np.ndarray:
        """(N, 2) (true, predicted) depth of the blocks that both depths see."""
        return np.array([(t, p) for t, p, _ in self.blocks if t is not None and p is not None], float).reshape(-1, 2)

    def summary(self, band: tuple[float, float] = (0.3, 1.5)) -> dict:
        b = self.pairs()
        inside = b[(b[:, 0] >= band[0]) & (b[:, 0] <= band[1])]
        err = np.abs(inside[:, 1] - inside[:, 0])
        bins = [(0.1, 0.3), (0.3, 0.6), (0.6, 1.0), (1.0, 1.5), (1.5, 3.0)]
        per_bin = {}
        for lo, hi in bins:
            e = np.abs(np.diff(b[(b[:, 0] >= lo) & (b[:, 0] < hi)], axis=1)).ravel()
            per_bin[f"{lo}-{hi}"] = {"blocks": int(e.size), "median_cm": round(float(np.median(e)) * 100, 2) if e.size else None,
                                     "p90_cm": round(float(np.percentile(e, 90)) * 100, 2) if e.size else None}
        w = np.array([(t, p) for t, p in self.walls if t is not None], dtype=object).reshape(-1, 2)
        miss = sum(p is None for _, p in w)
        werr = np.array([abs(p - t) for t, p in w if p is not None], float)
        return {"band_m": list(band), "blocks_in_band": int(len(inside)),
                "median_abs_error_cm": round(float(np.median(err)) * 100, 2) if err.size else None,
                "p90_abs_error_cm": round(float(np.percentile(err, 90)) * 100, 2) if err.size else None,
                "by_distance": per_bin, "pixel_abs_rel": round(self.pixel_abs_rel, 4),
                "wall_ahead": {"views": int(len(w)), "missed": int(miss),
                               "median_abs_error_cm": round(float(np.median(werr)) * 100, 2) if werr.size else None}}


def evaluate_depth(model: MonoDepth, roots, split: str, K: np.ndarray, base_from_camera: np.ndarray,
                   progress: bool = True) -> DepthScores:
    """Score the model on a split: each labelled block's depth as the controller reads it
    (block_depth in its box) from the prediction vs from the true depth, the wall ahead likewise."""
    from tqdm import tqdm

    from lfd.policies.mobile_percepts import block_depth, wall_ahead

    views, rgb, depth = load_views(roots, split)
    if not views:
        raise ValueError(f"{roots}: no {split} views in depth/{split} (write them with `lfd sim arena-views --depth`)")
    up = np.asarray(base_from_camera, float)[2, :3]
    blocks, walls, rel = [], [], []
    size = rgb.shape[1]
    for (root, stem), im, d in tqdm(list(zip(views, rgb, depth)), desc="depth eval", unit="view", disable=not progress):
        pred = model.predict(im, K, base_from_camera)
        ok = d < FAR
        rel.append(float(np.mean(np.abs(pred[ok] - d[ok]) / d[ok])))
        true_d = np.where(ok, d, 0.0)
        for line in (root / "labels" / split / f"{stem}.txt").read_text().splitlines():
            c, cx, cy, bw, bh = (float(v) for v in line.split())
            box = ((cx - bw / 2) * size, (cy - bh / 2) * size, (cx + bw / 2) * size, (cy + bh / 2) * size)
            blocks.append((block_depth(true_d, box), block_depth(pred, box), int(c)))
        walls.append((wall_ahead(true_d, K, up), wall_ahead(pred, K, up)))
    return DepthScores(blocks, float(np.mean(rel)), walls)


def main(argv: list[str] | None = None) -> int:
    """`python -m lfd.eval.depth_accuracy MODEL VIEWS [VIEWS ...]`: a depth model scored on view
    folders it was not trained on, every split of them (fresh renders), as `lfd train depth` scores
    its test split; the summary as JSON on stdout."""
    import argparse
    import json
    import sys
    from pathlib import Path

    from lfd.cli.train_depth import camera
    from lfd.errors import LfdUserError
    from lfd.models.depth import load_depth_model

    ap = argparse.ArgumentParser(prog="python -m lfd.eval.depth_accuracy", description=main.__doc__)
    ap.add_argument("model", type=Path, help="an `lfd train depth` folder (e.g. lfd/assets/mobile/depth)")
    ap.add_argument("views", type=Path, nargs="+", help="`lfd sim arena-views --depth` folders on fresh seeds")
    ap.add_argument("--split", nargs="+", default=["train", "test"], help="splits to score (default both)")
    args = ap.parse_args(argv)
    try:
        model = load_depth_model(args.model)
        K, mount = camera(int(model.meta.get("image_size", 416)))
        parts = [evaluate_depth(model, args.views, split, K, mount, progress=False) for split in args.split]
    except (LfdUserError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    scores = DepthScores([b for p in parts for b in p.blocks], float(np.mean([p.pixel_abs_rel for p in parts])),
                         [w for p in parts for w in p.walls])
    print(json.dumps({"model": str(args.model), "views": [str(v) for v in args.views], "splits": args.split,
                      **scores.summary()}, indent=1))
    return 0


__all__ = ["DepthScores", "evaluate_depth"]

if __name__ == "__main__":
    raise SystemExit(main())
