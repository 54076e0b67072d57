"""Brick perception against the simulator's truth, over seeded scenes of the three clutter levels
(issue: sorting bricks in clutter, perception acceptance).

    python -m lfd.eval.sort_perception --seed 1000 --scenes 20 --out eval/results/sort_perception

Per scene: the scene settled (`lfd.sim.bricks`), one frame from the head camera with the depth
noise model, perception through the *calibrated* camera (`lfd.sim.calibration.calibrate_sensor`),
and the truth from the physics (`brick_truth`: poses, contacts within 5 mm, regions).  Perceived
bricks are matched one to one to true ones by their top-face centre (nearest first, within
15 mm).  Reported:
- on the true bricks of uncluttered regions, the share found with the right colour and length
  class (the acceptance's >= 98 %), and the same over all bricks (clutter merges same-colour bricks
  that touch, as in the seed: what spread and tumble are for);
- region states: per true region, the perceived region that holds most of its matched bricks,
  and whether its state is the true one (>= 90 %).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

MATCH_M = 0.015


def match(true_xy: np.ndarray, seen_xy: np.ndarray, limit: float = MATCH_M) -> dict[int, int]:
    """true index -> seen index, nearest pairs first, each used once, within `limit` metres."""
    if not len(true_xy) or not len(seen_xy):
        return {}
    d = np.linalg.norm(true_xy[:, None] - seen_xy[None], axis=2)
    out, used = {}, set()
    for flat in np.argsort(d, axis=None):
        i, j = np.unravel_index(flat, d.shape)
        if d[i, j] > limit:
            break
        if i not in out and j not in used:
            out[int(i)] = int(j)
            used.add(int(j))
    return out


def score_scene(truth: dict, seen) -> dict:
    tb = truth["bricks"]
    pairs = match(np.array([b["centre"][:2] for b in tb]), np.array([b.centre[:2] for b in seen.bricks]))
    right = [i in pairs and seen.bricks[pairs[i]].colour == b["colour"] and seen.bricks[pairs[i]].studs == b["studs"]
             for i, b in enumerate(tb)]
    states = truth["region_states"]
    unclut = [i for i, b in enumerate(tb) if states[b["region"]] == "uncluttered"]
    region_right = []
    for r, state in enumerate(states):
        got = [seen.bricks[pairs[i]].region for i, b in enumerate(tb) if b["region"] == r and i in pairs]
        got = [g for g in got if g >= 0]
        region_right.append(bool(got) and seen.regions[max(set(got), key=got.count)].state == state)
    return {"bricks": len(tb), "seen": len(seen.bricks), "right": int(sum(right)),
            "uncluttered_bricks": len(unclut), "uncluttered_right": int(sum(right[i] for i in unclut)),
            "regions": states, "regions_right": region_right}


def run_scene(level: str, seed: int, calibration, noise) -> dict:
    from lfd.perception.bricks import perceive_bricks
    from lfd.sim.bricks import brick_truth, make_sort_scene
    from lfd.sim.render import CameraRenderer

    scene = make_sort_scene(level, seed)
    cam = scene.camera
    with CameraRenderer(scene.model, "head", cam.width, cam.height) as r:
        rgb, depth = r.rgb(scene.data), r.depth(scene.data)
    depth = noise.apply(depth, rgb, fx=cam.K[0, 0], rng=np.random.default_rng([seed, 7]))
    seen = perceive_bricks(rgb, depth, calibration.K, calibration.world_from_camera)
    return {"level": level, "seed": seed, **score_scene(brick_truth(scene), seen)}


def evaluate(seed: int, scenes: int, levels=("uncluttered", "cluttered", "piled"), progress: bool = True) -> dict:
    from tqdm import tqdm

    from lfd.sim.bricks import HEAD_CAMERA
    from lfd.sim.calibration import calibrate_sensor
    from lfd.sim.depth_noise import load_depth_noise

    cal, noise = calibrate_sensor(HEAD_CAMERA), load_depth_noise("default")
    jobs = [(lv, seed + k) for lv in levels for k in range(scenes)]
    rows = [run_scene(lv, s, cal, noise) for lv, s in tqdm(jobs, desc="scenes", disable=not progress)]
    return {"seed": seed, "scenes": scenes, "rows": rows, "summary": summarize(rows)}


def summarize(rows: list[dict]) -> dict:
    out = {}
    for level in dict.fromkeys(r["level"] for r in rows):
        rs = [r for r in rows if r["level"] == level]
        out[level] = {"bricks_right": sum(r["right"] for r in rs) / sum(r["bricks"] for r in rs),
                      "uncluttered_bricks": sum(r["uncluttered_bricks"] for r in rs),
                      "uncluttered_right": sum(r["uncluttered_right"] for r in rs),
                      "regions": sum(len(r["regions"]) for r in rs),
                      "regions_right": sum(sum(r["regions_right"]) for r in rs)}
    n_u = sum(v["uncluttered_bricks"] for v in out.values())
    n_r = sum(v["regions"] for v in out.values())
    out["all"] = {"uncluttered_share_right": sum(v["uncluttered_right"] for v in out.values()) / max(n_u, 1),
                  "uncluttered_bricks": n_u, "region_share_right": sum(v["regions_right"] for v in out.values()) / max(n_r, 1),
                  "regions": n_r}
    return out


def write(doc: dict, out: Path, command: str) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    s = doc["summary"]
    lines = [f"# Brick perception against the simulator's truth\n\n    {command}\n",
             f"Seeds {doc['seed']}-{doc['seed'] + doc['scenes'] - 1} per level (fresh: development used seeds 0-9), "
             "one head-camera frame each with the depth noise model (configs/depth_noise.yaml defaults), perception "
             "through the calibrated camera.\n",
             "| scene | bricks right (colour and length), all | on uncluttered regions | region states right |",
             "|---|---|---|---|"]
    for level, v in s.items():
        if level == "all":
            continue
        u = f"{v['uncluttered_right']}/{v['uncluttered_bricks']}" if v["uncluttered_bricks"] else "none"
        lines.append(f"| {level} | {v['bricks_right']:.1%} | {u} | {v['regions_right']}/{v['regions']} |")
    a = s["all"]
    lines += ["", f"**Uncluttered regions, all scenes: {a['uncluttered_share_right']:.1%} of {a['uncluttered_bricks']} "
              f"bricks right (bar >= 98 %); region states {a['region_share_right']:.1%} of {a['regions']} (bar >= 90 %).**",
              "", "In cluttered and piled scenes same-colour bricks that touch are seen as one (as in the seed), "
              "which is what the spread and tumble primitives are for."]
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    out.with_suffix(".json").write_text(json.dumps(doc, indent=1) + "\n")


def main(argv: list[str] | None = None) -> int:
    import sys

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=1000, help="first scene seed (default 1000: not the development seeds)")
    ap.add_argument("--scenes", type=int, default=20, help="scenes per clutter level")
    ap.add_argument("--out", type=Path, default=Path("eval/results/sort_perception"), help="results stem (.md, .json)")
    a = ap.parse_args(argv)
    doc = evaluate(a.seed, a.scenes)
    write(doc, a.out, "python -m lfd.eval.sort_perception " + " ".join(sys.argv[1:] if argv is None else argv))
    print(a.out.with_suffix(".md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
