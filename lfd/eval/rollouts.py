"""From one human demo to many robot episodes: run a policy (the pour's replay planner, the pick's
CVR-ZS chain) over seeded scenes and write the robot's own episodes as a LeRobot v3 dataset
(MimicGen/DemoGen's idea on lfd's pipeline).

    from lfd.eval.rollouts import RolloutJob, write_rollouts
    summary = write_rollouts(RolloutJob("pour", "replay", episodes=100, seed=0,
                                        from_dataset="outputs/pour/ds_beads", env_state=True), "outputs/rollouts/pour")

Features: `observation.state` (the 9 joints as the encoders report), `action` (8: joint targets and
the gripper, what the env was given), optionally `observation.environment_state` (the containers
lfd's perception sees in the first frame and the seconds since the episode began,
`lfd.policies.scene_state`) and
`observation.images.<camera>` (every step).  `meta/lfd_rollouts.json` records the job, the human
demo the episodes came from and, per scene, its seed, success, reason and whether it was kept.
The set is written in `.NAME.partial` and renamed when complete.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfd.envs import spec as S
from lfd.errors import LfdUserError
from lfd.geometry.crop import fit_image

ROLLOUTS_FILE = "meta/lfd_rollouts.json"
ENV_STATE = "observation.environment_state"
CAMERAS = {"pour": "front", "pick": "top"}


@dataclass(frozen=True)
class RolloutJob:
    task: str                         # pour | pick
    policy: str                       # a POLICIES name that does the task (replay, cvrzs_pick, ...)
    episodes: int                     # scenes to run
    seed: int = 0                     # scene i uses seed + i
    from_dataset: str | None = None   # pour: the human demo's dataset (episode `episode`)
    episode: int = 0
    images: bool = False              # record the camera every step
    env_state: bool = False           # pour: the perceived containers as environment_state
    only_successful: bool = False
    repo_id: str = "lfd/rollouts"
    max_steps: int | None = None
    hand_yaw: int = 0                 # pour planners: one hand yaw in every scene (PolicyOptions.hand_yaw)
    image_size: tuple[int, int] | None = None   # (width, height) the camera is recorded at; None: the env's
    rim_side: int = 0                 # pour planners: one side of the rim in every scene (PolicyOptions.rim_side)


def robot_features(cameras: dict[str, tuple[int, int]] | None = None) -> dict:
    """The Panda's episode features: `observation.state` (9 joints), `action` (8) and one
    `observation.images.<name>` video per camera (name -> (width, height))."""
    feats = {"observation.state": {"dtype": "float32", "shape": (len(S.STATE_NAMES),), "names": list(S.STATE_NAMES)},
             "action": {"dtype": "float32", "shape": (len(S.ACTION_NAMES),), "names": list(S.ACTION_NAMES)}}
    for cam, (w, h) in (cameras or {}).items():
        feats[f"observation.images.{cam}"] = {"dtype": "video", "shape": (h, w, 3), "names": ["height", "width", "channels"]}
    return feats


def _features(job: RolloutJob, cameras: dict[str, tuple[int, int]]) -> dict:
    from lfd.policies.scene_state import POUR_SCENE_NAMES

    cam = CAMERAS[job.task]
    feats = robot_features({cam: job.image_size or cameras[cam]} if job.images else None)
    if job.env_state:
        feats[ENV_STATE] = {"dtype": "float32", "shape": (len(POUR_SCENE_NAMES),), "names": POUR_SCENE_NAMES}
    return feats


class EpisodeBuffer:
    """A trial's frames, held until the trial's outcome says whether the dataset keeps them."""

    def __init__(self, job: RolloutJob, demo, control_dt: float) -> None:
        self.job, self.demo, self.frames, self.task, self._env_state = job, demo, [], "", None
        self.control_dt = control_dt
        self.camera = None          # the episode's calibrated camera (meta/lfd_calibration.json)

    def begin(self, task: str, obs: dict) -> None:
        from lfd.policies.scene_state import pour_scene_state

        self.frames, self.task = [], task
        self.camera = S.camera_from_obs(obs, CAMERAS[self.job.task])
        self._env_state = pour_scene_state(obs, self.demo) if self.job.env_state else None

    def step(self, obs: dict, action: np.ndarray) -> None:
        from lfd.policies.scene_state import with_clock

        frame = {"observation.state": np.asarray(obs[S.AGENT_POS], np.float32),
                 "action": np.asarray(action, np.float32), "task": self.task}
        if self._env_state is not None:
            frame[ENV_STATE] = with_clock(self._env_state, len(self.frames), self.control_dt)
        if self.job.images:
            cam = CAMERAS[self.job.task]
            frame[f"observation.images.{cam}"] = fit_image(obs[S.PIXELS][cam], self.job.image_size)
        self.frames.append(frame)


def _scene(job: RolloutJob) -> tuple[dict, dict, object]:
    """env kwargs, meter kwargs and the demo (pour: the human dataset's episode sets the scene)."""
    extra = {} if job.max_steps is None else {"max_episode_steps": job.max_steps}
    if job.task != "pour":
        return extra, {}, None
    if job.from_dataset is None:
        raise LfdUserError("--from-dataset: the pour's rollouts replay a human demo; pass its LeRobot dataset")
    from lfd.eval.pour import demo_scene

    env_kwargs, meter_kwargs, demo = demo_scene(job.from_dataset, job.episode)
    return {**env_kwargs, **extra}, meter_kwargs, demo


def check_job(job: RolloutJob) -> None:
    from lfd.eval.runner import TASKS
    from lfd.policies import POLICIES

    TASKS.get(job.task)
    entry = POLICIES.get(job.policy)
    if job.task not in entry.tasks:
        raise LfdUserError(f"--policy {job.policy}: does not do task '{job.task}' (it does {', '.join(entry.tasks)})")
    if job.image_size is not None and not job.images:
        raise LfdUserError("--image-size: only with --images (the size the camera is recorded at)")
    if job.env_state and job.task != "pour":
        raise LfdUserError("--env-state: only the pour has a perceived scene state (its two containers)")
    if job.from_dataset is not None:
        from lfd.datasets.local import check_local

        check_local(job.from_dataset)


def write_rollouts(job: RolloutJob, out: str | Path, progress: bool = True) -> dict:
    """Run the job and write its dataset at `out` (new or empty); returns the rollouts record."""
    import datasets
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from lfd.datasets.calibration import write_dataset_calibration
    from lfd.datasets.local import repo_id_of, save_episode_quietly
    from lfd.eval.runner import Episode, run_trials
    from lfd.fileio import check_out_dir, partial_path, publish
    from lfd.policies import PolicyOptions
    import lfd.envs

    out = Path(out)
    check_job(job)
    check_out_dir(out)
    env_kwargs, meter_kwargs, demo = _scene(job)
    probe = lfd.envs.make(job.task, **env_kwargs)
    cameras, fps, dt = probe.unwrapped.cameras, probe.unwrapped.metadata["render_fps"], probe.unwrapped.env_info.control_dt
    probe.close()
    tmp = partial_path(out)
    datasets.disable_progress_bars()   # lerobot's per-episode "Map" bars: ours is enough
    ds = LeRobotDataset.create(job.repo_id, fps=int(round(fps)), features=_features(job, cameras), root=tmp,
                               robot_type="franka_panda", use_videos=job.images, video_backend="pyav")
    buf, record, cams = EpisodeBuffer(job, demo, dt), [], []

    def keep(trials) -> None:
        t = trials[-1]
        kept = bool(buf.frames) and (t.success or not job.only_successful)
        if kept:
            for frame in buf.frames:
                ds.add_frame(frame)
            save_episode_quietly(ds)
            cams.append({CAMERAS[job.task]: buf.camera})
        record.append({"seed": t.seed, "success": t.success, "reason": t.reason, "steps": t.steps, "grasp":
                       getattr(t.report, "grasp", None), "kept": kept, "episode_index": ds.meta.total_episodes - 1 if kept else None})
        buf.frames = []

    opts = PolicyOptions(datasets=(job.from_dataset,) if job.from_dataset else (), episode=job.episode,
                         hand_yaw=job.hand_yaw, rim_side=job.rim_side)
    try:
        run_trials(job.task, job.policy, [Episode(job.seed + i) for i in range(job.episodes)], opts,
                   env_kwargs=env_kwargs, meter_kwargs=meter_kwargs, progress=progress, on_trial=keep, collect=buf,
                   camera_every=1 if job.images else None)   # the scene state needs the first frame only
        ds.finalize()
        if not any(r["kept"] for r in record):
            raise LfdUserError(f"no episode kept: 0 of {job.episodes} rollouts succeeded; try more --episodes "
                               "or drop --only-successful")
    except Exception:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    human = None if job.from_dataset is None else {
        "dataset": str(Path(job.from_dataset).resolve()), "episode": job.episode,
        "repo_id": repo_id_of(Path(job.from_dataset))}
    doc = {"job": dataclasses.asdict(job), "human_demo": human,
           "fps": int(round(fps)), "env_kwargs": env_kwargs, "episodes": record,
           "kept": sum(r["kept"] for r in record), "success_rate": float(np.mean([r["success"] for r in record]))}
    (tmp / ROLLOUTS_FILE).write_text(json.dumps(doc, indent=1) + "\n")
    write_dataset_calibration(tmp, cams)
    publish(tmp, out)
    return doc
