"""lfd's mobile manipulator (our own MJCF): a differential-drive base in the proportions of a
TurtleBot3 Waffle Pi carrying a 4-DoF arm in those of an OpenMANIPULATOR-X, with a forward RGB-D
camera mounted low on the front of the base (seed 002, Figure 4.4: lower than on the real robot, so
that blocks on the floor stay in view).

    from lfd.sim.mobile_robot import ROBOT, robot_xml, robot_actuators
    body = robot_xml(ROBOT, pos=(0.0, 0.0), yaw=0.0)       # a <body> for the worldbody
    acts = robot_actuators(ROBOT)                          # its <actuator> children

Why these proportions and not the Panda on a base: seed 002 ran this robot, and its open-loop
arm with predetermined joint angles and its 416 px camera at floor height are part of what it
measured.  Sizes (m, kg): the Waffle Pi's footprint 0.281 x 0.306, wheel radius 0.033, track
0.287, about 1.8 kg; the OpenMANIPULATOR-X's links 0.077 (base to shoulder), 0.130 (shoulder to
elbow: 0.128 up, 0.024 forward), 0.124 (elbow to wrist), 0.126 (wrist to the fingertips' centre)
and a parallel gripper (our fingers open to 7 cm, enough for the blocks' 5 cm).

Frames: the base's x forward, z up, its origin on the floor below the wheel axle's centre.  The
camera is an OpenCV camera (x right, y down, z forward) pitched down by `camera_pitch_deg`.
Actuators: wheel velocity servos (rad/s), arm joint position servos (rad), the gripper's finger
position (m, each finger from the centre line).  The arm's servos are stiff as the Dynamixels'
position loop is (kp 40 N m/rad within their 4 N m).  At kp 12 the arm reaching out for a block
sagged 0.03 rad under its own weight (measured): the fingers closed 1 cm short of a cube's centre
and 1 cm low, on its edge, and it slipped out.  At kp 40 the sag is about a third of that.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

ARM_JOINTS = ("waist", "shoulder", "elbow", "wrist")
WHEELS = ("wheel_left", "wheel_right")
CAMERA = "head"
PREFIX = "robot/"


@dataclass(frozen=True)
class MobileRobotConfig:
    wheel_radius: float = 0.033
    track: float = 0.287                   # distance between the wheels' contact lines
    chassis_half: tuple[float, float, float] = (0.14, 0.153, 0.045)
    chassis_x: float = -0.03               # chassis centre behind the axle (the Waffle's wheels sit forward)
    base_mass: float = 1.8
    wheel_max: float = 7.9                 # rad/s: 0.26 m/s, the Waffle Pi's top speed
    arm_mount: tuple[float, float] = (0.08, 0.0)    # arm base on the top plate, base frame x, y
    links: tuple[float, float, float, float, float] = (0.077, 0.128, 0.024, 0.124, 0.126)
    finger_open: float = 0.035             # each finger's travel from the centre line (7 cm opening)
    grip_force: float = 10.0               # N per finger, the Dynamixel gripper's order of force
    camera_pos: tuple[float, float] = (0.115, 0.13)    # base frame x, z of the optical centre (on a mast: the tags' height)
    camera_pitch_deg: float = 5.0
    camera_fovy_deg: float = 60.0
    camera_size: int = 416                 # square images, the detector's input size

    def __post_init__(self) -> None:
        if not 0 <= self.camera_pitch_deg < 90:
            raise ValueError(f"camera_pitch_deg={self.camera_pitch_deg}: pitch the camera down by 0-90 degrees")
        if self.wheel_radius <= 0 or self.track <= 0:
            raise ValueError("wheel_radius and track must be positive (metres)")

    @property
    def K(self):
        """The camera's intrinsics (OpenCV, pixel centres at integers)."""
        import numpy as np

        f = 0.5 * self.camera_size / math.tan(math.radians(self.camera_fovy_deg) / 2)
        c = (self.camera_size - 1) / 2
        return np.array([[f, 0.0, c], [0.0, f, c], [0.0, 0.0, 1.0]])


ROBOT = MobileRobotConfig()


def base_from_camera(c: MobileRobotConfig = ROBOT):
    """4x4 pose of the head camera (OpenCV frame: x right, y down, z forward) on the base (x forward,
    z up): the robot's description of its camera mount, pitched down by `camera_pitch_deg`."""
    import numpy as np

    p = math.radians(c.camera_pitch_deg)
    T = np.eye(4)
    T[:3, :3] = np.stack([[0.0, -1.0, 0.0], [-math.sin(p), 0.0, -math.cos(p)], [math.cos(p), 0.0, -math.sin(p)]], axis=1)
    T[:3, 3] = (c.camera_pos[0], 0.0, c.camera_pos[1])
    return T


def camera_up(c: MobileRobotConfig = ROBOT):
    """World up in the head camera's OpenCV frame for a base standing level (the mount's z row)."""
    return base_from_camera(c)[2, :3].copy()


def _f(*v: float) -> str:
    return " ".join(f"{x:.5g}" for x in v)


def _camera_xml(c: MobileRobotConfig) -> str:
    """MuJoCo cameras look along -z with +y up; pitched down by p about the base's y axis."""
    p = math.radians(c.camera_pitch_deg)
    x_axis = (0.0, -1.0, 0.0)                    # image right = the base's -y
    y_axis = (math.sin(p), 0.0, math.cos(p))     # image up: tilted forward as the camera pitches down
    return (f'<camera name="{CAMERA}" pos="{_f(c.camera_pos[0], 0, c.camera_pos[1])}" '
            f'xyaxes="{_f(*x_axis, *y_axis)}" fovy="{c.camera_fovy_deg:.5g}"/>')


