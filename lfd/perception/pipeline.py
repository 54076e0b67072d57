"""Container perception over a demo: segment -> components -> 3D points -> cylinders -> tracks.

`ContainerPerception` is streaming (`step(frame)` per frame, `finish()` once), so a dataset
builder can run it beside other per-frame work; `perceive_demo` runs it over a demo folder.
The result, `ContainerTracks`, holds per track (a stable container id, its role) per frame both
fits (world frame when camera.json has world_from_camera, else camera frame), validity and the
reason, and the smoothed trajectory (`trajectories.py`) of the surface fit, the state/action
arrays of a dataset.

    from lfd.perception.pipeline import perceive_demo
    tracks = perceive_demo("demos/seed3")
    src = tracks.by_role("source")
    src.valid.mean(), src.surface.radius[src.valid].mean(), src.trajectory.velocity.shape
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfd.errors import LfdUserError
from lfd.geometry.cylinder import Cylinder
from lfd.geometry.plane import Plane
from lfd.geometry.rotations import orient_axes
from lfd.perception.components import label_components
from lfd.perception.config import PerceptionConfig
from lfd.perception.containers import ContainerObservation, observe_frame
from lfd.geometry.camera import Camera
from lfd.perception.frames import Frame
from lfd.perception.segmentation import SEGMENTERS, fit_table_plane
from lfd.perception.tracking import Tracker, assign_roles, motion_score
from lfd.perception.trajectories import UP, Trajectory, trajectory


@dataclass
class CylinderSeries:
    """Per-frame cylinder parameters of one fit, NaN where there is none."""
    center: np.ndarray     # (T, 3)
    axis: np.ndarray       # (T, 3)
    radius: np.ndarray     # (T,)
    height: np.ndarray     # (T,)
    taper: np.ndarray      # (T,)
    residual: np.ndarray   # (T,)
    inlier_fraction: np.ndarray  # (T,)

    @classmethod
    def from_cylinders(cls, cyls: list[Cylinder | None]) -> CylinderSeries:
        n = len(cyls)
        out = cls(*(np.full((n, 3), np.nan) for _ in range(2)), *(np.full(n, np.nan) for _ in range(5)))
        for t, c in enumerate(cyls):
            if c is not None:
                out.center[t], out.axis[t] = c.center, c.axis
                out.radius[t], out.height[t], out.taper[t] = c.radius, c.height, c.taper
                out.residual[t], out.inlier_fraction[t] = c.residual, c.inlier_fraction
        return out


@dataclass
class ContainerTrack:
    id: int
    role: str
    valid: np.ndarray          # (T,) bool
    reason: list[str]          # (T,) "ok", why invalid, or "not seen"
    surface: CylinderSeries
    enclosing: CylinderSeries
    n_points: np.ndarray       # (T,) int
    area_px: np.ndarray        # (T,) int, mask pixels
    occluded_share: np.ndarray  # (T,)
    trajectory: Trajectory
    foreign_share: np.ndarray | None = None   # (T,) share of the silhouette in another colour (contents)


@dataclass
class ContainerTracks:
    fps: float
    n_frames: int
    frame: str                          # "world" or "camera"
    table: Plane | None                 # in `frame`
    tracks: list[ContainerTrack] = field(default_factory=list)
    frame_reasons: dict[int, str] = field(default_factory=dict)   # frames skipped as a whole

    def by_role(self, role: str) -> ContainerTrack | None:
        return next((t for t in self.tracks if t.role == role), None)


@dataclass
class ObservedChunk:
    """`observe` over frames start..stop-1 (`observe_chunk`): what `merge` needs."""

    start: int
    stop: int
    observations: list[list[ContainerObservation]]
    frame_reasons: dict[int, str]
    n_frames: int
    table: Plane | None


def observe_chunk(perc: ContainerPerception, makers, start: int, stop: int) -> ObservedChunk:
    """Observe frames start..stop-1 of an episode.  `makers`: one callable per frame from frame 0
    on, making the `Frame` (`frames.iter_frame_makers`); frames before `start` are made only
    until the table plane is known.  Needs `perc.frame_independent`."""
    if not perc.frame_independent:
        raise ValueError("this segmenter or config is not frame independent; observe the frames in order")
    obs, primed = [], start == 0
    for i, make in enumerate(makers):
        if i >= stop:
            break
        if i < start:
            primed = primed or perc.prime(make())
            continue
        obs.append(perc.observe(make()))
    return ObservedChunk(start, start + len(obs), obs, dict(perc.frame_reasons), perc.n_frames, perc.table)


def check_frame(frame: Frame) -> str:
    """Why a frame cannot be used as a whole ('' if it can)."""
    if frame.rgb.shape[:2] != frame.depth.shape:
        return (f"rgb {frame.rgb.shape[1]}x{frame.rgb.shape[0]} and depth "
                f"{frame.depth.shape[1]}x{frame.depth.shape[0]} differ in size")
    if not np.any(frame.depth > 0):   # NaN > 0 is False: one pass finds any usable depth
        return "no valid depth (all zero or NaN)"
    return ""


def _plane_to(T: np.ndarray | None, plane: Plane | None) -> Plane | None:
    if plane is None or T is None:
        return plane
    n = T[:3, :3] @ plane.normal
    return Plane(n, float(plane.offset - n @ T[:3, 3]))


class ContainerPerception:
    def __init__(self, camera: Camera, cfg: PerceptionConfig | None = None,
                 prompt: str | None = None, source_dir: str | Path | None = None, enclosing: bool = True) -> None:
        """`enclosing=False` skips the minimal enclosing cylinder (its series stay NaN): ~20 % of
        the fits' time, for callers that use the surface fit only (a dataset's state)."""
        self.camera, self.cfg, self.enclosing = camera, cfg or PerceptionConfig(), enclosing
        self.prompt = prompt or self.cfg.prompt
        seg = self.cfg.segmenter
        self.segmenter = SEGMENTERS.get(seg.backend)(seg, camera, None if source_dir is None else Path(source_dir))
        self.table: Plane | None = None          # camera frame
        self.tracker = Tracker(self.cfg.tracking.max_jump, self.cfg.tracking.max_missing)
        self.observations: list[tuple[int, ContainerObservation]] = []   # (track id, obs)
        self.frame_reasons: dict[int, str] = {}
        self.n_frames = 0

    def _table(self, frame: Frame) -> Plane | None:
        plane_of = getattr(self.segmenter, "table_plane", None)
        if plane_of is not None:
            return plane_of(frame)
        if self.table is None:
            try:
                self.table = fit_table_plane(frame.depth, self.camera, self.cfg.segmenter.depth)
            except ValueError:
                return None
        return self.table

    def step(self, frame: Frame) -> list[tuple[int, ContainerObservation]]:
        """Observe one frame; returns (track id, observation) pairs."""
        return self.track(frame.index, self.observe(frame))

    @property
    def frame_independent(self) -> bool:
        """Whether `observe` depends on nothing but the frame and the table plane (fitted once, on
        the first frame where the fit succeeds): then frames can be observed in chunks, each in
        its own process, with `prime` standing in for the frames before a chunk (`observe_chunk`)."""
        return (getattr(self.segmenter, "frame_independent", False)
                and getattr(self.cfg.segmenter.depth, "refit_every", 0) == 0)

    def prime(self, frame: Frame) -> bool:
        """Fit the table plane on `frame` as `observe` would, without observing it; True once the
        plane is known (the frames after it then see the plane a sequential run would give them)."""
        if check_frame(frame):
            return False
        try:
            self.table = self._table(frame)
        except ValueError:
            return False
        return self.table is not None

    def observe(self, frame: Frame) -> list[ContainerObservation]:
        """The per-frame part of `step` (segmentation, components, fits); no tracking."""
        self.n_frames = max(self.n_frames, frame.index + 1)
        reason = check_frame(frame)
        if reason:
            self.frame_reasons[frame.index] = reason
            return []
        try:
            self.table = self._table(frame)
        except ValueError as exc:
            self.frame_reasons[frame.index] = f"no table plane: {exc}"
            return []
        c = self.cfg.components
        labels = self.segmenter.segment(frame, self.prompt)
        comps = label_components(labels, c.min_area_px, frame.depth, c.depth_edge, c.morph_open_px,
                                 frame.rgb, c.merge_color_distance)
        return [o for o in observe_frame(frame, comps, self.camera, self.cfg, self.table, self.enclosing)
                if np.all(np.isfinite(o.centroid))]

    def track(self, index: int, obs: list[ContainerObservation]) -> list[tuple[int, ContainerObservation]]:
        """Assign frame `index`'s observations to tracks (frames in order)."""
        centres = [o.surface.center if o.surface is not None else o.centroid for o in obs]
        pairs = list(zip(self.tracker.assign(index, centres), obs))
        self.observations += pairs
        return pairs

    def merge(self, chunks: list[ObservedChunk]) -> None:
        """Track the observations of consecutive chunks (`observe_chunk`), as `step` over their frames would."""
        for ch in chunks:
            for i, obs in zip(range(ch.start, ch.stop), ch.observations):
                self.track(i, obs)
            self.frame_reasons |= ch.frame_reasons
            self.n_frames = max(self.n_frames, ch.n_frames)
            self.table = ch.table if ch.table is not None else self.table

    def finish(self) -> ContainerTracks:
        T = self.camera.world_from_camera
        table = _plane_to(T, self.table)
        up = UP if T is not None else (table.normal if table is not None else UP)
        out = ContainerTracks(self.camera.fps, self.n_frames, "world" if T is not None else "camera",
                              table, frame_reasons=dict(self.frame_reasons))
        keep = [t for t in self.tracker.tracks
                if len(t.frames) >= self.cfg.tracking.min_track_share * max(self.n_frames, 1)]
        for new_id, t in enumerate(keep):
            out.tracks.append(self._track(new_id, [o for i, o in self.observations if i == t.id], up))
        scores = [motion_score(tr.surface.center, tr.surface.axis, tr.valid, self.cfg.tracking.tilt_weight)
                  for tr in out.tracks]
        for tr, role in zip(out.tracks, assign_roles(scores)):
            tr.role = role
        return out

    def _track(self, tid: int, obs: list[ContainerObservation], up: np.ndarray) -> ContainerTrack:
        n = self.n_frames
        by_frame = {o.frame: o for o in obs}
        get = [by_frame.get(t) for t in range(n)]
        valid = np.array([o is not None and o.valid for o in get])
        reason = [self.frame_reasons.get(t, "not seen") if o is None else o.reason for t, o in enumerate(get)]
        surface = CylinderSeries.from_cylinders([o.surface if o is not None and o.valid else None for o in get])
        enclosing = CylinderSeries.from_cylinders([o.enclosing if o is not None and o.valid else None for o in get])
        surface.axis = orient_axes(surface.axis, reference=up, valid=valid)   # continuous signs
        if self.enclosing:
            enclosing.axis = orient_axes(enclosing.axis, reference=up, valid=valid)
        sm = self.cfg.smoothing
        traj = trajectory(surface.center, surface.axis, valid, self.camera.fps, sm.window, sm.polyorder, up)
        return ContainerTrack(tid, "other", valid, reason, surface, enclosing,
                              np.array([0 if o is None else o.n_points for o in get], dtype=int),
                              np.array([0 if o is None else o.area_px for o in get], dtype=int),
                              np.array([np.nan if o is None else o.occluded_share for o in get]), traj,
                              np.array([np.nan if o is None else o.foreign_share for o in get]))


