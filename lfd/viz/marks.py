"""What a policy asks to be drawn in a trial's rerun recording: small typed marks, no rerun import.

    from lfd.viz.marks import Box2D, Cylinder, Path3D
    marks = [Cylinder("live_0", centre, axis, 0.04, 0.09), Path3D("plan/tcp", tcp_points),
             Box2D("detection", np.array([10, 20, 50, 60]), "pen 0.93", camera="top")]

Paths are relative: 3D marks go under `world/`, 2D marks under the named camera's image.
Units: metres, world frame; pixels with the corner origin for 2D marks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Cylinder:
    path: str
    center: np.ndarray      # (3,)
    axis: np.ndarray        # (3,) unit
    radius: float
    height: float


@dataclass(frozen=True)
class Path3D:
    path: str
    points: np.ndarray      # (N, 3)


@dataclass(frozen=True)
class Box2D:
    path: str
    xyxy: np.ndarray        # (4,) image px, or (N, 4) with one label each (N = 0 clears a step's boxes)
    label: str | tuple[str, ...] = ""
    camera: str = ""


@dataclass(frozen=True)
class Lines2D:
    path: str
    strips: list            # list of (N, 2) image px
    camera: str = ""
    color: tuple[int, int, int] = (40, 220, 90)


@dataclass(frozen=True)
class Points2D:
    path: str
    points: np.ndarray      # (N, 2) image px
    camera: str = ""
    radius: float = 4.0


@dataclass(frozen=True)
class Text:
    path: str
    text: str


@dataclass(frozen=True)
class Depth2D:
    """A depth map the policy read (the sensor's or a network's), logged at `depth/<camera>`."""
    depth: np.ndarray       # (H, W) metres, 0 = none
    camera: str = ""
