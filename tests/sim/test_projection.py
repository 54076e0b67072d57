"""camera.json and groundtruth.json agree with MuJoCo's own segmentation render."""

from __future__ import annotations

import json

import mujoco
import numpy as np
from scipy.ndimage import distance_transform_edt

from lfd.sim.record import _init_state
from lfd.sim.demonstrator import randomize_demo
from lfd.sim.render import CameraRenderer
from lfd.sim.scenes import CAMERA_NAME, build_scene


def _quat_to_rot(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _outer_surface(radius, height, n_ang=180, n_h=40):
    ang, hh = np.meshgrid(np.linspace(0, 2 * np.pi, n_ang, endpoint=False), np.linspace(0.01, 0.99, n_h) * height)
    pts = np.stack([radius * np.cos(ang), radius * np.sin(ang), hh], -1).reshape(-1, 3)
    normals = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], -1).reshape(-1, 3)
    return pts, normals


def _project(cam, pts_world):
    T = np.array(cam["world_from_camera"])
    K = np.array(cam["K"])
    pc = (pts_world - T[:3, 3]) @ T[:3, :3]  # camera frame (OpenCV)
    uv = pc @ K.T
    return uv[:, :2] / uv[:, 2:3], pc


def test_groundtruth_points_project_onto_their_container_pixels(short_demo):
    cam = json.loads((short_demo / "camera.json").read_text())
    gt = json.loads((short_demo / "groundtruth.json").read_text())
    meta = json.loads((short_demo / "meta.json").read_text())
    cfg, script = randomize_demo(meta["seed"], duration=meta["duration"])
    sc = build_scene(meta["scene"], cfg)
    model = sc.compile()
    data = mujoco.MjData(model)
    model.opt.timestep = 1.0 / (cam["fps"] * max(1, round(1.0 / (cam["fps"] * cfg.timestep))))
    _init_state(model, data, sc, script)
    with CameraRenderer(model, CAMERA_NAME, cam["width"], cam["height"]) as r:
        seg = r.segmentation(data)
    cam_pos = np.array(cam["world_from_camera"])[:3, 3]
    for role, spec in gt["containers"].items():
        pos = np.array(gt["poses"][role]["pos"][0])
        R = _quat_to_rot(gt["poses"][role]["quat_wxyz"][0])
        np.testing.assert_allclose(pos, data.xpos[model.body(role).id], atol=1e-6)
        pts, normals = _outer_surface(spec["outer_radius"], spec["height"] if spec["kind"] != "bottle" else 0.09)
        world = pts @ R.T + pos
        facing = np.einsum("ij,ij->i", normals @ R.T, cam_pos - world) > 0
        uv, _ = _project(cam, world[facing])
        geom_ids = [g for g in range(model.ngeom) if model.geom_bodyid[g] == model.body(role).id]
        mask = np.isin(seg, geom_ids)
        dist = distance_transform_edt(~mask)  # px to the nearest container pixel
        ui, vi = np.round(uv).astype(int).T
        inside = (ui >= 0) & (ui < cam["width"]) & (vi >= 0) & (vi < cam["height"])
        assert inside.all()
        err = dist[vi, ui]
        assert np.median(err) < 1.0, f"{role}: median error {np.median(err):.2f} px"
        # the silhouette's horizontal extent matches too (tests K and the pose, not only overlap)
        if spec["kind"] == "cup":
            cols = np.where(mask.any(axis=0))[0]
            assert abs(uv[:, 0].min() - cols.min()) < 1.5 and abs(uv[:, 0].max() - cols.max()) < 1.5
