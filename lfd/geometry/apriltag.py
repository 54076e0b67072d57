"""The layout of an AprilTag (tag36h11): which of its 8 x 8 cells are black, as OpenCV draws it.

    from lfd.geometry.apriltag import tag_cells
    cells = tag_cells(0)        # (8, 8) bool, row 0 at the top, True = black

The 8 cells span the black square (the 6 x 6 code inside a one-cell black border); a printed tag
has a white margin of at least one cell around it.  The sim builds tags from this layout and the
detector aligns its template to images with it, so both read one definition.
"""

from __future__ import annotations

import numpy as np


def tag_cells(tag_id: int) -> np.ndarray:
    """(8, 8) bool, True where black: the tag36h11 code `tag_id` with its border."""
    import cv2

    d = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    return cv2.aruco.generateImageMarker(d, int(tag_id), 8, borderBits=1) < 128
