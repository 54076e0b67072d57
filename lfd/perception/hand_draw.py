"""Draw hand keypoints, skeleton and grasp on a BGR image, for checking detections by eye.

    >>> import cv2
    >>> from lfd.perception.hand_draw import draw_track_frame
    >>> from lfd.perception.hands import detect_image
    >>> track = detect_image("photo.jpg")
    >>> cv2.imwrite("overlay.png", draw_track_frame(cv2.imread("photo.jpg"), track, t=0))

Per hand (colour = hand id): the 21 points, the skeleton, a label "id handedness score", and the
grasp: an arrow from the thumb tip to the index tip (the direction of A), a ring at the centre
(X, Y) and the text "M=..px A=..deg".  Absent hands are not drawn.
"""

from __future__ import annotations

import numpy as np

from lfd.perception.grasp import INDEX_TIP, THUMB_TIP, grasp_from_keypoints

# MediaPipe's 21-landmark hand skeleton: thumb, index, middle, ring, pinky, then the palm.
HAND_CONNECTIONS: tuple[tuple[int, int], ...] = (
    (0, 1), (1, 2), (2, 3), (3, 4),
    (0, 5), (5, 6), (6, 7), (7, 8),
    (9, 10), (10, 11), (11, 12),
    (13, 14), (14, 15), (15, 16),
    (0, 17), (17, 18), (18, 19), (19, 20),
    (5, 9), (9, 13), (13, 17),
)
_COLOURS = ((0, 200, 255), (255, 120, 0), (80, 220, 80), (200, 80, 255))  # BGR per hand id
_GRASP = (0, 0, 255)


def _pt(p: np.ndarray) -> tuple[int, int]:
    return int(round(float(p[0]))), int(round(float(p[1])))


def draw_hand(img: np.ndarray, kp: np.ndarray, colour: tuple[int, int, int], label: str) -> None:
    """Draw one hand, (21, 2) px keypoints, onto `img` in place."""
    import cv2

    t = max(1, round(max(img.shape[:2]) / 400))  # line width grows with the image
    for a, b in HAND_CONNECTIONS:
        cv2.line(img, _pt(kp[a]), _pt(kp[b]), colour, t, cv2.LINE_AA)
    for i, p in enumerate(kp):
        cv2.circle(img, _pt(p), 2 * t if i not in (THUMB_TIP, INDEX_TIP) else 3 * t, colour, -1, cv2.LINE_AA)
    x, y, m, a = grasp_from_keypoints(kp)
    cv2.arrowedLine(img, _pt(kp[THUMB_TIP]), _pt(kp[INDEX_TIP]), _GRASP, t, cv2.LINE_AA, tipLength=0.25)
    cv2.circle(img, _pt((x, y)), 4 * t, _GRASP, t, cv2.LINE_AA)
    top = kp[:, 1].min()
    left = kp[:, 0].min()
    font = 0.4 * t
    cv2.putText(img, label, _pt((left, top - 14 * t)), cv2.FONT_HERSHEY_SIMPLEX, font, colour, t, cv2.LINE_AA)
    cv2.putText(img, f"M={m:.0f}px A={np.degrees(a):.0f}deg", _pt((left, top - 4 * t)),
                cv2.FONT_HERSHEY_SIMPLEX, font, _GRASP, t, cv2.LINE_AA)


def draw_hands(bgr: np.ndarray, keypoints_px: np.ndarray, present: np.ndarray,
               handedness: list[str | None], score: np.ndarray) -> np.ndarray:
    """A copy of `bgr` with the present hands of one frame drawn; arrays over the S hand slots:
    (S, 21, 2) px, (S,) bool, S labels, (S,) scores."""
    out = bgr.copy()
    for s in np.flatnonzero(present):
        label = f"{s} {handedness[s]} {score[s]:.2f}"
        draw_hand(out, keypoints_px[s], _COLOURS[s % len(_COLOURS)], label)
    return out


def draw_track_frame(bgr: np.ndarray, track, t: int) -> np.ndarray:
    """`draw_hands` for frame `t` of a HandTrack."""
    return draw_hands(bgr, track.keypoints_px[t], track.present[t], track.handedness[t], track.score[t])
