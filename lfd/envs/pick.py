"""`lfd/Pick-v0`: the Panda picks the object a prompt names from a mat and drops it into a bin
(one-shot grasping, seed 003).

    import gymnasium as gym, lfd.envs  # noqa: F401
    env = gym.make("lfd/Pick-v0")
    obs, info = env.reset(seed=0, options={"target": "pen"})
    env.unwrapped.task_description     # e.g. "take the pen": the prompt
    obs["pixels"]["top"]               # (480, 640, 3) top camera

Scene of a seed: the target and `n_objects - 1` others of the nine one-shot objects at seeded,
non-overlapping poses on the mat (lfd.sim.scenes.pick.random_placements), settled for 0.5 s with
the arm at home and the gripper open; the bin beside the mat, outside the camera's view.  The
target is `options["target"]`, else the env's `target`, else drawn from the seed.  The prompt is
one of six phrasings, chosen by the seed, or `options["prompt"]` (e.g. a spoken command's transcript,
"" when nothing was heard).  Control: 100 Hz (5 physics steps of 2 ms).  The top
camera is calibrated once (kept in the lfd cache) as a user would (checkerboard intrinsics, then hand-eye with
the Panda holding a board: lfd.sim.calibration.calibrate); the observation carries that estimate.
Success (`info["is_success"]`): the target rests inside the bin.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from lfd.envs import spec as S
from lfd.envs.base import PandaEnv

CAMERA = "top"
SETTLE_S = 0.5          # objects settle before the first frame
# N on the tendon when closed: 5 N (+ the servo's 200 N/m) holds the 80 g screwdriver ten times
# over at friction 0.9, and spreads the fingers' travel over 60 % of the grip ramp, so they close
# at ~0.1 m/s and do not tunnel through a 4 mm screw shaft
GRIP_FORCE = 5.0
PROMPTS = ("please pick up the {x}", "take the {x}", "grab the {x}", "robot, put the {x} in the bin",
           "can you get the {x}", "pick the {x}")


def prompt_for(target: str, seed: int) -> str:
    """The prompt of a trial: one of PROMPTS by the seed, with the object's spoken name."""
    from lfd.models.prompt import phrase

    return PROMPTS[seed % len(PROMPTS)].format(x=phrase(target))


@functools.cache
def trial_model():
    """One compiled model for every trial: all nine objects, parked off the table until placed.

    Compiling the Panda into a scene costs seconds; placing objects is writing their free joints.
    """
    import mujoco

    from lfd.sim.objects import ONESHOT9
    from lfd.sim.scenes.pick import make_pick_scene
    from lfd.sim.robots import attach_panda
    from lfd.sim.scenes import SceneConfig
    from lfd.sim.scenes.workspace import PARK, Placement

    parked = [Placement(n, (PARK[0] + 0.5 * i, PARK[1])) for i, n in enumerate(ONESHOT9)]
    scene = make_pick_scene(parked, SceneConfig())
    spec = mujoco.MjSpec.from_string(scene.xml)
    attach_panda(spec, scene.robot_base)
    # the Franka's own controller compensates the arm's weight; without it the position servos
    # sag ~1 mm at the table and the fingers, closing 1-2 mm above it, drag on its surface
    for body in spec.bodies:
        if body.name.startswith("panda/"):
            body.gravcomp = 1.0
    return spec.compile()


@functools.cache
def calibration(seed: int = 0):
    """The top camera as calibrated (lfd.sim.calibration.calibrate_cached), once per seed."""
    from lfd.sim.calibration import calibrate_cached
    from lfd.sim.scenes.workspace import top_camera

    return calibrate_cached(top_camera(), seed=seed)


