"""Open a local LeRobot dataset without ever reaching for the Hub.

lerobot 0.6.1 falls back to downloading from the Hugging Face Hub when a local root lacks a file
(a missing meta/episodes folder, a data parquet, a video): offline that ends in a network
traceback, online it would fetch someone else's dataset.  `missing_files` lists what a root lacks
before lerobot is asked; `open_dataset` refuses such a root with one line naming the file, and
opens a complete one with the Hub switched off.

    from lfd.datasets.local import open_dataset
    ds = open_dataset("outputs/pour/ds_beads", episodes=[0])     # a LeRobotDataset, pyav videos
"""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path

from lfd.errors import LfdUserError

REQUIRED = ("meta/info.json", "meta/tasks.parquet")


def missing_files(root: str | Path) -> list[str]:
    """Files a local v3 dataset root needs and lacks (paths relative to it); [] when complete."""
    root = Path(root)
    out = [f for f in REQUIRED if not (root / f).is_file()]
    if out:
        return out
    episodes = sorted((root / "meta" / "episodes").glob("chunk-*/file-*.parquet"))
    if not episodes:
        return ["meta/episodes/chunk-000/file-000.parquet"]
    try:
        info = json.loads((root / "meta" / "info.json").read_text())
        import pandas as pd

        ep = pd.concat([pd.read_parquet(p) for p in episodes])
    except Exception as exc:  # noqa: BLE001 - a torn JSON or parquet is damage to report, whatever its type
        return [f"meta/ (unreadable: {type(exc).__name__}: {str(exc).splitlines()[0][:100] if str(exc) else ''})"]
    need = {info["data_path"].format(chunk_index=int(c), file_index=int(f))
            for c, f in zip(ep["data/chunk_index"], ep["data/file_index"])}
    for key, spec in info.get("features", {}).items():
        if spec.get("dtype") == "video" and f"videos/{key}/chunk_index" in ep:
            need |= {info["video_path"].format(video_key=key, chunk_index=int(c), file_index=int(f))
                     for c, f in zip(ep[f"videos/{key}/chunk_index"], ep[f"videos/{key}/file_index"])}
    return sorted(p for p in need if not (root / p).is_file())


@contextlib.contextmanager
def hub_offline():
    """The Hugging Face Hub switched off for the block (env and huggingface_hub's constant)."""
    import huggingface_hub.constants as hc

    before_env, before = os.environ.get("HF_HUB_OFFLINE"), hc.HF_HUB_OFFLINE
    os.environ["HF_HUB_OFFLINE"], hc.HF_HUB_OFFLINE = "1", True
    try:
        yield
    finally:
        hc.HF_HUB_OFFLINE = before
        if before_env is None:
            os.environ.pop("HF_HUB_OFFLINE", None)
        else:
            os.environ["HF_HUB_OFFLINE"] = before_env


def repo_id_of(root: Path) -> str:
    build = root / "meta" / "lfd_build.json"
    with contextlib.suppress(Exception):
        return json.loads(build.read_text())["plan"]["repo_id"]
    return f"local/{root.name}"


def open_dataset(root: str | Path, episodes: list[int] | None = None, repo_id: str | None = None):
    """A LeRobotDataset of a complete local root (else LfdUserError naming the first missing file)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = Path(root)
    if not (root / "meta" / "info.json").is_file():
        raise LfdUserError(f"{root}: not a LeRobot dataset (no meta/info.json); build one with `lfd dataset build`")
    missing = missing_files(root)
    if missing:
        more = f" and {len(missing) - 1} more" if len(missing) > 1 else ""
        raise LfdUserError(f"{root}: the dataset is damaged: {missing[0]} is missing{more}; rebuild it with "
                           f"`lfd dataset build` (lfd dataset validate {root} lists what is wrong)")
    try:
        with hub_offline():
            return LeRobotDataset(repo_id or repo_id_of(root), root=root, episodes=episodes, video_backend="pyav")
    except LfdUserError:
        raise
    except Exception as exc:  # noqa: BLE001 - lerobot's many failure types on a damaged root mean one thing here
        raise LfdUserError(f"{root}: lerobot cannot read this dataset ({type(exc).__name__}: "
                           f"{str(exc).splitlines()[0][:160] if str(exc) else ''}); rebuild it with `lfd dataset build`") from None
