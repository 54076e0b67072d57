"""Record a scripted pouring demonstration into a demo folder (format: datasets/README.md).

    from lfd.sim.record import record_demo
    summary = record_demo("demos/seed3", seed=3)

The folder is written under a temporary name beside `out` and renamed when complete, so an
interrupted recording never leaves a half-written demo.
"""

from __future__ import annotations

import json
import math
import shutil
from dataclasses import asdict
from pathlib import Path

import numpy as np

from lfd import constants as C
from lfd.fileio import check_out_dir, partial_path, publish
from lfd.sim.demonstrator import PourScript, randomize_demo
from lfd.sim.scenes import CAMERA_NAME, TABLE_HEIGHT, SceneConfig, build_scene

SETTLE_S = 1.0   # material settles in the source before frame 0


class _VideoWriter:
    """H.264 (yuv420p, CRF 16, a key frame every 10 frames) through PyAV's bundled FFmpeg; one thread for byte-identical output."""

    def __init__(self, path: Path, width: int, height: int, fps: int) -> None:
        import av

        self._c = av.open(str(path), "w")
        self._s = self._c.add_stream("libx264", rate=fps)
        self._s.width, self._s.height, self._s.pix_fmt = width, height, "yuv420p"
        self._s.options = {"crf": "16", "preset": "veryfast", "g": "10"}   # GOP 10: copied into datasets (lfd.datasets.remux)
        self._s.codec_context.thread_count = 1
        self._av = av

    def write(self, rgb: np.ndarray) -> None:
        frame = self._av.VideoFrame.from_ndarray(rgb, format="rgb24")
        for packet in self._s.encode(frame):
            self._c.mux(packet)

    def close(self) -> None:
        for packet in self._s.encode():
            self._c.mux(packet)
        self._c.close()


def _encode_depth(depth_m: np.ndarray, scale: float, depth_max: float) -> np.ndarray:
    valid = np.isfinite(depth_m) & (depth_m > 0) & (depth_m <= depth_max)
    return np.where(valid, np.round(depth_m / scale), 0).astype(np.uint16)


def _init_state(model, data, scene, script: PourScript | None) -> None:
    """Keyframe (robot home), source pose at t=0, then let the material settle."""
    import mujoco

    if model.nkey:
        mujoco.mj_resetDataKeyframe(model, data, 0)
    if script is not None:
        pos, quat = script.pose(0.0)
        data.mocap_pos[0], data.mocap_quat[0] = pos, quat
    mujoco.mj_forward(model, data)
    for _ in range(int(round(SETTLE_S / model.opt.timestep))):
        mujoco.mj_step(model, data)
    data.time = 0.0


def simulate(model, data, script: PourScript | None, frames, substeps: int, on_frame) -> None:
    """Step the demo: `on_frame(k)` sees the state at frame k, then `substeps` physics steps follow
    with the scripted source pose set before each step."""
    import mujoco

    dt = model.opt.timestep
    for k in frames:
        on_frame(k)
        for i in range(substeps):
            if script is not None:
                data.mocap_pos[0], data.mocap_quat[0] = script.pose((k * substeps + i + 1) * dt)
            mujoco.mj_step(model, data)


def prepare_demo(scene: str, seed: int, **choices):
    """(scene, model, data, script, n_frames, substeps) for a seeded demo, state settled at frame 0."""
    import mujoco

    cfg, script = randomize_demo(seed, **choices)
    sc = build_scene(scene, cfg)
    model = sc.compile()
    data = mujoco.MjData(model)
    cam = cfg.camera
    n_frames = int(math.floor(script.duration * cam.fps + 1e-9))
    substeps = max(1, int(round(1.0 / (cam.fps * cfg.timestep))))
    model.opt.timestep = 1.0 / (cam.fps * substeps)  # frames fall exactly on physics steps
    _init_state(model, data, sc, script)
    return sc, model, data, script, n_frames, substeps


def record_demo(out: str | Path, *, scene: str = "pour", seed: int = 0, duration: float | None = None,
                source: str | None = None, target: str | None = None, material: str | None = None,
                n_material: int | None = None, camera=None, depth_noise=None, progress: bool = False) -> dict:
    """Record one demo folder; returns a summary (frames, counts, paths).  `depth_noise`: the depth
    sensor's model (lfd.sim.depth_noise.DepthNoise; None: perfect depth), seeded by `seed` and the frame."""
    import cv2

    from lfd.sim.depth_noise import DepthNoise
    from lfd.sim.outcome import material_counts
    from lfd.sim.render import CameraRenderer

    out = Path(out)
    check_out_dir(out)
    sc, model, data, script, n_frames, substeps = prepare_demo(
        scene, seed, source=source, target=target, material=material, n_material=n_material,
        duration=duration, camera=camera)
    cfg, cam = sc.config, sc.config.camera

    tmp = partial_path(out)
    tmp.mkdir()
    try:
        noise = (depth_noise or DepthNoise(enabled=False), seed)
        gt = _record_frames(tmp, model, data, sc, script, n_frames, substeps, progress,
                            CameraRenderer, material_counts, cv2, noise)
        _write_json(tmp / C.DEMO_CAMERA, calibrated_camera_json(cam))
        meta = _meta(scene, seed, cfg, script, n_frames)
        _write_json(tmp / C.DEMO_META, meta)
        _write_json(tmp / C.DEMO_GROUNDTRUTH, gt)
        publish(tmp, out)   # an empty folder in the way was checked above
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    final = {k: v[-1] for k, v in gt["counts"].items()}
    return {"out": str(out), "frames": n_frames, "fps": cam.fps, "duration": n_frames / cam.fps,
            "task": meta["task"], "final_counts": final, "n_material": cfg.n_material,
            "source": cfg.source, "target": cfg.target, "material": cfg.material}


