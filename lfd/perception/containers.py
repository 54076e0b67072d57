"""One frame's containers: component -> clean 3D points -> surface and enclosing cylinders.

Per component (from `components.py`): colour outliers (material of another colour) are dropped;
masked depth is back-projected (seed §4.5, invalid depth out); components covering less than
`min_area_m2` (balls) are dropped; the outline is checked for occlusion (nearer surfaces just
outside it) and for the image border; then both cylinders are fitted in the camera frame and
moved to the world frame.  Problems give `valid=False` and a `reason`, never an exception.

The surface fit (wall inliers, from `fit.max_points` points) gives the axis and radius; the dense
extent of all the container's points along that axis gives centre and height (a bottle's wall
is its body, its height includes the neck); a container whose points reach the table and whose
fitted axis leans less than 25 deg stands on it: its axis is the table's normal (`stand_upright`),
and where the normals-gated surface fit finds no wall, the wall is fitted again from the normal
without the gate (kept when it stands within 25 deg and shows at least 3 cm of wall); a standing
container's base cut off by the segmenter's height threshold is extended down to the table.  The
enclosing cylinder holds all `fit.max_points_enclosing` points; by default (`max_enclosing_tilt_deg: 0`) it is coaxial with
the surface fit as fitted, before `stand_upright` (since from one side a free enclosing axis leans
towards the camera).

    from lfd.perception.containers import observe_frame
    obs = observe_frame(frame, labels, camera, cfg, table)     # list[ContainerObservation]
    [(o.valid, o.reason, o.surface and o.surface.radius) for o in obs]
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import cv2
import numpy as np

from lfd.geometry.camera import Camera, backproject, depth_normals, transform_points
from lfd.geometry.cylinder import (
    Cylinder,
    DegeneratePointsError,
    fit_enclosing_cylinder,
    fit_surface_cylinder,
    with_extent_of,
)
from lfd.geometry.plane import Plane
from lfd.perception.components import Component, lab_chroma
from lfd.perception.config import PerceptionConfig
from lfd.perception.frames import Frame


@dataclass
class ContainerObservation:
    frame: int
    bbox: tuple[int, int, int, int]        # x, y, w, h pixels
    area_px: int
    n_points: int
    centroid: np.ndarray                   # (3,) mean of the points, world (or camera) frame
    surface: Cylinder | None = None        # world (or camera) frame
    enclosing: Cylinder | None = None
    occluded_share: float = 0.0            # share of the outline behind nearer surfaces
    foreign_share: float = 0.0             # share of the silhouette in another colour: contents seen
    valid: bool = False
    reason: str = ""


def color_inliers(rgb: np.ndarray, mask: np.ndarray, max_distance: float) -> np.ndarray:
    """Mask pixels whose Lab chroma (a, b) lies within `max_distance` of the mask's median: a
    container is one colour under shading (L varies, a and b little); material is another."""
    if max_distance <= 0 or not mask.any():
        return mask
    ab, med = lab_chroma(rgb, mask)
    keep = np.zeros_like(mask)
    keep[mask] = (ab[0] - med[0]) ** 2 + (ab[1] - med[1]) ** 2 <= max_distance ** 2
    return keep


def occluded_share(depth: np.ndarray, mask: np.ndarray, jump: float, ring_px: int = 2) -> float:
    """Share of the pixels just outside `mask` whose depth is nearer than the mask's own nearby
    depth by more than `jump` metres: something in front covers part of the object."""
    m8 = mask.astype(np.uint8)
    kernel = np.ones((2 * ring_px + 1, 2 * ring_px + 1), np.uint8)
    ring = cv2.dilate(m8, kernel).astype(bool) & ~mask
    if not ring.any():
        return 0.0
    own = np.where(mask, depth, np.float32(np.inf)).astype(np.float32)
    nearest_own = cv2.erode(own, kernel)             # min depth of the object around each pixel
    z = depth[ring]
    front = (z > 0) & (z < nearest_own[ring] - jump)
    return float(front.mean())


def _subsample(n: int, k: int) -> np.ndarray:
    """k evenly spread indices of n (all if n <= k): deterministic, keeps spatial coverage."""
    return np.arange(n) if n <= k else np.linspace(0, n - 1, k).round().astype(int)


def snap_base_to_table(cyl: Cylinder, table: Plane, snap: float, max_tilt_deg: float = 25.0) -> Cylinder:
    """Extend a standing cylinder's lower end down to the table when it ends within `snap`
    metres above it (the segmenter cuts the bottom `min_height` off)."""
    up = table.normal
    cos_t = float(cyl.axis @ up)
    if abs(cos_t) < np.cos(np.radians(max_tilt_deg)):
        return cyl
    a = cyl.axis if cos_t > 0 else -cyl.axis
    bottom = cyl.center - a * cyl.height / 2
    gap = float(table.distance(bottom[None])[0])
    if not 0 < gap <= snap:
        return cyl
    extra = gap / abs(cos_t)                      # along the axis, down to the plane
    new_h = cyl.height + extra
    center = cyl.center - a * extra / 2
    radius = cyl.radius - np.sign(cos_t) * cyl.taper * extra / 2   # mid radius moves with the centre
    return replace(cyl, center=center, height=new_h, radius=float(radius))


STANDING_MAX_TILT_DEG = 25.0  # a container on the table whose fitted axis leans less than this stands upright
STANDING_MIN_WALL = 0.03      # metres of wall the refit of a standing container must see (not a flat top)


def stand_upright(cyl: Cylinder, points: np.ndarray, table: Plane, snap: float, max_tilt_deg: float = STANDING_MAX_TILT_DEG,
                  extent_bin: float = 0.005) -> Cylinder:
    """A container standing on the table has the table's normal as its axis: when `points` reach
    down to the table (the lowest within `snap` metres of it: the segmenter cuts the bottom off)
    and the fitted axis leans less than `max_tilt_deg` from the normal, the axis becomes the
    normal through the fitted centre, the extent is taken along it again (`with_extent_of`).
    (A container does not rest on a flat table leaning by 20 deg; a flared bowl's wall under the
    sensor's depth noise is fitted leaning that much, 19-21 deg on seeds 630-635, and the extent
    along the leaning axis then spans the rim's diameter: 97-103 mm for the 65 mm bowl.)  One
    held in the air, or lying on its side, is left as fitted."""
    up = table.normal
    cos_t = float(cyl.axis @ up)
    if abs(cos_t) < np.cos(np.radians(max_tilt_deg)) or float(table.distance(points).min()) > snap:
        return cyl
    return with_extent_of(replace(cyl, axis=up if cos_t > 0 else -up), points, extent_bin)


def _fits(points: np.ndarray, sub: np.ndarray, normals: np.ndarray, cfg,
          enclosing: bool = True, axis_hint: np.ndarray | None = None) -> tuple[Cylinder, Cylinder | None]:
    """Both cylinders (the enclosing one None unless `enclosing`); the surface fit uses
    points[sub] with their `normals`, its axis search starting from `axis_hint` when given."""
    f = cfg.fit
    surface = fit_surface_cylinder(points[sub], normals, axis_hint=axis_hint, min_scale=f.min_scale,
                                   max_normal_angle_deg=f.max_normal_angle_deg, taper=f.taper)
    many = points[_subsample(len(points), f.max_points_enclosing)]
    surface = with_extent_of(surface, many)
    if not enclosing:
        return surface, None
    return surface, fit_enclosing_cylinder(many, axis_hint=surface.axis, max_tilt=np.radians(f.max_enclosing_tilt_deg))


def observe_component(frame: Frame, comp: Component, camera: Camera, cfg: PerceptionConfig,
                      table: Plane | None, enclosing: bool = True) -> ContainerObservation | None:
    """The observation of one component, or None when it is too small to be a container; its
    enclosing cylinder None unless `enclosing`."""
    H, W = frame.depth.shape
    f, c = cfg.fit, cfg.components
    m = f.normal_step + 2                         # margin for the normal stencil and the ring
    x, y, w, h = comp.bbox
    x0, y0, x1, y1 = max(x - m, 0), max(y - m, 0), min(x + w + m, W), min(y + h + m, H)
    mask = np.zeros((y1 - y0, x1 - x0), bool)
    mask[y - y0:y - y0 + h, x - x0:x - x0 + w] = comp.mask
    depth = frame.depth[y0:y1, x0:x1]
    keep = color_inliers(frame.rgb[y0:y1, x0:x1], mask, c.max_color_distance)
    pts, (v, u) = backproject(depth, camera.K, keep, f.depth_min, f.depth_max, offset=(y0, x0))
    area_m2 = float(np.sum((pts[:, 2] ** 2) / (camera.K[0, 0] * camera.K[1, 1])))  # pixel footprint z^2/f^2
    if area_m2 < c.min_area_m2:
        return None
    T = camera.world_from_camera
    centroid = pts.mean(axis=0) if len(pts) else np.full(3, np.nan)
    obs = ContainerObservation(frame.index, comp.bbox, comp.area, len(pts),
                               transform_points(T, centroid[None])[0] if T is not None else centroid)
    obs.occluded_share = occluded_share(depth, mask, c.depth_edge)
    obs.foreign_share = 1.0 - float(np.count_nonzero(keep)) / max(int(np.count_nonzero(mask)), 1)
    if x == 0 or y == 0 or x + w == W or y + h == H:
        obs.reason = "touches the image border (partly out of view)"
    elif obs.occluded_share > f.max_occluded_boundary:
        obs.reason = f"occluded ({obs.occluded_share:.0%} of the outline is behind nearer surfaces)"
    elif len(pts) < f.min_points:
        obs.reason = f"too few valid depth points ({len(pts)} < {f.min_points})"
    if obs.reason:
        return obs
    sub = _subsample(len(pts), f.max_points)
    normals = depth_normals(depth, camera.K, f.normal_step, c.depth_edge, offset=(y0, x0), at=(v[sub] - y0, u[sub] - x0))
    snap = cfg.segmenter.depth.min_height + f.snap_margin
    try:
        try:
            surface, enc = _fits(pts, sub, normals, cfg, enclosing)
        except DegeneratePointsError:
            # A container standing on the table: fit its wall again from the table's normal,
            # without the normals' gate (under the depth noise a flared bowl's normals are too
            # rough: on dev seeds 640-651 the gated fit kept under 10 points in 8 of 12 frames)
            if table is None or float(table.distance(pts).min()) > snap:
                raise
            surface, enc = _fits(pts, sub, None, cfg, enclosing, axis_hint=table.normal)
            if abs(float(surface.axis @ table.normal)) < np.cos(np.radians(STANDING_MAX_TILT_DEG)) \
                    or surface.height < STANDING_MIN_WALL:
                raise DegeneratePointsError("too few points agree on one cylinder surface standing on the table") from None
    except DegeneratePointsError as exc:
        obs.reason = f"no cylinder: {exc}"
        return obs
    if table is not None:
        upright = stand_upright(surface, pts[_subsample(len(pts), f.max_points_enclosing)], table, snap)
        surface = snap_base_to_table(upright, table, snap)
    if T is not None:
        surface, enc = surface.transformed(T), enc and enc.transformed(T)
    obs.surface, obs.enclosing, obs.valid, obs.reason = surface, enc, True, "ok"
    return obs


def observe_frame(frame: Frame, components: list[Component], camera: Camera, cfg: PerceptionConfig,
                  table: Plane | None, enclosing: bool = True) -> list[ContainerObservation]:
    out = []
    for comp in components:
        obs = observe_component(frame, comp, camera, cfg, table, enclosing)
        if obs is not None:
            out.append(obs)
    return out