class PickEnv(PandaEnv):
    task = "pick"

    def __init__(self, target: str | None = None, n_objects: int = 4, calib_seed: int = 0,
                 max_episode_steps: int = 2000, camera_every: int = 1, render_mode: str | None = "rgb_array") -> None:
        from lfd.sim.objects import ONESHOT9
        from lfd.sim.scenes.workspace import top_camera

        if target is not None and target not in ONESHOT9:
            raise ValueError(f"target {target!r}: choose one of {', '.join(ONESHOT9)}")
        if not 1 <= n_objects <= len(ONESHOT9):
            raise ValueError(f"n_objects {n_objects}: must lie in 1..{len(ONESHOT9)}")
        self.target, self.n_objects, self.calib_seed = target, int(n_objects), int(calib_seed)
        cam = top_camera()
        super().__init__(cameras={CAMERA: (cam.width, cam.height)}, substeps=5, max_episode_steps=max_episode_steps,
                         camera_every=camera_every, render_mode=render_mode)
        self._renderer = None
        self._prompt = ""

    @property
    def task_description(self) -> str:
        return self._prompt

    def _choose_target(self, seed: int, options: dict) -> str:
        from lfd.sim.objects import ONESHOT9

        target = options.get("target", self.target)
        if target is None:
            return ONESHOT9[int(np.random.default_rng([seed, 1]).integers(len(ONESHOT9)))]
        if target not in ONESHOT9:
            raise ValueError(f"options['target'] {target!r}: choose one of {', '.join(ONESHOT9)}")
        return target

    def _build(self, seed: int, options: dict) -> None:
        import mujoco

        from lfd.sim.panda import PandaController
        from lfd.sim.scenes import TABLE_HEIGHT
        from lfd.sim.scenes.pick import random_placements

        target = self._choose_target(seed, options)
        placements = random_placements(np.random.default_rng(seed), target, self.n_objects)
        model = trial_model()
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, 0)
        for p in placements:
            adr = model.jnt_qposadr[model.body(p.name).jntadr[0]]
            data.qpos[adr:adr + 7] = (p.xy[0], p.xy[1], TABLE_HEIGHT, math.cos(p.yaw / 2), 0.0, 0.0, math.sin(p.yaw / 2))
        mujoco.mj_forward(model, data)
        ctl = PandaController(model, data, grip_force=GRIP_FORCE)
        ctl.command(ctl.q, 1.0)
        for _ in range(int(SETTLE_S / model.opt.timestep)):
            mujoco.mj_step(model, data)
        self._model, self._data, self._ctl = model, data, ctl
        self._placements, self._target = tuple(placements), target
        self._target_id = model.body(target).id
        self._prompt = str(options["prompt"]) if "prompt" in options else prompt_for(target, seed)
        if self._renderer is None:
            from lfd.sim.render import CameraRenderer
            from lfd.sim.scenes.workspace import TOP_CAMERA

            (w, h), = self.cameras.values()
            self._renderer = CameraRenderer(model, TOP_CAMERA, w, h)

    def _render(self) -> dict:
        return {S.PIXELS: {CAMERA: self._renderer.rgb(self._data)}}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = super().reset(seed=seed, options=options)
        info["object_mask"] = self._object_mask()   # truth at the first frame: which object each pixel shows
        return obs, info

    def _object_mask(self) -> np.ndarray:
        """(H, W) int16: the index in `info["objects"]` of the object each top-camera pixel shows, -1 none."""
        seg = self._renderer.segmentation(self._data)
        out = np.full(seg.shape, -1, np.int16)
        for i, p in enumerate(self._placements):
            out[np.isin(seg, np.flatnonzero(self._model.geom_bodyid == self._model.body(p.name).id))] = i
        return out

    def _calibration(self) -> dict:
        c = calibration(self.calib_seed)
        return {CAMERA: S.calibration_arrays(c.K, c.dist, c.world_from_camera, c.base_from_camera)}

    def _truth(self) -> dict[str, Any]:
        return {"target": self._target, "prompt": self._prompt, "target_pos": self._data.xpos[self._target_id].copy(),
                "objects": [p.name for p in self._placements],
                "placements": [(p.name, float(p.xy[0]), float(p.xy[1]), float(p.yaw)) for p in self._placements]}

    def _is_success(self, truth: dict[str, Any]) -> bool:
        from lfd.sim.scenes.pick import in_bin

        return in_bin(truth["target_pos"])

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()
