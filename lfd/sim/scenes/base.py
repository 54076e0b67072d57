"""What every scene shares: the table and its frame, `SceneConfig`, `Scene`, the `SCENES` registry
(filled by the scene modules that lfd/sim/scenes/__init__.py imports) and the MJCF header.

    from lfd.sim.scenes.base import SCENES, TABLE_HEIGHT, SceneConfig, Scene

Frames: world z up, the table top at `TABLE_HEIGHT`; a container body's origin is its base centre.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from lfd.registry import Registry
from lfd.sim.camera import CameraConfig
from lfd.sim.containers import ContainerSpec, MaterialSpec, container_spec, material_spec

TABLE_HEIGHT = 0.75          # metres, top surface
TABLE_CENTRE = (0.45, 0.0)   # x, y of the table centre
TABLE_HALF = (0.50, 0.55)    # half extents of the top
CAMERA_NAME = "front"
HAND = "hand"                           # mocap body of the scripted human (pour scenes)
ROBOT_BASE = (0.02, 0.0, TABLE_HEIGHT)  # the Panda stands on the table, near its edge


@dataclass(frozen=True)
class SceneConfig:
    source: str = "cup_small"
    target: str = "cup_large"
    material: str = "beads"
    n_material: int = 30
    source_xy: tuple[float, float] = (0.38, 0.08)
    target_xy: tuple[float, float] = (0.60, -0.02)
    camera: CameraConfig = field(default_factory=CameraConfig)
    timestep: float = 0.002
    source_mocap: bool = True   # True: the source is carried by the scripted human (a mocap body)

    def __post_init__(self) -> None:
        container_spec(self.source), container_spec(self.target), material_spec(self.material)
        if self.n_material < 0:
            raise ValueError(f"n_material={self.n_material} must be >= 0")
        gap = np.hypot(*np.subtract(self.source_xy, self.target_xy))
        need = container_spec(self.source).rim_radius + container_spec(self.target).rim_radius + 0.01
        if gap < need:
            raise ValueError(f"source and target are {gap:.3f} m apart, less than {need:.3f} m; move them apart")


@dataclass
class Scene:
    name: str
    xml: str
    config: SceneConfig
    containers: dict[str, ContainerSpec]      # body name -> spec (roles: "source", "target")
    material: MaterialSpec
    material_bodies: list[str]
    robot_base: tuple[float, float, float] | None = None   # Panda mount point, None: no robot

    @property
    def has_robot(self) -> bool:
        return self.robot_base is not None

    def compile(self):
        import mujoco

        if not self.has_robot:
            return mujoco.MjModel.from_xml_string(self.xml)
        from lfd.sim.robots import attach_panda

        spec = mujoco.MjSpec.from_string(self.xml)
        attach_panda(spec, self.robot_base)
        return spec.compile()


SCENES: Registry[Callable[[SceneConfig], Scene]] = Registry("scene")

_HEADER = """
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep}" integrator="implicitfast" cone="elliptic" impratio="5"/>
  <visual>
    <global offwidth="{w}" offheight="{h}"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0 0 0"/>
  </visual>
  <default>
    <default class="container">
      <geom friction="0.8 0.01 0.001" solref="0.004 1" solimp="0.95 0.99 0.001" condim="4"/>
    </default>
    <default class="material">
      <geom friction="0.5 0.005 0.002" solref="0.008 1" solimp="0.95 0.99 0.001" condim="6"/>
    </default>
  </default>
  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.75 0.75 0.75" rgb2="0.65 0.65 0.65"
             width="256" height="256"/>
    <material name="floor_mat" texture="floor_tex" texrepeat="6 6" reflectance="0"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.75 0.82 0.9" rgb2="0.35 0.4 0.48"
             width="64" height="64"/>
  </asset>
"""


def _table() -> str:
    cx, cy = TABLE_CENTRE
    hx, hy = TABLE_HALF
    t = 0.02
    legs = "".join(
        f'<geom type="box" size="0.025 0.025 {(TABLE_HEIGHT - 2 * t) / 2:.4f}" '
        f'pos="{sx * (hx - 0.05):.3f} {sy * (hy - 0.05):.3f} {(TABLE_HEIGHT - 2 * t) / 2:.4f}" rgba="0.3 0.25 0.2 1"/>'
        for sx in (-1, 1) for sy in (-1, 1)
    )
    return (
        f'<body name="table" pos="{cx} {cy} 0">'
        f'<geom name="table_top" type="box" size="{hx} {hy} {t}" pos="0 0 {TABLE_HEIGHT - t}" '
        f'rgba="0.52 0.5 0.48 1" friction="0.8 0.01 0.001"/>{legs}</body>'
    )


def build_scene(name: str, cfg: SceneConfig) -> Scene:
    return SCENES.get(name)(cfg)
