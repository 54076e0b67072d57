"""The pouring scenes: "pour" (the demonstration: a scripted human's hand carries the source) and
"panda_pour" (the evaluation: the Franka Panda at the same table).

    from lfd.sim.scenes import SceneConfig, build_scene
    scene = build_scene("pour", SceneConfig())
    model = scene.compile()
"""

from __future__ import annotations

import numpy as np

from lfd.sim.containers import ContainerSpec, MaterialSpec, container_geoms, container_spec, material_spec
from lfd.sim.scenes.base import _HEADER, CAMERA_NAME, HAND, ROBOT_BASE, SCENES, TABLE_HEIGHT, Scene, SceneConfig, _table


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


# MuJoCo's sleeping (mjENBL_SLEEP): a body tree at rest (under `sleep_tolerance`, 1 mm/s, for a
# while) is left out of the step until something awake touches it.  In a pour the target and what
# lies in it rest through most of a trial; their contacts (a container's wall ring stands on the
# table on 96 points: 200 of a step's ~250 contacts) fed the constraint solver, ~70 % of the
# physics' CPU.  Dev seeds 630-639, five cells: a trial's CPU 8.1 -> 5.1 s, 35 -> 36 clean.
SLEEP = '<option><flag sleep="enable"/></option>'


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
           f"{SLEEP}{world}</mujoco>")
    return Scene("panda_pour", xml, cfg, {"source": container_spec(cfg.source), "target": container_spec(cfg.target)},
                 material_spec(cfg.material), mat_names, robot_base=ROBOT_BASE)
