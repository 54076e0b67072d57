"""Container state and action of an episode from the perception pipeline (lfd/perception/pipeline.py).

State per container (source, then target): the smoothed surface-fit cylinder centre and axis, the
surface-fit radius and height, and a valid flag.  Action t: the source's smoothed displacement and
rotation vector from frame t to t + 1 (`Trajectory.displacement`, `Trajectory.rotvec`).  Invalid
entries are written as zeros with valid = 0 (see features.py).
"""

from __future__ import annotations

import numpy as np

from lfd import constants as C
from lfd.perception.frames import Frame


class ContainerExtractor:
    def __init__(self, src, opts) -> None:
        from lfd.perception.pipeline import ContainerPerception

        self._src = src
        self._perc = ContainerPerception(src.calibration, prompt=opts.prompt, source_dir=src.path)

    def step(self, i: int, rgb: np.ndarray, depth: np.ndarray) -> None:
        self._perc.step(Frame(i, rgb, depth.copy()))

    def finish(self) -> tuple[np.ndarray, np.ndarray, dict]:
        tracks = self._perc.finish()
        n = self._src.n_frames
        state = np.zeros((n, len(C.STATE_NAMES)), np.float32)
        action = np.zeros((n, len(C.ACTION_NAMES)), np.float32)
        width = len(C.CYLINDER_FIELDS)
        quality: dict = {"frame": tracks.frame, "tracks": len(tracks.tracks)}
        for k, role in enumerate(C.CONTAINER_ROLES):
            tr = tracks.by_role(role)
            if tr is None:
                quality[f"{role}_valid_share"] = 0.0
                continue
            traj = tr.trajectory
            ok = tr.valid & np.all(np.isfinite(traj.centre), axis=1) & np.all(np.isfinite(traj.axis), axis=1)
            block = np.concatenate([traj.centre, traj.axis, tr.surface.radius[:, None], tr.surface.height[:, None],
                                    ok[:, None].astype(float)], axis=1)
            state[:, k * width:(k + 1) * width] = np.where(ok[:, None], block, 0.0)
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
        return state, action, quality


def _median(x: np.ndarray) -> float | None:
    x = x[np.isfinite(x)]
    return float(np.median(x)) if x.size else None
