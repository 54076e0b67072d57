"""The contract between lfd's environments and its policies: observation keys, the action layout
and the public facts of an environment (`EnvInfo`).  No heavy imports: policies import this
module, never an environment.

    from lfd.envs.spec import ACTION_NAMES, EnvInfo, camera_from_obs
    info = env.unwrapped.env_info                # an EnvInfo: task, control_dt, cameras, robot base
    cam = camera_from_obs(obs, "front")          # the calibrated camera, a lfd.geometry.camera.Camera

Observation (a dict of numpy arrays only; nothing in it is the simulator's truth):
- `pixels/<camera>`: (H, W, 3) uint8 RGB, the latest camera frame;
- `depth/<camera>`: (H, W) float32 metres, 0 = no return (RGB-D tasks only);
- `agent_pos`: (9,) float64, the Panda's 7 arm joints (rad) and 2 finger joints (m), as its
  encoders report them;
- `ee_pose`: (4, 4) float64, the tool-centre point in the world frame as the robot's controller
  reports it (forward kinematics of the last physics step);
- `camera/<camera>/{K, dist, world_from_camera, base_from_camera}`: the camera as a calibration
  procedure estimated it (`lfd.sim.calibration`), never the simulator's own camera.

Action: (8,) float64, joint position targets of the 7 arm joints (rad) and a gripper command in
[0, 1] (1 open, 0 closed), held for one control step (`EnvInfo.control_dt`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ARM_JOINTS = 7
ACTION_NAMES = tuple(f"joint{i}" for i in range(1, ARM_JOINTS + 1)) + ("gripper",)
STATE_NAMES = tuple(f"joint{i}" for i in range(1, ARM_JOINTS + 1)) + ("finger1", "finger2")
PIXELS, DEPTH, AGENT_POS, EE_POSE, CAMERA = "pixels", "depth", "agent_pos", "ee_pose", "camera"
CALIBRATION_KEYS = ("K", "dist", "world_from_camera", "base_from_camera")
GRIPPER_OPEN, GRIPPER_CLOSED = 1.0, 0.0


@dataclass(frozen=True)
class EnvInfo:
    """What a policy may know about an environment besides its observations: the robot (its own
    description, as a real robot's URDF gives it), where its base stands, the control rate."""
    task: str
    control_dt: float                       # seconds per action
    cameras: tuple[str, ...]
    robot_base: tuple[float, float, float]  # world position of the robot's base (its user knows it)
    home_q: tuple[float, ...]               # arm joints the environment commands at reset
    robot: str = "panda"
    depth: bool = False                     # whether observations carry `depth/<camera>`


def camera_from_obs(obs: dict, name: str):
    """The calibrated camera `name` of an observation, as a `lfd.geometry.camera.Camera`."""
    from lfd.geometry.camera import Camera

    c = obs[CAMERA][name]
    h, w = obs[PIXELS][name].shape[:2]
    return Camera(np.asarray(c["K"], float), int(w), int(h), world_from_camera=np.asarray(c["world_from_camera"], float),
                  dist=np.asarray(c["dist"], float))


def calibration_arrays(K: np.ndarray, dist: np.ndarray, world_from_camera: np.ndarray,
                       base_from_camera: np.ndarray) -> dict[str, np.ndarray]:
    """One camera's calibration as the observation carries it (float64 arrays)."""
    return {"K": np.asarray(K, np.float64), "dist": np.asarray(dist, np.float64).reshape(5),
            "world_from_camera": np.asarray(world_from_camera, np.float64),
            "base_from_camera": np.asarray(base_from_camera, np.float64)}
