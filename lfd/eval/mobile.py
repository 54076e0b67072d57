"""The mobile task's part of the trial runner (seed 002): what happened to the requested block, and
why a trial failed, from the simulator's truth in `info` (scoring only).

    from lfd.eval.runner import TASKS
    hooks = TASKS.get("mobile")          # its meter: lifted, carried, placed, the robot's path

Reasons: "ok"; "not picked" (no block of the class ever left the floor); "dropped" (one was lifted
but lies outside the deposition zone); "still held" (in or over the zone, the gripper not
opened); each with the seed's failure mode in brackets from the FSM's final state in the
policy's report (`state`): navigation (a tag not reached), detection (the block not found or
lost), depth (the arm went for the block and lifted nothing: it was not where its depth put it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfd.envs.mobile import RESTING
from lfd.eval.runner import TASKS, TaskHooks

NOT_PICKED = {"NAV_REPOSITORY": "navigation: the repository's tag not reached",
              "NAV_BLOCK": "detection: the block not found or lost"}    # else the arm went for it: depth
LIFTED = 0.03            # metres above the floor: the block is off the ground (the blocks stand 4-5 cm)


@dataclass
class MobileMetrics:
    target_class: str
    lifted: bool
    final_xy: list
    zone_distance_m: float       # from the requested block nearest the zone to the zone's centre
    path_m: float                # the robot's base travelled


class MobileMeter:
    def __init__(self, info: dict) -> None:
        self.target = info["target_class"]
        self.names = [n for n, b in info["blocks"].items() if b["class"] == self.target]
        self.lifted, self.path, self.last = False, 0.0, np.array(info["robot_xy_yaw"][:2])
        self.trace: list[list[float]] = []

    def step(self, info: dict, obs: dict) -> None:
        self.lifted |= any(info["blocks"][n]["xyz"][2] > LIFTED for n in self.names)
        xy = np.array(info["robot_xy_yaw"][:2])
        self.path += float(np.linalg.norm(xy - self.last))
        self.last = xy

    def log(self, info: dict) -> tuple[dict, dict]:
        self.trace.append([*self.last, 0.0])
        return {"path_m": self.path}, {"blocks": np.array([info["blocks"][n]["xyz"] for n in self.names]),
                                       "base_path": np.array(self.trace)}     # the base's path so far, a top view

    def finish(self, info: dict, report) -> tuple[bool, str, MobileMetrics]:
        from lfd.sim.arena import DEPOSITION, testbed_zones

        zone = testbed_zones()[DEPOSITION]
        near = min(self.names, key=lambda n: math.dist(info["blocks"][n]["xyz"][:2], zone.centre))
        xyz = info["blocks"][near]["xyz"]
        m = MobileMetrics(self.target, self.lifted, [round(v, 4) for v in xyz[:2]],
                          round(math.dist(xyz[:2], zone.centre), 4), round(self.path, 3))
        if info["is_success"]:
            return True, "ok", m
        state = getattr(report, "state", None)          # None: a policy that does not report its FSM
        if not self.lifted:
            if state is None:
                return False, "not picked", m
            return False, "not picked (" + NOT_PICKED.get(state, "depth: the arm closed beside the block") + ")", m
        what = "still held" if zone.contains(xyz[:2]) or xyz[2] > RESTING else "dropped"
        return False, what + (" (navigation: the deposition's tag not reached)" if state == "NAV_DEPOSITION" else ""), m


TASKS.register("mobile")(TaskHooks("mobile", MobileMeter, log_every=2))
