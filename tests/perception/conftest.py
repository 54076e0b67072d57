"""Perception fixtures: a ray-cast RGB-D scene (table, solid cylinders, balls) and sim demos.

The ray caster is exact geometry (no renderer), so expected cylinders are known to float
precision; the sim demos come from `lfd.sim.record.record_demo` (MuJoCo) once per session.
"""

from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from lfd.geometry.camera import Camera
from lfd.perception.frames import Frame
from tests.conftest import made_once

TABLE_Z = 0.75


@dataclass
class Cyl:
    base: tuple[float, float, float]        # world, centre of the bottom face
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    radius: float = 0.045
    height: float = 0.10
    rgb: tuple[int, int, int] = (220, 40, 40)

    @property
    def unit_axis(self) -> np.ndarray:
        a = np.asarray(self.axis, float)
        return a / np.linalg.norm(a)

    @property
    def center(self) -> np.ndarray:
        return np.asarray(self.base, float) + self.unit_axis * self.height / 2


@dataclass
class Ball:
    center: tuple[float, float, float]
    radius: float = 0.02
    rgb: tuple[int, int, int] = (255, 140, 25)


@dataclass
class Scene:
    cylinders: list[Cyl] = field(default_factory=list)
    balls: list[Ball] = field(default_factory=list)


def look_at_camera(position=(0.5, -0.62, 1.2), lookat=(0.5, 0.0, 0.8), width=640, height=480,
                   fovy_deg=50.0) -> Camera:
    """Pinhole camera in OpenCV convention (as lfd.sim.camera builds it)."""
    pos, fwd = np.asarray(position, float), np.asarray(lookat, float) - np.asarray(position, float)
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(fwd, right)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = np.stack([right, down, fwd], axis=1), pos
    f = 0.5 * height / np.tan(np.radians(fovy_deg) / 2)
    K = np.array([[f, 0, (width - 1) / 2], [0, f, (height - 1) / 2], [0, 0, 1.0]])
    return Camera(K, width, height, 30.0, 1e-4, T, 3.0)


def _hit_cylinder(o, d, c: Cyl):
    """Nearest ray parameter t (per ray) hitting the solid cylinder (side or caps), inf if none."""
    a, b = c.unit_axis, np.asarray(c.base, float)
    w = o - b                                          # (3,)
    da, wa = d @ a, w @ a                              # (N,), scalar
    dp, wp = d - np.outer(da, a), w - wa * a           # perpendicular parts
    A, B, C = (dp * dp).sum(1), 2 * dp @ wp, wp @ wp - c.radius ** 2
    disc = B * B - 4 * A * C
    t = np.full(len(d), np.inf)
    ok = (disc >= 0) & (A > 1e-12)
    ts = np.where(ok, (-B - np.sqrt(np.where(ok, disc, 0))) / (2 * np.where(ok, A, 1)), np.inf)
    s = wa + ts * da
    side = ok & (ts > 0) & (s >= 0) & (s <= c.height)
    t[side] = ts[side]
    for cap in (0.0, c.height):                        # caps: planes s = 0, s = h
        with np.errstate(divide="ignore", invalid="ignore"):
            tc = (cap - wa) / da
        p = w + tc[:, None] * d - cap * a
        inside = (tc > 0) & (((p - np.outer(p @ a, a)) ** 2).sum(1) <= c.radius ** 2)
        t = np.where(inside & (tc < t), tc, t)
    return t


def _hit_ball(o, d, ball: Ball):
    w = o - np.asarray(ball.center)
    A, B, C = (d * d).sum(1), 2 * d @ w, w @ w - ball.radius ** 2   # rays are not unit: |d| > 1
    disc = B * B - 4 * A * C
    t = np.where(disc >= 0, (-B - np.sqrt(np.maximum(disc, 0))) / (2 * A), np.inf)
    return np.where(t > 0, t, np.inf)


