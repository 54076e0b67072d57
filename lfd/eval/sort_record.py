"""The robot's sorting episodes as a LeRobot v3 dataset (`lfd eval sort --record ROOT`): one
episode per trial, at FPS frames a second of simulated time, with the features of lfd's rollouts
(`lfd.eval.rollouts`): `observation.state` (the Panda's 9 joints as the encoders report),
`action` (8: the joint targets and the gripper command the controller was given) and
`observation.images.head` (the head camera, downscaled to IMAGE_SIZE).  `meta/lfd_sort.json`
holds every trial's Table I counts, episode by episode.  The set is written in `.NAME.partial`
and renamed when complete.

    from lfd.eval.sort_record import SortRecorder
    rec = SortRecorder("outputs/sort_ds")
    row = run_trial("cluttered", "ours", "colour", seed=1000, record=rec)
    rec.close()
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

from lfd.datasets.local import save_episode_quietly

FPS = 10
IMAGE_SIZE = (160, 120)      # width, height of the recorded head camera
META_FILE = "meta/lfd_sort.json"
CAMERA = "observation.images.head"


class SortRecorder:
    """Collects a trial's frames (`step`, called every control step), saves them as an episode
    (`end`), and publishes the dataset (`close`)."""

    def __init__(self, out: str | Path, repo_id: str = "lfd/sort") -> None:
        import datasets
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        from lfd.eval.rollouts import robot_features
        from lfd.fileio import check_out_dir, partial_path

        self.out = Path(out)
        check_out_dir(self.out)
        self.tmp = partial_path(self.out)
        features = robot_features({"head": IMAGE_SIZE})
        datasets.disable_progress_bars()
        self.ds = LeRobotDataset.create(repo_id, fps=FPS, features=features, root=self.tmp, robot_type="franka_panda",
                                        use_videos=True, video_backend="pyav")
        self.rows, self.trial, self.task, self.next_t = [], None, "", 0.0

    def begin(self, trial, task: str) -> None:
        self.trial, self.task, self.next_t = trial, task, float(trial.d.time)

    def step(self, q_target: np.ndarray, grip: float) -> None:
        """One control step: a frame when FPS says one is due."""
        import cv2

        t = self.trial
        if t.d.time + 1e-9 < self.next_t:
            return
        self.next_t += 1.0 / FPS
        state = t.d.qpos[np.r_[t.ctl.chain.qpos_adr, t.ctl.finger_adr]].astype(np.float32)
        image = cv2.resize(t.renderer.rgb(t.d), IMAGE_SIZE, interpolation=cv2.INTER_AREA)
        self.ds.add_frame({"observation.state": state, "action": np.r_[q_target, grip].astype(np.float32),
                           CAMERA: image, "task": self.task})

    def end(self, row: dict) -> None:
        save_episode_quietly(self.ds)
        self.rows.append({**row, "episode_index": self.ds.meta.total_episodes - 1})
        self.trial = None

    def discard(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)

    def close(self) -> Path:
        from lfd.fileio import publish

        try:
            self.ds.finalize()
            (self.tmp / META_FILE).write_text(json.dumps({"fps": FPS, "trials": self.rows}, indent=1) + "\n")
        except Exception:
            self.discard()
            raise
        return publish(self.tmp, self.out)
