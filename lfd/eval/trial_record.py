"""Every evaluated trial as one episode of a LeRobot v3 dataset (`lfd eval mobile --record ROOT`):
what the robot saw and did, successes and failures alike, ready for `lerobot-train` or a look in
`lfd dataset view`.

    from lfd.eval.trial_record import RecordSpec, record_trials
    spec = RecordSpec.for_env("mobile", camera="head", image_size=(208, 208))
    trials = record_trials("mobile", "mobile_fsm", episodes, opts, spec, "datasets/mobile_trials", workers=2)

Frames: one per control step (the env's fps), `observation.state` (agent_pos as the encoders
report it), `action` (what the env was given) and `observation.images.<camera>` (rendered every
step while recording, downscaled to `image_size`).  `meta/lfd_trials.json` has each trial's seed,
success, reason and steps, with its episode index.  Each worker writes its chunk of trials as a
dataset of its own in `.ROOT.partial/`; lerobot's `aggregate_datasets` merges them in trial order
and the whole is renamed to ROOT when complete.
"""

from __future__ import annotations

import json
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
        self.spec, self.root, self.frames, self.task, self.rows = spec, Path(root), [], "", []
        self.ds = LeRobotDataset.create(spec.repo_id, fps=spec.fps, features=spec.features, root=self.root,
                                        robot_type=spec.robot_type, use_videos=True, video_backend="pyav")

    def begin(self, task: str, obs: dict) -> None:
        self.frames, self.task = [], task

    def step(self, obs: dict, action: np.ndarray) -> None:
        image = fit_image(obs[S.PIXELS][self.spec.camera], self.spec.image_size)
        self.frames.append({"observation.state": np.asarray(obs[S.AGENT_POS], np.float32),
                            "action": np.asarray(action, np.float32),
                            f"observation.images.{self.spec.camera}": image, "task": self.task})

    def keep(self, trials) -> None:
        from lfd.datasets.local import save_episode_quietly

        t, index = trials[-1], None
        if self.frames:
            for frame in self.frames:
                self.ds.add_frame(frame)
            save_episode_quietly(self.ds)
            index = self.ds.meta.total_episodes - 1
        self.rows.append({"seed": t.seed, "success": t.success, "reason": t.reason, "steps": t.steps,
                          "episode_index": index})
        self.frames = []

    def close(self) -> list[dict]:
        self.ds.finalize()
        return self.rows


def record_chunk(spec: RecordSpec, root: Path, run) -> list:
    """`run(collect, on_trial)` (the runner's run_trials over a chunk) recorded at `root`, its
    trials' rows in root's TRIALS_FILE; returns the trials."""
    ds = TrialDataset(spec, root)
    trials = run(ds, ds.keep)
    rows = ds.close()
    (root / TRIALS_FILE).write_text(json.dumps({"fps": spec.fps, "trials": rows}, indent=1) + "\n")
    return trials


def _merge(spec: RecordSpec, tmp: Path, progress: bool) -> None:
    """The chunks' datasets (tmp/part_*) into tmp/all, in trial order."""
    import av
    from lerobot.datasets.aggregate import aggregate_datasets

    from lfd.datasets.distributed import no_bars, restat
    from lfd.datasets.local import hub_offline

    parts = sorted(tmp.glob("part_*"))
    rows = [json.loads((p / TRIALS_FILE).read_text())["trials"] for p in parts]
    full = [p for p, r in zip(parts, rows) if any(x["episode_index"] is not None for x in r)]
    if len(full) == 1:
        full[0].rename(tmp / "all")
    elif full:
        av.logging.set_libav_level(av.logging.ERROR)
        with hub_offline(), no_bars(not progress):
            aggregate_datasets([spec.repo_id] * len(full), spec.repo_id, roots=full, aggr_root=tmp / "all")
        restat(tmp / "all")
    out, shift = [], 0
    for r in rows:
        out += [{**x, "episode_index": None if x["episode_index"] is None else x["episode_index"] + shift} for x in r]
        shift += sum(x["episode_index"] is not None for x in r)
    (tmp / "all" / "meta").mkdir(parents=True, exist_ok=True)
    (tmp / "all" / TRIALS_FILE).write_text(json.dumps({"fps": spec.fps, "trials": out}, indent=1) + "\n")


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
