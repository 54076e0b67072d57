"""Checkerboard calibration targets built from box geoms (exact squares, crisp edges when rendered).

The board's frame: origin at the first inner corner, x along the board's columns, y along its
rows, z out of the printed face.  A red tab beside the first inner corner breaks the board's
180-degree symmetry, so the detected corner order (and hence the board pose) is unambiguous.

    from lfd.sim.calibration_target import Checkerboard
    board = Checkerboard(cols=8, rows=7, square=0.025)
    board.object_points().shape          # (42, 3): the inner corners in the board frame, metres
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Checkerboard:
    cols: int = 8          # squares along x (inner corners: cols - 1); one even, one odd count
    rows: int = 7          # squares along y
    square: float = 0.025  # side, metres
    margin: float = 0.012  # white border around the squares, metres

    @property
    def pattern(self) -> tuple[int, int]:
        """Inner corners (per row, per column) as cv2.findChessboardCorners wants them."""
        return self.cols - 1, self.rows - 1

    def object_points(self) -> np.ndarray:
        """(N, 3) inner corners in the board frame, row by row (cv2's order)."""
        nx, ny = self.pattern
        gx, gy = np.meshgrid(np.arange(nx), np.arange(ny))
        return np.stack([gx.ravel(), gy.ravel(), np.zeros(nx * ny)], 1) * self.square

    def tab_point(self) -> np.ndarray:
        """Centre of the red tab in the board frame (beside inner corner 0, outside the squares)."""
        return np.array([-self.square - self.margin / 2, -self.square - self.margin / 2, 0.0])

    def geoms(self, prefix: str) -> str:
        """MJCF geoms in the board frame: a white plate (face at z = 0), black squares, the red tab."""
        s, m = self.square, self.margin
        x0, y0 = -s, -s  # outer corner of the squares area
        w, h = self.cols * s, self.rows * s
        t = 0.003
        out = [f'<geom name="{prefix}_plate" type="box" size="{w / 2 + m:.5f} {h / 2 + m:.5f} {t / 2:.5f}" '
               f'pos="{x0 + w / 2:.5f} {y0 + h / 2:.5f} {-t / 2:.5f}" rgba="1 1 1 1" contype="0" conaffinity="0"/>']
        for r in range(self.rows):
            for c in range(self.cols):
                if (r + c) % 2 == 0:
                    out.append(f'<geom name="{prefix}_sq{r}_{c}" type="box" size="{s / 2:.5f} {s / 2:.5f} 0.0002" '
                               f'pos="{x0 + (c + 0.5) * s:.5f} {y0 + (r + 0.5) * s:.5f} 0.0002" rgba="0 0 0 1" '
                               'contype="0" conaffinity="0"/>')
        tx, ty, _ = self.tab_point()
        out.append(f'<geom name="{prefix}_tab" type="box" size="{m / 2.5:.5f} {m / 2.5:.5f} 0.0002" '
                   f'pos="{tx:.5f} {ty:.5f} 0.0002" rgba="0.9 0.1 0.1 1" contype="0" conaffinity="0"/>')
        return "".join(out)
