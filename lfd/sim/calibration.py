"""Calibration images rendered in the sim, as a user would take them with a real camera.

- `intrinsic_views`: a checkerboard waved in front of the camera (a mocap body: the user's hand).
- `handeye_views`: the Panda holding a checkerboard on a bracket beside its hand, at random joint
  configurations; each view comes with the hand's pose in the robot base frame from the robot's
  own forward kinematics (what a real arm reports), never with the camera's true pose.

`true_camera` gives the sim's ground truth for tests and error reports only.

    from lfd.sim.calibration import intrinsic_views, handeye_views
    from lfd.sim.scenes.workspace import top_camera
    images = intrinsic_views(top_camera(), n=15, seed=0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfd.sim.calibration_target import Checkerboard
from lfd.sim.camera import CameraConfig
from lfd.sim.scenes import _HEADER, ROBOT_BASE, TABLE_HEIGHT, _table

INTRINSIC_BOARD = Checkerboard(cols=8, rows=7, square=0.016)
HANDEYE_BOARD = Checkerboard(cols=6, rows=5, square=0.018)
BRACKET = (0.0, -0.22, 0.09)  # board origin in the hand frame: on a 22 cm arm, clear of the wrist from above
CAM = "calib"


def _xml(camera: CameraConfig, body: str) -> str:
    return (f'<mujoco model="calibration">{_HEADER.format(timestep=0.002, w=camera.width, h=camera.height)}'
            f'<worldbody><light pos="0.5 0 2.5" dir="0 0 -1" directional="true" castshadow="false"/>'
            f"{_table()}{body}{camera.mjcf(CAM)}</worldbody></mujoco>")


def _look_at_quat(normal: np.ndarray, roll: float) -> np.ndarray:
    """Quaternion (w, x, y, z) whose z axis is `normal`, rotated by `roll` about it."""
    z = normal / np.linalg.norm(normal)
    x = np.cross([0.0, 1.0, 0.0], z) if abs(z[1]) < 0.9 else np.cross([1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    c, s = math.cos(roll), math.sin(roll)
    x, y = c * x + s * y, -s * x + c * y
    R = np.stack([x, y, z], 1)
    import mujoco

    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, R.ravel())
    return q


def intrinsic_views(camera: CameraConfig, n: int = 15, seed: int = 0, board: Checkerboard = INTRINSIC_BOARD
                    ) -> list[np.ndarray]:
    """`n` RGB images of the board at random poses in front of the camera, at distances where its
    diagonal spans 45-80 % of the image height (and never behind the table top)."""
    import mujoco

    from lfd.sim.render import CameraRenderer

    rng = np.random.default_rng(seed)
    model = mujoco.MjModel.from_xml_string(_xml(camera, f'<body name="board" mocap="true">{board.geoms("b")}</body>'))
    data = mujoco.MjData(model)
    T = camera.world_from_camera
    K = camera.K
    diag = math.hypot(board.cols, board.rows) * board.square
    view = 2 * math.tan(math.radians(camera.fovy_deg) / 2)
    d_near, d_far = diag / (0.8 * view), diag / (0.45 * view)
    d_far = min(d_far, 0.9 * (T[2, 3] - TABLE_HEIGHT) / max(0.2, -T[2, 2]))  # stay above the table
    images = []
    with CameraRenderer(model, CAM, camera.width, camera.height) as r:
        for _ in range(n):
            dist = rng.uniform(d_near, d_far)
            px = np.array([rng.uniform(0.3, 0.7) * camera.width, rng.uniform(0.3, 0.7) * camera.height])
            ray = np.linalg.solve(K, [*px, 1.0])
            centre_cam = ray / ray[2] * dist
            tilt = rng.normal(0, 0.35, 2)
            normal_cam = np.array([math.sin(tilt[0]), math.sin(tilt[1]), -1.0])  # faces the camera
            normal = T[:3, :3] @ normal_cam
            q = _look_at_quat(normal, rng.uniform(-math.pi, math.pi))
            R = np.zeros(9)
            mujoco.mju_quat2Mat(R, q)
            centre_board = np.array([(board.cols - 2) * board.square / 2, (board.rows - 2) * board.square / 2, 0])
            data.mocap_pos[0] = T[:3, :3] @ centre_cam + T[:3, 3] - R.reshape(3, 3) @ centre_board
            data.mocap_quat[0] = q
            mujoco.mj_forward(model, data)
            images.append(r.rgb(data))
    return images


def _panda_with_board(camera: CameraConfig, board: Checkerboard):
    import mujoco

    from lfd.sim.robots import PANDA_PREFIX, attach_panda

    spec = mujoco.MjSpec.from_string(_xml(camera, ""))
    attach_panda(spec, ROBOT_BASE)
    hand = spec.body(f"{PANDA_PREFIX}hand")
    bracket = mujoco.MjSpec.from_string(
        f'<mujoco><worldbody><body name="board" pos="{BRACKET[0]} {BRACKET[1]} {BRACKET[2]}" quat="0 1 0 0">'
        f'{board.geoms("hb")}<geom name="hb_stick" type="box" size="0.004 0.11 0.004" pos="0.03 0.13 -0.008" '
        f'rgba="0.3 0.3 0.3 1" contype="0" conaffinity="0"/></body></worldbody></mujoco>')
    hand.add_frame().attach_body(bracket.body("board"), "calib/", "")
    return spec.compile()


def _facing(camera: CameraConfig) -> np.ndarray | None:
    """The rotation that turns a board facing up (+z) to face a camera that does not look
    straight down (None for one that does: the top camera's poses stay as they are)."""
    d = -camera.world_from_camera[:3, 2]                  # from the scene towards the camera
    v = np.cross([0.0, 0.0, 1.0], d)
    s = float(np.linalg.norm(v))
    if s < 1e-9:
        return None
    k = v / s
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    a = math.atan2(s, float(d[2]))
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K   # Rodrigues


def _handeye_targets(rng, n: int, camera: CameraConfig | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
    """Hand poses (world frame), gripper down with random yaw and some tilt (turned to face an
    oblique `camera`), that put the board in the camera's view and the wrist off to the side,
    out of its line of sight."""
    tilt = None if camera is None else _facing(camera)
    out = []
    for _ in range(n):
        board = np.array([0.45 + rng.uniform(-0.06, 0.06), rng.uniform(-0.04, 0.04),
                          TABLE_HEIGHT + rng.uniform(0.10, 0.25)])
        yaw, tx, ty = rng.uniform(-0.9, 0.9), *rng.uniform(-0.35, 0.35, 2)  # rotation variety for AX = XB
        rot = _rot_z(yaw) @ _rot_x(tx) @ _rot_y(ty) @ np.diag([1.0, -1.0, -1.0])
        if tilt is not None:
            rot = tilt @ rot
        out.append((board - rot @ np.asarray(BRACKET), rot))  # the hand sits off to the side
    return out


def _rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def handeye_views(camera: CameraConfig, n: int = 12, seed: int = 0, board: Checkerboard = HANDEYE_BOARD
                  ) -> list[tuple[np.ndarray, np.ndarray]]:
    """`n` (RGB image, T_base_hand) pairs: the Panda moved (by IK) to random gripper-down poses
    over the workspace; T_base_hand comes from the robot's forward kinematics."""
    import mujoco

    from lfd.sim.ik import IkChain, solve_ik
    from lfd.sim.render import CameraRenderer
    from lfd.sim.robots import PANDA_HOME, PANDA_PREFIX

    rng = np.random.default_rng(seed)
    model = _panda_with_board(camera, board)
    data = mujoco.MjData(model)
    chain = IkChain.from_joints(model, [f"{PANDA_PREFIX}joint{i}" for i in range(1, 8)], f"{PANDA_PREFIX}hand")
    base, hand = model.body(f"{PANDA_PREFIX}link0").id, model.body(f"{PANDA_PREFIX}hand").id
    views = []
    with CameraRenderer(model, CAM, camera.width, camera.height) as r:
        for pos, rot in _handeye_targets(rng, n, camera):
            q, _ = solve_ik(model, chain, np.asarray(PANDA_HOME), target_pos=pos, target_rot=rot)
            data.qpos[chain.qpos_adr] = q
            mujoco.mj_forward(model, data)
            views.append((r.rgb(data), _rel(data, base, hand)))
    return views


def _pose(data, body: int) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = data.xmat[body].reshape(3, 3), data.xpos[body]
    return T


def _rel(data, base: int, body: int) -> np.ndarray:
    return np.linalg.inv(_pose(data, base)) @ _pose(data, body)


def true_camera(camera: CameraConfig) -> tuple[np.ndarray, np.ndarray]:
    """Ground truth (tests and error reports only): K and T_base_cam (robot base at ROBOT_BASE)."""
    T_world_base = np.eye(4)
    T_world_base[:3, 3] = ROBOT_BASE
    return camera.K, np.linalg.inv(T_world_base) @ camera.world_from_camera


@dataclass
class CameraCalibration:
    """What the calibration procedure estimated (never the sim's truth)."""
    K: np.ndarray               # (3, 3)
    dist: np.ndarray            # (5,) OpenCV distortion
    base_from_camera: np.ndarray  # (4, 4) camera pose in the robot base frame
    rms_px: float               # intrinsics reprojection RMS
    views: tuple[int, int]      # (intrinsic views used, hand-eye views used)

    @property
    def world_from_camera(self) -> np.ndarray:
        T = np.eye(4)
        T[:3, 3] = ROBOT_BASE  # the robot's base pose on the table is known to its user
        return T @ self.base_from_camera

    def at_resolution(self, size: tuple[int, int], to: tuple[int, int]) -> "CameraCalibration":
        """The same calibration for the camera streaming at `to` (width, height) instead of the
        `size` it was calibrated at (the same sensor, binned): K scales about the pixel corners
        (u' + 0.5 = s (u + 0.5)); distortion, in normalised coordinates, and the pose stay."""
        sx, sy = to[0] / size[0], to[1] / size[1]
        K = self.K.copy()
        K[0, 0], K[0, 1], K[0, 2] = sx * K[0, 0], sx * K[0, 1], sx * (K[0, 2] + 0.5) - 0.5
        K[1, 1], K[1, 2] = sy * K[1, 1], sy * (K[1, 2] + 0.5) - 0.5
        return CameraCalibration(K, self.dist.copy(), self.base_from_camera.copy(), self.rms_px * sx, self.views)

    def to_json(self) -> dict:
        return {"K": self.K.tolist(), "dist": self.dist.tolist(), "base_from_camera": self.base_from_camera.tolist(),
                "rms_px": self.rms_px, "views": list(self.views)}

    @classmethod
    def from_json(cls, d: dict) -> "CameraCalibration":
        return cls(np.array(d["K"], float), np.array(d["dist"], float), np.array(d["base_from_camera"], float),
                   float(d["rms_px"]), tuple(int(v) for v in d["views"]))

    def errors(self, camera: CameraConfig) -> dict:
        """Against the sim's truth (reports and tests only)."""
        K, T = true_camera(camera)
        dR = self.base_from_camera[:3, :3].T @ T[:3, :3]
        return {"focal_rel_error": float(max(abs(self.K[0, 0] / K[0, 0] - 1), abs(self.K[1, 1] / K[1, 1] - 1))),
                "principal_point_px": float(np.hypot(self.K[0, 2] - K[0, 2], self.K[1, 2] - K[1, 2])),
                "position_error_m": float(np.linalg.norm(self.base_from_camera[:3, 3] - T[:3, 3])),
                "rotation_error_deg": float(np.degrees(np.arccos(np.clip((np.trace(dR) - 1) / 2, -1, 1))))}


def calibrate(camera: CameraConfig, seed: int = 0, n_intrinsic: int = 15, n_handeye: int = 24) -> CameraCalibration:
    """The whole procedure: checkerboard intrinsics (cv2.calibrateCamera), then the robot holding a
    board for the camera-to-base transform (PnP per view + cv2.calibrateHandEye)."""
    from lfd.calibration.checkerboard import find_corners
    from lfd.calibration.solve import camera_in_base, intrinsics_from_views

    corners = [c for c in (find_corners(im, INTRINSIC_BOARD) for im in intrinsic_views(camera, n_intrinsic, seed))
               if c is not None]
    K, dist, rms = intrinsics_from_views(corners, INTRINSIC_BOARD, (camera.width, camera.height))
    seen = [(T, c) for im, T in handeye_views(camera, n_handeye, seed) if (c := find_corners(im, HANDEYE_BOARD)) is not None]
    T = camera_in_base([t for t, _ in seen], [c for _, c in seen], HANDEYE_BOARD, K, dist)
    return CameraCalibration(K, dist, T, rms, (len(corners), len(seen)))


def _cache_key(camera: CameraConfig, seed: int, n_intrinsic: int, n_handeye: int) -> str:
    """What a calibration's result depends on: the camera, the seed, the view counts, the code of
    the procedure and the renderer's and OpenCV's versions."""
    import dataclasses
    import hashlib
    import json
    from pathlib import Path

    import cv2
    import mujoco

    h = hashlib.sha256(json.dumps([dataclasses.asdict(camera), seed, n_intrinsic, n_handeye, mujoco.__version__,
                                   cv2.__version__]).encode())
    here = Path(__file__).resolve()
    for src in sorted([here, here.with_name("calibration_target.py"), *(here.parents[1] / "calibration").glob("*.py")]):
        h.update(src.read_bytes())
    return h.hexdigest()[:20]


def calibrate_cached(camera: CameraConfig, seed: int = 0, n_intrinsic: int = 15, n_handeye: int = 24) -> CameraCalibration:
    """`calibrate`, kept in the lfd cache (`calibration/<key>.json`): the same inputs and code give
    the same estimate, so a later process reads it (bit for bit) instead of rendering and solving
    again (4-5 CPU-s)."""
    import json

    from lfd.fileio import atomic_write, cache_dir

    path = cache_dir() / "calibration" / f"{_cache_key(camera, seed, n_intrinsic, n_handeye)}.json"
    if path.is_file():
        try:
            return CameraCalibration.from_json(json.loads(path.read_text()))
        except (ValueError, KeyError, TypeError):
            pass                                   # a damaged entry: calibrate again and replace it
    c = calibrate(camera, seed, n_intrinsic, n_handeye)
    atomic_write(path, json.dumps(c.to_json()))
    return c


SENSOR = (640, 480)          # an RGB-D sensor's native resolution: streams of the same aspect are binned from it
HANDEYE_VIEWS = 48           # robot poses of the hand-eye calibration (2.5 mm, 0.2 deg here)


def calibrate_sensor(camera: CameraConfig, seed: int = 0) -> CameraCalibration:
    """`camera` calibrated as a user would, at the sensor's native SENSOR resolution (the hand-eye
    needs the pixels: at 320 x 240 it is several mm worse) with HANDEYE_VIEWS views, then given at
    the camera's own resolution (`at_resolution`); kept in the lfd cache.  A stream of another aspect
    comes from a sensor SENSOR[0] wide of that aspect."""
    from dataclasses import replace

    size = (int(camera.width), int(camera.height))
    s = max(1.0, SENSOR[0] / size[0])            # a smaller stream is binned from a sensor >= SENSOR wide
    native = (round(size[0] * s), round(size[1] * s))
    c = calibrate_cached(replace(camera, width=native[0], height=native[1], fps=30), seed=seed, n_handeye=HANDEYE_VIEWS)
    return c.at_resolution(native, size)