def calibrated_camera_json(cam) -> dict:
    """camera.json as a user's calibration gives it (lfd.sim.calibration.calibrate_sensor:
    checkerboard intrinsics, hand-eye with the Panda), never the simulator's camera."""
    from lfd.sim.calibration import calibrate_sensor

    c = calibrate_sensor(cam)
    return {**cam.camera_json(C.DEFAULT_DEPTH_SCALE), "K": c.K.tolist(), "dist": c.dist.tolist(),
            "world_from_camera": c.world_from_camera.tolist(),
            "calibration": {"method": "checkerboard intrinsics + hand-eye (lfd.sim.calibration)",
                            "rms_px": c.rms_px, "views": list(c.views)}}


def _record_frames(tmp, model, data, sc, script, n_frames, substeps, progress, Renderer, counts_fn, cv2, noise):
    from tqdm import tqdm

    cam = sc.config.camera
    (tmp / C.DEMO_DEPTH_DIR).mkdir()
    video = _VideoWriter(tmp / C.DEMO_RGB, cam.width, cam.height, cam.fps)
    poses = {role: {"pos": [], "quat_wxyz": []} for role in sc.containers}
    counts: dict[str, list[int]] = {k: [] for k in ("source", "target", "spilled", "in_flight")}
    body_ids = {role: model.body(role).id for role in sc.containers}
    with Renderer(model, CAMERA_NAME, cam.width, cam.height) as rend:
        def on_frame(k: int) -> None:
            rgb = rend.rgb(data)
            video.write(rgb)
            model_, seed = noise
            depth = model_.apply(rend.depth(data), rgb, float(cam.K[0, 0]), np.random.default_rng([seed, k]))
            depth = _encode_depth(depth, C.DEFAULT_DEPTH_SCALE, cam.depth_max)
            cv2.imwrite(str(tmp / C.DEMO_DEPTH_DIR / C.DEMO_DEPTH_PATTERN.format(k)), depth,
                        [cv2.IMWRITE_PNG_COMPRESSION, 1])
            for role, bid in body_ids.items():
                poses[role]["pos"].append(data.xpos[bid].round(7).tolist())
                poses[role]["quat_wxyz"].append(data.xquat[bid].round(7).tolist())
            for key, val in counts_fn(model, data, sc).items():
                counts[key].append(val)

        frames = tqdm(range(n_frames), desc="record-demo", unit="frame", disable=not progress)
        simulate(model, data, script, frames, substeps, on_frame)
    video.close()
    containers = {
        role: {"name": spec.name, "kind": spec.kind, "outer_radius": spec.outer_radius,
               "inner_radius": spec.inner_radius, "height": spec.height, "rim_radius": spec.rim_radius,
               "frame": "origin at the base centre, local +z = container axis"}
        for role, spec in sc.containers.items()
    }
    return {"fps": cam.fps, "n_frames": n_frames, "containers": containers,
            "material": {"name": sc.material.name, "radius": sc.material.radius, "count": len(sc.material_bodies)},
            "poses": poses, "counts": counts}


def _meta(scene: str, seed: int, cfg: SceneConfig, script: PourScript, n_frames: int) -> dict:
    from lfd import __version__

    return {
        "task": f"pour the {cfg.material} from the {cfg.source.replace('_', ' ')} into the {cfg.target.replace('_', ' ')}",
        "scene": scene, "seed": seed, "source": cfg.source, "target": cfg.target,
        "material": cfg.material, "n_material": cfg.n_material, "table_height": TABLE_HEIGHT,
        "source_xy": list(cfg.source_xy), "target_xy": list(cfg.target_xy),
        "tilt_deg": round(script.tilt_deg, 4), "duration": n_frames / cfg.camera.fps,
        "camera": asdict(cfg.camera), "lfd_version": __version__,
    }


def _write_json(path: Path, obj) -> None:
    path.write_text(json.dumps(obj, indent=1) + "\n")
