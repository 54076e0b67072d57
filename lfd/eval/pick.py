"""Pick-and-place evaluation on the simulated Panda: seeded scenes, one top image, the pick policy, outcomes.

    from lfd.eval.pick import evaluate_pick
    result = evaluate_pick(["pen"], trials=2, seed=0, prompt_dir="outputs/pick/prompt",
                           detector_dir="outputs/pick/detector", cvrzs_root="outputs/pick/cvrzs",
                           rerun_dir="outputs/pick/rrd")
    result["summary"]["pen"]["success_rate"], result["calibration"]["errors"]

Per trial: a random subset of the nine objects at seeded non-overlapping poses (lfd.sim.pick_scene),
one top-camera image, the policy (lfd.policies.pick) with the calibration lfd.sim.calibration
estimated, then the plan executed by position servos at 100 Hz.  Only this module reads the
simulator's truth, to score: success = the target rests inside the bin at the end.  Failure
reasons, first that applies: prompt rejected, not detected, wrong object (the detection box holds
mostly another object's pixels in the renderer's segmentation), refused (ensemble spread),
unreachable (IK), grasp missed (the target never rose LIFTED above the table), slipped (it rose,
then did not end in the bin).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

import lfd.sim  # noqa: F401  sets MUJOCO_GL before any mujoco import below

IK_OK = 0.01            # worst weighted IK residual (m) a plan may have to count as reachable
LIFTED = 0.03           # m above its resting height: the object left the table with the hand
CONTROL_DT = 0.01       # s per control step (100 Hz)
SETTLE_S = 0.5          # objects settle before the image is taken
TABLE_Z = 0.75          # lfd.sim.scenes.TABLE_HEIGHT: objects' frames rest on the table top
IK_EVERY = 5            # control steps between IK solutions; joints are interpolated in between
REASONS = ("prompt rejected", "not detected", "wrong object", "refused", "unreachable", "grasp missed", "slipped")
PROMPTS = ("please pick up the {x}", "take the {x}", "grab the {x}", "robot, put the {x} in the bin",
           "can you get the {x}", "pick the {x}")
PAPER_TABLE3 = {"nut": 0.90, "pen": 0.90, "eraser": 0.70, "screw": 0.85, "screwdriver": 0.90, "spoon": 0.75,
                "glue_stick": 0.80, "usb_stick": 0.65, "lip_corrector": 0.80}   # seed 003 Table 3 (rubber = eraser)


@dataclass(frozen=True)
class TrialSpec:
    target: str
    seed: int
    n_objects: int = 4

    @property
    def prompt(self) -> str:
        from lfd.models.prompt import phrase

        return PROMPTS[self.seed % len(PROMPTS)].format(x=phrase(self.target))


def trial_seed(seed: int, target: str, i: int) -> int:
    """Distinct, reproducible seeds per (object, trial); no Python hash() (it is salted per process)."""
    from lfd.sim.objects import ONESHOT9

    k = ONESHOT9.index(target) if target in ONESHOT9 else sum(map(ord, target))
    return seed * 100_003 + k * 1_000 + i


_MODEL: dict = {}


def trial_model():
    """One compiled model for every trial: all nine objects, parked off the table until placed.

    Compiling the Panda into a scene costs seconds; placing objects is writing their free joints.
    """
    if "model" not in _MODEL:
        from lfd.sim.objects import ONESHOT9
        from lfd.sim.pick_scene import make_pick_scene
        from lfd.sim.scenes import SceneConfig
        from lfd.sim.workspace import PARK, Placement

        parked = [Placement(n, (PARK[0] + 0.5 * i, PARK[1])) for i, n in enumerate(ONESHOT9)]
        import mujoco

        from lfd.sim.robots import attach_panda

        scene = make_pick_scene(parked, SceneConfig())
        spec = mujoco.MjSpec.from_string(scene.xml)
        attach_panda(spec, scene.robot_base)
        # the Franka's own controller compensates the arm's weight; without it the position servos
        # sag ~1 mm at the table and the fingers, closing 1-2 mm above it, drag on its surface
        for body in spec.bodies:
            if body.name.startswith("panda/"):
                body.gravcomp = 1.0
        model = spec.compile()
        _MODEL["model"] = model
    return _MODEL["model"]


def setup_trial(spec: TrialSpec):
    """Seeded placements in the shared model, the Panda at home with the gripper open, objects settled."""
    import mujoco

    from lfd.sim.panda import PandaController
    from lfd.sim.pick_scene import make_pick_scene, random_placements
    from lfd.sim.scenes import SceneConfig

    placements = random_placements(np.random.default_rng(spec.seed), spec.target, spec.n_objects)
    scene = make_pick_scene(placements, SceneConfig(), target=spec.target)   # the record (xml unused)
    model = trial_model()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    for p in placements:
        adr = model.jnt_qposadr[model.body(p.name).jntadr[0]]
        data.qpos[adr:adr + 7] = (p.xy[0], p.xy[1], TABLE_Z, math.cos(p.yaw / 2), 0.0, 0.0, math.sin(p.yaw / 2))
    mujoco.mj_forward(model, data)
    ctl = PandaController(model, data, grip_force=GRIP_FORCE)
    ctl.command(ctl.q, 1.0)
    for _ in range(int(SETTLE_S / model.opt.timestep)):
        mujoco.mj_step(model, data)
    return scene, model, data, ctl


# N on the tendon when closed: 5 N (+ the servo's 200 N/m) holds the 80 g screwdriver ten times
# over at friction 0.9, and spreads the fingers' travel over 60 % of the grip ramp, so they close
# at ~0.1 m/s and do not tunnel through a 4 mm screw shaft
GRIP_FORCE = 5.0


def observe(model, data):
    """Top-camera RGB (what the policy gets) and the renderer's segmentation (scoring only)."""
    from lfd.sim.render import CameraRenderer
    from lfd.sim.workspace import TOP_CAMERA, top_camera

    cam = top_camera()
    with CameraRenderer(model, TOP_CAMERA, cam.width, cam.height) as r:
        return r.rgb(data), r.segmentation(data)


