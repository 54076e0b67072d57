"""The "workspace" scene: a 40 x 30 cm mat on the table seen from straight above, and one-shot renders.

    from lfd.sim.scenes.workspace import render_oneshot, top_camera
    shots = render_oneshot(["nut", "pen"])            # one model: identical background in every shot
    shots.background.shape, shots.objects["pen"].mask.sum(), shots.objects["pen"].tips_px

    from lfd.sim.scenes import SceneConfig, build_scene
    scene = build_scene("workspace", SceneConfig())   # the nine one-shot objects laid out on the mat

Camera "top": 640 x 480, 0.70 m above the table top, looking straight down at the mat's centre,
vertical field of view chosen so the image spans 0.44 x 0.33 m of table (1.45 px/mm): image x
runs along world +x, image y along world -y.  Shadows are off (as in every lfd scene), so an
object changes only its own pixels and background subtraction has a clean truth.

Pixel coordinates returned here (`tips_px`, `workspace_px`) are *continuous* with the origin at
the top-left corner of the top-left pixel (pixel (i, j) covers [i, i+1) x [j, j+1)), the
convention of lfd.perception.grasp and of YOLO labels; OpenCV's K puts pixel centres at integers,
hence the +0.5 in `project_px`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from lfd.sim.camera import CameraConfig
from lfd.sim.containers import material_spec
from lfd.sim.objects import ONESHOT9, ObjectSpec, grasp_tips_object, object_body, object_spec
from lfd.sim.scenes.base import _HEADER, CAMERA_NAME, ROBOT_BASE, SCENES, TABLE_HEIGHT, Scene, SceneConfig, _table

WORKSPACE_CENTRE = (0.45, 0.0)   # on the table, well inside the Panda's reach (its base is at x = 0.02)
WORKSPACE_HALF = (0.20, 0.15)    # the mat: 40 x 30 cm, about a small arm's workspace (Niryo Ned, seed 003)
TOP_CAMERA = "top"
TOP_HEIGHT = 0.70                # camera above the table top, metres
VIEW_HALF_HEIGHT = 0.165         # half of the table span the image height covers, metres
PARK = (10.0, 10.0, 0.0)         # objects not in a shot wait here, far outside the view
MAT_RGB = ("0.80 0.78 0.72", "0.70 0.68 0.62")   # light matte mat with faint speckle (texture for SSIM)

_OBJECT_DEFAULTS = """
  <default>
    <default class="object">
      <geom friction="0.9 0.01 0.001" solref="0.004 1" solimp="0.95 0.99 0.001" condim="4"/>
    </default>
  </default>
  <asset>
    <texture name="mat_tex" type="2d" builtin="flat" mark="random" random="0.08" rgb1="{rgb1}" markrgb="{rgb2}"
             width="512" height="512"/>
    <material name="mat_mat" texture="mat_tex" texrepeat="2 2" reflectance="0"/>
  </asset>
"""


def top_camera(width: int = 640, height: int = 480) -> CameraConfig:
    """The straight-down camera over the mat (see the module docstring)."""
    fovy = math.degrees(2 * math.atan(VIEW_HALF_HEIGHT / TOP_HEIGHT))
    cx, cy = WORKSPACE_CENTRE
    return CameraConfig(width=width, height=height, fovy_deg=fovy, position=(cx, cy, TABLE_HEIGHT + TOP_HEIGHT),
                        lookat=(cx, cy, TABLE_HEIGHT))


@dataclass(frozen=True)
class Placement:
    """An object on the table: body name, world (x, y) of its frame origin, yaw about +z (rad)."""
    name: str
    xy: tuple[float, float]
    yaw: float = 0.0

    @property
    def spec(self) -> ObjectSpec:
        return object_spec(self.name)


@dataclass
class WorkspaceScene(Scene):
    placements: list[Placement] = field(default_factory=list)


def shelf_layout(names: Sequence[str], gap: float = 0.03) -> list[Placement]:
    """Lay objects along rows on the mat (long side along x), left to right, rows front to back."""
    x0, y0 = WORKSPACE_CENTRE[0] - WORKSPACE_HALF[0] + gap, WORKSPACE_CENTRE[1] + WORKSPACE_HALF[1] - gap
    x, y, row_h, out = x0, y0, 0.0, []
    for name in names:
        ex, ey, _ = object_spec(name).extent
        if x + ex > WORKSPACE_CENTRE[0] + WORKSPACE_HALF[0] - gap + 1e-9:
            x, y, row_h = x0, y - row_h - gap, 0.0
        out.append(Placement(name, (x + ex / 2, y - ey / 2)))
        x, row_h = x + ex + gap, max(row_h, ey)
    if out and y - row_h < WORKSPACE_CENTRE[1] - WORKSPACE_HALF[1]:
        raise ValueError(f"objects {list(names)} do not fit on the mat in rows; lay out fewer")
    return out


def _mat() -> str:
    # visual only, 0.2 mm above the table top, so objects rest on the table's collision box
    cx, cy = WORKSPACE_CENTRE
    hx, hy = WORKSPACE_HALF
    return (f'<geom name="mat" type="box" size="{hx} {hy} 0.0005" pos="{cx} {cy} {TABLE_HEIGHT - 0.0003:.5f}" '
            'material="mat_mat" contype="0" conaffinity="0" group="1"/>')


def workspace_xml(placements: Sequence[Placement], cfg: SceneConfig, top: CameraConfig | None = None) -> str:
    """MJCF of the table, the mat, both cameras ("front" from `cfg`, "top") and free-jointed objects."""
    top = top or top_camera()
    w, h = max(cfg.camera.width, top.width), max(cfg.camera.height, top.height)
    bodies = "".join(object_body(p.spec, p.name, p.xy, p.yaw, TABLE_HEIGHT) for p in placements)
    # the header's headlight already lights faces that look up at 0.95; a dim oblique sun adds shading
    world = ('<light name="sun" pos="0.45 0 2.5" dir="0.3 0.4 -1" directional="true" castshadow="false" '
             'diffuse="0.15 0.15 0.15"/>'
             '<geom name="floor" type="plane" size="3 3 0.1" material="floor_mat"/>'
             f"{_table()}{_mat()}{bodies}{cfg.camera.mjcf(CAMERA_NAME)}{top.mjcf(TOP_CAMERA)}")
    return (f'<mujoco model="workspace">{_HEADER.format(timestep=cfg.timestep, w=w, h=h)}'
            f"{_OBJECT_DEFAULTS.format(rgb1=MAT_RGB[0], rgb2=MAT_RGB[1])}<worldbody>{world}</worldbody></mujoco>")


def make_workspace_scene(placements: Sequence[Placement], cfg: SceneConfig, robot: bool = False) -> WorkspaceScene:
    """A workspace scene with these objects; `robot=True` mounts the Panda (pick-and-place)."""
    return WorkspaceScene("workspace", workspace_xml(placements, cfg), cfg, {}, material_spec(cfg.material), [],
                          robot_base=ROBOT_BASE if robot else None, placements=list(placements))


@SCENES.register("workspace")
def workspace_scene(cfg: SceneConfig) -> Scene:
    """The nine one-shot objects in rows on the mat; `cfg`'s container and material fields are unused."""
    return make_workspace_scene(shelf_layout(ONESHOT9), cfg)


