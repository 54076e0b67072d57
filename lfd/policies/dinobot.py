"""DINOBot-style baseline (§5): semantic retrieval by a global image descriptor, then replay.

No DINO weights exist offline, so the descriptor is documented and weight-free: an HSV colour
histogram (8 hue x 4 saturation x 4 value bins) concatenated with a 16x12 grey thumbnail (zero
mean, unit norm); similarity is the cosine.  Retrieval returns the library demo most similar to
the live first frame; the policy then replays it relative to the grasped object (no alignment to
the target), as DINOBot replays its end-effector trajectory after aligning to the object.

    from lfd.policies.dinobot import descriptor, retrieve
    best = retrieve(live_rgb, [load_demo(root, 0), load_demo(root2, 0)])
"""

from __future__ import annotations

import numpy as np


def descriptor(rgb: np.ndarray) -> np.ndarray:
    """(320,) unit-norm global descriptor of an RGB image (uint8 HxWx3)."""
    import cv2

    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    hist = cv2.calcHist([hsv], [0, 1, 2], None, [8, 4, 4], [0, 180, 0, 256, 0, 256]).ravel()
    hist = np.sqrt(hist / max(hist.sum(), 1.0))          # Hellinger: tames the table's dominance
    thumb = cv2.resize(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY), (16, 12), interpolation=cv2.INTER_AREA)
    t = thumb.astype(float).ravel()
    t -= t.mean()
    v = np.concatenate([hist / max(np.linalg.norm(hist), 1e-9), t / max(np.linalg.norm(t), 1e-9)])
    return v / np.linalg.norm(v)


def retrieve(rgb: np.ndarray, library: list):
    """The library entry (any object with `first_rgb`) most similar to `rgb`."""
    if not library:
        raise ValueError("empty demo library")
    q = descriptor(rgb)
    scores = [float(q @ descriptor(d.first_rgb)) for d in library]
    return library[int(np.argmax(scores))]
