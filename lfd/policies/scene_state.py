"""What a state-based policy knows of the scene: the containers lfd's perception sees in the first
live frame, in the roles of the human demo (`observation.environment_state`).

    from lfd.policies.scene_state import POUR_SCENE_NAMES, pour_scene_state
    state = pour_scene_state(obs, demo)      # (10,) float32: source x y z r h, target x y z r h

The same function fills rollout datasets (`lfd dataset rollouts --env-state`) and feeds a trained
checkpoint at evaluation, so train and test see one definition.  It reads the calibrated camera
and the RGB-D frame of the observation, never the simulator's truth; containers not seen are
zeros (such a rollout fails and `--only-successful` drops it).
"""

from __future__ import annotations

import numpy as np

from lfd.envs import spec as S

POUR_SCENE_NAMES = [f"{role}_{k}" for role in ("source", "target") for k in ("x", "y", "z", "radius", "height")]
POUR_CAMERA = "front"


def pour_scene_state(obs: dict, demo) -> np.ndarray:
    """(10,) the perceived source and target cylinders (centre, radius, height; world frame, m),
    roles matched to the demo's containers by size (`match_roles`)."""
    from lfd.policies.pour import match_roles, observe

    live = observe(obs[S.PIXELS][POUR_CAMERA], obs[S.DEPTH][POUR_CAMERA], S.camera_from_obs(obs, POUR_CAMERA))
    try:
        source, target = match_roles(live, demo)
    except ValueError:
        return np.zeros(len(POUR_SCENE_NAMES), np.float32)
    return np.array([*source.center, source.radius, source.height, *target.center, target.radius, target.height],
                    np.float32)
