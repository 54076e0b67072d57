"""Pour evaluation on the simulated Panda: seeded live scene, one RGB-D observation, plan, execute, measure.

    from lfd.eval.pour import evaluate_pour
    result = evaluate_pour("outputs/pour/ds_beads", trials=1, seed=0, rerun_dir="eval/results/rrd")
    result["summary"]["success_rate"]

The policy sees one rendered RGB-D frame and the dataset; only this module's metrics read the
simulator's truth (material counts, the source's pose for the DTW distance).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from lfd.eval import metrics as M

IK_OK = 0.08          # worst weighted IK residual (m; 0.3 m/rad) a plan may have: about 10 deg short of the demo's full tilt
ROT_WEIGHT = 0.15     # m per rad in the IK: at the edge of reach the lip's place beats the last degrees of tilt
LIVE_COUNTS = {"beads": 30, "pingpong": 3}   # pieces in a live trial, per material


@dataclass(frozen=True)
class TrialSpec:
    source: str
    target: str
    material: str
    seed: int
    n_material: int | None = None


def live_config(spec: TrialSpec, demo):
    """Seeded placement: the target where the demo's source-target relation keeps the aligned source
    in the Panda's reach (far from the robot when the demo poured away from it, near otherwise),
    the source elsewhere, at least the scene's minimum gap plus 4 cm apart.  (A scene layout the
    evaluation chooses; the policy is told nothing of it.)"""
    from lfd.sim.camera import CameraConfig
    from lfd.sim.containers import container_spec
    from lfd.sim.scenes import SceneConfig

    rng = np.random.default_rng(spec.seed)
    cam = demo.camera
    camera = CameraConfig(width=cam.width, height=cam.height, fps=int(round(cam.fps)))
    if not np.allclose(camera.world_from_camera, cam.world_from_camera, atol=1e-6):
        raise ValueError("the dataset's camera is not the sim's default camera pose; pass a matching CameraConfig")
    need = container_spec(spec.source).rim_radius + container_spec(spec.target).rim_radius + 0.05
    away = demo.source.center[0] <= demo.target.center[0]   # the demo poured away from the robot (+x)
    tx = (0.50, 0.56) if away else (0.32, 0.40)
    for _ in range(100):
        tgt = (rng.uniform(*tx), rng.uniform(-0.10, 0.10))
        src = (rng.uniform(0.32, 0.48) if away else rng.uniform(0.45, 0.60), rng.uniform(-0.18, 0.18))
        if math.dist(src, tgt) >= need:
            break
    n = spec.n_material or LIVE_COUNTS[spec.material]
    return SceneConfig(source=spec.source, target=spec.target, material=spec.material, n_material=n,
                       source_xy=src, target_xy=tgt, camera=camera, source_mocap=False)


def _setup(cfg):
    import mujoco

    from lfd.sim.panda import compile_with_grasp
    from lfd.sim.scenes import build_scene

    scene = build_scene("panda_pour", cfg)
    model = compile_with_grasp(scene)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    data.ctrl[:7] = data.qpos[model.jnt_qposadr[[model.joint(f"panda/joint{i}").id for i in range(1, 8)]]]
    data.ctrl[7] = 255.0
    for _ in range(int(1.0 / model.opt.timestep)):   # material settles in the source
        mujoco.mj_step(model, data)
    return scene, model, data


def _observe(model, data, cfg, demo):
    from lfd.policies.pour import observe
    from lfd.sim.render import CameraRenderer
    from lfd.sim.scenes import CAMERA_NAME

    with CameraRenderer(model, CAMERA_NAME, cfg.camera.width, cfg.camera.height) as r:
        rgb, depth = r.rgb(data), r.depth(data)
    depth = np.where(depth <= cfg.camera.depth_max, depth, 0.0).astype(np.float32)
    return rgb, depth, observe(rgb, depth, demo.camera)


def _choose(ctl, plans):
    """The grasp candidate whose plan IK tracks best (position weighted over tilt), judged on every
    3rd tick (a third of the IK work; the path is smooth), then solved in full."""
    best = min(plans, key=lambda p: ctl.plan(p.tcp[::3], rot_weight=ROT_WEIGHT).worst)
    return best, ctl.plan(best.tcp, rot_weight=ROT_WEIGHT)


def _execute(model, data, scene, ctl, plan, ik, substeps: int, log=None) -> dict:
    import mujoco

    from lfd.sim.outcome import material_counts
    from lfd.sim.panda import GraspWeld

    weld = GraspWeld(model, data)
    sid = model.body("source").id
    half_h = scene.containers["source"].height / 2
    src_pos, counts, tcp = [], [], []
    for k, (q, g) in enumerate(zip(ik.q, plan.grip)):
        ctl.command(q, g)
        for _ in range(substeps):
            mujoco.mj_step(model, data)
            if g < 0.5 and not weld.attached and weld.fingers_touch():
                weld.attach()
        # the true cylinder centre (body origin is the base centre): the measure the demo's state uses
        src_pos.append(data.xpos[sid] + data.xmat[sid].reshape(3, 3)[:, 2] * half_h)
        tcp.append(ctl.tcp()[0])
        counts.append(material_counts(model, data, scene))
        if log is not None:
            log(k, data, counts[-1], tcp[-1])
    return {"source_centre": np.array(src_pos), "tcp": np.array(tcp), "counts": counts,
            "grasped": weld.attached}


def run_trial(demo, spec: TrialSpec, *, baseline_library=None, rerun_path: str | Path | None = None,
              expected_fraction: float = 1.0) -> dict:
    """One seeded trial; `baseline_library` (list of DemoRef) switches to the DINOBot-style baseline."""
    from lfd.policies.dinobot import retrieve
    from lfd.policies.pour import PourPolicy
    from lfd.policies.poses import Pose
    from lfd.sim.panda import PandaController

    t0 = time.process_time()
    cfg = live_config(spec, demo)
    scene, model, data = _setup(cfg)
    rgb, depth, live = _observe(model, data, cfg, demo)
    ctl = PandaController(model, data, grip_force=10.0)
    used = demo
    if baseline_library is not None:
        used = retrieve(rgb, baseline_library)
    try:
        plans = PourPolicy(used, align=baseline_library is None).plan(live, Pose(*ctl.tcp()))
    except ValueError as exc:   # fewer than two containers seen
        return _failed(spec, str(exc), t0)
    plan, ik = _choose(ctl, plans)
    substeps = max(1, int(round(1.0 / (used.fps * model.opt.timestep))))
    rec = _recorder(rerun_path, rgb, depth, demo, plan, live)
    out = _execute(model, data, scene, ctl, plan, ik, substeps, rec)
    if rerun_path is not None:
        _close_recorder()
    return _measure(spec, cfg, used, plan, ik, out, expected_fraction, t0, model, data)


def _failed(spec, reason, t0) -> dict:
    return {**asdict(spec), "success": False, "clean": False, "poured_fraction": 0.0, "spillage": 0.0,
            "deviation": None, "dtw_m": None, "reason": reason, "cpu_s": time.process_time() - t0}


def _measure(spec, cfg, demo, plan, ik, out, expected, t0, model, data) -> dict:
    n = cfg.n_material
    final = out["counts"][-1]
    curve = M.pouring_curve([c["target"] for c in out["counts"]], n)
    r = plan.replay_from
    executed = out["source_centre"][r:r + len(plan.reference)] - np.array([*cfg.target_xy, 0.0])
    demo_path = demo.path_from_target()
    demo_path = demo_path[np.all(np.isfinite(demo_path), axis=1)]
    # every 3rd tick: 10 Hz is dense for a 1 m/s pour and keeps the O(N^2) DTW at ~10 ms
    dtw = M.dtw_distance(executed[::3], demo_path[::3]) if len(executed) and len(demo_path) else None
    poured = M.poured_fraction(final["target"], n)
    # the policy's choice of source was right if its source cylinder stands on the true source
    role_ok = bool(np.hypot(*(plan.info["source"].center[:2] - np.asarray(cfg.source_xy))) < 0.03)
    reason = "ok" if M.is_success(final["target"], n) else (
        "wrong role" if not role_ok else "not grasped" if not out["grasped"] else
        "unreachable" if ik.worst >= IK_OK else "missed target")
    return {**asdict(spec), "n_material": n, "demo": demo.name, "grasp": plan.grasp,
            "ik_worst": ik.worst, "role_ok": role_ok, "final": final, "success": M.is_success(final["target"], n),
            "clean": M.is_success(final["target"], n) and M.is_clean(final["spilled"]),
            "poured_fraction": poured, "spillage": M.spillage(final["spilled"], n),
            "deviation": M.pouring_deviation(poured, expected), "dtw_m": dtw,
            "curve": curve[::3].round(4).tolist(), "curve_dt": 3 / demo.fps, "reason": reason,
            "cpu_s": time.process_time() - t0}


_RR = {}


def _recorder(path, rgb, depth, demo, plan, live):
    if path is None:
        return None
    import rerun as rr

    rr.init(f"lfd-pour-{Path(path).stem}")
    rr.save(str(path))
    rr.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    T, cam = demo.camera.world_from_camera, demo.camera
    rr.log("world/camera", rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]), static=True)
    rr.log("world/camera/image", rr.Pinhole(image_from_camera=cam.K, width=cam.width, height=cam.height),
           static=True)
    rr.log("world/camera/image/rgb", rr.Image(rgb).compress(jpeg_quality=90), static=True)
    rr.log("world/camera/image/depth", rr.DepthImage(depth, meter=1.0), static=True)
    for i, c in enumerate(live):
        q = _quat_z_to(c.axis)
        rr.log(f"world/cylinders/live_{i}", rr.Cylinders3D(lengths=[c.height], radii=[c.radius], centers=[c.center],
                                                           quaternions=[q]), static=True)
    rr.log("world/plan/source_reference", rr.LineStrips3D([plan.reference]), static=True)
    rr.log("world/plan/tcp", rr.LineStrips3D([np.array([p.pos for p in plan.tcp])]), static=True)
    _RR["rr"] = rr

    def log(k, data, counts, tcp):
        if k % 3:
            return
        rr.set_time("tick", sequence=k)
        rr.log("world/robot/tcp", rr.Points3D([tcp], radii=0.008))
        for key, val in counts.items():
            rr.log(f"material/{key}", rr.Scalars(float(val)))
    return log


def _close_recorder() -> None:
    _RR.pop("rr").disconnect()


def _quat_z_to(axis: np.ndarray) -> list[float]:
    """xyzw quaternion rotating +z onto `axis` (rerun's cylinder axis)."""
    from scipy.spatial.transform import Rotation

    v = np.cross([0.0, 0.0, 1.0], axis)
    ang = math.atan2(np.linalg.norm(v), axis[2])
    rv = v / np.linalg.norm(v) * ang if np.linalg.norm(v) > 1e-9 else np.zeros(3)
    return Rotation.from_rotvec(rv).as_quat().tolist()


def evaluate_pour(dataset_root, trials: int = 1, seed: int = 0, rerun_dir=None, episode: int = 0,
                  baseline: bool = False, progress: bool = False) -> dict:
    """Trials with the demo's own containers and material at seeded placements; a dict of per-trial
    results and a summary (success rate, spillage, poured fraction, DTW)."""
    from tqdm import tqdm

    from lfd.policies.pour import load_demo

    demo = load_demo(dataset_root, episode)
    src, tgt, mat = _demo_choice(dataset_root, episode)
    rows = []
    for i in tqdm(range(trials), desc="eval pour", disable=not progress):
        rrd = None if rerun_dir is None else Path(rerun_dir) / f"pour_{seed + i}.rrd"
        if rrd is not None:
            rrd.parent.mkdir(parents=True, exist_ok=True)
        lib = [demo] if baseline else None
        rows.append(run_trial(demo, TrialSpec(src, tgt, mat, seed + i), baseline_library=lib, rerun_path=rrd))
    return {"dataset": str(dataset_root), "trials": rows, "summary": summary(rows)}


def _demo_choice(root, episode: int) -> tuple[str, str, str]:
    """The demo's containers and material from the dataset's task text (written by record-demo)."""
    import json

    tasks = Path(root) / "meta" / "tasks.parquet"
    import pandas as pd

    text = str(pd.read_parquet(tasks).index[0]) if tasks.exists() else ""
    from lfd.sim.containers import CONTAINERS, MATERIALS

    words = text.replace(" ", "_")
    mat = next((m for m in MATERIALS.names() if m in words), "beads")
    found = sorted(((words.find(c), c) for c in CONTAINERS.names() if c in words))
    names = [c for _, c in found]
    _ = json
    return (names[0] if names else "cup_small"), (names[1] if len(names) > 1 else "cup_large"), mat


def summary(rows: list[dict]) -> dict:
    return {"trials": len(rows), "success_rate": float(np.mean([r["success"] for r in rows])) if rows else 0.0,
            "clean_rate": float(np.mean([r["clean"] for r in rows])) if rows else 0.0,
            "spillage": M.summarise([r["spillage"] for r in rows]),
            "poured_fraction": M.summarise([r["poured_fraction"] for r in rows]),
            "deviation": M.summarise([r["deviation"] for r in rows if r["deviation"] is not None]),
            "dtw_m": M.summarise([r["dtw_m"] for r in rows if r["dtw_m"] is not None]),
            "cpu_s": M.summarise([r["cpu_s"] for r in rows])}
