"""Every evaluated trial as one episode of a LeRobot v3 dataset (`lfd eval mobile --record ROOT`):
what the robot saw and did, successes and failures alike, for `lerobot-train`, `lfd dataset
info|validate` or `lfd viz`.

    from lfd.eval.trial_record import RecordSpec, record_trials
    spec = RecordSpec.for_env("mobile", camera="head", image_size=(208, 208))
    trials = record_trials("mobile", "mobile_fsm", episodes, opts, spec, "datasets/mobile_trials", workers=2)

Frames: one per control step (the env's fps), `observation.state` (agent_pos as the encoders
report it), `action` (what the env was given) and `observation.images.<camera>` (rendered every
step while recording, downscaled to `image_size`).  `meta/lfd_calibration.json` has the
camera's calibration at that size per episode (no world pose for a camera on a moving base);
`meta/lfd_trials.json` its mount (`base_from_camera`) and each trial's seed, success, reason and
steps, with its episode index.  Each worker writes its chunk of trials as a
dataset of its own in `.ROOT.partial/`; lerobot's `aggregate_datasets` merges them in trial order
and the whole is renamed to ROOT when complete.
"""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfd.envs import spec as S
from lfd.geometry.crop import fit_image

TRIALS_FILE = "meta/lfd_trials.json"


@dataclass(frozen=True)
class RecordSpec:
    features: dict
    fps: int
    robot_type: str
    camera: str
    image_size: tuple[int, int]        # (width, height) the camera is recorded at
    repo_id: str = "lfd/trials"

    @staticmethod
    def for_env(task: str, camera: str, image_size: tuple[int, int], repo_id: str | None = None,
                **env_kwargs) -> RecordSpec:
        """The features of `task`'s env: its state and action names, one camera."""
        import lfd.envs

        env = lfd.envs.make(task, **env_kwargs)
        try:
            u = env.unwrapped
            state, action = list(u.state_names), list(u.action_names)
            fps, robot = int(round(u.metadata["render_fps"])), u.env_info.robot
        finally:
            env.close()
        w, h = image_size
        feats = {"observation.state": {"dtype": "float32", "shape": (len(state),), "names": state},
                 "action": {"dtype": "float32", "shape": (len(action),), "names": action},
                 f"observation.images.{camera}": {"dtype": "video", "shape": (h, w, 3),
                                                  "names": ["height", "width", "channels"]}}
        return RecordSpec(feats, fps, robot, camera, (w, h), repo_id or f"lfd/{task}_trials")


class TrialDataset:
    """A chunk's dataset: the runner's collector (`begin`, `step`) and its `on_trial` (`keep`)."""

    def __init__(self, spec: RecordSpec, root: Path) -> None:
        import datasets
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        datasets.disable_progress_bars()
        os.environ.setdefault("SVT_LOG", "1")   # SVT-AV1: errors only, not its 20-line banner per episode
        self.spec, self.root, self.frames, self.task, self.rows = spec, Path(root), 0, "", []
        self.cameras: list[dict] = []          # per episode, the recorded camera's calibration
        self.camera, self.mount = None, None
        self.ds = LeRobotDataset.create(spec.repo_id, fps=spec.fps, features=spec.features, root=self.root,
                                        robot_type=spec.robot_type, use_videos=True, video_backend="pyav")

    def begin(self, task: str, obs: dict) -> None:
        """A trial starts: its task text and the camera's calibration, scaled to the recorded size."""
        from lfd.geometry.camera import Camera
        from lfd.sim.calibration import CameraCalibration

        self.frames, self.task = 0, task
        c, name = obs[S.CAMERA][self.spec.camera], self.spec.camera
        h, w = obs[S.PIXELS][name].shape[:2]
        mount = np.asarray(c.get("base_from_camera", np.eye(4)), float)
        cal = CameraCalibration(np.asarray(c["K"], float), np.asarray(c["dist"], float).reshape(5), mount, 0.0,
                                (0, 0)).at_resolution((w, h), self.spec.image_size)
        world = c.get("world_from_camera")             # None on a moving base: no world pose
        self.camera = Camera(cal.K, *self.spec.image_size, fps=self.spec.fps, dist=cal.dist,
                             world_from_camera=None if world is None else np.asarray(world, float))
        self.mount = mount.tolist()

    def step(self, obs: dict, action: np.ndarray) -> None:
        """One control step into lerobot's episode buffer (its images go to disk as they come)."""
        image = fit_image(obs[S.PIXELS][self.spec.camera], self.spec.image_size)
        self.ds.add_frame({"observation.state": np.asarray(obs[S.AGENT_POS], np.float32),
                           "action": np.asarray(action, np.float32),
                           f"observation.images.{self.spec.camera}": image, "task": self.task})
        self.frames += 1

    def keep(self, trials) -> None:
        """The trial just run (every trial is kept: failures are data too) saved as an episode."""
        from lfd.datasets.local import save_episode_quietly

        t, index = trials[-1], None
        if self.frames:
            save_episode_quietly(self.ds)
            index = self.ds.meta.total_episodes - 1
            self.cameras.append({self.spec.camera: self.camera})
        self.rows.append({"seed": t.seed, "success": t.success, "reason": t.reason, "steps": t.steps,
                          "episode_index": index})
        self.frames = 0

    def close(self) -> list[dict]:
        from lfd.datasets.calibration import write_dataset_calibration

        self.ds.finalize()
        write_dataset_calibration(self.root, self.cameras)
        return self.rows


