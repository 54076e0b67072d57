"""AprilTags (tag36h11) in an image and their poses in the camera frame: OpenCV's detector
(`cv2.aruco.ArucoDetector`), the tag's own template aligned to the image by ECC (every pixel of
the tag places its corners, not only the pixels near them), then `cv2.solvePnP` with
SOLVEPNP_IPPE_SQUARE.

    from lfd.perception.tags import detect_tags
    for tag in detect_tags(rgb, K, tag_size=0.18, up=up_in_camera):
        tag.id, tag.camera_from_tag, tag.distance, tag.centre_px

Frames: the camera is OpenCV's (x right, y down, z forward); a tag's frame has its origin at the
centre of the black square, x right and y up as one faces it, z out of the tag towards the viewer
(ArUco's convention).  `tag_size` is the black square's edge in metres.

`up` (world up in the camera frame, known from the robot's calibrated camera mount on a level
base) says the tags hang upright on walls: the pose is then solved for the tag's heading and
position only.  Why: a tag seen nearly head-on pins its position well but its tilt poorly (the
tilt shows only as sub-pixel foreshortening), and a camera at the tags' height sees every tag
head-on in the vertical.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd.geometry.apriltag import tag_cells

TEMPLATE_PX = 16              # template pixels per tag cell


@dataclass(frozen=True)
class TagDetection:
    id: int
    corners_px: np.ndarray        # (4, 2) top-left, top-right, bottom-right, bottom-left as seen
    camera_from_tag: np.ndarray   # 4x4
    reprojection_px: float        # RMS of the four corners

    @property
    def centre_px(self) -> np.ndarray:
        return self.corners_px.mean(axis=0)

    @property
    def distance(self) -> float:
        """Metres from the camera's optical centre to the tag's centre."""
        return float(np.linalg.norm(self.camera_from_tag[:3, 3]))


def _detector():
    import cv2

    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    return cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11), params)


def align_template(gray: np.ndarray, corners: np.ndarray, tag_id: int) -> np.ndarray:
    """(4, 2) corners from the tag's template (its cells and a one-cell white margin) aligned to
    the image by ECC over a homography, started from `corners`; those corners when ECC fails."""
    import cv2

    px = TEMPLATE_PX
    tpl = np.where(np.pad(tag_cells(tag_id), 1), 0, 255).astype(np.float32)
    tpl = cv2.resize(tpl, (10 * px, 10 * px), interpolation=cv2.INTER_NEAREST)
    # template pixel centres at integers: the black square's corners lie half a pixel before its first pixel
    src = np.array([[px, px], [9 * px, px], [9 * px, 9 * px], [px, 9 * px]], np.float32) - 0.5
    H = cv2.getPerspectiveTransform(src, np.asarray(corners, np.float32)).astype(np.float32)
    try:
        _, H = cv2.findTransformECC(tpl, gray.astype(np.float32), H, cv2.MOTION_HOMOGRAPHY,
                                    (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 100, 1e-6), None, 3)
    except cv2.error:               # no convergence (a tag too small or blurred): keep the detector's
        return np.asarray(corners, np.float64)
    out = cv2.perspectiveTransform(src[None], H)[0].astype(np.float64)
    return out if np.all(np.linalg.norm(out - corners, axis=1) < 3.0) else np.asarray(corners, np.float64)


def _object_points(tag_size: float) -> np.ndarray:
    s = tag_size / 2
    return np.array([[-s, s, 0], [s, s, 0], [s, -s, 0], [-s, -s, 0]], np.float64)


def _reprojection(T: np.ndarray, obj: np.ndarray, img: np.ndarray, K: np.ndarray, dist: np.ndarray) -> np.ndarray:
    import cv2

    rvec = cv2.Rodrigues(T[:3, :3])[0]
    proj, _ = cv2.projectPoints(obj, rvec, T[:3, 3], K, dist)
    return (proj.reshape(-1, 2) - img).ravel()


def _upright(T: np.ndarray, up: np.ndarray, obj, img, K, dist) -> np.ndarray:
    """T re-solved with the tag's y axis along `up`: its heading about `up` and its position."""
    from scipy.optimize import least_squares

    up = np.asarray(up, float) / np.linalg.norm(up)
    e1 = np.cross(up, [0.0, 0.0, 1.0])
    e1 = e1 / np.linalg.norm(e1) if np.linalg.norm(e1) > 1e-6 else np.array([1.0, 0.0, 0.0])
    e2 = np.cross(e1, up)

    def pose(x):
        z = np.cos(x[0]) * e2 + np.sin(x[0]) * e1      # the tag's normal, perpendicular to up
        P = np.eye(4)
        P[:3, :3] = np.stack([np.cross(up, z), up, z], axis=1)
        P[:3, 3] = x[1:]
        return P

    z0 = T[:3, 2] - np.dot(T[:3, 2], up) * up
    x0 = np.r_[np.arctan2(np.dot(z0, e1), np.dot(z0, e2)), T[:3, 3]]
    fit = least_squares(lambda x: _reprojection(pose(x), obj, img, K, dist), x0, method="lm")
    return pose(fit.x)


def tag_pose(corners_px: np.ndarray, K: np.ndarray, tag_size: float, dist: np.ndarray | None = None,
             up: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """camera_from_tag (4x4) and the RMS reprojection error (px) of a square tag's four corners;
    with `up`, the better of IPPE's two solutions re-solved upright."""
    import cv2

    obj, img = _object_points(tag_size), np.asarray(corners_px, np.float64).reshape(4, 2)
    K = np.asarray(K, np.float64)
    dist = np.zeros(5) if dist is None else np.asarray(dist, np.float64)
    n, rvecs, tvecs, _ = cv2.solvePnPGeneric(obj, img, K, dist, flags=cv2.SOLVEPNP_IPPE_SQUARE)
    if not n:
        raise ValueError("solvePnP found no pose for the tag's corners")
    best, best_err = None, np.inf
    for rvec, tvec in zip(rvecs, tvecs):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = cv2.Rodrigues(rvec)[0], tvec.ravel()
        if up is not None:
            T = _upright(T, up, obj, img, K, dist)
        err = float(np.sqrt(np.mean(_reprojection(T, obj, img, K, dist) ** 2) * 2))
        if err < best_err:
            best, best_err = T, err
    return best, best_err


def detect_tags(rgb: np.ndarray, K: np.ndarray, tag_size: float, dist: np.ndarray | None = None,
                ids: set[int] | None = None, up: np.ndarray | None = None) -> list[TagDetection]:
    """Every tag36h11 in an RGB (H, W, 3) uint8 image (only `ids` when given), sorted by id."""
    import cv2

    gray = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2GRAY)
    corners, found, _ = _detector().detectMarkers(gray)
    out = []
    for c, i in zip(corners, [] if found is None else found.ravel()):
        if ids is not None and int(i) not in ids:
            continue
        c = align_template(gray, c.reshape(4, 2), int(i))
        T, err = tag_pose(c, K, tag_size, dist, up)
        out.append(TagDetection(int(i), c, T, err))
    return sorted(out, key=lambda t: t.id)
