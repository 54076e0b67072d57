"""Gymnasium environments of lfd's simulated tasks, registered as `lfd/<Task>-v0`.

    import gymnasium as gym
    import lfd.envs  # noqa: F401
    env = gym.make("lfd/Pour-v0")          # or lfd/Pick-v0, lfd/Mobile-v0; kwargs: see each task module
    lfd.envs.ENVS.names()                  # ['mobile', 'pick', 'pour']

LeRobot: `lfd.envs.lerobot` registers `--env.type=lfd` (`--env.task=pour|pick`) for lerobot-eval,
found with `--env.discover_packages_path=lfd.envs`.  Keys, action layout: `lfd.envs.spec`.
"""

from __future__ import annotations

import gymnasium as gym

from lfd.registry import Registry

ENVS: Registry[str] = Registry("task")   # task -> gymnasium id
ENTRY_POINTS = {"pour": "lfd.envs.pour:PourEnv", "pick": "lfd.envs.pick:PickEnv", "mobile": "lfd.envs.mobile:MobileEnv"}

for _task, _entry in ENTRY_POINTS.items():
    _id = f"lfd/{_task.capitalize()}-v0"
    ENVS.register(_task)(_id)
    if _id not in gym.registry:
        gym.register(id=_id, entry_point=_entry, disable_env_checker=True)


def make(task: str, **kwargs) -> gym.Env:
    """`gym.make` of a task by its lfd name (`pour`, `pick`)."""
    return gym.make(ENVS.get(task), **kwargs)