def record_chunk(spec: RecordSpec, root: Path, run) -> list:
    """`run(collect, on_trial)` (the runner's run_trials over a chunk) recorded at `root`, its
    trials' rows in root's TRIALS_FILE; returns the trials."""
    ds = TrialDataset(spec, root)
    trials = run(ds, ds.keep)
    rows = ds.close()
    doc = {"fps": spec.fps, "camera": spec.camera, "base_from_camera": ds.mount, "trials": rows}
    (root / TRIALS_FILE).write_text(json.dumps(doc, indent=1) + "\n")
    return trials


def _merge(spec: RecordSpec, tmp: Path, progress: bool) -> None:
    """The chunks' datasets (tmp/part_*) into tmp/all, in trial order, with their calibrations and
    trial rows (episode indices shifted to the merged set's)."""
    from lfd.datasets.calibration import read_dataset_calibration, write_dataset_calibration
    from lfd.datasets.distributed import aggregate

    parts = sorted(tmp.glob("part_*"))
    docs = [json.loads((p / TRIALS_FILE).read_text()) for p in parts]
    counts = [sum(x["episode_index"] is not None for x in d["trials"]) for d in docs]
    full = [p for p, n in zip(parts, counts) if n]
    cams = [read_dataset_calibration(p, i) for p, n in zip(parts, counts) for i in range(n)]
    if len(full) == 1:
        full[0].rename(tmp / "all")
    elif full:
        aggregate(full, [spec.repo_id] * len(full), spec.repo_id, tmp / "all", progress)
    rows, shift = [], 0
    for d, n in zip(docs, counts):
        rows += [{**x, "episode_index": None if x["episode_index"] is None else x["episode_index"] + shift}
                 for x in d["trials"]]
        shift += n
    write_dataset_calibration(tmp / "all", cams)
    doc = {**docs[0], "trials": rows} if docs else {"fps": spec.fps, "trials": rows}
    (tmp / "all" / TRIALS_FILE).write_text(json.dumps(doc, indent=1) + "\n")


def record_trials(task: str, policy: str, episodes, options, spec: RecordSpec, out: str | Path, *,
                  workers: int = 1, progress: bool = False, **kwargs) -> list:
    """`run_trials_parallel` with every trial recorded as an episode of the dataset `out` (new or
    empty); returns the trials."""
    from lfd.eval.runner import run_trials_parallel
    from lfd.fileio import check_out_dir, partial_path, publish

    out = Path(out)
    check_out_dir(out, "--record")
    tmp = partial_path(out)
    tmp.mkdir()
    try:
        trials = run_trials_parallel(task, policy, episodes, options, workers=workers, progress=progress,
                                     record=(spec, tmp), **kwargs)
        _merge(spec, tmp, progress)
        publish(tmp / "all", out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return trials