def box_owner(model, seg: np.ndarray, box: np.ndarray, names: list[str]) -> str | None:
    """The object with the most segmentation pixels inside a detection box (None: only background)."""
    x0, y0, x1, y1 = (int(round(v)) for v in box)
    ids = seg[max(y0, 0):max(y1, 0), max(x0, 0):max(x1, 0)].ravel()
    ids = ids[ids >= 0]
    counts = {n: int(np.isin(ids, np.flatnonzero(model.geom_bodyid == model.body(n).id)).sum()) for n in names}
    best = max(counts, key=counts.get) if counts else None
    return best if best is not None and counts[best] > 0 else None


def _owner_window(seen) -> np.ndarray:
    """Where to look for the object the policy went for: 9 x 9 px around the grasp centre (a long
    object's box can hold more of a neighbour than of itself), else the detection box."""
    if seen.grasp_px is None:
        return seen.box
    x, y = seen.grasp_px[:2]
    return np.array([x - 4.5, y - 4.5, x + 4.5, y + 4.5])


def execute(model, data, ctl, waypoints, target: str, log=None) -> dict:
    """Run the waypoints (straight lines, minimum jerk, IK per control step); track the target."""
    import mujoco

    body = model.body(target).id
    z0 = float(data.xpos[body][2])
    sub = max(1, int(round(CONTROL_DT / model.opt.timestep)))
    cur, grip, rows, worst, lifted, k = tcp(ctl), 1.0, [], 0.0, False, 0
    for wp in waypoints:
        plan = plan_segment(ctl, cur, wp)
        worst = max(worst, plan.worst)
        if plan.worst > IK_OK:
            return {"worst_ik": worst, "lifted": lifted, "unreachable": True, "trajectory": rows}
        # the grip command ramps over the segment: a step to "closed" drives light fingers at metres
        # per second, through a 9 mm pen in one 2 ms timestep
        grips = np.linspace(grip, wp.grip, len(plan.q) + 1)[1:]
        for q, g in zip(plan.q, grips):
            ctl.command(q, g)
            for _ in range(sub):
                mujoco.mj_step(model, data)
            lifted |= wp.phase in ("lift", "carry") and data.xpos[body][2] > z0 + LIFTED
            rows.append((k, data.qpos[ctl.chain.qpos_adr].copy(), tcp(ctl)[0], data.xpos[body].copy(), wp.phase))
            if log is not None:
                log(rows[-1])
            k += 1
        cur, grip = (wp.pos, wp.rot), wp.grip
    for _ in range(int(1.0 / model.opt.timestep)):   # whatever was released lands
        mujoco.mj_step(model, data)
    return {"worst_ik": worst, "lifted": lifted, "unreachable": False, "trajectory": rows}


