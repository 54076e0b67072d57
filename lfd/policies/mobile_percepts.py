"""What the mobile controller perceives, from the head camera's RGB-D frame and its calibration:
the tags as `TagSeen` (lfd.perception.tags), the distance to the wall straight ahead from depth,
a detected block's depth at its box and its centre from that depth, or from the box alone where it
meets the floor (no depth: the monocular grasp point).

    from lfd.policies.mobile_percepts import tags_seen, wall_ahead, block_depth, block_centre_on_floor
    tags = tags_seen(rgb, K, up)                         # {id: TagSeen(forward, lateral, normal)}
    wall = wall_ahead(depth, K, up)                      # metres, None when depth sees nothing there
    d = block_depth(depth, (x0, y0, x1, y1))             # metres to the block's near face
    xy = block_centre_on_floor(box, K, base_from_camera, 0.02)   # its centre from the box's floor contact

Frames: the OpenCV camera (x right, y down, z forward); `up` is world up in that frame (the
robot's calibrated camera mount on a level base, lfd.sim.mobile_robot.camera_up).  Depth is z
along the optical axis in metres, 0 = no return (the sensor's noise model leaves holes).
"""

from __future__ import annotations

import math

import numpy as np

from lfd.policies.mobile_fsm import TagSeen

TAG_SIZE = 0.18              # the seed's tags (section 4.4), the black square's edge
CONTACT_MARGIN_PX = 16.0     # a box ending this near the image's bottom may hide its floor contact


def tags_seen(rgb: np.ndarray, K: np.ndarray, up: np.ndarray, tag_size: float = TAG_SIZE) -> dict[int, TagSeen]:
    """Every tag in view: metres ahead of the camera (the seed's d) and to the right of its axis,
    and its face's normal in the level plane (right, forward components)."""
    from lfd.perception.tags import detect_tags

    out = {}
    for t in detect_tags(rgb, K, tag_size, up=up):
        n = t.camera_from_tag[:3, 2]                      # the tag's z: out of its face, towards the camera
        level = np.hypot(n[0], n[2])
        normal = (float(n[0] / level), float(n[2] / level)) if level > 1e-6 else None
        lo, hi = t.corners_px.min(axis=0), t.corners_px.max(axis=0)
        out[t.id] = TagSeen(forward=float(t.camera_from_tag[2, 3]), lateral=float(t.camera_from_tag[0, 3]), normal=normal,
                            box=(float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])))
    return out


