"""End-effector poses and their interpolation: the plan format policies hand to a controller.

    import numpy as np
    from lfd.policies.poses import Pose, interpolate
    path = interpolate(Pose(np.zeros(3), np.eye(3)), Pose(np.array([0.1, 0, 0]), np.eye(3)), 30)

Frames: world, metres; `rot` is a 3x3 world-from-tool rotation (tool z = approach, y = finger axis).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd.geometry.trajectory import min_jerk


@dataclass(frozen=True)
class Pose:
    pos: np.ndarray    # (3,) world
    rot: np.ndarray    # (3, 3) world-from-tool

    def compose(self, other: "Pose") -> "Pose":
        """self * other: `other` given in this pose's frame."""
        return Pose(self.pos + self.rot @ other.pos, self.rot @ other.rot)


def interpolate(a: Pose, b: Pose, n: int) -> list[Pose]:
    """n >= 2 poses from a to b, both included: straight line, slerp, minimum-jerk timing."""
    from scipy.spatial.transform import Rotation, Slerp

    s = min_jerk(np.linspace(0.0, 1.0, max(n, 2)))   # progress 0 -> 1, both ends included
    slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([a.rot, b.rot])))
    return [Pose(a.pos + si * (b.pos - a.pos), R) for si, R in zip(s, slerp(s).as_matrix())]
