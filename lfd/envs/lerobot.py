"""lfd's environments as a LeRobot `EnvConfig`: `lerobot-eval --env.type=lfd --env.task=pour|pick|mobile`.

    lerobot-eval --env.discover_packages_path=lfd.envs --env.type=lfd --env.task=pour \\
        --policy.path=outputs/train/act/checkpoints/last/pretrained_model \\
        --eval.n_episodes=10 --eval.batch_size=1 --seed=1000 --output_dir=outputs/eval/act

`--env.discover_packages_path=lfd.envs` makes lerobot import this package and its modules (this
one registers the config, lfd.envs the gymnasium ids), so nothing of lerobot is patched.  Features:
`pixels/<camera>` -> `observation.images.<camera>`, `agent_pos` -> `observation.state` (9 joints),
`action` (8: 7 joint targets and the gripper).  Seed lerobot-eval with `--seed`; the env draws
each later episode's scene from that seed (vector autoreset), so a run replays exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig
from lerobot.utils.constants import ACTION, OBS_IMAGES, OBS_STATE

from lfd.envs import ENVS
from lfd.envs import spec as S

CAMERAS = {"pour": "front", "pick": "top", "mobile": "head"}
PICK_SIZE = (640, 480)    # the top camera the pick's models were trained on


@EnvConfig.register_subclass("lfd")
@dataclass
class LfdEnvConfig(EnvConfig):
    task: str | None = "pour"
    fps: int = 30
    episode_length: int = 600                 # control steps before truncation
    observation_width: int = 320              # pour's camera (pick's is fixed at 640 x 480)
    observation_height: int = 240
    source: str = "cup_small"                 # pour: containers and material
    target: str = "cup_large"
    material: str = "beads"
    layout: str = "far"
    pick_target: str | None = None            # pick: the object asked for (None: drawn per scene)
    mobile_camera_size: int = 416             # mobile: the head camera's square side (px)
    features: dict[str, PolicyFeature] = field(default_factory=dict)
    features_map: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.task not in CAMERAS:
            raise ValueError(f"--env.task={self.task}: choose one of {', '.join(CAMERAS)}")
        cam = CAMERAS[self.task]
        w, h = {"pick": PICK_SIZE, "mobile": (self.mobile_camera_size,) * 2}.get(
            self.task, (self.observation_width, self.observation_height))
        n_action, n_state = (len(S.ACTION_NAMES), len(S.STATE_NAMES)) if self.task != "mobile" else _mobile_sizes()
        self.features = {ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(n_action,)),
                         S.AGENT_POS: PolicyFeature(type=FeatureType.STATE, shape=(n_state,)),
                         f"{S.PIXELS}/{cam}": PolicyFeature(type=FeatureType.VISUAL, shape=(h, w, 3))}
        self.features_map = {ACTION: ACTION, S.AGENT_POS: OBS_STATE, f"{S.PIXELS}/{cam}": f"{OBS_IMAGES}.{cam}"}

    @property
    def package_name(self) -> str:
        return "lfd.envs"

    @property
    def gym_id(self) -> str:
        return ENVS.get(self.task)

    @property
    def gym_kwargs(self) -> dict:
        if self.task == "pick":
            return {"target": self.pick_target, "max_episode_steps": self.episode_length}
        if self.task == "mobile":
            return {"camera_size": self.mobile_camera_size, "max_episode_steps": self.episode_length}
        return {"source": self.source, "target": self.target, "material": self.material, "layout": self.layout,
                "width": self.observation_width, "height": self.observation_height, "control_hz": float(self.fps),
                "max_episode_steps": self.episode_length}


def _mobile_sizes() -> tuple[int, int]:
    from lfd.envs.mobile import ACTION_NAMES, STATE_NAMES

    return len(ACTION_NAMES), len(STATE_NAMES)
