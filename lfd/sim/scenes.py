"""Scenes: MJCF builders registered by name.  Each returns a `Scene` (model XML + assets + layout).

    from lfd.sim.scenes import SCENES, SceneConfig, build_scene
    scene = build_scene("pour", SceneConfig())
    model = scene.compile()

Frames: world z up, the table top at `TABLE_HEIGHT`; a container body's origin is its base centre.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from lfd.registry import Registry
from lfd.sim.camera import CameraConfig
from lfd.sim.containers import ContainerSpec, MaterialSpec, container_geoms, container_spec, material_spec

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


def _container_body(name: str, spec: ContainerSpec, xy: tuple[float, float]) -> str:
    pos = f"{xy[0]:.5f} {xy[1]:.5f} {TABLE_HEIGHT:.5f}"
    h, r = spec.height, spec.outer_radius
    ixx = spec.mass * (3 * r * r + h * h) / 12
    izz = spec.mass * r * r / 2
    return (
        f'<body name="{name}" pos="{pos}"><freejoint name="{name}_joint"/>'
        f'<inertial pos="0 0 {h / 3:.4f}" mass="{spec.mass}" diaginertia="{ixx:.6g} {ixx:.6g} {izz:.6g}"/>'
        f"{container_geoms(spec, name)}</body>"
    )


def _hand(xy: tuple[float, float]) -> tuple[str, str]:
    """The scripted human's hand: a mocap body welded to the source container.

    A weld (not a mocap container) gives the container real velocities, so contacts with the
    material see a moving wall instead of a teleporting one.
    """
    body = f'<body name="{HAND}" mocap="true" pos="{xy[0]:.5f} {xy[1]:.5f} {TABLE_HEIGHT:.5f}"/>'
    equality = f'<equality><weld name="hand_grip" body1="{HAND}" body2="source" solref="0.004 1"/></equality>'
    return body, equality


def _layer_slots(r_free: float, r: float) -> list[tuple[float, float]]:
    """(radius, angle) slots of one layer: concentric rings of pieces that do not touch."""
    slots, rho = [], r_free
    while rho >= 1.05 * r:
        k = int(np.floor(np.pi / np.arcsin(min(1.0, 1.05 * r / rho))))
        slots += [(rho, 2 * np.pi * i / k) for i in range(k)]
        rho -= 2.1 * r
    if rho > -0.05 * r:  # room left in the middle
        slots.append((0.0, 0.0))
    return slots


def material_start_positions(spec: ContainerSpec, mat: MaterialSpec, n: int, xy, seed: int) -> np.ndarray:
    """Points inside the source container where the pieces start (they settle before recording)."""
    rng = np.random.default_rng(seed)
    slots = _layer_slots(spec.inner_radius - mat.radius - 0.001, mat.radius)
    pts = []
    for i in range(n):
        layer, k = divmod(i, len(slots))
        rad, ang = slots[k]
        ang += 0.7 * layer + rng.uniform(-0.05, 0.05)
        z = TABLE_HEIGHT + spec.wall + mat.radius * (1.05 + 2.1 * layer)
        pts.append((xy[0] + rad * np.cos(ang), xy[1] + rad * np.sin(ang), z))
    return np.array(pts).reshape(-1, 3)


def _material_bodies(mat: MaterialSpec, pts: np.ndarray) -> tuple[str, list[str]]:
    rgba = " ".join(f"{c:g}" for c in mat.rgba)
    names = [f"material_{i}" for i in range(len(pts))]
    xml = "".join(
        f'<body name="{n}" pos="{p[0]:.5f} {p[1]:.5f} {p[2]:.5f}"><freejoint/>'
        f'<geom name="{n}_geom" type="sphere" size="{mat.radius}" mass="{mat.mass}" rgba="{rgba}" class="material"/></body>'
        for n, p in zip(names, pts)
    )
    return xml, names


def _world(cfg: SceneConfig) -> tuple[str, list[str]]:
    """Worldbody content and the equality block (the hand weld when the human pours)."""
    src, tgt, mat = container_spec(cfg.source), container_spec(cfg.target), material_spec(cfg.material)
    pts = material_start_positions(src, mat, cfg.n_material, cfg.source_xy, seed=0)
    mat_xml, mat_names = _material_bodies(mat, pts)
    hand, equality = _hand(cfg.source_xy) if cfg.source_mocap else ("", "")
    body = (
        '<light name="sun" pos="0.5 -0.3 2.5" dir="0 0.2 -1" directional="true" castshadow="false" '
        'diffuse="0.6 0.6 0.6"/>'
        '<geom name="floor" type="plane" size="3 3 0.1" material="floor_mat"/>'
        f"{_table()}{hand}"
        f"{_container_body('source', src, cfg.source_xy)}"
        f"{_container_body('target', tgt, cfg.target_xy)}"
        f"{mat_xml}{cfg.camera.mjcf(CAMERA_NAME)}"
    )
    return f"<worldbody>{body}</worldbody>{equality}", mat_names


@SCENES.register("pour")
def pour_scene(cfg: SceneConfig) -> Scene:
    """The demonstration scene: no robot; a mocap hand (the human) carries the source container."""
    world, mat_names = _world(cfg)
    xml = (f'<mujoco model="pour">{_HEADER.format(timestep=cfg.timestep, w=cfg.camera.width, h=cfg.camera.height)}'
           f"{world}</mujoco>")
    return Scene("pour", xml, cfg, {"source": container_spec(cfg.source), "target": container_spec(cfg.target)},
                 material_spec(cfg.material), mat_names)


@SCENES.register("panda_pour")
def panda_pour_scene(cfg: SceneConfig) -> Scene:
    """The evaluation scene: the Franka Panda (mujoco-menagerie) at the table.

    With `source_mocap=False` (evaluation) both containers are free bodies for the robot to handle;
    with True a scripted human pours in front of the robot, which holds its home pose.
    """
    world, mat_names = _world(cfg)
    xml = (f'<mujoco model="panda_pour">{_HEADER.format(timestep=cfg.timestep, w=cfg.camera.width, h=cfg.camera.height)}'
           f"{world}</mujoco>")
    return Scene("panda_pour", xml, cfg, {"source": container_spec(cfg.source), "target": container_spec(cfg.target)},
                 material_spec(cfg.material), mat_names, robot_base=ROBOT_BASE)


def build_scene(name: str, cfg: SceneConfig) -> Scene:
    return SCENES.get(name)(cfg)
from lfd.sim import workspace as _workspace  # noqa: E402,F401  registers "workspace"
from lfd.sim import pick_scene as _pick_scene  # noqa: E402,F401  registers "pick"
