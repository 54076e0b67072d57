"""The base of lfd's gymnasium environments: a Franka Panda at the table, driven by joint targets.

    import gymnasium as gym
    import lfd.envs  # noqa: F401  registers lfd/Pour-v0 and lfd/Pick-v0
    env = gym.make("lfd/Pour-v0", width=320, height=240)
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

A task is a subclass that builds its scene in `_build` and says what success is; the base owns
seeding, stepping, rendering and the observation (keys and meaning: `lfd.envs.spec`).

Determinism: `reset(seed=s)` builds the scene of seed s; `reset()` without a seed (gymnasium's
vector autoreset) draws the next scene seed from the env's generator, which `reset(seed=s)` seeded,
so a vector env given its seeds once replays the same scenes and trajectories, byte for byte.

Cameras: `camera_every` is the control steps per camera frame (1: every step, as lerobot
policies expect; 0: one frame at reset, for planners that look once).  In between, `pixels`
hold the latest frame, as a camera slower than the control loop would.

Truth: `info` carries what the simulator knows (for measurement: the runner and its task
modules); observations carry only what a robot's own sensors and calibration give.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from lfd.envs import spec as S


class PandaEnv(gym.Env):
    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 30}
    task: ClassVar[str] = ""
    timestep: ClassVar[float] = 0.002    # MuJoCo's step, s (every lfd scene)
    state_names: ClassVar[tuple[str, ...]] = S.STATE_NAMES     # agent_pos's entries
    action_names: ClassVar[tuple[str, ...]] = S.ACTION_NAMES

    def __init__(self, *, cameras: dict[str, tuple[int, int]], substeps: int, max_episode_steps: int,
                 camera_every: int = 1, depth: bool = False, render_mode: str | None = "rgb_array") -> None:
        from lfd.sim.robots import PANDA_HOME
        from lfd.sim.scenes import ROBOT_BASE

        if substeps < 1 or max_episode_steps < 1 or camera_every < 0:
            raise ValueError(f"substeps {substeps} and max_episode_steps {max_episode_steps} must be >= 1, "
                             f"camera_every {camera_every} >= 0")
        self.render_mode = render_mode
        self.substeps, self.camera_every, self._max_episode_steps = int(substeps), int(camera_every), int(max_episode_steps)
        self.cameras, self.depth = dict(cameras), bool(depth)
        self.env_info = S.EnvInfo(self.task, self.substeps * self.timestep, tuple(self.cameras),
                                  tuple(ROBOT_BASE), tuple(PANDA_HOME), depth=self.depth)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.env_info.control_dt)}
        self.action_space = self._action_space()
        self.observation_space = self._observation_space()
        self._model = self._data = self._ctl = None
        self._frames: dict[str, dict[str, np.ndarray]] = {}
        self._cal: dict | None = None           # the cameras' calibration arrays: estimated once
        self._k = 0

    # ---- what a task provides ------------------------------------------------------------------
    def _build(self, seed: int, options: dict) -> None:
        """Make the scene of `seed`: set self._model, self._data and self._ctl (a PandaController),
        the arm commanded at home and the world settled."""
        raise NotImplementedError

    def _render(self) -> dict[str, dict[str, np.ndarray]]:
        """{"pixels": {camera: rgb}, "depth": {camera: metres}} of the current state."""
        raise NotImplementedError

    def _calibration(self) -> dict[str, dict[str, np.ndarray]]:
        """{camera: calibration arrays} as estimated (spec.calibration_arrays); asked once per env."""
        raise NotImplementedError

    def _truth(self) -> dict[str, Any]:
        """The simulator's measurements for `info` (scoring only)."""
        return {}

    def _is_success(self, truth: dict[str, Any]) -> bool:
        """Success as the task's paper defines it, judged on this state's `_truth()`."""
        raise NotImplementedError

    def _after_step(self, action: np.ndarray) -> None:
        """Called once a control step, after its physics steps (a task's own bookkeeping, e.g. what
        the hand holds)."""

    @property
    def task_description(self) -> str:
        raise NotImplementedError

    # ---- gymnasium -----------------------------------------------------------------------------
    def _action_space(self) -> gym.spaces.Box:
        """The arm's joint ranges (the Panda's description) and the gripper's [0, 1]."""
        from lfd.sim.panda import ARM_JOINTS
        from lfd.sim.robots import panda_model

        model = panda_model(self.env_info.robot_base)
        rng = np.array([model.joint(j).range for j in ARM_JOINTS])
        return gym.spaces.Box(np.r_[rng[:, 0], 0.0], np.r_[rng[:, 1], 1.0], dtype=np.float64)

    def _observation_space(self) -> gym.spaces.Dict:
        box = lambda shape, lo=-np.inf, hi=np.inf, dt=np.float64: gym.spaces.Box(lo, hi, shape, dt)  # noqa: E731
        cal = gym.spaces.Dict({"K": box((3, 3)), "dist": box((5,)), "world_from_camera": box((4, 4)),
                               "base_from_camera": box((4, 4))})
        space = {S.PIXELS: gym.spaces.Dict({c: box((h, w, 3), 0, 255, np.uint8) for c, (w, h) in self.cameras.items()}),
                 S.AGENT_POS: box((len(S.STATE_NAMES),)), S.EE_POSE: box((4, 4)),
                 S.CAMERA: gym.spaces.Dict({c: cal for c in self.cameras})}
        if self.depth:
            space[S.DEPTH] = gym.spaces.Dict({c: box((h, w), 0.0, np.inf, np.float32) for c, (w, h) in self.cameras.items()})
        return gym.spaces.Dict(space)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        scene_seed = int(seed) if seed is not None else int(self.np_random.integers(0, 2**31 - 1))
        self.scene_seed = scene_seed
        self._build(scene_seed, dict(options or {}))
        chain, model = self._ctl.chain, self._model
        self._agent_adr = np.r_[chain.qpos_adr, [model.joint(f"panda/finger_joint{i}").qposadr[0] for i in (1, 2)]]
        if self._cal is None:
            self._cal = self._calibration()
        self._k = 0
        self._frames = self._render()
        return self._obs(), self._info()

    def step(self, action):
        import mujoco

        if self._data is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, np.float64).reshape(len(S.ACTION_NAMES))
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action {a.tolist()} is not finite")
        self._ctl.command(a[:S.ARM_JOINTS], float(a[S.ARM_JOINTS]))
        for _ in range(self.substeps):
            mujoco.mj_step(self._model, self._data)
        self._after_step(a)
        self._k += 1
        if self.camera_every and self._k % self.camera_every == 0:
            self._frames = self._render()
        info = self._info()
        truncated = self._k >= self._max_episode_steps
        return self._obs(), float(info["is_success"]), False, truncated, info

    def render(self):
        return self._frames[S.PIXELS][next(iter(self.cameras))].copy() if self._frames else None

    def close(self) -> None:
        self._model = self._data = self._ctl = None

    # ---- assembled here ------------------------------------------------------------------------
    def _obs(self) -> dict:
        pos, rot = self._ctl.tcp()
        ee = np.eye(4)
        ee[:3, :3], ee[:3, 3] = rot, pos
        obs = {S.PIXELS: {c: v.copy() for c, v in self._frames[S.PIXELS].items()},
               S.AGENT_POS: self._data.qpos[self._agent_adr].astype(np.float64),
               S.EE_POSE: ee, S.CAMERA: {c: {k: v.copy() for k, v in cal.items()} for c, cal in self._cal.items()}}
        if self.depth:
            obs[S.DEPTH] = {c: v.copy() for c, v in self._frames[S.DEPTH].items()}
        return obs

    def _info(self) -> dict:
        truth = self._truth()
        return {"is_success": bool(self._is_success(truth)), "step": self._k, "scene_seed": self.scene_seed,
                "task": self.task, **truth}
