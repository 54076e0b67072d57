"""One policy protocol and one registry for every task: planners, baselines and learned policies.

    from lfd.policies import POLICIES, PolicyOptions, make_policy
    policy = make_policy("replay", env.unwrapped.env_info, PolicyOptions(datasets=("outputs/pour/ds_beads",)))
    policy.reset(obs, env.unwrapped.task_description)
    while (action := policy.act(obs)) is not None:
        obs, reward, terminated, truncated, info = env.step(action)

A policy sees observations (`lfd.envs.spec`: camera frames, joint encoders, the calibrated camera)
and the task text; never the simulator.  `act` returns the next action, or None once it has
finished (or given up); a planner may plan in `reset` and then stream its plan.  `report()` is
the policy's own account (what it saw, what it chose), which an evaluation may use to say *why* a
trial failed, never whether it succeeded.  `marks()` are what it wants drawn in the trial's
rerun recording (lfd.viz.marks).  `camera_every` is how often it needs a camera frame (control
steps per frame; 0: once, at reset), which the runner passes to the environment.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from lfd.envs.spec import EnvInfo
from lfd.errors import LfdUserError
from lfd.registry import Registry


class Policy(Protocol):
    camera_every: int

    def reset(self, obs: dict, task: str) -> None: ...

    def act(self, obs: dict) -> np.ndarray | None: ...

    def report(self) -> object: ...

    def marks(self) -> list: ...


@dataclass(frozen=True)
class PolicyOptions:
    """What a policy is built from; each entry uses the fields it needs and names the flag it lacks."""
    datasets: tuple[Path, ...] = ()     # pour: LeRobot dataset roots of demos (replay: the first; dinobot: all)
    episode: int = 0                    # the demo episode of each dataset
    prompt_model: Path | None = None    # pick: folders of `lfd train prompt|detector|cvrzs`; None: embedded
    detector: Path | None = None
    cvrzs: Path | None = None
    checkpoint: Path | None = None      # lerobot: a `pretrained_model` folder of lerobot-train
    device: str = "cpu"
    hand_yaw: int = 0                   # pour planners: +1 or -1 keeps that hand yaw in every scene; 0: either
    depth: str = "rgbd"                 # mobile: depth at the blocks from the RGB-D camera or "mono" (a network)
    depth_model: Path | None = None     # mobile, mono: a folder of `lfd train depth`; None: embedded
    arm: str = "closed"                 # mobile: "open" (the seed's fixed arm poses) or "closed" (aimed by depth)
    rim_side: int = 0                   # pour planners: +1 or -1 keeps that side of the rim in every scene; 0: either

    def need(self, field: str, flag: str, why: str):
        value = getattr(self, field)
        if value in (None, ()):
            raise LfdUserError(f"{flag} is required: {why}")
        return value


@dataclass(frozen=True)
class PolicyEntry:
    name: str
    tasks: tuple[str, ...]
    summary: str
    make: Callable[[EnvInfo, PolicyOptions], Policy]


POLICIES: Registry[PolicyEntry] = Registry("policy")


def register_policy(name: str, tasks: tuple[str, ...], summary: str):
    """Decorator: register a factory `make(env_info, options) -> Policy` under `name`."""
    def deco(make):
        POLICIES.register(name)(PolicyEntry(name, tuple(tasks), summary, make))
        return make
    return deco


def make_policy(name: str, env_info: EnvInfo, options: PolicyOptions | None = None) -> Policy:
    entry = POLICIES.get(name)
    if env_info.task not in entry.tasks:
        raise LfdUserError(f"policy '{name}' does not do task '{env_info.task}' (it does: {', '.join(entry.tasks)}); "
                           f"choose one of: {', '.join(n for n in POLICIES.names() if env_info.task in POLICIES.get(n).tasks)}")
    return entry.make(env_info, options or PolicyOptions())


def policies_for(task: str) -> list[str]:
    return [n for n in POLICIES.names() if task in POLICIES.get(n).tasks]