def tcp(ctl) -> tuple[np.ndarray, np.ndarray]:
    """(position, rotation) of the TCP, from PandaController.tcp (a pair or a Pose)."""
    t = ctl.tcp()
    return (t.pos, t.rot) if hasattr(t, "pos") else t


def plan_segment(ctl, cur, wp):
    """Joint targets for one waypoint's segment (a `Plan`: (steps, 7) targets and IK residuals)."""
    return _joint_segment(ctl, wp) if wp.joint_space else _line_segment(ctl, cur, wp)


def _line_segment(ctl, cur, wp):
    """A straight TCP line: IK every IK_EVERY steps, warm-started, joints linear in between (steps
    are millimetres apart, so the TCP leaves the line by microns).

    IK here is lfd.sim.ik's plain damped least squares on the controller's chain: the controller's
    own `plan` adds a null-space pull to mid-range joints that leaves 3-5 mm of TCP error, as much
    as a screw is wide.
    """
    from lfd.policies.pick import segment_poses
    from lfd.sim.ik import solve_ik
    from lfd.sim.panda import Plan

    poses = segment_poses(*cur, wp)
    keys = list(range(IK_EVERY - 1, len(poses), IK_EVERY))
    if not keys or keys[-1] != len(poses) - 1:
        keys.append(len(poses) - 1)
    q, qs, errs = ctl.q, [], []
    for i in keys:
        q, e = solve_ik(ctl.model, ctl.chain, q, *poses[i], data=ctl._scratch, iterations=30)
        qs.append(q)
        errs.append(e)
    t, q0 = np.r_[-1, keys], np.r_[[ctl.q], qs]
    q = np.stack([np.interp(np.arange(len(poses)), t, q0[:, j]) for j in range(q0.shape[1])], 1)
    return Plan(q, np.array(errs))


IK_SEEDS = 12   # extra seeded starts for a free move's goal when the current joints do not converge


def _joint_segment(ctl, wp):
    """A free move: IK of the goal from the current joints, else from seeded random joints
    (deterministic), then minimum-jerk interpolation in joint space."""
    from lfd.geometry.trajectory import min_jerk
    from lfd.sim.ik import solve_ik
    from lfd.sim.panda import Plan

    rng = np.random.default_rng(0)
    lo, hi = ctl.chain.lower, ctl.chain.upper
    seeds = [ctl.q] + [lo + (hi - lo) * (0.2 + 0.6 * rng.random(len(lo))) for _ in range(IK_SEEDS)]
    best = (None, np.inf)
    for seed in seeds:
        q, e = solve_ik(ctl.model, ctl.chain, seed, wp.pos, wp.rot, data=ctl._scratch, iterations=60)
        if e < best[1]:
            best = (q, e)
        if e < 1e-3:
            break
    s = min_jerk(np.arange(1, wp.steps + 1) / wp.steps)[:, None]   # progress in (0, 1]
    return Plan(ctl.q + s * (best[0] - ctl.q), np.full(1, best[1]))


