"""The mobile manipulator's arm: planar inverse kinematics of its shoulder-elbow-wrist chain and the
pick and place sequences of seed 002's open-loop arm (section 4.2: predetermined joint
configurations, the base's controller brings the block to them), plus the closed-loop variant that
aims at the block's position seen in depth.

    from lfd.policies.mobile_arm import ArmSequence, pick_sequence, arm_ik
    seq = pick_sequence(reach=0.22)            # waypoints: (joints, finger opening, seconds)
    q = arm_ik(0.22, -0.16)                    # shoulder, elbow, wrist (rad) for a top-down tip there

Frames: the arm's plane is the base's x-z plane through the waist axis; `reach` is metres forward
of the waist axis, heights are metres relative to the shoulder joint.  Joint angles are
rotations about the base's +y (positive tips the arm forward and down); the gripper points
straight down when shoulder + elbow + wrist = pi/2.  Kinematics from the robot's description
(lfd.sim.mobile_robot: the OpenMANIPULATOR-X's link lengths), as a real robot's URDF gives them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfd.sim.mobile_robot import ROBOT, MobileRobotConfig

DOWN = math.pi / 2          # shoulder + elbow + wrist for a top-down gripper
PICK_CLEARANCE = 0.06       # the open gripper's tip this far above the block's top before it lowers
CARRY = (-0.9, 0.6, 1.6)    # the block held up and back over the base, clear of the camera's view


@dataclass(frozen=True)
class Waypoint:
    joints: tuple[float, float, float]     # shoulder, elbow, wrist (rad); the waist stays at 0
    fingers: float                         # each finger's opening from the centre line (m)
    seconds: float                         # time to hold this target before the next


def _rot(v, q: float) -> np.ndarray:
    """Rotate the (x, z) vector v by q about +y."""
    return np.array([v[0] * math.cos(q) + v[1] * math.sin(q), -v[0] * math.sin(q) + v[1] * math.cos(q)])


def arm_fk(q, c: MobileRobotConfig = ROBOT) -> np.ndarray:
    """(x, z) of the tool centre relative to the shoulder joint for (shoulder, elbow, wrist)."""
    _, l2z, l2x, l3, l4 = c.links
    elbow = _rot((l2x, l2z), q[0])
    wrist = elbow + _rot((l3, 0.0), q[0] + q[1])
    return wrist + _rot((l4, 0.0), q[0] + q[1] + q[2])


def shoulder_height(c: MobileRobotConfig = ROBOT) -> float:
    """The shoulder joint above the floor (m): the chassis top plus the waist link."""
    return 0.012 + 2 * c.chassis_half[2] + c.links[0]


def arm_ik(reach: float, height: float, pitch: float = DOWN, c: MobileRobotConfig = ROBOT) -> tuple[float, float, float]:
    """(shoulder, elbow, wrist) putting the tool centre at (reach, height) with the gripper at
    `pitch` (elbow up); ValueError when the point is out of the arm's reach."""
    _, l2z, l2x, l3, l4 = c.links
    w = np.array([reach, height]) - _rot((l4, 0.0), pitch)        # the wrist joint's place
    a, b = math.hypot(l2x, l2z), l3
    r = float(np.linalg.norm(w))
    if not abs(a - b) <= r <= a + b:
        raise ValueError(f"({reach:.3f}, {height:.3f}) m is out of the arm's reach ({a + b:.3f} m from the shoulder "
                         "to the wrist)")
    # angle of the upper link from the elbow-up triangle, then the forearm's
    inner = math.acos(np.clip((a * a + r * r - b * b) / (2 * a * r), -1, 1))
    toward = math.atan2(w[0], w[1])                       # the wrist's direction, measured from +z towards +x
    upper = toward - inner                                # the upper link's direction from +z
    q2 = upper - math.atan2(l2x, l2z)
    elbow = _rot((l2x, l2z), q2)
    fore = w - elbow
    q3 = math.atan2(-fore[1], fore[0]) - q2               # the forearm's angle below +x, less the shoulder's
    return float(q2), float(q3), float(pitch - q2 - q3)


def max_reach(block_height: float, c: MobileRobotConfig = ROBOT, slack: float = 0.002) -> float:
    """The farthest reach (m ahead of the waist axis) at which `pick_sequence` can pick a block of
    `block_height`: both its heights (above the block, at its middle) top-down, `slack` short of
    the straight arm."""
    _, l2z, l2x, l3, l4 = c.links
    s, limit = shoulder_height(c), math.hypot(l2x, l2z) + l3
    wrists = [h - s + l4 for h in (block_height + PICK_CLEARANCE, block_height / 2)]   # the wrist above the tool
    return min(math.sqrt(limit ** 2 - w ** 2) for w in wrists) - slack


def pick_sequence(reach: float, block_height: float, c: MobileRobotConfig = ROBOT) -> list[Waypoint]:
    """Open above the block, lower to its middle, close, lift and carry (block_height: its top, m)."""
    s = shoulder_height(c)
    above = arm_ik(reach, block_height + PICK_CLEARANCE - s, c=c)
    at = arm_ik(reach, block_height / 2 - s, c=c)
    return [Waypoint(above, c.finger_open, 1.5), Waypoint(at, c.finger_open, 1.0), Waypoint(at, 0.0, 1.0),
            Waypoint(above, 0.0, 1.0), Waypoint(CARRY, 0.0, 1.5)]


def place_sequence(reach: float, block_height: float, c: MobileRobotConfig = ROBOT) -> list[Waypoint]:
    """From carrying: over the place, down to the block's middle above the floor, open, back up."""
    s = shoulder_height(c)
    above = arm_ik(reach, block_height + 0.06 - s, c=c)
    at = arm_ik(reach, block_height / 2 + 0.005 - s, c=c)
    return [Waypoint(above, 0.0, 1.5), Waypoint(at, 0.0, 1.0), Waypoint(at, c.finger_open, 0.8),
            Waypoint(above, c.finger_open, 1.0), Waypoint(CARRY, c.finger_open, 1.5)]
