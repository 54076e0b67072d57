"""Open a local LeRobot dataset without ever reaching for the Hub.

lerobot 0.6.1 falls back to downloading from the Hugging Face Hub when a local root lacks a file
(a missing meta/episodes folder, a data parquet, a video): offline that ends in a network
traceback, online it would fetch someone else's dataset.  `damage` lists what a root lacks (or
holds torn: JSON, parquet) before lerobot is asked; `open_dataset` refuses such a root with one line naming the file, and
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
JSON_FILES = ("meta/info.json", "meta/stats.json")   # stats.json is optional; info.json is not


def _first_line(exc: BaseException) -> str:
    text = str(exc).splitlines()[0][:120] if str(exc) else ""
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _parquet_problem(path: Path) -> str | None:
    """Why a parquet file cannot be read (its footer and schema), or None."""
    import pyarrow.parquet as pq

    try:
        pq.read_metadata(path)
    except Exception as exc:  # noqa: BLE001 - a torn file raises whatever pyarrow raises
        return f"unreadable parquet, truncated or not a parquet file ({_first_line(exc)})"
    return None


def _video_problem(path: Path) -> str | None:
    """Why a video file does not open as a video (a truncated MP4 loses its index), or None."""
    import av

    try:
        with av.open(str(path)) as c:
            if not c.streams.video:
                return "holds no video stream"
    except (av.error.FFmpegError, OSError, ValueError) as exc:
        return f"video does not open, truncated or damaged ({type(exc).__name__})"
    return None


def _needed(root: Path, info: dict, episodes: list[Path]) -> set[str]:
    import pandas as pd

    ep = pd.concat([pd.read_parquet(p) for p in episodes])
    need = {info["data_path"].format(chunk_index=int(c), file_index=int(f))
            for c, f in zip(ep["data/chunk_index"], ep["data/file_index"])}
    for key, spec in info.get("features", {}).items():
        if spec.get("dtype") == "video" and f"videos/{key}/chunk_index" in ep:
            need |= {info["video_path"].format(video_key=key, chunk_index=int(c), file_index=int(f))
                     for c, f in zip(ep[f"videos/{key}/chunk_index"], ep[f"videos/{key}/file_index"])}
    return need


def damage(root: str | Path) -> list[str]:
    """What is wrong with a local v3 dataset root's files, as `path: why` (relative paths), before
    lerobot is asked: missing files, JSON that does not parse, parquet files that do not open.
    [] when every file lerobot will read is there and opens (videos are decoded by validate)."""
    root = Path(root)
    out = [f"{f}: missing" for f in REQUIRED if not (root / f).is_file()]
    parsed = {}
    for rel in JSON_FILES:
        if (root / rel).is_file():
            try:
                parsed[rel] = json.loads((root / rel).read_text())
            except (ValueError, UnicodeDecodeError) as exc:
                out.append(f"{rel}: not valid JSON ({_first_line(exc)})")
    if (root / "meta/tasks.parquet").is_file() and (why := _parquet_problem(root / "meta/tasks.parquet")):
        out.append(f"meta/tasks.parquet: {why}")
    episodes = sorted((root / "meta" / "episodes").glob("chunk-*/file-*.parquet"))
    if not episodes:
        out.append("meta/episodes/chunk-000/file-000.parquet: missing")
    out += [f"{p.relative_to(root)}: {why}" for p in episodes if (why := _parquet_problem(p))]
    if out:
        return out
    try:
        need = _needed(root, parsed["meta/info.json"], episodes)
    except (KeyError, ValueError, TypeError) as exc:
        return [f"meta/info.json or meta/episodes: inconsistent ({_first_line(exc)})"]
    for rel in sorted(need):
        if not (root / rel).is_file():
            out.append(f"{rel}: missing")
        elif (why := (_parquet_problem if rel.endswith(".parquet") else _video_problem)(root / rel)):
            out.append(f"{rel}: {why}")
    return out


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


@contextlib.contextmanager
def _quiet_datasets():
    """`datasets` logs a failed read at ERROR before raising it; the raised error is reported instead."""
    import logging

    log = logging.getLogger("datasets")
    level = log.level
    log.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        log.setLevel(level)


def save_episode_quietly(ds) -> None:
    """`ds.save_episode()` without HF datasets' per-episode "Map" bar: lerobot's own parquet reader
    turns the bars back on when it finishes (its SuppressProgressBars), so they are turned off again
    before each save; the caller's own progress bar is enough."""
    import datasets

    datasets.disable_progress_bars()
    ds.save_episode()


def repo_id_of(root: Path) -> str:
    """The name lfd wrote the dataset under (a build's plan or a rollout job), else local/<folder>."""
    with contextlib.suppress(Exception):
        return json.loads((root / "meta" / "lfd_build.json").read_text())["plan"]["repo_id"]
    with contextlib.suppress(Exception):
        return json.loads((root / "meta" / "lfd_rollouts.json").read_text())["job"]["repo_id"]
    return f"local/{root.name}"


def check_local(root: str | Path) -> None:
    """LfdUserError (one line: the first problem and the fix) unless `root` is a whole local dataset."""
    root = Path(root)
    if not (root / "meta" / "info.json").is_file():
        raise LfdUserError(f"{root}: not a LeRobot dataset (no meta/info.json); build one with `lfd dataset build`")
    found = damage(root)
    if found:
        more = f" and {len(found) - 1} more" if len(found) > 1 else ""
        raise LfdUserError(f"{root}: the dataset is damaged: {found[0]}{more}; rebuild it with "
                           f"`lfd dataset build` (lfd dataset validate {root} lists what is wrong)")


def open_dataset(root: str | Path, episodes: list[int] | None = None, repo_id: str | None = None):
    """A LeRobotDataset of a complete local root (else LfdUserError naming the first missing file)."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = Path(root)
    check_local(root)
    try:
        with hub_offline(), _quiet_datasets():
            return LeRobotDataset(repo_id or repo_id_of(root), root=root, episodes=episodes, video_backend="pyav")
    except LfdUserError:
        raise
    except Exception as exc:  # noqa: BLE001 - lerobot's many failure types on a damaged root mean one thing here
        raise LfdUserError(f"{root}: lerobot cannot read this dataset ({type(exc).__name__}: "
                           f"{str(exc).splitlines()[0][:160] if str(exc) else ''}); rebuild it with `lfd dataset build`") from None
