"""One-shot pick-and-place (seed 003 Figure 1): prompt -> class -> detector box -> crop -> CVR-ZS grasp
-> world via the calibrated camera and the table plane -> a TCP plan to the bin.

    from lfd.policies.pick import PickModels, PickPolicy
    models = PickModels.load("outputs/pick/prompt", "outputs/pick/detector", "outputs/pick/cvrzs")
    policy = PickPolicy(models, camera, table_z=0.75)   # camera: the calibrated lfd.geometry.camera.Camera
    seen = policy.perceive(rgb, "please pick up the pen")   # rgb: (480, 640, 3) uint8 top image
    seen.status, seen.box, seen.grasp_px                    # "ok", xyxy px, (X, Y, M, A) image px
    plan = policy.plan(seen, home_pos)             # waypoints: TCP poses and gripper commands

The policy sees the top camera's RGB image, the prompt and what calibration estimated (K,
distortion, camera pose in the robot base frame); never the simulator's poses.  Pixels are
continuous with the origin at the top-left corner (lfd.augment's convention; OpenCV's K puts pixel
centres at integers, hence the -0.5 before undistorting).  A is atan2(dy, dx) in the image, y down.
World: metres, z up; the table plane is the robot base's z (the Panda stands on the table).
A grasp is refused when the selected CVR-ZS members disagree by more than `max_spread_px` (X, Y
or M, crop px) or `max_spread_deg` (A, modulo the object's grasp period): the ensemble spread of
lfd.models.grasp_regressor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfd.geometry.crop import CROP_MARGIN, CROP_SIZE, crop_to_image, crop_window, square_crop
from lfd.geometry.trajectory import min_jerk


@dataclass(frozen=True)
class PickConfig:
    max_spread_px: float = 8.0       # refusal: selected members' std of X, Y or M, crop px
    max_spread_deg: float = 20.0     # refusal: RMS angle of the selected members, degrees, modulo the
    # object's grasp period below
    grasp_period_deg: tuple[tuple[str, float], ...] = (("nut", 60.0),)   # objects whose grasp repeats more
    # often than a parallel gripper's 180 deg: a hexagonal nut is grasped alike every 60 deg, so its
    # members' angles are compared modulo 60 deg
    grasp_height: float = 0.0095     # TCP above the table when closing: finger meshes 0.3 mm above it
    approach_height: float = 0.06    # pre-grasp TCP above the table: low, as a top-down hand 28 cm
    lift_height: float = 0.08        # from the Panda's base reaches no higher than ~8 cm
    bin_xy: tuple[float, float] = (0.42, -0.30)   # where the user put the bin (world x, y)
    release_height: float = 0.14     # TCP above the table over the bin

    def __post_init__(self) -> None:
        if not 0.0 < self.grasp_height < self.approach_height < self.lift_height:
            raise ValueError(f"heights grasp {self.grasp_height} < approach {self.approach_height} < lift "
                             f"{self.lift_height} must increase; fix PickConfig")
        if self.max_spread_px <= 0 or self.max_spread_deg <= 0:
            raise ValueError("max_spread_px and max_spread_deg must be > 0 (use a large value to never refuse)")


@dataclass
class Perception:
    """What the policy saw; `status` is ok | rejected_prompt | not_detected | refused."""
    prompt: str
    status: str
    object: str | None = None
    prompt_conf: float = 0.0
    box: np.ndarray | None = None          # (4,) xyxy image px
    det_conf: float = 0.0
    window: tuple[int, int, int] | None = None   # crop x0, y0, side (image px)
    grasp_px: np.ndarray | None = None     # (4,) X, Y, M (image px), A (rad)
    spread_px: float = 0.0                 # the largest of the X, Y, M spreads, crop px
    spread_deg: float = 0.0


@dataclass
class Waypoint:
    pos: np.ndarray        # (3,) world TCP position
    rot: np.ndarray        # (3, 3) world-from-TCP
    grip: float            # 1 open, 0 closed
    steps: int             # control steps to reach it from the previous waypoint
    phase: str
    joint_space: bool = False   # True: any path (joints interpolated), False: a straight TCP line


@dataclass
class GraspModels:
    """Per-object CVR-ZS folders under one root, loaded when first asked for."""
    root: Path
    cache: dict = field(default_factory=dict)

    def get(self, name: str):
        from lfd.errors import LfdUserError
        from lfd.models.grasp_regressor import GraspCVRZS

        if name not in self.cache:
            if not (self.root / name / "config.json").is_file():
                raise LfdUserError(f"{self.root / name}: no CVR-ZS model for '{name}'; train it with "
                                   f"`lfd train cvrzs --data SET --object {name} --out {self.root}`")
            self.cache[name] = GraspCVRZS.load(self.root / name)
        return self.cache[name]


@dataclass
class PickModels:
    prompt: object          # lfd.models.prompt.PromptClassifier
    detector: object        # lfd.models.detector.backends.Detector
    det_conf: float         # the detector's absence threshold (seed 003 §3.2)
    grasps: GraspModels

    @classmethod
    def load(cls, prompt_dir, detector_dir, cvrzs_root) -> "PickModels":
        import json

        from lfd.models.detector.backends import load_detector
        from lfd.models.prompt import PromptClassifier

        meta = json.loads((Path(detector_dir) / "config.json").read_text())
        return cls(PromptClassifier.load(prompt_dir), load_detector(detector_dir),
                   float(meta["config"]["conf_threshold"]), GraspModels(Path(cvrzs_root)))


def pixels_to_plane(uv: np.ndarray, K: np.ndarray, dist: np.ndarray, world_from_camera: np.ndarray,
                    z: float) -> np.ndarray:
    """(N, 2) continuous pixels -> (N, 3) world points where their rays meet the plane z = `z`."""
    import cv2

    pts = (np.asarray(uv, float).reshape(-1, 1, 2) - 0.5).astype(np.float64)
    n = cv2.undistortPoints(pts, K, dist).reshape(-1, 2)               # normalised camera coords
    rays = np.c_[n, np.ones(len(n))] @ world_from_camera[:3, :3].T    # (N, 3) world directions
    o = world_from_camera[:3, 3]
    s = (z - o[2]) / rays[:, 2]
    return o + s[:, None] * rays


def grasp_tips_px(g: np.ndarray) -> np.ndarray:
    """(2, 2) thumb and index tip pixels of a grasp (X, Y, M, A)."""
    d = 0.5 * g[2] * np.array([math.cos(g[3]), math.sin(g[3])])
    return np.stack([g[:2] - d, g[:2] + d])


def top_down_rot(close_dir: np.ndarray) -> np.ndarray:
    """World-from-TCP rotation: approach straight down, fingers closing along `close_dir` (x, y).

    The direction is taken modulo pi towards world +x, which keeps the Panda's wrist (joint 7)
    within half a turn of its home angle, as a parallel gripper is symmetric under a half turn.
    """
    y = np.array([close_dir[0], close_dir[1], 0.0])
    y /= np.linalg.norm(y)
    if y[0] < 0:
        y = -y
    z = np.array([0.0, 0.0, -1.0])
    return np.stack([np.cross(y, z), y, z], 1)


def segment_poses(pos0: np.ndarray, rot0: np.ndarray, wp: Waypoint) -> list[tuple[np.ndarray, np.ndarray]]:
    """wp.steps TCP poses from (pos0, rot0) to the waypoint: straight line, slerp, minimum jerk."""
    from scipy.spatial.transform import Rotation, Slerp

    s = min_jerk(np.arange(1, wp.steps + 1) / wp.steps)   # progress in (0, 1]
    rots = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([rot0, wp.rot])))(s).as_matrix()
    return [(pos0 + si * (wp.pos - pos0), R) for si, R in zip(s, rots)]


class PickPolicy:
    """Perceive once from the top image, then plan a top-down pick and a drop over the bin."""

    def __init__(self, models: PickModels, camera, table_z: float, cfg: PickConfig | None = None) -> None:
        """`camera`: the calibrated top camera (a lfd.geometry.camera.Camera with distortion);
        `table_z`: the table plane's height, the robot base's (the Panda stands on the table)."""
        self.models, self.camera, self.cfg = models, camera, cfg or PickConfig()
        self.world_from_camera = camera.world_from_camera
        self.table_z = float(table_z)

    def perceive(self, rgb: np.ndarray, prompt: str) -> Perception:
        if not prompt.strip():                       # a spoken command of which nothing was heard
            return Perception(prompt, "rejected_prompt", None, 0.0)
        r = self.models.prompt.classify([prompt])[0]
        seen = Perception(prompt, "rejected_prompt", r.object, r.confidence)
        if r.object is None:
            return seen
        self._detect(rgb, seen)
        if seen.box is not None:
            self._regress(rgb, seen)
        return seen

    def _detect(self, rgb: np.ndarray, seen: Perception) -> None:
        det = self.models.detector
        boxes, scores, cls = det.predict([np.ascontiguousarray(rgb[..., ::-1])], conf=0.001)[0]   # BGR in
        c = det.names.index(seen.object) if seen.object in det.names else -1
        mine = np.flatnonzero(cls == c)
        seen.status = "not_detected"
        if len(mine) and scores[mine].max() >= self.models.det_conf:
            best = mine[np.argmax(scores[mine])]
            seen.box, seen.det_conf = boxes[best].astype(float), float(scores[best])

    def _regress(self, rgb: np.ndarray, seen: Perception) -> None:
        import torch

        box = tuple(int(round(v)) for v in seen.box)   # the detector's float box to integer px
        seen.window = crop_window(box, CROP_MARGIN)      # cut as lfd augment cut the regressors' crops
        crop = torch.from_numpy(square_crop(rgb, seen.window, CROP_SIZE)).permute(2, 0, 1)[None]   # (1, 3, S, S)
        with torch.no_grad():
            period = dict(self.cfg.grasp_period_deg).get(seen.object, 180.0)
            pred = self.models.grasps.get(seen.object).predict(crop, angle_period=math.radians(period))
        seen.grasp_px = crop_to_image(pred.grasp[0].double().numpy(), seen.window, CROP_SIZE)
        seen.spread_px, seen.spread_deg = float(pred.spread_px[0].max()), float(pred.spread_deg[0])
        confident = seen.spread_px <= self.cfg.max_spread_px and seen.spread_deg <= self.cfg.max_spread_deg
        seen.status = "ok" if confident else "refused"

    def grasp_world(self, seen: Perception) -> tuple[np.ndarray, np.ndarray, float]:
        """Grasp centre (3,) on the table plane at grasp height, closing direction (2,), width (m)."""
        c = self.camera
        z = self.table_z + self.cfg.grasp_height
        tips = pixels_to_plane(grasp_tips_px(seen.grasp_px), c.K, c.dist, self.world_from_camera, z)
        return tips.mean(0), (tips[1] - tips[0])[:2], float(np.linalg.norm(tips[1] - tips[0]))

    def plan(self, seen: Perception, start_pos: np.ndarray) -> list[Waypoint]:
        """Pre-grasp, descend, close, lift, carry to the bin, release (TCP waypoints, world)."""
        cfg, tz = self.cfg, self.table_z
        centre, direction, _ = self.grasp_world(seen)
        R = top_down_rot(direction)
        above = np.array([centre[0], centre[1], tz + cfg.approach_height])
        low = np.array([centre[0], centre[1], tz + cfg.grasp_height])
        lift = np.array([centre[0], centre[1], tz + cfg.lift_height])
        drop = np.array([*cfg.bin_xy, tz + cfg.release_height])
        steps = lambda a, b, v=0.25: max(20, int(np.linalg.norm(b - a) / v / 0.01))   # 0.25 m/s at 100 Hz
        # free moves (to the pre-grasp, to the bin) interpolate joints: a straight line from home to
        # a top-down pose near the base passes poses the arm cannot take
        return [Waypoint(above, R, 1.0, steps(start_pos, above), "pre-grasp", joint_space=True),
                Waypoint(low, R, 1.0, steps(above, low, 0.1), "descend"),
                Waypoint(low, R, 1.0, 20, "settle"),
                Waypoint(low, R, 0.0, 100, "close"),
                Waypoint(lift, R, 0.0, steps(low, lift, 0.1), "lift"),
                Waypoint(drop, top_down_rot(np.array([1.0, 0.0])), 0.0, steps(lift, drop), "carry", joint_space=True),
                Waypoint(drop, top_down_rot(np.array([1.0, 0.0])), 1.0, 50, "release")]


# ---- the embedded default models (lfd demo, --default-models, CI) ----------------------------------

DEFAULT_MODELS = Path(__file__).resolve().parents[1] / "assets" / "pick"


def embedded_objects() -> list[str]:
    """The objects with an embedded CVR-ZS model (scripts/embed_pick_models.py --objects)."""
    root = DEFAULT_MODELS / "cvrzs"
    return sorted(p.name for p in root.iterdir() if p.is_dir()) if root.is_dir() else []


def default_models(objects=None) -> dict:
    """Folders {prompt, detector, cvrzs} of the models embedded in the package (lfd/assets/pick):
    the recipe's prompt classifier and 20-CPU-minute detector (eval/pick_recipe.md) and the CVR-ZS
    ensembles of `objects` (default: every embedded one), stored as float16 by scripts/embed_pick_models.py."""
    from lfd.errors import LfdUserError

    paths = {"prompt": DEFAULT_MODELS / "prompt", "detector": DEFAULT_MODELS / "detector",
             "cvrzs": DEFAULT_MODELS / "cvrzs"}
    have = embedded_objects()
    missing = [o for o in objects or () if o not in have]
    if missing or not (paths["detector"] / "config.json").is_file():
        raise LfdUserError(f"{DEFAULT_MODELS}: no embedded model for {', '.join(missing) or 'the detector'} "
                           f"(embedded: {', '.join(have) or 'none'}); pass --prompt-model, --detector and --cvrzs "
                           "folders trained as in eval/pick_recipe.md")
    return paths
