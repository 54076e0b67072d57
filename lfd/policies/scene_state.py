"""What a state-based policy knows of the scene: the containers lfd's perception sees in the first
live frame, in the roles of the human demo, and the time since the episode began
(`observation.environment_state`).

    from lfd.policies.scene_state import POUR_SCENE_NAMES, pour_scene_state, with_clock
    scene = pour_scene_state(obs, demo)      # (10,) float32: source x y z r h, target x y z r h
    state = with_clock(scene, step, dt)      # (11,): ... and time_s = step * dt

The same functions fill rollout datasets (`lfd dataset rollouts --env-state`) and feed a trained
checkpoint at evaluation, so train and test see one definition.  They read the calibrated camera
and the RGB-D frame of the observation, never the simulator's truth; containers not seen are
zeros (such a rollout fails and `--only-successful` drops it).

Why the clock: the demonstrator's plan is indexed by time.  A policy of the joints and the
containers alone stalled in closed loop (eval/README.md, "Learned policies"): the joint targets
lead the measured joints by the controller's lag, and a policy that under-predicts that lead moves
slower than its data and closes the gripper short of the grasp.  The robot's own clock is
something every real robot has.  Checkpoints trained on the 10 values without it keep working
(`LeRobotPolicy.scene_width`).
"""

from __future__ import annotations

import numpy as np

from lfd.envs import spec as S

CONTAINER_NAMES = [f"{role}_{k}" for role in ("source", "target") for k in ("x", "y", "z", "radius", "height")]
POUR_SCENE_NAMES = [*CONTAINER_NAMES, "time_s"]
POUR_CAMERA = "front"


def pour_scene_state(obs: dict, demo) -> np.ndarray:
    """(10,) the perceived source and target cylinders (centre, radius, height; world frame, m),
    roles matched to the demo's containers by size (`match_roles`)."""
    from lfd.policies.pour import match_roles, observe

    live = observe(obs[S.PIXELS][POUR_CAMERA], obs[S.DEPTH][POUR_CAMERA], S.camera_from_obs(obs, POUR_CAMERA))
    try:
        source, target = match_roles(live, demo)
    except ValueError:
        return np.zeros(len(CONTAINER_NAMES), np.float32)
    return np.array([*source.center, source.radius, source.height, *target.center, target.radius, target.height],
                    np.float32)


def with_clock(scene: np.ndarray, step: int, dt: float, width: int = len(POUR_SCENE_NAMES)) -> np.ndarray:
    """The environment state of step `step` (0 at reset): the containers and, when `width` has room
    for it, the seconds since the episode began."""
    if width == len(CONTAINER_NAMES):
        return scene
    if width != len(POUR_SCENE_NAMES):
        raise ValueError(f"environment_state of {width} values: expected {len(CONTAINER_NAMES)} "
                         f"({', '.join(CONTAINER_NAMES)}) or {len(POUR_SCENE_NAMES)} (and time_s)")
    return np.append(scene, np.float32(step * dt)).astype(np.float32)
