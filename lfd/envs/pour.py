"""`lfd/Pour-v0`: the Panda pours material from a source container into a target (thesis seed 000).

    import gymnasium as gym, lfd.envs  # noqa: F401
    env = gym.make("lfd/Pour-v0", source="cup_small", target="cup_large", material="beads", width=320, height=240)
    obs, info = env.reset(seed=0)        # obs["pixels"]["front"], obs["depth"]["front"], obs["agent_pos"]
    info["counts"]                       # truth: pieces in source / target / spilled / in flight

Scene of a seed: the two containers at seeded places (`layout="far"`: the target 0.50-0.56 m from
the robot base's x, the source nearer; "near": the other way round), at least their rims plus 5 cm
apart; the material settles in the source for 1 s with the arm held at home.  One front RGB-D
camera (640x480 by default), calibrated once (kept in the lfd cache) as a user would
(`calibration`); the observation carries that estimate, never the simulator's camera.
`depth_noise` gives its depth a sensor's noise ("default" or a YAML of
lfd.sim.depth_noise.DepthNoise; None: perfect depth).  Control: `control_hz` (default 30, a 30 fps
demo's frame rate) as the nearest whole number of 2 ms physics steps (30 Hz: 17 steps, 34 ms).

The grasp holds by contact and friction alone: nothing attaches the source to the hand (the
model's one equality is the hand's own finger coupling).  The gripper squeezes with GRIP_FORCE (30 N a finger, within
the Panda hand's 70 N continuous), closes at ~0.1 m/s (GRIP_KV: faster fingers tunnel through a
4 mm wall) and has rubber pads (lfd.sim.panda.rubber_pads: torsional friction, stiff contacts).
A source can slip in the hand or drop; `info["grasp"]` says which (lfd.sim.panda.GraspMonitor).
Success (`info["is_success"]`): at least 75% of the pieces in the target (lfd.eval.metrics.is_success).
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from lfd.envs import spec as S
from lfd.envs.base import PandaEnv

LIVE_COUNTS = {"beads": 30, "pingpong": 3}   # pieces in a live trial, per material
SETTLE_S = 1.0                               # material settles in the source before the first frame
GRIP_FORCE = 60.0                            # N on the gripper tendon when closed (30 N a finger)
GRIP_KV = 600.0                              # N s/m: free closing at ~0.1 m/s, Franka's own speed
CAMERA = "front"


def placement(rng: np.random.Generator, source: str, target: str, far: bool) -> tuple[tuple, tuple]:
    """(source_xy, target_xy): the target far from the robot (or near), the source elsewhere, their
    rims at least 5 cm apart (100 draws at most)."""
    from lfd.sim.containers import container_spec

    need = container_spec(source).rim_radius + container_spec(target).rim_radius + 0.05
    tx = (0.50, 0.56) if far else (0.32, 0.40)
    for _ in range(100):
        tgt = (rng.uniform(*tx), rng.uniform(-0.10, 0.10))
        src = (rng.uniform(0.32, 0.48) if far else rng.uniform(0.45, 0.60), rng.uniform(-0.18, 0.18))
        if math.dist(src, tgt) >= need:
            break
    return src, tgt


@functools.cache
def calibration(seed: int = 0):
    """The front camera (the default CameraConfig's pose) calibrated as a user would at the sensor's
    native resolution (lfd.sim.calibration.calibrate_sensor), once per seed."""
    from lfd.sim.calibration import SENSOR, calibrate_sensor
    from lfd.sim.camera import CameraConfig

    return calibrate_sensor(CameraConfig(width=SENSOR[0], height=SENSOR[1]), seed=seed)


class PourEnv(PandaEnv):
    task = "pour"

    def __init__(self, source: str = "cup_small", target: str = "cup_large", material: str = "beads",
                 n_material: int | None = None, layout: str = "far", width: int = 640, height: int = 480,
                 control_hz: float = 30.0, max_episode_steps: int = 600, camera_every: int = 1,
                 calib_seed: int = 0, depth_noise: str | None = None, render_mode: str | None = "rgb_array") -> None:
        from lfd.sim.containers import container_spec, material_spec
        from lfd.sim.depth_noise import load_depth_noise

        container_spec(source), container_spec(target), material_spec(material)   # unknown names fail here
        if layout not in ("far", "near"):
            raise ValueError(f"layout {layout!r}: choose 'far' (target far from the robot) or 'near'")
        if not 1.0 <= control_hz <= 250.0:
            raise ValueError(f"control_hz {control_hz}: must lie in [1, 250]")
        self.source, self.target, self.material, self.layout = source, target, material, layout
        self.control_hz, self.calib_seed = float(control_hz), int(calib_seed)
        self.n_material = int(n_material or LIVE_COUNTS[material])
        self.depth_noise = load_depth_noise(depth_noise)
        super().__init__(cameras={CAMERA: (int(width), int(height))},
                         substeps=max(1, int(round(1.0 / (control_hz * self.timestep)))),
                         max_episode_steps=max_episode_steps, camera_every=camera_every, depth=True,
                         render_mode=render_mode)
        self._camera_cfg = None

    @property
    def task_description(self) -> str:
        return (f"pour the {self.material} from the {self.source.replace('_', ' ')} into the "
                f"{self.target.replace('_', ' ')}")

    def _scene_config(self, seed: int):
        from lfd.sim.camera import CameraConfig
        from lfd.sim.scenes import SceneConfig

        src, tgt = placement(np.random.default_rng(seed), self.source, self.target, self.layout == "far")
        (w, h), = self.cameras.values()
        camera = CameraConfig(width=w, height=h, fps=int(round(self.control_hz)))
        return SceneConfig(source=self.source, target=self.target, material=self.material, n_material=self.n_material,
                           source_xy=src, target_xy=tgt, camera=camera, source_mocap=False)

    def _build(self, seed: int, options: dict) -> None:
        import mujoco

        from lfd.sim.panda import GraspMonitor, PandaController, rubber_pads
        from lfd.sim.render import CameraRenderer
        from lfd.sim.scenes import CAMERA_NAME, build_scene

        self.close()
        cfg = self._scene_config(seed)
        scene = build_scene("panda_pour", cfg)
        model = scene.compile()
        rubber_pads(model)
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, 0)
        data.ctrl[:7] = data.qpos[model.jnt_qposadr[[model.joint(f"panda/joint{i}").id for i in range(1, 8)]]]
        data.ctrl[7] = 255.0
        for _ in range(int(SETTLE_S / model.opt.timestep)):
            mujoco.mj_step(model, data)
        self._model, self._data, self._scene, self._camera_cfg = model, data, scene, cfg.camera
        self._ctl = PandaController(model, data, grip_force=GRIP_FORCE, grip_kv=GRIP_KV)
        self._grasp = GraspMonitor(model, data)
        self._renderer = CameraRenderer(model, CAMERA_NAME, cfg.camera.width, cfg.camera.height)
        self._source_id = model.body("source").id
        self._xy = {"source": cfg.source_xy, "target": cfg.target_xy}

    def _render(self) -> dict:
        r, cam = self._renderer, self._camera_cfg
        rgb, depth = r.rgb(self._data), r.depth(self._data)
        depth = np.where(depth <= cam.depth_max, depth, 0.0)
        rng = np.random.default_rng([self.scene_seed, self._k])          # the sensor's noise of this frame
        depth = self.depth_noise.apply(depth, rgb, float(cam.K[0, 0]), rng)
        return {S.PIXELS: {CAMERA: rgb}, S.DEPTH: {CAMERA: depth}}

    def _calibration(self) -> dict:
        from lfd.sim.calibration import SENSOR

        (w, h), = self.cameras.values()
        c = calibration(self.calib_seed).at_resolution(SENSOR, (w, h))
        return {CAMERA: S.calibration_arrays(c.K, c.dist, c.world_from_camera, c.base_from_camera)}

    def _after_step(self, action: np.ndarray) -> None:
        self._grasp.update(closed=action[S.ARM_JOINTS] < 0.5)

    def _truth(self) -> dict[str, Any]:
        from lfd.sim.outcome import material_counts

        d, sid = self._data, self._source_id
        # the true cylinder centre (the body origin is the base centre): the measure a demo's state uses
        centre = d.xpos[sid] + d.xmat[sid].reshape(3, 3)[:, 2] * (self._scene.containers["source"].height / 2)
        return {"counts": material_counts(self._model, d, self._scene), "source_centre": centre.copy(),
                "grasp": self._grasp.summary(), "n_material": self.n_material, "source": self.source,
                "target": self.target, "material": self.material,
                "source_xy": self._xy["source"], "target_xy": self._xy["target"]}

    def _is_success(self, truth: dict[str, Any]) -> bool:
        from lfd.eval.metrics import is_success

        return is_success(truth["counts"]["target"], self.n_material)

    def close(self) -> None:
        if getattr(self, "_renderer", None) is not None:
            self._renderer.close()
            self._renderer = None
        super().close()
