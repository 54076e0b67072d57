"""The tracks file written by `lfd perceive`: one row per (frame, container), Parquet or JSON.

Format `lfd.tracks` version 1 (the suffix picks the encoding: `.parquet` or `.json`).  Frame
"world" (camera.json has world_from_camera; z up) or "camera" (OpenCV camera frame); metres,
radians, seconds.  Columns:

| column | meaning |
|---|---|
| frame, time | frame index, frame / fps |
| track_id, role | stable container id (0..), "source" (moves and tilts most), "target", "other" |
| valid, reason | the fits are usable; "ok" or why not (occluded, image border, too few points, ...) |
| n_points, area_px, occluded_share | 3D points used, mask pixels, share of the outline behind nearer surfaces |
| center_x/y/z, axis_x/y/z, radius, height | THE cylinder: the surface fit (axis signs continuous, first up; radius at mid-height) |
| surface_taper, surface_residual, surface_inlier_fraction | d radius / d axis, rms radial residual (m), share of points on the wall |
| enclosing_center_x/y/z, enclosing_axis_x/y/z, enclosing_radius, enclosing_height, enclosing_residual | minimal enclosing cylinder of all the container's points |
| smooth_center_x/y/z, smooth_axis_x/y/z | zero-phase Savitzky-Golay smoothed cylinder |
| velocity_x/y/z | (smooth centre t+1 - t) * fps, m/s: action t |
| angular_velocity_x/y/z, rotation_angle, tilt | axis rotation t -> t+1 (rad/s, rad), tilt from up (rad) |

Invalid rows hold NaN (JSON null) in the numeric columns.  File-level metadata (Parquet schema
metadata key `lfd`, or the JSON `meta` object): format, version, frame, fps, n_frames, demo,
table plane (normal, offset: n . p + offset = 0) and the perception config used.

    from lfd.perception.tracks_io import read_tracks
    df, meta = read_tracks("tracks.parquet")
    df[(df.role == "source") & df.valid][["time", "center_z", "tilt"]]
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from lfd.errors import LfdUserError
from lfd.perception.config import PerceptionConfig
from lfd.perception.pipeline import ContainerTrack, ContainerTracks, CylinderSeries

FORMAT, VERSION = "lfd.tracks", 1
XYZ = ("x", "y", "z")


def _vec(prefix: str, arr: np.ndarray) -> dict:
    return {f"{prefix}_{c}": arr[:, i] for i, c in enumerate(XYZ)}


def _cyl_columns(prefix: str, s: CylinderSeries) -> dict:
    return {**_vec(f"{prefix}center", s.center), **_vec(f"{prefix}axis", s.axis),
            f"{prefix}radius": s.radius, f"{prefix}height": s.height}


def track_columns(t: ContainerTrack, fps: float) -> dict:
    n = len(t.valid)
    tr = t.trajectory
    return {
        "frame": np.arange(n), "time": np.arange(n) / fps, "track_id": np.full(n, t.id),
        "role": [t.role] * n, "valid": t.valid, "reason": t.reason, "n_points": t.n_points,
        "area_px": t.area_px, "occluded_share": t.occluded_share,
        **_cyl_columns("", t.surface),
        "surface_taper": t.surface.taper, "surface_residual": t.surface.residual,
        "surface_inlier_fraction": t.surface.inlier_fraction,
        **_cyl_columns("enclosing_", t.enclosing), "enclosing_residual": t.enclosing.residual,
        **_vec("smooth_center", tr.centre), **_vec("smooth_axis", tr.axis),
        **_vec("velocity", tr.velocity), **_vec("angular_velocity", tr.angular_velocity),
        "rotation_angle": tr.rotation_angle, "tilt": tr.tilt,
    }


def tracks_frame(tracks: ContainerTracks):
    """All rows as a pandas DataFrame, sorted by (frame, track_id)."""
    import pandas as pd

    parts = [pd.DataFrame(track_columns(t, tracks.fps)) for t in tracks.tracks]
    if not parts:
        return pd.DataFrame(columns=list(track_columns(_empty_track(), 1.0)))
    return pd.concat(parts).sort_values(["frame", "track_id"], kind="stable").reset_index(drop=True)


def _empty_track() -> ContainerTrack:
    from lfd.perception.trajectories import trajectory

    s = CylinderSeries.from_cylinders([])
    return ContainerTrack(0, "other", np.zeros(0, bool), [], s, s, np.zeros(0, int), np.zeros(0, int),
                          np.zeros(0), trajectory(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, bool), 1.0))


def tracks_meta(tracks: ContainerTracks, demo: str | Path | None, cfg: PerceptionConfig | None) -> dict:
    table = None if tracks.table is None else {"normal": tracks.table.normal.tolist(),
                                                "offset": float(tracks.table.offset)}
    return {"format": FORMAT, "version": VERSION, "frame": tracks.frame, "fps": tracks.fps,
            "n_frames": tracks.n_frames, "demo": None if demo is None else str(demo), "table": table,
            "frame_reasons": {str(k): v for k, v in tracks.frame_reasons.items()},
            "config": None if cfg is None else asdict(cfg)}


def write_tracks(tracks: ContainerTracks, path: str | Path, demo: str | Path | None = None,
                 cfg: PerceptionConfig | None = None) -> Path:
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".parquet", ".json"):
        raise LfdUserError(f"{path}: unknown tracks format '{suffix}'; use .parquet or .json")
    df, meta = tracks_frame(tracks), tracks_meta(tracks, demo, cfg)
    path.parent.mkdir(parents=True, exist_ok=True)
    if suffix == ".json":
        rows = [{k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()}
                for r in df.to_dict(orient="records")]
        path.write_text(json.dumps({"meta": meta, "rows": rows}, default=_plain) + "\n")
    else:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(df, preserve_index=False)
        table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                               b"lfd": json.dumps(meta, default=_plain).encode()})
        pq.write_table(table, path)
    return path


def _plain(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def read_tracks(path: str | Path):
    """(DataFrame, meta) from a tracks file written by `write_tracks`."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise LfdUserError(f"{path}: tracks file not found; write one with `lfd perceive`")
    if path.suffix.lower() == ".json":
        data = json.loads(path.read_text())
        return pd.DataFrame(data["rows"]).astype({"valid": bool}), data["meta"]
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    meta = json.loads((table.schema.metadata or {}).get(b"lfd", b"{}"))
    if meta.get("format") != FORMAT:
        raise LfdUserError(f"{path}: not an lfd tracks file (no '{FORMAT}' metadata)")
    return table.to_pandas(), meta
