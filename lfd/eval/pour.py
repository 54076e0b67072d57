"""The pour task for the runner: the env a demo asks for, the meter (thesis §3.3 metrics), and
the demo's own cell as one call.

    from lfd.eval.pour import evaluate_pour
    result = evaluate_pour("outputs/pour/ds_beads", trials=1, seed=0, rerun_dir="eval/results/rrd")
    result["summary"]["success_rate"]

Measured from the env's truth: the material counts per step (poured fraction, spillage, the
pouring curve), the source's true centre (its path against the demo's by DTW, over the policy's
replay of the demo when it reports one, else the whole trial).  Failure reasons, first that
applies: the policy's own error (it saw fewer than two containers), wrong role (the cylinder it
took for the source does not stand on the source), not grasped (both fingers never held it:
the grasp is contact and friction alone), dropped (held, then lost with the gripper closed),
unreachable (its plan's IK missed by IK_OK or more), missed target.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfd.eval import metrics as M
from lfd.eval.runner import TASKS, Episode, TaskHooks

IK_OK = 0.08          # worst weighted IK residual (m; 0.3 m/rad) a plan may have: about 10 deg short of the demo's full tilt
ROLE_TOL = 0.03       # m: the policy's source cylinder stands on the true source
CURVE_EVERY = 3       # every 3rd step of the pouring curve is kept (10 Hz)


@dataclass
class PourMetrics:
    source: str
    target: str
    material: str
    n_material: int
    final: dict                      # pieces in source / target / spilled / in flight at the end
    clean: bool                      # success with no piece spilled (§3.3.2 rate of successful pours)
    poured_fraction: float
    spillage: float
    deviation: float | None          # poured fraction minus the expected (None: nothing was done)
    dtw_m: float | None              # DTW of the source path vs the demo's (§3.3.3)
    role_ok: bool | None
    grasped: bool                    # both fingers held the source at some step (contact alone)
    dropped: bool                    # ... and then lost it with the gripper closed
    slip_mm: float                   # worst move of the source in the hand while held
    slip_deg: float
    time_to_success_s: float | None = None      # first step with the success fraction in the target (s)
    curve: list = field(default_factory=list)   # fraction in the target every CURVE_EVERY steps
    curve_dt: float = 0.0


class PourMeter:
    """`demo_path`: the DTW reference (the demo's source path, xy from its target) for policies
    whose report does not carry the demo they followed."""

    def __init__(self, info: dict, expected: float = 1.0, demo_path: np.ndarray | None = None) -> None:
        self.first, self.expected, self.demo_path = info, expected, demo_path
        self.n = int(info["n_material"])
        self.counts: list[dict] = []
        self.centres: list[np.ndarray] = []

    def step(self, info: dict, obs: dict) -> None:
        self.counts.append(info["counts"])
        self.centres.append(info["source_centre"])

    def log(self, info: dict) -> tuple[dict, dict]:
        return ({f"material/{k}": float(v) for k, v in info["counts"].items()}, {"source_centre": info["source_centre"]})

    def finish(self, info: dict, report) -> tuple[bool, str, PourMetrics]:
        final = info["counts"]
        success = bool(info["is_success"])
        poured = M.poured_fraction(final["target"], self.n)
        fps = getattr(report, "demo_fps", 0.0) or 30.0
        role_ok = self._role_ok(report)
        acted = bool(self.counts)
        m = PourMetrics(info["source"], info["target"], info["material"], self.n, final,
                        success and M.is_clean(final["spilled"]), poured, M.spillage(final["spilled"], self.n),
                        M.pouring_deviation(poured, self.expected) if acted else None, self._dtw(report) if acted else None,
                        role_ok, bool(info["grasp"]["ever_held"]), info["grasp"]["dropped_at"] is not None,
                        info["grasp"]["slip_mm"], info["grasp"]["slip_deg"], self._time_to_success(fps),
                        M.pouring_curve([c["target"] for c in self.counts], self.n)[::CURVE_EVERY].round(4).tolist(),
                        CURVE_EVERY / fps)
        return success, "ok" if success else self._reason(report, role_ok, m), m

    def _time_to_success(self, fps: float) -> float | None:
        k = next((k for k, c in enumerate(self.counts) if M.is_success(c["target"], self.n)), None)
        return None if k is None else round((k + 1) / fps, 3)

    def _role_ok(self, report) -> bool | None:
        xy = getattr(report, "source_xy", None)
        return None if xy is None else bool(np.hypot(*(np.asarray(xy) - np.asarray(self.first["source_xy"]))) < ROLE_TOL)

    def _dtw(self, report) -> float | None:
        demo = getattr(report, "demo_path", None)
        demo = self.demo_path if demo is None else demo
        if demo is None:
            return None
        span = getattr(report, "replay_span", None) or (0, len(self.centres))
        executed = np.array(self.centres[span[0]:span[1]]).reshape(-1, 3) - np.array([*self.first["target_xy"], 0.0])
        demo = demo[np.all(np.isfinite(demo), axis=1)]
        # every 3rd tick: 10 Hz is dense for a 1 m/s pour and keeps the O(N^2) DTW at ~10 ms
        return M.dtw_distance(executed[::3], demo[::3]) if len(executed) and len(demo) else None

    @staticmethod
    def _reason(report, role_ok, m: PourMetrics) -> str:
        if getattr(report, "error", ""):
            return report.error
        if role_ok is False:
            return "wrong role"
        if not m.grasped:
            return "not grasped"
        if m.dropped:
            return "dropped"
        ik = getattr(report, "ik_worst", None)
        return "unreachable" if ik is not None and ik >= IK_OK else "missed target"


TASKS.register("pour")(TaskHooks("pour", PourMeter, log_every=3))


def demo_choice(root, episode: int = 0) -> tuple[str, str, str]:
    """The demo's containers and material from the dataset's task text (written by record-demo)."""
    import pandas as pd

    from lfd.sim.containers import CONTAINERS, MATERIALS

    tasks = Path(root) / "meta" / "tasks.parquet"
    text = str(pd.read_parquet(tasks).index[0]) if tasks.exists() else ""
    words = text.replace(" ", "_")
    mat = next((m for m in MATERIALS.names() if m in words), "beads")
    names = [c for _, c in sorted((words.find(c), c) for c in CONTAINERS.names() if c in words)]
    return (names[0] if names else "cup_small"), (names[1] if len(names) > 1 else "cup_large"), mat


def env_kwargs_for(demo, source: str, target: str, material: str) -> dict:
    """The live scene a demo is evaluated in: its camera's size, its frame rate as the control
    rate, the target far from the robot when the demo poured away from it (+x), near otherwise
    (a layout the evaluation chooses; the policy is told nothing of it)."""
    away = demo.source.center[0] <= demo.target.center[0]
    return {"source": source, "target": target, "material": material, "layout": "far" if away else "near",
            "width": demo.camera.width, "height": demo.camera.height, "control_hz": demo.fps}


def demo_scene(root, episode: int = 0) -> tuple[dict, dict, object]:
    """A run from one demo episode: the env's kwargs (`env_kwargs_for`), the meter's kwargs (the
    demo's source path, the DTW reference of every policy) and the demo itself."""
    from lfd.policies.pour import load_demo

    demo = load_demo(root, episode)
    return env_kwargs_for(demo, *demo_choice(root, episode)), {"demo_path": demo.path_from_target()}, demo


def summary(rows: list[dict]) -> dict:
    mean = lambda key: float(np.mean([r[key] for r in rows])) if rows else 0.0  # noqa: E731
    return {"trials": len(rows), "success_rate": mean("success"), "clean_rate": mean("clean"),
            "spillage": M.summarise([r["spillage"] for r in rows]),
            "poured_fraction": M.summarise([r["poured_fraction"] for r in rows]),
            "deviation": M.summarise([r["deviation"] for r in rows if r["deviation"] is not None]),
            "dtw_m": M.summarise([r["dtw_m"] for r in rows if r["dtw_m"] is not None]),
            "cpu_s": M.summarise([r["cpu_s"] for r in rows])}


def own_page(result: dict) -> str:
    """The results page of `evaluate_pour`: the summary and one row per trial."""
    from lfd.eval.report import md_table

    s = result["summary"]
    f = lambda d, k=1.0: f"{k * d['mean']:.2f} ± {k * d['std']:.2f}" if d.get("n") else "-"  # noqa: E731
    rows = [[r["seed"], r["success"], r["reason"], r.get("grasp", "-"), f"{r['poured_fraction']:.2f}", f"{r['spillage']:.2f}",
             "-" if r["dtw_m"] is None else f"{1000 * r['dtw_m']:.0f}"] for r in result["trials"]]
    noise = f" (live depth: sensor noise `{result['depth_noise']}`)" if result.get("depth_noise") else ""
    return "\n".join([f"Dataset `{result['dataset']}`{noise}; {s['trials']} trials; success (at least {100 * M.SUCCESS_SHARE:.0f}% "
                      f"of the pieces in the target) **{100 * s['success_rate']:.0f}%**, clean {100 * s['clean_rate']:.0f}%; "
                      f"poured {f(s['poured_fraction'])}, spillage {f(s['spillage'])}, DTW {f(s['dtw_m'], 1000)} mm.", "",
                      *md_table(["seed", "success", "reason", "grasp", "poured", "spilled", "DTW (mm)"], rows)])


def evaluate_pour(dataset_root, trials: int = 1, seed: int = 0, rerun_dir=None, episode: int = 0,
                  baseline: bool = False, progress: bool = False, depth_noise: str | None = None,
                  workers: int = 1) -> dict:
    """Trials with the demo's own containers and material at seeded placements (seeds seed ..
    seed + trials - 1); per-trial rows and a summary (success rate, spillage, poured fraction, DTW).
    `depth_noise`: the live depth's sensor model (lfd.envs.pour.PourEnv; None: perfect depth);
    `workers`: processes the trials run in (the same rows, but for cpu_s)."""
    from lfd.eval.runner import run_trials_parallel
    from lfd.policies import PolicyOptions
    from lfd.policies.pour import load_demo

    demo = load_demo(dataset_root, episode)
    kwargs = {**env_kwargs_for(demo, *demo_choice(dataset_root, episode)), "depth_noise": depth_noise}
    rows = [t.row() for t in run_trials_parallel("pour", "dinobot" if baseline else "replay",
                                                 [Episode(seed + i) for i in range(trials)],
                                                 PolicyOptions(datasets=(Path(dataset_root),), episode=episode),
                                                 workers=workers, env_kwargs=kwargs, rerun_dir=rerun_dir,
                                                 progress=progress)]
    return {"dataset": str(dataset_root), "depth_noise": depth_noise, "trials": rows, "summary": summary(rows)}
