"""Container state and action of an episode from the perception pipeline (lfd/perception/pipeline.py).

State per container (source, then target): the smoothed surface-fit cylinder centre and axis, the
surface-fit radius and height, and a valid flag.  Action t: the source's smoothed displacement and
rotation vector from frame t to t + 1 (`Trajectory.displacement`, `Trajectory.rotvec`).  Invalid
entries are written as zeros with valid = 0 (see features.py).
"""

from __future__ import annotations

import numpy as np

from lfd import constants as C
from lfd.datasets.state import ContainerState, pack_state


def chunk_range(n_frames: int, k: int, chunks: int) -> tuple[int, int]:
    """Frames start..stop-1 of chunk k of `chunks` (consecutive, near-equal)."""
    return k * n_frames // chunks, (k + 1) * n_frames // chunks


def _perception(src, opts):
    from lfd.perception.pipeline import ContainerPerception

    # the state holds the surface fit only: no enclosing cylinders
    return ContainerPerception(src.calibration, prompt=opts.prompt, source_dir=src.path, enclosing=False)


def observe_containers(src, opts, k: int = 0, chunks: int = 1):
    """Chunk k of `chunks` of the episode's per-frame container perception (`ObservedChunk`):
    the expensive part, which chunks run in parallel processes."""
    from lfd.perception.frames import iter_frame_makers
    from lfd.perception.pipeline import observe_chunk

    start, stop = chunk_range(src.n_frames, k, chunks)
    return observe_chunk(_perception(src, opts), iter_frame_makers(src.path, src.calibration), start, stop)


def container_arrays(src, opts, chunks: list) -> tuple[np.ndarray, np.ndarray, dict]:
    """State, action and quality from all chunks of an episode, in order (cheap: tracking and
    smoothing); equal to perceiving the frames in order in one process."""
    perc = _perception(src, opts)
    perc.merge(chunks)
    tracks = perc.finish()
    n = src.n_frames
    action = np.zeros((n, len(C.ACTION_NAMES)), np.float32)
    cylinders = {}
    quality: dict = {"frame": tracks.frame, "tracks": len(tracks.tracks)}
    for role in C.CONTAINER_ROLES:
        tr = tracks.by_role(role)
        if tr is None:
            quality[f"{role}_valid_share"] = 0.0
            continue
        traj = tr.trajectory
        ok = tr.valid & np.all(np.isfinite(traj.centre), axis=1) & np.all(np.isfinite(traj.axis), axis=1)
        cylinders[role] = ContainerState(traj.centre, traj.axis, tr.surface.radius, tr.surface.height, ok)
        quality[f"{role}_valid_share"] = float(ok.mean())
        quality[f"{role}_residual_median_m"] = _median(tr.surface.residual[ok])
        quality[f"{role}_radius_median_m"] = _median(tr.surface.radius[ok])
        if role == "source":
            motion = np.concatenate([traj.displacement, traj.rotvec], axis=1)
            good = ok & np.roll(ok, -1) & np.all(np.isfinite(motion), axis=1)
            good[-1] = False  # the last frame has no successor
            action[good] = motion[good]
            quality["action_valid_share"] = float(good[:-1].mean()) if n > 1 else 0.0
    reasons = {}
    for tr in tracks.tracks:
        for r in tr.reason:
            if r != "ok":
                reasons[r] = reasons.get(r, 0) + 1
    quality["invalid_reasons"] = dict(sorted(reasons.items(), key=lambda kv: -kv[1])[:5])
    return pack_state(cylinders, n), action, quality


def _median(x: np.ndarray) -> float | None:
    x = x[np.isfinite(x)]
    return float(np.median(x)) if x.size else None
