"""`lfd/Mobile-v0`: seed 002's task on lfd's mobile manipulator in the 4 x 3 m testbed: bring a block
of the requested class from the material repository into the deposition zone.

    import lfd.envs
    env = lfd.envs.make("mobile", n_blocks=3)
    obs, info = env.reset(seed=0)            # options={"start": (x, y, yaw)}: the robot there (tests)
    env.unwrapped.task_description          # "move the red cube from the material repository to ..."
    obs, reward, terminated, truncated, info = env.step(np.zeros(7))

Action (7,): waist, shoulder, elbow, wrist position targets (rad), each finger's opening (m, 0 to
`finger_open`), left and right wheel speeds (rad/s), held for one control step (0.1 s).
Observation: `pixels/head` (S, S, 3) uint8 and `depth/head` (S, S) float32 metres (0 = no return,
the depth sensor's noise model of the pour, `depth_noise`, with the head camera's
minimum range HEAD_MIN_RANGE), `agent_pos` (8,): the 4 arm joints,
2 fingers and 2 wheel speeds as the encoders report them, `camera/head`: K and dist from a
checkerboard calibration of the camera (lfd.sim.calibration's procedure) and `base_from_camera`
from the robot's description (its camera mount).  No pose of the robot in the world: it has no
localisation (seed 002, section 4.4); `info` carries the truth for scoring only.

The requested class: `block` (the repository then holds one, as in the seed's red-cube runs), or
drawn by the seed from the classes there.

Success (the seed's): a block of the requested class rests on the floor inside the deposition
zone (in any pose, RESTING) and the gripper has let it go.  `terminated` when it does; `truncated` at `max_episode_steps`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from lfd.envs import spec as S

ACTION_NAMES = ("waist", "shoulder", "elbow", "wrist", "fingers", "wheel_left", "wheel_right")
STATE_NAMES = ("waist", "shoulder", "elbow", "wrist", "finger_left", "finger_right", "wheel_left", "wheel_right")
CAMERA = "head"
# A block rests on the floor when its body origin (the bottom of a lying block) is below this: a
# 10 cm bar held across its diameter swings to hang from the fingers and may be set down on its
# end (origin 5 cm up); carried, a block is 15 cm or more up.
RESTING = 0.06
CONTROL_DT = 0.1                    # s per action; 50 physics steps of 2 ms


# The head camera's nearest depth: a D435-class stereo camera streaming ~420 px has a min-Z of
# ~0.105 m (0.2 m at full resolution, the pour's default), so a block in the gripper's reach
# (~0.16 m ahead of the camera) still has depth.
HEAD_MIN_RANGE = 0.105
SENSOR_PX = 832                     # the head camera's native square side: calibrated there, streamed binned


@functools.cache
def head_calibration(size: int, seed: int = 0) -> dict[str, np.ndarray]:
    """K and dist of the head camera streaming `size` px, from checkerboard views at its native
    SENSOR_PX (the camera's optics do not depend on where it is mounted, so the checkerboard
    scene's camera stands in for it), then scaled to `size` as a binned stream is."""
    from lfd.calibration.checkerboard import find_corners
    from lfd.calibration.solve import intrinsics_from_views
    from lfd.sim.calibration import INTRINSIC_BOARD, CameraCalibration, intrinsic_views
    from lfd.sim.camera import CameraConfig
    from lfd.sim.mobile_robot import ROBOT

    cam = CameraConfig(width=SENSOR_PX, height=SENSOR_PX, fovy_deg=ROBOT.camera_fovy_deg)
    corners = [c for c in (find_corners(im, INTRINSIC_BOARD) for im in intrinsic_views(cam, 15, seed)) if c is not None]
    K, dist, rms = intrinsics_from_views(corners, INTRINSIC_BOARD, (SENSOR_PX, SENSOR_PX))
    cal = CameraCalibration(np.asarray(K, float), np.asarray(dist, float).reshape(5), np.eye(4), rms, (len(corners), 0))
    cal = cal.at_resolution((SENSOR_PX, SENSOR_PX), (size, size))
    return {"K": cal.K, "dist": cal.dist}


class MobileEnv(gym.Env):
    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": round(1 / CONTROL_DT)}
    task: ClassVar[str] = "mobile"
    state_names: ClassVar[tuple[str, ...]] = STATE_NAMES
    action_names: ClassVar[tuple[str, ...]] = ACTION_NAMES

    def __init__(self, *, n_blocks: int = 3, camera_size: int = 416, depth_noise: str | None = "default",
                 max_episode_steps: int = 1800, camera_every: int = 1, render_mode: str | None = "rgb_array",
                 block: str | None = None) -> None:
        from lfd.sim.depth_noise import load_depth_noise
        from lfd.sim.mobile_robot import ROBOT

        if not 1 <= n_blocks <= 6:
            raise ValueError(f"n_blocks={n_blocks}: the repository holds 1-6 blocks")
        if max_episode_steps < 1 or camera_every < 0:
            raise ValueError(f"max_episode_steps {max_episode_steps} must be >= 1, camera_every {camera_every} >= 0")
        from lfd.sim.objects import BLOCKS5

        if block is not None and block not in BLOCKS5:
            raise ValueError(f"block {block!r}: choose one of {', '.join(BLOCKS5)}")
        self.n_blocks, self.size, self.render_mode, self.block = int(n_blocks), int(camera_size), render_mode, block
        self._max_episode_steps, self.camera_every = int(max_episode_steps), int(camera_every)
        self.noise = load_depth_noise(depth_noise)
        if str(depth_noise) == "default":          # the head camera's own minimum range (HEAD_MIN_RANGE)
            self.noise = dataclasses.replace(self.noise, min_range_m=HEAD_MIN_RANGE)
        self.robot = dataclasses.replace(ROBOT, camera_size=self.size)
        self.env_info = S.EnvInfo(self.task, CONTROL_DT, (CAMERA,), (0.0, 0.0, 0.0), (0.0, -0.9, 0.6, 1.6),
                                  robot="lfd_mobile", depth=True)
        hi = np.array([2.8, 1.6, 1.5, 2.0, self.robot.finger_open, self.robot.wheel_max, self.robot.wheel_max])
        lo = np.array([-2.8, -1.8, -1.6, -1.8, 0.0, -self.robot.wheel_max, -self.robot.wheel_max])
        self.action_space = gym.spaces.Box(lo, hi, dtype=np.float64)
        box = lambda shape, lo=-np.inf, hi=np.inf, dt=np.float64: gym.spaces.Box(lo, hi, shape, dt)  # noqa: E731
        self.observation_space = gym.spaces.Dict({
            S.PIXELS: gym.spaces.Dict({CAMERA: box((self.size, self.size, 3), 0, 255, np.uint8)}),
            S.DEPTH: gym.spaces.Dict({CAMERA: box((self.size, self.size), 0.0, np.inf, np.float32)}),
            S.AGENT_POS: box((len(STATE_NAMES),)),
            S.CAMERA: gym.spaces.Dict({CAMERA: gym.spaces.Dict({"K": box((3, 3)), "dist": box((5,)),
                                                                 "base_from_camera": box((4, 4))})})})
        self._model = self._data = self._renderer = self._arena = None
        self._cal: dict | None = None
        self._k, self.target_class, self.scene_seed = 0, "", 0

    @property
    def task_description(self) -> str:
        return f"move the {self.target_class.replace('_', ' ')} from the material repository to the deposition zone"

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        import mujoco

        from lfd.sim.arena import make_arena
        from lfd.sim.mobile_robot import base_from_camera
        from lfd.sim.render import CameraRenderer

        super().reset(seed=seed)
        self.scene_seed = int(seed) if seed is not None else int(self.np_random.integers(0, 2**31 - 1))
        start = (options or {}).get("start")
        self._arena = make_arena(self.scene_seed, n_blocks=self.n_blocks, robot=self.robot, block=self.block,
                                 start=None if start is None else tuple(float(v) for v in start))
        classes = sorted(set(self._arena.blocks.values()))
        self.target_class = self.block or classes[int(np.random.default_rng([self.scene_seed, 7]).integers(len(classes)))]
        self._model = self._arena.compile()
        self._data = mujoco.MjData(self._model)
        self._ids()
        self._data.ctrl[self._act[:4]] = self.env_info.home_q
        for _ in range(250):                                   # 0.5 s: the blocks and the robot settle
            mujoco.mj_step(self._model, self._data)
        if self._renderer is not None:            # a renderer is bound to its model: each scene gets its own
            self._renderer.close()
        self._renderer = CameraRenderer(self._model, "robot/" + CAMERA, self.size, self.size)
        if self._cal is None:
            self._cal = {**{k: v.copy() for k, v in head_calibration(self.size).items()},
                         "base_from_camera": base_from_camera(self.robot)}
        self._k = 0
        self._frames = self._render()
        return self._obs(), self._info()

    def _ids(self) -> None:
        import mujoco

        m = self._model
        act = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "robot/" + n)  # noqa: E731
        self._act = np.array([act(n) for n in ("waist", "shoulder", "elbow", "wrist", "finger_left", "finger_right",
                                               "wheel_left", "wheel_right")])
        joints = [m.joint("robot/" + n) for n in STATE_NAMES]
        self._qpos_adr = np.array([j.qposadr[0] for j in joints[:6]])
        self._qvel_adr = np.array([j.dofadr[0] for j in joints[6:]])

    def step(self, action):
        import mujoco

        if self._data is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, np.float64).reshape(len(ACTION_NAMES))
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action {a.tolist()} is not finite")
        a = np.clip(a, self.action_space.low, self.action_space.high)
        self._data.ctrl[self._act] = np.r_[a[:5], a[4], a[5:]]       # both fingers open alike
        for _ in range(round(CONTROL_DT / self._model.opt.timestep)):
            mujoco.mj_step(self._model, self._data)
        self._k += 1
        if self.camera_every and self._k % self.camera_every == 0:
            self._frames = self._render()
        info = self._info()
        return self._obs(), float(info["is_success"]), bool(info["is_success"]), self._k >= self._max_episode_steps, info

    def _render(self) -> dict:
        rgb, depth = self._renderer.rgb(self._data), self._renderer.depth(self._data)
        if self.noise is not None:
            depth = self.noise.apply(depth, rgb, fx=float(self.robot.K[0, 0]),
                                     rng=np.random.default_rng([self.scene_seed, self._k]))
        return {S.PIXELS: {CAMERA: rgb}, S.DEPTH: {CAMERA: depth}}

    def _obs(self) -> dict:
        d = self._data
        return {S.PIXELS: {CAMERA: self._frames[S.PIXELS][CAMERA].copy()},
                S.DEPTH: {CAMERA: self._frames[S.DEPTH][CAMERA].copy()},
                S.AGENT_POS: np.r_[d.qpos[self._qpos_adr], d.qvel[self._qvel_adr]].astype(np.float64),
                S.CAMERA: {CAMERA: {k: v.copy() for k, v in self._cal.items()}}}

    def _truth(self) -> dict[str, Any]:
        d = self._data
        base = d.body("robot/base")
        blocks = {name: {"class": cls, "xyz": d.body(name).xpos.tolist()} for name, cls in self._arena.blocks.items()}
        return {"robot_xy_yaw": [float(base.xpos[0]), float(base.xpos[1]), float(math.atan2(base.xmat[3], base.xmat[0]))],
                "blocks": blocks, "target_class": self.target_class}

    def _is_success(self, truth: dict) -> bool:
        from lfd.sim.arena import DEPOSITION

        zone = self._arena.zones[DEPOSITION]
        released = float(self._data.qpos[self._qpos_adr[4]]) > 0.5 * self.robot.finger_open
        return released and any(b["class"] == self.target_class and zone.contains(b["xyz"][:2]) and b["xyz"][2] < RESTING
                                for b in truth["blocks"].values())

    def _info(self) -> dict:
        truth = self._truth()
        return {"is_success": bool(self._is_success(truth)), "step": self._k, "scene_seed": self.scene_seed,
                "task": self.task, **truth}

    def render(self):
        return self._frames[S.PIXELS][CAMERA].copy() if self._data is not None else None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
        self._model = self._data = self._renderer = None
