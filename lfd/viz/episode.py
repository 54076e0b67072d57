"""Log one episode of an lfd LeRobot dataset to rerun, on a `frame` timeline.

    lfd viz datasets/pour --episode 0 --save ep0.rrd
    rerun ep0.rrd

Entities: `world/camera` (pinhole + pose from the dataset calibration) with `image`, `depth` and
`hands` (21 keypoints, skeleton, grasp arrow per hand); `world/points/{source,target}` (depth
pixels within each cylinder, back-projected to the world frame); `world/cylinders/{source,target}`;
`state/<name>` and `action/<name>` as time series.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lfd import constants as C
from lfd.datasets.state import ContainerState, unpack_state
from lfd.geometry.rotations import quat_z_to

HAND_EDGES = ((0, 1), (1, 2), (2, 3), (3, 4), (0, 5), (5, 6), (6, 7), (7, 8), (5, 9), (9, 10), (10, 11),
              (11, 12), (9, 13), (13, 14), (14, 15), (15, 16), (13, 17), (17, 18), (18, 19), (19, 20), (0, 17))
ROLE_COLOURS = {"source": (230, 60, 60), "target": (60, 110, 230)}


def _log_cylinders(rr, state: np.ndarray) -> dict[str, ContainerState]:
    cyls = {}
    for role, c in unpack_state(state).items():
        path = f"world/cylinders/{role}"
        if c.valid < 0.5:
            rr.log(path, rr.Clear(recursive=False))
            continue
        cyls[role] = c
        rr.log(path, rr.Cylinders3D(lengths=[c.height], radii=[c.radius], centers=[c.centre],
                                    quaternions=[quat_z_to(c.axis)], colors=[ROLE_COLOURS[role]],
                                    fill_mode=rr.components.FillMode.MajorWireframe, labels=[role]))
    return cyls


def _points_in_cylinders(rr, depth_m: np.ndarray, K: np.ndarray, T: np.ndarray, cyls: dict) -> None:
    h, w = depth_m.shape
    v, u = np.mgrid[0:h:2, 0:w:2]
    z = depth_m[::2, ::2]
    ok = np.isfinite(z) & (z > 0)
    pc = np.stack([(u[ok] - K[0, 2]) * z[ok] / K[0, 0], (v[ok] - K[1, 2]) * z[ok] / K[1, 1], z[ok]], -1)
    pw = pc @ T[:3, :3].T + T[:3, 3]
    for role in C.CONTAINER_ROLES:
        if role not in cyls:
            rr.log(f"world/points/{role}", rr.Clear(recursive=False))
            continue
        c = cyls[role]
        d = pw - c.centre
        along = d @ c.axis
        radial = np.linalg.norm(d - np.outer(along, c.axis), axis=1)
        sel = (np.abs(along) <= c.height / 2 + 0.01) & (radial <= c.radius * 1.3 + 0.01)
        rr.log(f"world/points/{role}", rr.Points3D(pw[sel], colors=[ROLE_COLOURS[role]], radii=0.002))


def _log_hands(rr, hands: np.ndarray) -> None:
    n = len(C.HAND_FIELDS)
    for s in range(C.NUM_HANDS):
        row = hands[s * n:(s + 1) * n]
        base = f"world/camera/image/hands/{s}"
        if row[0] < 0.5:
            rr.log(base, rr.Clear(recursive=True))
            continue
        kp = row[5:].reshape(21, 2)
        X, Y, M, A = row[1:5]
        rr.log(f"{base}/keypoints", rr.Points2D(kp, radii=3.0, colors=[(40, 220, 90)]))
        rr.log(f"{base}/skeleton", rr.LineStrips2D([kp[list(e)] for e in HAND_EDGES], colors=[(240, 240, 240)]))
        vec = M * np.array([np.cos(A), np.sin(A)])
        rr.log(f"{base}/grasp", rr.Arrows2D(origins=[[X - vec[0] / 2, Y - vec[1] / 2]], vectors=[vec],
                                            colors=[(255, 200, 0)], labels=["grasp"]))


CHUNK = 32  # frames decoded per call: one forward pass through the video instead of a seek per frame


def _decode(ds, episode: int, timestamps: np.ndarray, depth: bool) -> dict:
    """Frames of the episode's videos at `timestamps` (seconds from the episode start).

    Uses lerobot's own decoder and depth de-quantisation (DatasetReader._query_videos, lerobot
    0.6.1) so the frames are exactly what training sees.
    """
    keys = [C.OBS_IMAGE] + ([C.OBS_DEPTH] if depth else [])
    out = ds.reader._query_videos({k: [float(t) for t in timestamps] for k in keys}, episode)
    return {k: (v if v.ndim == 4 else v[None]) for k, v in out.items()}


def log_episode(root: str | Path, episode: int, save: str | Path | None = None, spawn: bool = False) -> int:
    """Log `episode` of the dataset at `root`; returns the number of frames logged."""
    import rerun as rr

    from lfd.datasets.calibration import read_dataset_calibration
    from lfd.datasets.inspect import _load
    from lfd.datasets.local import open_dataset

    ds = _load(Path(root))
    if not 0 <= episode < ds.meta.total_episodes:
        from lfd.errors import LfdUserError

        raise LfdUserError(f"{root}: --episode {episode} out of range; the dataset has {ds.meta.total_episodes}")
    ds = open_dataset(root, episodes=[episode], repo_id=ds.repo_id)
    cal = read_dataset_calibration(root, episode).get(C.CAMERA_NAME)
    rr.init(f"lfd-{Path(root).name}-episode-{episode}", spawn=spawn)
    if save:   # written beside `save` and renamed when complete: a crash leaves no torn .rrd
        from lfd.fileio import partial_path

        tmp = partial_path(save)
        rr.save(str(tmp))
    rr.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    if cal is not None:
        T = cal.world_from_camera
        rr.log("world/camera", rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]), static=True)
        rr.log("world/camera/image", rr.Pinhole(image_from_camera=cal.K, width=cal.width, height=cal.height,
                                                camera_xyz=rr.ViewCoordinates.RDF), static=True)
    feats = ds.meta.features
    names = {k: feats[k]["names"] for k in (C.OBS_STATE, C.ACTION) if k in feats}
    table = ds.hf_dataset.with_format("numpy")
    cols = {k: np.asarray(table[k][:]) for k in ("frame_index", "timestamp", C.OBS_HANDS, *names)}
    has_depth = C.OBS_DEPTH in feats and cal is not None
    for start in range(0, len(ds), CHUNK):
        video = _decode(ds, episode, cols["timestamp"][start:start + CHUNK].ravel(), has_depth)
        for j in range(len(video[C.OBS_IMAGE])):
            i = start + j
            rr.set_time("frame", sequence=int(cols["frame_index"][i]))
            rgb = (video[C.OBS_IMAGE][j].permute(1, 2, 0).numpy() * 255).round().astype(np.uint8)
            rr.log("world/camera/image", rr.Image(rgb).compress(jpeg_quality=90))  # 20x smaller .rrd
            _log_hands(rr, cols[C.OBS_HANDS][i])
            for key, labels in names.items():
                for name, val in zip(labels, cols[key][i]):
                    rr.log(f"{key.split('.')[-1]}/{name}", rr.Scalars(float(val)))
            if has_depth:
                depth_m = video[C.OBS_DEPTH][j][0].numpy() / 1000.0  # lerobot returns millimetres
                rr.log("world/camera/image/depth", rr.DepthImage(depth_m, meter=1.0))
                cyls = _log_cylinders(rr, cols[C.OBS_STATE][i])
                _points_in_cylinders(rr, depth_m, cal.K, cal.world_from_camera, cyls)
    if save:
        rr.disconnect()
        import os

        os.replace(tmp, save)
    return len(ds)
