"""`lerobot`: a LeRobot checkpoint (ACT, diffusion, ... as `lerobot-train` saves it) as an lfd policy.

    from lfd.policies import PolicyOptions, make_policy
    policy = make_policy("lerobot", env_info, PolicyOptions(checkpoint="outputs/train/act/checkpoints/last/pretrained_model"))

The checkpoint's own pre- and post-processors run around `select_action`, exactly as in
lerobot-eval: observations become `observation.images.<camera>` (float, [0, 1], CHW, area-averaged
to the size the checkpoint was trained on when the env's camera is larger) and
`observation.state` (the 9 joints); its action (8: joint targets and the gripper) goes to the env.
It looks at every step (`camera_every = 1`) and never finishes by itself: the env's episode
length ends its trials.
"""

from __future__ import annotations

import contextlib
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfd.envs import spec as S
from lfd.envs.spec import EnvInfo
from lfd.errors import LfdUserError
from lfd.geometry.crop import fit_image
from lfd.policies.base import PolicyOptions, register_policy
from lfd.policies.scene_state import CONTAINER_NAMES, POUR_SCENE_NAMES, pour_scene_state, with_clock

ENV_STATE = "observation.environment_state"


@dataclass
class LeRobotReport:
    checkpoint: str = ""
    policy_type: str = ""
    steps: int = 0


class LeRobotPolicy:
    camera_every = 1      # 0 for a state-based checkpoint: it reads no image after the first frame

    def __init__(self, env_info: EnvInfo, checkpoint: Path, device: str = "cpu", demo=None) -> None:
        from lerobot.configs.policies import PreTrainedConfig
        from lerobot.policies.factory import get_policy_class, make_pre_post_processors

        checkpoint = Path(checkpoint)
        if not (checkpoint / "config.json").is_file() or not (checkpoint / "model.safetensors").is_file():
            raise LfdUserError(f"--checkpoint {checkpoint}: not a LeRobot checkpoint (needs config.json and "
                               "model.safetensors, e.g. outputs/train/X/checkpoints/last/pretrained_model)")
        cfg = PreTrainedConfig.from_pretrained(checkpoint, local_files_only=True)
        cfg.device = device
        with contextlib.redirect_stdout(io.StringIO()):   # lerobot prints "Loading weights from local directory"
            self.policy = get_policy_class(cfg.type).from_pretrained(checkpoint, config=cfg, local_files_only=True)
        self.policy.eval()
        overrides = {"device_processor": {"device": device}}
        self.pre, self.post = make_pre_post_processors(cfg, pretrained_path=str(checkpoint),
                                                       preprocessor_overrides=overrides)
        self.env_info = env_info
        self._report = LeRobotReport(str(checkpoint), cfg.type)
        self._task = ""
        self._check_features(cfg, checkpoint)
        self.demo, self._env_state = demo, None
        self.reads_scene = ENV_STATE in cfg.input_features   # the containers of the first frame (+ the clock)
        self.scene_width = int(cfg.input_features[ENV_STATE].shape[0]) if self.reads_scene else 0
        if self.scene_width not in (0, len(CONTAINER_NAMES), len(POUR_SCENE_NAMES)):
            raise LfdUserError(f"--checkpoint {checkpoint}: its environment_state has {self.scene_width} values; lfd "
                               f"gives {len(POUR_SCENE_NAMES)} ({', '.join(POUR_SCENE_NAMES)}) or the first "
                               f"{len(CONTAINER_NAMES)}; train on `lfd dataset rollouts --env-state`")
        if self.reads_scene and demo is None:
            raise LfdUserError(f"--checkpoint {checkpoint}: a state-based policy reads the containers in the roles "
                               "of its human demo; pass that demo's dataset with --dataset")
        self.images = any(k.startswith("observation.images.") for k in cfg.input_features)
        self.image_sizes = {k.removeprefix("observation.images."): (int(f.shape[2]), int(f.shape[1]))
                            for k, f in cfg.input_features.items() if k.startswith("observation.images.")}   # (w, h)
        self.camera_every = 1 if self.images else 0

    def _check_features(self, cfg, checkpoint: Path) -> None:
        """A checkpoint of another task (or camera) is refused by name, before any trial."""
        cams = {f"observation.images.{c}" for c in self.env_info.cameras}
        wanted = {k for k in cfg.input_features if k.startswith("observation.images.")}
        if wanted - cams or (ENV_STATE in cfg.input_features and self.env_info.task != "pour"):
            raise LfdUserError(f"--checkpoint {checkpoint}: trained on {', '.join(sorted(cfg.input_features))}, which "
                               f"the {self.env_info.task} env does not give (its cameras: "
                               f"{', '.join(self.env_info.cameras)}); pass a checkpoint trained for this task")

    def reset(self, obs: dict, task: str) -> None:
        self.policy.reset()
        self._task, self._report.steps = task, 0
        self._env_state = pour_scene_state(obs, self.demo) if self.reads_scene else None

    def act(self, obs: dict) -> np.ndarray:
        import torch
        from lerobot.envs.utils import preprocess_observation

        raw = {S.AGENT_POS: obs[S.AGENT_POS]}
        if self.images:     # each camera at the size the checkpoint was trained on
            raw[S.PIXELS] = {cam: fit_image(rgb, self.image_sizes.get(cam)) for cam, rgb in obs[S.PIXELS].items()}
        if self._env_state is not None:
            raw["environment_state"] = with_clock(self._env_state, self._report.steps, self.env_info.control_dt,
                                                  self.scene_width)
        batch = preprocess_observation(raw)
        batch["task"] = [self._task]
        with torch.inference_mode():
            action = self.post(self.policy.select_action(self.pre(batch)))
        self._report.steps += 1
        return action[0].detach().cpu().numpy().astype(np.float64)

    def report(self) -> LeRobotReport:
        return self._report

    def marks(self) -> list:
        return []


@register_policy("lerobot", ("pour", "pick"), "a LeRobot checkpoint (ACT, diffusion, ...) from lerobot-train; "
                 "--checkpoint DIR (a pretrained_model folder)")
def make_lerobot(env_info: EnvInfo, opts: PolicyOptions) -> LeRobotPolicy:
    demo = None
    if opts.datasets and env_info.task == "pour":
        from lfd.policies.pour import load_demo

        demo = load_demo(opts.datasets[0], opts.episode)
    return LeRobotPolicy(env_info, opts.need("checkpoint", "--checkpoint", "the lerobot policy runs a trained "
                                             "checkpoint"), opts.device, demo)