def run_trial(policy, spec: TrialSpec, rerun_path: str | Path | None = None) -> dict:
    """One seeded trial: scene, image, perception, plan, execution, outcome and reason."""
    from lfd.sim.pick_scene import in_bin

    t0 = time.process_time()
    scene, model, data, ctl = setup_trial(spec)
    rgb, seg = observe(model, data)
    seen = policy.perceive(rgb, spec.prompt)
    names = [p.name for p in scene.placements]
    owner = None if seen.box is None else box_owner(model, seg, _owner_window(seen), names)
    rec = TrialRecorder(rerun_path, policy, rgb, seen) if rerun_path is not None else None
    out = {"worst_ik": None, "lifted": False, "unreachable": False, "trajectory": []}
    if seen.status == "ok" and seen.object is not None:
        out = execute(model, data, ctl, policy.plan(seen, tcp(ctl)[0]), spec.target,
                      rec.step if rec is not None else None)
    success = in_bin(data.xpos[model.body(spec.target).id])
    reason = "ok" if success else failure_reason(seen, owner, spec.target, out)
    row = {**asdict(spec), "prompt": spec.prompt, "objects": names, "success": success, "reason": reason,
           "seen": seen.object, "status": seen.status, "det_conf": round(seen.det_conf, 4),
           "box_owner": owner, "spread_px": round(seen.spread_px, 3), "spread_deg": round(seen.spread_deg, 3),
           "grasp_px": None if seen.grasp_px is None else np.round(seen.grasp_px, 3).tolist(),
           "grasp_error_mm": grasp_error_mm(policy, seen, scene, spec.target),
           "worst_ik": out["worst_ik"], "lifted": out["lifted"], "rrd": None if rerun_path is None else str(rerun_path),
           "cpu_s": round(time.process_time() - t0, 2)}
    if rec is not None:
        rec.finish(row)
    return row


def failure_reason(seen, owner: str | None, target: str, out: dict) -> str:
    if seen.status == "rejected_prompt":
        return "prompt rejected"
    if seen.object != target or (owner is not None and owner != target):
        return "wrong object"
    if seen.status == "not_detected":
        return "not detected"
    if seen.status == "refused":
        return "refused"
    if out["unreachable"]:
        return "unreachable"
    return "slipped" if out["lifted"] else "grasp missed"


def grasp_error_mm(policy, seen, scene, target: str) -> float | None:
    """Distance on the table between the policy's grasp centre and the true one (scoring only)."""
    if seen.grasp_px is None or seen.object != target:
        return None
    from lfd.sim.workspace import _world_tips

    p = next(p for p in scene.placements if p.name == target)
    true_xy = _world_tips(p).mean(0)[:2]
    centre, _, _ = policy.grasp_world(seen)
    return round(1000 * float(np.linalg.norm(centre[:2] - true_xy)), 2)


class TrialRecorder:
    """One trial to an .rrd: top image, detection box, grasp, joint and TCP trajectories, outcome."""

    def __init__(self, path, policy, rgb: np.ndarray, seen) -> None:
        import rerun as rr

        self.rr, self.path = rr, Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.rec = rr.RecordingStream(f"lfd-pick-{self.path.stem}")
        self.rec.save(str(self.path))
        self._static(policy, rgb, seen)
        self.tcp: list[np.ndarray] = []

    def _static(self, policy, rgb, seen) -> None:
        rr, rec, c = self.rr, self.rec, policy.calib
        T = policy.world_from_camera
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        rec.log("world/camera", rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]), static=True)
        rec.log("world/camera/image", rr.Pinhole(image_from_camera=c.K, width=rgb.shape[1], height=rgb.shape[0]),
                static=True)
        rec.log("world/camera/image/rgb", rr.Image(rgb).compress(jpeg_quality=90), static=True)
        rec.log("prompt", rr.TextDocument(f"{seen.prompt} -> {seen.object} ({seen.prompt_conf:.2f}); {seen.status}"),
                static=True)
        if seen.box is not None:
            label = f"{seen.object} {seen.det_conf:.2f}"
            box = rr.Boxes2D(array=seen.box, array_format=rr.Box2DFormat.XYXY, labels=[label])
            rec.log("world/camera/image/detection", box, static=True)
        if seen.grasp_px is not None:
            from lfd.policies.pick import grasp_tips_px

            rec.log("world/camera/image/grasp", rr.LineStrips2D([grasp_tips_px(seen.grasp_px)], colors=[(40, 220, 90)],
                                                                 radii=2.0), static=True)
            rec.log("world/camera/image/grasp_centre", rr.Points2D([seen.grasp_px[:2]], radii=4.0), static=True)

    def step(self, row) -> None:
        k, q, tcp, obj, phase = row
        if k % 5:
            return
        rr, rec = self.rr, self.rec
        rec.set_time("step", sequence=k)
        for j, v in enumerate(q):
            rec.log(f"joints/q{j + 1}", rr.Scalars(float(v)))
        self.tcp.append(tcp)
        rec.log("world/robot/tcp", rr.Points3D([tcp], radii=0.006))
        rec.log("world/robot/tcp_path", rr.LineStrips3D([np.array(self.tcp)]))
        rec.log("world/target", rr.Points3D([obj], radii=0.01, colors=[(240, 160, 30)]))
        rec.log("phase", rr.TextLog(phase))

    def finish(self, row: dict) -> None:
        import json

        self.rec.log("outcome", self.rr.TextDocument(json.dumps({k: row[k] for k in ("success", "reason", "target",
                                                                                    "seed", "grasp_error_mm")})),
                     static=True)
        self.rec.flush()
        self.rec.disconnect()


