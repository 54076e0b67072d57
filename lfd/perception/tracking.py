"""Stable container identities across frames, and which container is the source.

Each frame's observations are assigned to tracks by the Hungarian method on the 3D distance
between an observation's centre (the surface cylinder's, else the points' centroid) and the
track's last centre; pairs farther than `max_jump` metres (times the frames since the track was
last seen, capped at 5) stay unassigned and start new tracks.  At the end, tracks seen in less
than `min_track_share` of the frames are dropped.  Roles: the source is the track that moves and
tilts most (max displacement from its first centre + `tilt_weight` x max axis change); the
target is the least moving of the rest; any others are "other".

    from lfd.perception.tracking import Tracker
    tr = Tracker(max_jump=0.15)
    ids = tr.assign(frame_index, [obs.centroid for obs in observations])   # one id per observation
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lfd.geometry.rotations import axis_angle


@dataclass
class Track:
    id: int
    last_centre: np.ndarray
    last_frame: int
    frames: list[int] = field(default_factory=list)


class Tracker:
    def __init__(self, max_jump: float = 0.15, max_missing: int = 30) -> None:
        self.max_jump, self.max_missing = max_jump, max_missing
        self.tracks: list[Track] = []

    def assign(self, frame: int, centres: list[np.ndarray]) -> list[int]:
        """Track id for each centre (3,) of this frame; unmatched centres open new tracks."""
        live = [t for t in self.tracks if frame - t.last_frame <= self.max_missing]
        ids = [-1] * len(centres)
        if live and centres:
            from scipy.optimize import linear_sum_assignment   # here: its import costs 0.4 s

            C = np.array([[np.linalg.norm(c - t.last_centre) for t in live] for c in centres])
            gate = np.array([self.max_jump * min(frame - t.last_frame, 5) for t in live])
            rows, cols = linear_sum_assignment(np.where(C <= gate, C, 1e6))
            for r, k in zip(rows, cols):
                if C[r, k] <= gate[k]:
                    ids[r] = live[k].id
        for i, c in enumerate(centres):
            if ids[i] < 0:
                self.tracks.append(Track(len(self.tracks), c, frame))
                ids[i] = self.tracks[-1].id
        for i, c in zip(ids, centres):
            t = self.tracks[i]
            t.last_centre, t.last_frame = c, frame
            t.frames.append(frame)
        return ids


def motion_score(centres: np.ndarray, axes: np.ndarray, valid: np.ndarray, tilt_weight: float) -> float:
    """Max displacement (m) from the first valid centre + tilt_weight x max axis change (rad)."""
    idx = np.flatnonzero(valid)
    if len(idx) == 0:
        return 0.0
    c0, a0 = centres[idx[0]], axes[idx[0]]
    disp = np.linalg.norm(centres[idx] - c0, axis=1).max()
    turn = axis_angle(axes[idx], np.broadcast_to(a0, (len(idx), 3))).max()
    return float(disp + tilt_weight * turn)


def assign_roles(scores: list[float]) -> list[str]:
    """'source' for the most moving track, 'target' for the least moving of the rest."""
    roles = ["other"] * len(scores)
    if not scores:
        return roles
    order = np.argsort(scores)[::-1]
    roles[int(order[0])] = "source"
    if len(scores) > 1:
        roles[int(order[-1])] = "target"
    return roles