def _rays(K: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(N, 3) camera-frame directions with z = 1 through pixels (u, v)."""
    return np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u, dtype=float)], axis=1)


def wall_ahead(depth: np.ndarray, K: np.ndarray, up: np.ndarray, half_width: float = 0.12,
               height: tuple[float, float] = (0.0, 0.08)) -> float | None:
    """Metres, along the floor, to the nearest surface straight ahead between `height` (m above and
    below the camera) and within `half_width` (m) either side of the heading: the median over the
    pixels that see there, so a few wrong depths do not stop the robot.  Blocks on the floor lie
    below the band (the camera is 13 cm up, the blocks 4-5 cm tall); walls fill it."""
    h, w = depth.shape
    v, u = np.mgrid[0:h:2, 0:w:2]
    z = depth[v, u].ravel()
    ok = z > 0
    if not ok.any():
        return None
    pts = _rays(K, u.ravel()[ok].astype(float), v.ravel()[ok].astype(float)) * z[ok, None]    # (N, 3) camera frame
    up = np.asarray(up, float) / np.linalg.norm(up)
    rise = pts @ up                                          # metres above the camera
    fwd_axis = np.array([0.0, 0.0, 1.0]) - up[2] * up        # the heading, level
    fwd_axis /= np.linalg.norm(fwd_axis)
    side = np.cross(up, fwd_axis)
    ahead, across = pts @ fwd_axis, pts @ side
    band = (rise >= height[0]) & (rise <= height[1]) & (np.abs(across) <= half_width) & (ahead > 0)
    return float(np.median(ahead[band])) if band.sum() >= 10 else None


def block_depth(depth: np.ndarray, box: tuple[float, float, float, float]) -> float | None:
    """Metres to a block's near face: a low percentile of the valid depths in the middle of its box
    (its edges hold floor and background)."""
    x0, y0, x1, y1 = box
    cx, cy, hw, hh = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 4, (y1 - y0) / 4
    patch = depth[int(max(cy - hh, 0)):int(cy + hh) + 1, int(max(cx - hw, 0)):int(cx + hw) + 1]
    z = patch[patch > 0]
    return float(np.percentile(z, 20)) if z.size >= 3 else None


def block_centre(depth: np.ndarray, box: tuple[float, float, float, float], K: np.ndarray,
                 base_from_camera: np.ndarray, half_depth: float | None = None,
                 floor: float = 0.005) -> np.ndarray | None:
    """A block's centre (x, y on the floor, z its middle; base frame, m) from the depth inside its
    box: the valid pixels back-projected, those above the floor kept.  Along the heading: the near
    face (the 5th percentile, robust to stray pixels) plus the class's known `half_depth` (the
    seed's Table 4.1 sizes); without it the middle of the near face and the far end of the top
    (the 95th percentile), which a sphere's or a bar's far side, seen only from above, pulls short.
    The middle across it; z half its top.  None when fewer than 10 pixels see it."""
    from lfd.geometry.camera import backproject, transform_points

    h, w = depth.shape
    x0, y0, x1, y1 = (int(np.clip(v, 0, lim)) for v, lim in zip(box, (w - 1, h - 1, w - 1, h - 1)))
    pts, _ = backproject(depth[y0:y1 + 1, x0:x1 + 1], K, offset=(y0, x0))
    pts = transform_points(base_from_camera, pts)
    pts = pts[pts[:, 2] > floor]
    if len(pts) < 10:
        return None
    lo, hi = np.percentile(pts[:, 0], [5, 95])
    x = (lo + hi) / 2 if half_depth is None else lo + half_depth
    return np.array([x, float(np.median(pts[:, 1])), float(np.percentile(pts[:, 2], 95)) / 2])


def block_centre_on_floor(box: tuple[float, float, float, float], K: np.ndarray, base_from_camera: np.ndarray,
                          ahead: float, radius: float | None = None, image_shape: tuple[int, int] | None = None,
                          margin: float = CONTACT_MARGIN_PX, side: float = 8.0) -> np.ndarray | None:
    """A block's centre (x, y on the floor; base frame, m) from its box alone and the calibrated
    camera: the ray through the middle of the box's bottom edge met with the floor (z = 0) is where
    the block's nearest part touches it, seen from above; the centre lies `ahead` further along the
    view (the class's near face to centre), or for a sphere of `radius` r tan(a/2) further, a the
    ray's angle below the horizon (its lowest visible point is the tangent one, not the contact).
    Monocular: no depth is read.  None when the box comes within `margin` px of the bottom of an
    image of `image_shape` (h, w) or within `side` px of its sides (the contact, or its middle, may
    be out of view: the detector's box of a block cut off by the bottom edge ends up to 11 px above
    it, dev seed 108), or when the ray does not come down to the floor."""
    x0, _, x1, y1 = box
    if image_shape is not None and (y1 >= image_shape[0] - margin or x0 < side or x1 > image_shape[1] - 1 - side):
        return None
    T = np.asarray(base_from_camera, float)
    ray = T[:3, :3] @ _rays(np.asarray(K, float), np.array([(x0 + x1) / 2]), np.array([float(y1)]))[0]
    if ray[2] >= -1e-6:
        return None
    hit = T[:3, 3] + ray * (-T[2, 3] / ray[2])
    level = np.array([ray[0], ray[1]]) / np.hypot(ray[0], ray[1])
    if radius is not None:
        ahead = radius * math.tan(math.atan2(-ray[2], np.hypot(ray[0], ray[1])) / 2)
    return hit[:2] + ahead * level