def summary(rows: list[dict], objects: list[str]) -> dict:
    out = {}
    for name in objects:
        mine = [r for r in rows if r["target"] == name]
        errs = [r["grasp_error_mm"] for r in mine if r["grasp_error_mm"] is not None]
        out[name] = {"trials": len(mine), "success_rate": sum(r["success"] for r in mine) / max(len(mine), 1),
                     "failures": {k: sum(r["reason"] == k for r in mine) for k in REASONS},
                     "median_grasp_error_mm": float(np.median(errs)) if errs else None,
                     "paper": PAPER_TABLE3.get(name)}
    return out


def evaluate_pick(objects: list[str], trials: int = 20, seed: int = 0, *, prompt_dir, detector_dir, cvrzs_root,
                  rerun_dir=None, n_objects: int = 4, progress: bool = False, calib_seed: int = 0,
                  on_trial=None) -> dict:
    """`trials` trials per object; a dict of calibration (with its errors vs truth), rows and summary.

    Trials run round-robin over the objects (trial 0 of each, then trial 1, ...), and `on_trial`
    gets the result so far after each one, so a run cut short still covers every object evenly.
    """
    from tqdm import tqdm

    from lfd.policies.pick import PickModels, PickPolicy
    from lfd.sim.calibration import calibrate
    from lfd.sim.workspace import top_camera

    t0 = time.process_time()
    calib = calibrate(top_camera(), seed=calib_seed)
    cal = {"errors": calib.errors(top_camera()), "rms_px": calib.rms_px, "views": list(calib.views),
           "cpu_s": round(time.process_time() - t0, 1)}
    policy = PickPolicy(PickModels.load(prompt_dir, detector_dir, cvrzs_root), calib)
    specs = [TrialSpec(o, trial_seed(seed, o, i), n_objects) for i in range(trials) for o in objects]
    result = {"objects": objects, "trials": trials, "seed": seed, "n_objects": n_objects,
              "models": {"prompt": str(prompt_dir), "detector": str(detector_dir), "cvrzs": str(cvrzs_root)},
              "calibration": cal, "rows": []}
    for spec in tqdm(specs, desc="eval pick", disable=not progress):
        rrd = None if rerun_dir is None else Path(rerun_dir) / f"pick_{spec.target}_{spec.seed}.rrd"
        result["rows"].append(run_trial(policy, spec, rrd))
        result.update(summary=summary(result["rows"], objects), cpu_s=round(time.process_time() - t0, 1))
        if on_trial is not None:
            on_trial(result)
    return result