# --- one-shot renders -----------------------------------------------------------------------------

@dataclass
class ObjectShot:
    rgb: np.ndarray        # (H, W, 3) uint8: the object alone on the mat
    mask: np.ndarray       # (H, W) bool: the renderer's segmentation of the object (truth)
    tips_px: np.ndarray    # (2, 2) thumb and index tip of the true grasp, px (corner origin)


@dataclass
class OneShotRenders:
    camera: CameraConfig
    background: np.ndarray             # (H, W, 3) uint8: the empty mat
    workspace_px: tuple[int, int, int, int]   # x0, y0, x1, y1: the mat in the image, px
    objects: dict[str, ObjectShot]


def project_px(cam: CameraConfig, points: np.ndarray) -> np.ndarray:
    """World points (N, 3) -> continuous pixels (N, 2), corner origin (OpenCV centre + 0.5), of
    the sim's true camera (lfd.geometry.camera.Camera.project_px)."""
    return cam.camera().project_px(points)


def _world_tips(p: Placement) -> np.ndarray:
    c, s = math.cos(p.yaw), math.sin(p.yaw)
    tips = np.array(grasp_tips_object(p.spec))               # (2, 3) object frame
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return tips @ R.T + np.array([p.xy[0], p.xy[1], TABLE_HEIGHT])


def _workspace_px(cam: CameraConfig) -> tuple[int, int, int, int]:
    (cx, cy), (hx, hy) = WORKSPACE_CENTRE, WORKSPACE_HALF
    corners = np.array([[cx - hx, cy + hy, TABLE_HEIGHT], [cx + hx, cy - hy, TABLE_HEIGHT]])
    (u0, v0), (u1, v1) = project_px(cam, corners)
    return (max(0, math.ceil(u0)), max(0, math.ceil(v0)), min(cam.width, math.floor(u1)), min(cam.height, math.floor(v1)))


def _show(model, data, joints: dict[str, int], name: str | None, placements: dict[str, Placement]) -> None:
    import mujoco

    for i, (body, adr) in enumerate(joints.items()):
        p = placements[body]
        if body == name:
            pos, yaw = (p.xy[0], p.xy[1], TABLE_HEIGHT), p.yaw
        else:
            pos, yaw = (PARK[0] + 0.5 * i, PARK[1], PARK[2]), 0.0
        data.qpos[adr:adr + 7] = (*pos, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
    mujoco.mj_forward(model, data)


def render_oneshot(names: Sequence[str], yaw: float = 0.0, camera: CameraConfig | None = None) -> OneShotRenders:
    """Render the empty mat and each object alone at the mat's centre (static rest pose, no physics).

    All objects live in one model (parked out of view when not shown), so the background, texture
    and light are the same in every image: the one-shot inputs of seed 003 §3.1, plus the truth
    kept aside for tests (segmentation mask, true grasp tips).
    """
    from lfd.sim.render import CameraRenderer  # first: it sets MUJOCO_GL before mujoco loads

    import mujoco

    cam = camera or top_camera()
    placements = {n: Placement(n, WORKSPACE_CENTRE, yaw) for n in names}
    model = mujoco.MjModel.from_xml_string(workspace_xml(list(placements.values()), SceneConfig(), cam))
    data = mujoco.MjData(model)
    joints = {n: int(model.jnt_qposadr[model.body(n).jntadr[0]]) for n in names}
    shots = {}
    with CameraRenderer(model, TOP_CAMERA, cam.width, cam.height) as r:
        _show(model, data, joints, None, placements)
        background = r.rgb(data)
        for n in names:
            _show(model, data, joints, n, placements)
            geoms = np.flatnonzero(model.geom_bodyid == model.body(n).id)
            mask = np.isin(r.segmentation(data), geoms)
            shots[n] = ObjectShot(r.rgb(data), mask, project_px(cam, _world_tips(placements[n])))
    return OneShotRenders(cam, background, _workspace_px(cam), shots)