def _arm_xml(c: MobileRobotConfig, top: float) -> str:
    l1, l2z, l2x, l3, l4 = c.links
    grey, dark = 'rgba="0.75 0.75 0.78 1"', 'rgba="0.2 0.2 0.22 1"'
    fingers = "".join(
        f'<body name="finger_{side}" pos="{l4 - 0.02:.4f} 0 0"><joint name="finger_{side}" type="slide" '
        f'axis="0 {sign} 0" range="0 {c.finger_open}" damping="2" armature="0.01"/>'
        f'<geom name="finger_{side}" type="box" size="0.02 0.004 0.012" pos="0.01 {sign * 0.004:.3f} 0" '
        f'friction="1.2 0.02 0.001" condim="4" mass="0.01" {dark}/></body>'
        for side, sign in (("left", 1), ("right", -1)))
    return (
        f'<body name="arm_base" pos="{_f(c.arm_mount[0], c.arm_mount[1], top)}">'
        f'<geom type="cylinder" size="0.025 0.02" pos="0 0 0.02" mass="0.1" {grey}/>'
        f'<body name="link1" pos="0 0 0.04"><joint name="waist" axis="0 0 1" range="-2.8 2.8" damping="0.5" armature="0.01"/>'
        f'<geom type="box" size="0.015 0.015 {(l1 - 0.04) / 2:.4f}" pos="0 0 {(l1 - 0.04) / 2:.4f}" mass="0.1" {grey}/>'
        f'<body name="link2" pos="0 0 {l1 - 0.04:.4f}"><joint name="shoulder" axis="0 1 0" range="-1.8 1.6" damping="0.5" armature="0.01"/>'
        f'<geom type="capsule" fromto="0 0 0 {l2x} 0 {l2z}" size="0.014" mass="0.12" {grey}/>'
        f'<body name="link3" pos="{l2x} 0 {l2z}"><joint name="elbow" axis="0 1 0" range="-1.6 1.5" damping="0.5" armature="0.01"/>'
        f'<geom type="capsule" fromto="0 0 0 {l3} 0 0" size="0.013" mass="0.1" {grey}/>'
        f'<body name="link4" pos="{l3} 0 0"><joint name="wrist" axis="0 1 0" range="-1.8 2.0" damping="0.3" armature="0.01"/>'
        f'<geom type="box" size="0.02 0.02 0.012" pos="0.015 0 0" mass="0.08" {dark}/>'
        f'<site name="tcp" pos="{l4} 0 0" size="0.004"/>{fingers}</body></body></body></body></body>')


def robot_xml(c: MobileRobotConfig = ROBOT, pos: tuple[float, float] = (0.0, 0.0), yaw: float = 0.0) -> str:
    """The robot's <body> (a free joint; names prefixed 'robot/') standing on the floor at `pos`,
    heading `yaw` (rad, about world z)."""
    hx, hy, hz = c.chassis_half
    r, half_track = c.wheel_radius, c.track / 2
    bottom = 0.012                                  # chassis clearance above the floor
    top = bottom + 2 * hz
    wheels = "".join(
        f'<body name="{w}" pos="0 {s * half_track:.4f} {r}"><joint name="{w}" axis="0 1 0" damping="0.02" armature="0.002"/>'
        f'<geom type="cylinder" size="{r} 0.009" quat="0.7071068 0.7071068 0 0" friction="1.2 0.01 0.001" '
        f'condim="4" mass="0.1" rgba="0.1 0.1 0.1 1"/></body>'
        for w, s in zip(WHEELS, (1, -1)))
    casters = "".join(
        f'<geom name="caster_{k}" type="sphere" size="0.006" pos="{x:.4f} 0 0.0065" friction="0.001 0.001 0.001" '
        f'condim="1" mass="0.01" rgba="0.3 0.3 0.3 1"/>' for k, x in (("front", c.chassis_x + hx - 0.02),
                                                                      ("back", c.chassis_x - hx + 0.02)))
    q = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
    xml = (
        f'<body name="base" pos="{_f(pos[0], pos[1], 0.0)}" quat="{_f(*q)}"><freejoint name="base"/>'
        f'<geom name="chassis" type="box" size="{_f(hx, hy - 0.03, hz)}" pos="{_f(c.chassis_x, 0, bottom + hz)}" '
        f'mass="{c.base_mass}" rgba="0.35 0.35 0.38 1"/>{casters}{wheels}{_camera_xml(c)}{_arm_xml(c, top)}</body>')
    return xml.replace('name="', f'name="{PREFIX}')


def robot_actuators(c: MobileRobotConfig = ROBOT) -> str:
    """Wheel velocity servos, arm position servos, one gripper position servo per finger."""
    p = PREFIX
    wheels = "".join(f'<velocity name="{p}{w}" joint="{p}{w}" kv="0.6" ctrlrange="{-c.wheel_max} {c.wheel_max}" '
                     f'forcerange="-1.5 1.5"/>' for w in WHEELS)
    arm = "".join(f'<position name="{p}{j}" joint="{p}{j}" kp="40" kv="1.5" forcerange="-4 4"/>' for j in ARM_JOINTS)
    grip = "".join(f'<position name="{p}finger_{s}" joint="{p}finger_{s}" kp="400" kv="4" ctrlrange="0 {c.finger_open}" '
                   f'forcerange="{-c.grip_force} {c.grip_force}"/>' for s in ("left", "right"))
    return wheels + arm + grip