def markdown(result: dict, command: str) -> str:
    """The results table (with seed 003 Table 3 beside it), failure breakdown and calibration errors."""
    e, views = result["calibration"]["errors"], result["calibration"]["views"]
    lines = [f"# Pick-and-place on the simulated Panda\n\nRegenerate with:\n\n    {command}\n",
             f"{result['trials']} trials per object asked for, {len(result['rows'])} of "
             f"{result['trials'] * len(result['objects'])} ran; seed {result['seed']}, {result['n_objects']} objects "
             f"on the mat per trial, CPU {result['cpu_s']:.0f} s in all.  "
             "Success: the object ends inside the bin.  Paper: seed 003 Table 3 (real Niryo Ned, 20 trials).\n",
             "| object | success | paper | trials | " + " | ".join(REASONS) + " | median grasp error (mm) |",
             "|---|---|---|---|" + "---|" * len(REASONS) + "---|"]
    for name, s in result["summary"].items():
        med = "-" if s["median_grasp_error_mm"] is None else f"{s['median_grasp_error_mm']:.1f}"
        paper = "-" if s["paper"] is None else f"{s['paper']:.2f}"
        lines.append(f"| {name} | {s['success_rate']:.2f} | {paper} | {s['trials']} | "
                     + " | ".join(str(s["failures"][k]) for k in REASONS) + f" | {med} |")
    lines += ["", "Calibration (lfd.sim.calibration.calibrate, against the sim's truth): focal length "
              f"{100 * e['focal_rel_error']:.3f} %, principal point {e['principal_point_px']:.2f} px, camera position "
              f"{1000 * e['position_error_m']:.2f} mm, rotation {e['rotation_error_deg']:.3f} deg "
              f"({views[0]} intrinsic and {views[1]} hand-eye views).", ""]
    return "\n".join(lines)


def write_results(result: dict, out_stem: str | Path, command: str) -> tuple[Path, Path]:
    import json

    stem = Path(out_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    md, js = stem.with_suffix(".md"), stem.with_suffix(".json")
    md.write_text(markdown(result, command))
    js.write_text(json.dumps({**result, "command": command}, indent=1, default=float))
    return md, js


def demo_pick(out: str | Path, seed: int = 0, target: str = "pen") -> dict:
    """`lfd demo`'s pick step: one trial with the embedded default models, its .rrd and
    pick.md/json in `out`; returns the trial's row."""
    out = Path(out)
    m = default_models(objects=(target,))
    result = evaluate_pick([target], trials=1, seed=seed, prompt_dir=m["prompt"], detector_dir=m["detector"],
                           cvrzs_root=m["cvrzs"], rerun_dir=out)
    write_results(result, out / "pick", f"lfd eval pick --default-models --objects {target} --trials 1 --seed {seed}")
    return result["rows"][0]


# ---- the embedded default models (lfd demo, --default-models, CI) ----------------------------------

DEFAULT_MODELS = Path(__file__).resolve().parents[1] / "assets" / "pick"


def embedded_objects() -> list[str]:
    """The objects with an embedded CVR-ZS model (scripts/embed_pick_models.py --objects)."""
    root = DEFAULT_MODELS / "cvrzs"
    return sorted(p.name for p in root.iterdir() if p.is_dir()) if root.is_dir() else []


def default_models(objects=None) -> dict:
    """Folders {prompt, detector, cvrzs} of the models embedded in the package (lfd/assets/pick):
    the recipe's prompt classifier and 20-CPU-minute detector (eval/pick_recipe.md) and the CVR-ZS
    ensembles of `objects` (default: every embedded one), stored as float16 by scripts/embed_pick_models.py."""
    from lfd.errors import LfdUserError

    paths = {"prompt": DEFAULT_MODELS / "prompt", "detector": DEFAULT_MODELS / "detector",
             "cvrzs": DEFAULT_MODELS / "cvrzs"}
    have = embedded_objects()
    missing = [o for o in objects or () if o not in have]
    if missing or not (paths["detector"] / "config.json").is_file():
        raise LfdUserError(f"{DEFAULT_MODELS}: no embedded model for {', '.join(missing) or 'the detector'} "
                           f"(embedded: {', '.join(have) or 'none'}); pass --prompt-model, --detector and --cvrzs "
                           "folders trained as in eval/pick_recipe.md")
    return paths
