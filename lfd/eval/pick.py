"""The pick task for the runner: trial seeds, the meter, seed 003's Table 3 as one call.

    from lfd.eval.pick import evaluate_pick
    result = evaluate_pick(["pen"], trials=2, seed=0)            # the models embedded in lfd
    result["summary"]["pen"]["success_rate"], result["calibration"]["errors"]

Success: the target rests inside the bin at the end (the env's truth).  Failure reasons, first
that applies: prompt rejected, wrong object (the policy went for another object, or its detection
box holds mostly another object's pixels in the renderer's segmentation), not detected, refused
(ensemble spread), unreachable (IK), grasp missed (the target never rose LIFTED above its resting
height), slipped (it rose, then did not end in the bin).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfd.eval.runner import TASKS, Episode, TaskHooks

LIFTED = 0.03           # m above its resting height: the object left the table with the hand
REASONS = ("prompt rejected", "not detected", "wrong object", "refused", "unreachable", "grasp missed", "slipped")


@dataclass
class PickMetrics:
    target: str
    n_objects: int
    prompt: str
    objects: list
    seen: str | None                 # what the policy understood the prompt to ask for
    status: str
    det_conf: float
    box_owner: str | None            # the object whose pixels the policy's grasp (or box) covers
    spread_px: float
    spread_deg: float
    grasp_px: list | None
    grasp_error_mm: float | None     # table-plane distance of the policy's grasp centre from the true one
    worst_ik: float | None
    lifted: bool


def trial_seed(seed: int, target: str, i: int) -> int:
    """Distinct, reproducible seeds per (object, trial); no Python hash() (it is salted per process)."""
    from lfd.sim.objects import ONESHOT9

    k = ONESHOT9.index(target) if target in ONESHOT9 else sum(map(ord, target))
    return seed * 100_003 + k * 1_000 + i


def owner_window(report) -> np.ndarray | None:
    """Where to look for the object the policy went for: 9 x 9 px around the grasp centre (a long
    object's box can hold more of a neighbour than of itself), else the detection box."""
    if report.grasp_px is None:
        return None if report.box is None else np.asarray(report.box)
    x, y = report.grasp_px[:2]
    return np.array([x - 4.5, y - 4.5, x + 4.5, y + 4.5])


def box_owner(mask: np.ndarray, box: np.ndarray | None, names: list[str]) -> str | None:
    """The object with the most pixels of the truth mask (object index per pixel) inside a box."""
    if box is None:
        return None
    x0, y0, x1, y1 = (int(round(v)) for v in box)
    ids = mask[max(y0, 0):max(y1, 0), max(x0, 0):max(x1, 0)].ravel()
    counts = np.bincount(ids[ids >= 0], minlength=len(names))
    return names[int(np.argmax(counts))] if counts.max(initial=0) > 0 else None


class PickMeter:
    def __init__(self, info: dict) -> None:
        self.first = info
        self.z0 = float(info["target_pos"][2])
        self.lifted = False

    def step(self, info: dict, obs: dict) -> None:
        self.lifted |= bool(info["target_pos"][2] > self.z0 + LIFTED)

    def log(self, info: dict) -> tuple[dict, dict]:
        return {}, {"target": info["target_pos"]}

    def finish(self, info: dict, report) -> tuple[bool, str, PickMetrics]:
        from lfd.policies.cvrzs_pick import PickReport

        names, target = list(self.first["objects"]), self.first["target"]
        # a policy that reports no perception (a learned one) is taken to have gone for the target
        r = report if isinstance(report, PickReport) else PickReport(status="ok", object=target)
        owner = box_owner(self.first["object_mask"], owner_window(r), names)
        m = PickMetrics(target, len(names), r.prompt or self.first.get("prompt", ""), names, r.object, r.status, round(r.det_conf, 4), owner,
                        round(r.spread_px, 3), round(r.spread_deg, 3),
                        None if r.grasp_px is None else np.round(r.grasp_px, 3).tolist(),
                        self._grasp_error_mm(r), r.worst_ik, self.lifted)
        success = bool(info["is_success"])
        return success, "ok" if success else self._reason(r, owner, target), m

    def _reason(self, r, owner, target: str) -> str:
        if r.status == "rejected_prompt":
            return "prompt rejected"
        if r.object != target or (owner is not None and owner != target):
            return "wrong object"
        if r.status in ("not_detected", "refused"):
            return r.status.replace("_", " ")
        if r.unreachable:
            return "unreachable"
        return "slipped" if self.lifted else "grasp missed"

    def _grasp_error_mm(self, r) -> float | None:
        if r.grasp_centre is None or r.object != self.first["target"]:
            return None
        from lfd.sim.scenes.workspace import Placement, _world_tips

        name, x, y, yaw = next(p for p in self.first["placements"] if p[0] == self.first["target"])
        true_xy = _world_tips(Placement(name, (x, y), yaw)).mean(0)[:2]
        return round(1000 * float(np.linalg.norm(np.asarray(r.grasp_centre)[:2] - true_xy)), 2)


TASKS.register("pick")(TaskHooks("pick", PickMeter, log_every=5))


def summary(rows: list[dict], objects: list[str]) -> dict:
    from lfd.eval.papers import PICK_TABLE3

    out = {}
    for name in objects:
        mine = [r for r in rows if r["target"] == name]
        errs = [r["grasp_error_mm"] for r in mine if r["grasp_error_mm"] is not None]
        out[name] = {"trials": len(mine), "success_rate": sum(r["success"] for r in mine) / max(len(mine), 1),
                     "failures": {k: sum(r["reason"] == k for r in mine) for k in REASONS},
                     "median_grasp_error_mm": float(np.median(errs)) if errs else None,
                     "paper": PICK_TABLE3.get(name)}
    return out


def calibration_summary(calib_seed: int = 0) -> dict:
    """The top camera's calibration (as the env's policies get it) and its errors against the sim's truth."""
    from lfd.envs.pick import calibration
    from lfd.sim.scenes.workspace import top_camera

    t0 = time.process_time()
    c = calibration(calib_seed)
    return {"errors": c.errors(top_camera()), "rms_px": c.rms_px, "views": list(c.views),
            "cpu_s": round(time.process_time() - t0, 1)}


def evaluate_pick(objects: list[str], trials: int = 20, seed: int = 0, *, prompt_dir=None, detector_dir=None,
                  cvrzs_root=None, rerun_dir=None, n_objects: int = 4, progress: bool = False, calib_seed: int = 0,
                  on_trial=None, hear=None) -> dict:
    """`trials` trials per object with `cvrzs_pick` (model folders; None: the embedded ones).

    Trials run round-robin over the objects (trial 0 of each, then trial 1, ...), and `on_trial`
    gets the result so far after each one, so a run cut short still covers every object evenly.
    `hear(target, seed) -> {"said": ..., "heard": transcript or ""}`: the trial's command is spoken
    and the policy gets what was heard (lfd.speech.evaluate.Spoken), listed in result["speech"].
    """
    from lfd.eval.runner import run_trials
    from lfd.policies import PolicyOptions

    t0 = time.process_time()
    result = {"objects": objects, "trials": trials, "seed": seed, "n_objects": n_objects,
              "models": {"prompt": str(prompt_dir), "detector": str(detector_dir), "cvrzs": str(cvrzs_root)},
              "calibration": calibration_summary(calib_seed), "rows": []}
    episodes = [Episode(trial_seed(seed, o, i), {"target": o}, f"{o}_{trial_seed(seed, o, i)}")
                for i in range(trials) for o in objects]
    if hear is not None:
        result["speech"] = []
        for ep in episodes:
            h = hear(ep.options["target"], ep.seed)
            ep.options["prompt"] = h["heard"]
            result["speech"].append({"trial": ep.stem, **h})

    def update(done) -> None:
        result["rows"] = [t.row() for t in done]
        result.update(summary=summary(result["rows"], objects), cpu_s=round(time.process_time() - t0, 1))
        if on_trial is not None:
            on_trial(result)

    opts = PolicyOptions(prompt_model=prompt_dir, detector=detector_dir, cvrzs=cvrzs_root)
    run_trials("pick", "cvrzs_pick", episodes, opts, env_kwargs={"n_objects": n_objects, "calib_seed": calib_seed},
               rerun_dir=rerun_dir, progress=progress, on_trial=update)
    return result


def markdown(result: dict, command: str) -> str:
    """The results table (with seed 003 Table 3 beside it), failure breakdown and calibration errors."""
    from lfd.eval.report import md_table

    e, views = result["calibration"]["errors"], result["calibration"]["views"]
    lines = [f"{result['trials']} trials per object asked for, {len(result['rows'])} of "
             f"{result['trials'] * len(result['objects'])} ran; seed {result['seed']}, {result['n_objects']} objects "
             f"on the mat per trial, CPU {result['cpu_s']:.0f} s in all.  "
             "Success: the object ends inside the bin.  Paper: seed 003 Table 3 (real Niryo Ned, 20 trials).", ""]
    rows = []
    for name, s in result["summary"].items():
        med = "-" if s["median_grasp_error_mm"] is None else f"{s['median_grasp_error_mm']:.1f}"
        paper = "-" if s["paper"] is None else f"{s['paper']:.2f}"
        rows.append([name, f"{s['success_rate']:.2f}", paper, s["trials"], *(s["failures"][k] for k in REASONS), med])
    lines += md_table(["object", "success", "paper", "trials", *REASONS, "median grasp error (mm)"], rows)
    lines += ["", "Calibration (lfd.sim.calibration.calibrate, against the sim's truth): focal length "
              f"{100 * e['focal_rel_error']:.3f} %, principal point {e['principal_point_px']:.2f} px, camera position "
              f"{1000 * e['position_error_m']:.2f} mm, rotation {e['rotation_error_deg']:.3f} deg "
              f"({views[0]} intrinsic and {views[1]} hand-eye views).", ""]
    if result.get("speech"):
        lines += ["Spoken commands (espeak-ng or the recording given, then `lfd listen`): what was said and heard.", ""]
        lines += md_table(["trial", "said", "heard"], [[h["trial"], h["said"], h["heard"] or f"({h['why']})"]
                                                       for h in result["speech"]])
    return "\n".join(lines)


def write_results(result: dict, out_stem: str | Path, command: str) -> tuple[Path, Path]:
    from lfd.eval.report import write_report

    return write_report(out_stem, "Pick-and-place on the simulated Panda", command, markdown(result, command), result)


def demo_pick(out: str | Path, seed: int = 0, target: str = "pen") -> dict:
    """`lfd demo`'s pick step: one trial with the embedded default models, its .rrd and
    pick.md/json in `out`; returns the trial's row."""
    from lfd.policies.pick import default_models

    out = Path(out)
    m = default_models(objects=(target,))
    result = evaluate_pick([target], trials=1, seed=seed, prompt_dir=m["prompt"], detector_dir=m["detector"],
                           cvrzs_root=m["cvrzs"], rerun_dir=out)
    write_results(result, out / "pick", f"lfd eval pick --default-models --objects {target} --trials 1 --seed {seed}")
    return result["rows"][0]

