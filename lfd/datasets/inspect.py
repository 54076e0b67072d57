"""`lfd dataset info` and `lfd dataset validate`: what a dataset holds, and whether it is sound.

    from lfd.datasets.inspect import dataset_info, validate_dataset
    problems = validate_dataset("datasets/pour")     # [] when sound
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lfd import constants as C
from lfd.datasets.calibration import CALIBRATION_FILE, read_dataset_calibration
from lfd.errors import LfdUserError


def _load(root: Path):
    from lfd.datasets.local import open_dataset

    return open_dataset(root)


def dataset_info(root: str | Path) -> dict:
    root = Path(root)
    ds = _load(root)
    feats = {k: {"dtype": v["dtype"], "shape": list(v["shape"])} for k, v in ds.meta.features.items()}
    for k, v in ds.meta.features.items():
        if v["dtype"] == "video":   # h264 where the build copied the input's stream
            feats[k]["codec"] = (v.get("info") or {}).get("video.codec")
    quality = json.loads((root / C.QC_FILE).read_text()) if (root / C.QC_FILE).is_file() else []
    return {"root": str(root), "repo_id": ds.repo_id, "fps": ds.fps, "episodes": ds.meta.total_episodes,
            "frames": ds.meta.total_frames, "features": feats,
            "tasks": sorted(ds.meta.tasks.index.tolist()) if hasattr(ds.meta.tasks, "index") else [],
            "calibration": (root / CALIBRATION_FILE).is_file(),
            "flagged_episodes": [q["episode_index"] for q in quality if q.get("flagged")],
            "quality": quality}


def _video_frames(path: Path) -> int | str:
    """Frames a video decodes to, or why it does not (a truncated or foreign file)."""
    import av

    try:
        with av.open(str(path)) as c:
            return sum(1 for _ in c.decode(video=0))
    except (av.error.FFmpegError, OSError, ValueError) as exc:
        return f"video does not decode, truncated or damaged ({type(exc).__name__}: {str(exc)[:100]})"


def validate_dataset(root: str | Path) -> list[str]:
    """Schema, frame counts against the videos, monotonic timestamps, finite values, calibration."""
    from lfd.datasets.local import damage

    root = Path(root)
    if (root / "meta" / "info.json").is_file() and (found := damage(root)):
        return found   # damage is a finding, not a Hub download
    ds = _load(root)
    problems: list[str] = []
    data = ds.hf_dataset.with_format("numpy")
    col = {k: np.asarray(data[k][:]) for k in ("episode_index", "timestamp", "frame_index")}
    ep_idx, t, frame_idx = col["episode_index"], col["timestamp"].reshape(-1), col["frame_index"].reshape(-1)
    if len(data) != ds.meta.total_frames:
        problems.append(f"meta/info.json: total_frames {ds.meta.total_frames} != {len(data)} rows")
    for key, spec in ds.meta.features.items():
        if spec["dtype"] in ("float32", "float64"):
            values = np.asarray(data[key][:], dtype=np.float64).reshape(len(data), -1)
            if values.shape[1] != int(np.prod(spec["shape"])):
                problems.append(f"{key}: {values.shape[1]} values per frame != declared {tuple(spec['shape'])}")
            if not np.all(np.isfinite(values)):
                problems.append(f"{key}: {int((~np.isfinite(values)).sum())} non-finite values")
    for e in range(ds.meta.total_episodes):
        sel = ep_idx == e
        te, fe = t[sel], frame_idx[sel]
        if len(te) and (np.any(np.diff(te) <= 0) or not np.allclose(te, fe / ds.fps, atol=1e-4)):
            problems.append(f"episode {e}: timestamps not monotonic or != frame_index / fps")
        for key in ds.meta.video_keys:
            n = int(sel.sum())
            path = root / ds.meta.get_video_file_path(e, key)
            # v3 concatenates episodes into shared files: compare the episode's span, not the file
            ep_meta = ds.meta.episodes[e]
            start, end = ep_meta[f"videos/{key}/from_timestamp"], ep_meta[f"videos/{key}/to_timestamp"]
            if abs((end - start) * ds.fps - n) > 0.5:
                problems.append(f"{path}: episode {e} spans {(end - start) * ds.fps:.1f} frames, data has {n}")
    for key in ds.meta.video_keys:
        files = sorted((root / "videos" / key).rglob("*.mp4"))
        counts = {p: _video_frames(p) for p in files}
        torn = [f"{p.relative_to(root)}: {why}" for p, why in counts.items() if isinstance(why, str)]
        problems += torn
        total = sum(n for n in counts.values() if not isinstance(n, str))
        if not torn and total != ds.meta.total_frames:
            problems.append(f"videos/{key}: {total} decoded frames != {ds.meta.total_frames} data frames")
    try:
        read_dataset_calibration(root)
    except LfdUserError as exc:
        problems.append(str(exc))
    return problems