def render(scene: Scene, cam: Camera, table_rgb=(150, 150, 150)) -> Frame:
    """Exact RGB-D of the scene: depth is z in the camera frame (metres), 0 where nothing is hit
    (beyond the table, which spans |x - 0.5| < 0.6, |y| < 0.6); flat colours, no shading."""
    v, u = np.mgrid[0:cam.height, 0:cam.width]
    K, T = cam.K, cam.world_from_camera
    rays_c = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u, float)], -1).reshape(-1, 3)
    d = rays_c @ T[:3, :3].T                            # world directions; t is then z-depth
    o = T[:3, 3]
    t_table = (TABLE_Z - o[2]) / d[:, 2]
    p = o + t_table[:, None] * d
    on_table = (t_table > 0) & (np.abs(p[:, 0] - 0.5) < 0.6) & (np.abs(p[:, 1]) < 0.6)
    t = np.where(on_table, t_table, np.inf)
    rgb = np.zeros((len(d), 3), np.uint8)
    rgb[on_table] = table_rgb
    for obj, hit in [(c, _hit_cylinder) for c in scene.cylinders] + [(b, _hit_ball) for b in scene.balls]:
        tc = hit(o, d, obj)
        near = tc < t
        t[near], rgb[near] = tc[near], obj.rgb
    depth = np.where(np.isfinite(t), t, 0.0)           # ray z-component is 1 in the camera frame
    depth = np.round(depth / cam.depth_scale) * cam.depth_scale   # uint16 quantisation as recorded
    return Frame(0, rgb.reshape(cam.height, cam.width, 3), depth.reshape(cam.height, cam.width).astype(np.float32))


@pytest.fixture(scope="session")
def camera() -> Camera:
    return look_at_camera()


def write_demo(folder: Path, frames: list[Frame], cam: Camera) -> Path:
    """A demo folder (datasets/README.md format) from frames: rgb.mp4, depth PNGs, camera.json."""
    import av
    import cv2

    folder.mkdir(parents=True, exist_ok=True)
    (folder / "depth").mkdir(exist_ok=True)
    with av.open(str(folder / "rgb.mp4"), "w") as c:
        s = c.add_stream("libx264", rate=int(cam.fps))
        s.width, s.height, s.pix_fmt = cam.width, cam.height, "yuv420p"
        s.options = {"crf": "16"}
        for f in frames:
            for pkt in s.encode(av.VideoFrame.from_ndarray(f.rgb, format="rgb24")):
                c.mux(pkt)
        for pkt in s.encode():
            c.mux(pkt)
    for i, f in enumerate(frames):
        cv2.imwrite(str(folder / "depth" / f"{i:06d}.png"), np.round(f.depth / cam.depth_scale).astype(np.uint16))
    (folder / "camera.json").write_text(json.dumps({
        "width": cam.width, "height": cam.height, "fps": cam.fps, "K": cam.K.tolist(),
        "depth_scale": cam.depth_scale, "world_from_camera": cam.world_from_camera.tolist()}))
    return folder


# --- sim demos (MuJoCo) ----------------------------------------------------------------------------

# name -> (seed, camera distance to the look-at point in metres; None = the sim's default ~0.74 m)
SIM_DEMOS = {"seed0": (0, None), "seed11": (11, None), "seed3": (3, None),
             "seed4_near": (4, 0.5), "seed11_far": (11, 1.0)}
SIM_DURATION = 3.0   # seconds: lift, tilt, hold and return compressed
SIM_FPS = 15         # 45 frames a demo: enough for medians, half the frames of the sim's 30 fps


def sim_camera(distance: float | None):
    """The sim's camera at SIM_FPS, moved along its line of sight to `distance` metres from the look-at."""
    from lfd.sim.camera import CameraConfig

    cfg = CameraConfig(fps=SIM_FPS)
    if distance is None:
        return cfg
    pos, look = np.asarray(cfg.position), np.asarray(cfg.lookat)
    pos = look + (pos - look) * distance / np.linalg.norm(pos - look)
    return dataclasses.replace(cfg, position=tuple(pos.tolist()))


@pytest.fixture(scope="session")
def sim_demos(tmp_path_factory) -> dict[str, Path]:
    """Short demos recorded by `lfd sim record-demo` (its Python API), camera 0.5-1.0 m away."""
    pytest.importorskip("mujoco")
    os.environ.setdefault("MUJOCO_GL", "egl")
    from lfd.sim.record import record_demo

    def make(root):
        for name, (seed, dist) in SIM_DEMOS.items():
            record_demo(root / name, seed=seed, duration=SIM_DURATION, camera=sim_camera(dist))

    root = made_once(tmp_path_factory, "sim_demos", make)
    return {name: root / name for name in SIM_DEMOS}


TWO_CUPS = Scene([Cyl((0.42, 0.05, TABLE_Z)), Cyl((0.60, 0.0, TABLE_Z), radius=0.058, height=0.12, rgb=(40, 80, 220))])


@pytest.fixture(scope="session")
def two_cups(camera) -> Frame:
    """Two upright solid cylinders on the table, as the sim's camera sees them."""
    return render(TWO_CUPS, camera)