def perceive_demo(demo_dir: str | Path, cfg: PerceptionConfig | None = None, prompt: str | None = None,
                  progress: bool = False, limit: int | None = None) -> ContainerTracks:
    """Run container perception over a demo folder (format: datasets/README.md)."""
    from tqdm import tqdm

    from lfd.perception.frames import depth_paths, iter_frames, read_camera

    demo_dir = Path(demo_dir)
    camera = read_camera(demo_dir)
    paths = depth_paths(demo_dir)
    n = len(paths) if limit is None else min(limit, len(paths))
    perc = ContainerPerception(camera, cfg, prompt, demo_dir)
    for frame in tqdm(iter_frames(demo_dir, camera, limit), total=n, desc="perceive", unit="frame",
                      disable=not progress):
        if frame.index == 0 and (frame.rgb.shape[1], frame.rgb.shape[0]) != (camera.width, camera.height):
            raise LfdUserError(f"{demo_dir / 'rgb.mp4'}: frames are {frame.rgb.shape[1]}x{frame.rgb.shape[0]} "
                               f"but camera.json says {camera.width}x{camera.height}")
        if frame.index == 0 and check_frame(frame):
            raise LfdUserError(f"{paths[0]}: {check_frame(frame)}; fix the recording")
        perc.step(frame)
    tracks = perc.finish()
    if not any(t.valid.any() for t in tracks.tracks):
        bad = sorted(set(tracks.frame_reasons.values()))
        raise LfdUserError(f"{demo_dir}: no container found in any of {perc.n_frames} frames"
                           + (f" ({'; '.join(bad)})" if bad else "")
                           + "; check the depth PNGs, depth_scale in camera.json and the segmenter config")
    return tracks
