"""Shared test setup: offscreen GL, the shared menagerie and real-data locations; small real inputs
made once per session (a recorded pour demo as a LeRobot dataset, tiny untrained LeRobot ACT
checkpoints shaped for each task's observations)."""

from __future__ import annotations

import os
import socket
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
REAL_DATA = SHARED / "data" / "real"

os.environ.setdefault("MUJOCO_GL", "egl")
# one core per xdist worker (the suite runs two on two cores): torch's and OpenMP's pools, here and
# in the subprocesses the tests start (lerobot-train, lerobot-eval), would otherwise run 2 threads
# each and oversubscribe the cores
os.environ.setdefault("OMP_NUM_THREADS", "1")
if (SHARED / "menagerie").is_dir():
    os.environ.setdefault("MENAGERIE_ROOT", str(SHARED / "menagerie"))


def real_data(sub: str) -> Path:
    """A folder of ../shared/data/real, or skip the test with a clear message when it is absent."""
    path = REAL_DATA / sub
    if not path.exists():
        pytest.skip(f"real data {path} not present (it lives beside the checkout, not in the repo)")
    return path


def made_once(tmp_path_factory, name: str, make) -> Path:
    """A folder `make(path)` fills, made once per test run and shared by its xdist workers.

    Each worker has its own session: a session fixture would otherwise be built by both workers
    (the same minutes twice).  The first worker to ask builds it under a file lock in the run's
    shared temp folder; the others wait for the lock and reuse it.  Tests only read it.
    """
    from filelock import FileLock

    worker = os.environ.get("PYTEST_XDIST_WORKER")
    base = tmp_path_factory.getbasetemp()
    path = (base.parent if worker else base) / f"shared-{name}"
    with FileLock(f"{path}.lock"):
        if not (path / ".made").is_file():
            if path.exists():                       # a build that failed in another worker: start over
                import shutil

                shutil.rmtree(path)
            path.mkdir(parents=True)
            make(path)
            (path / ".made").touch()
    return path


def venv_tool(name: str) -> str:
    """A console script installed beside the running Python (the venv may not be on PATH)."""
    import shutil
    import sys

    path = Path(sys.executable).parent / name
    return str(path) if path.exists() else (shutil.which(name) or name)

@pytest.fixture
def no_network(monkeypatch):
    """Every connection attempt and address lookup is recorded and refused; tests assert none was made."""
    attempts = []

    def refuse(*args, **kwargs):
        attempts.append(args[1:] if args else kwargs)
        raise OSError("network disabled in this test")

    for target, name in ((socket.socket, "connect"), (socket.socket, "connect_ex"),
                         (socket, "create_connection"), (socket, "getaddrinfo")):
        monkeypatch.setattr(target, name, refuse)
    return attempts



CAMERAS = {"pour": ("front", 240, 320), "pick": ("top", 480, 640)}


@pytest.fixture(scope="session")
def pour_dataset(tmp_path_factory):
    """A 6 s scripted pour (seed 4, 320x240, cup_small -> cup_large, beads) built into a dataset."""
    from lfd.datasets.build import build_dataset
    from lfd.datasets.extract import ExtractOptions
    from lfd.sim.camera import CameraConfig
    from lfd.sim.record import record_demo

    def make(root: Path) -> None:
        record_demo(root / "demo", seed=4, duration=6.0, source="cup_small", target="cup_large", material="beads",
                    camera=CameraConfig(width=320, height=240))
        build_dataset([root / "demo"], root / "ds", repo_id="lfd/ds", opts=ExtractOptions(hands=False))

    return made_once(tmp_path_factory, "pour", make) / "ds"


def tiny_act(out, camera: str, h: int, w: int):
    """An untrained ACT (32-wide, one layer each, chunks of 10) saved as lerobot-train saves one."""
    import torch
    from lerobot.configs import FeatureType, PolicyFeature
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy
    from lerobot.policies.factory import make_pre_post_processors

    torch.manual_seed(0)
    image = f"observation.images.{camera}"
    cfg = ACTConfig(input_features={image: PolicyFeature(FeatureType.VISUAL, (3, h, w)),
                                    "observation.state": PolicyFeature(FeatureType.STATE, (9,))},
                    output_features={"action": PolicyFeature(FeatureType.ACTION, (8,))},
                    chunk_size=10, n_action_steps=10, dim_model=32, n_heads=2, dim_feedforward=64, n_encoder_layers=1,
                    n_decoder_layers=1, n_vae_encoder_layers=1, latent_dim=8, pretrained_backbone_weights=None,
                    device="cpu", push_to_hub=False)
    stats = {"observation.state": {"mean": torch.zeros(9), "std": torch.ones(9)},
             "action": {"mean": torch.zeros(8), "std": torch.ones(8)},
             image: {"mean": torch.full((3, 1, 1), 0.5), "std": torch.full((3, 1, 1), 0.25)}}
    pre, post = make_pre_post_processors(cfg, dataset_stats=stats)
    for part in (ACTPolicy(cfg), pre, post):
        part.save_pretrained(out)
    return out


@pytest.fixture(scope="session")
def act_checkpoints(tmp_path_factory):
    root = tmp_path_factory.mktemp("act")
    return {task: tiny_act(root / task, *cam) for task, cam in CAMERAS.items()}
