"""A scripted, human-like pour: rest, lift, carry, tilt, hold, untilt, carry back, lower, rest.

The source container is a mocap body (the human's hand).  Each phase follows a minimum-jerk profile
(the smooth bell-shaped velocity of human reaching).  During the tilt the container rotates about
its lip, which sits over the target's opening; the lip is lowered as the container tilts so that
its lowest point stays `clearance` above the target's rim (no contact with the target).

    from lfd.sim.demonstrator import randomize_demo
    cfg, script = randomize_demo(seed=3)
    pos, quat = script.pose(2.5)      # world pose of the source body at t = 2.5 s
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfd.geometry.trajectory import min_jerk
from lfd.sim.containers import CONTAINERS, MATERIALS, ContainerSpec, container_spec, fits, material_spec
from lfd.sim.scenes import TABLE_HEIGHT, SceneConfig

# Phase names and their share of the script's duration (sums to 1).
PHASES = (("rest", 0.05), ("lift", 0.12), ("carry", 0.15), ("tilt", 0.16), ("hold", 0.17),
          ("untilt", 0.10), ("carry_back", 0.12), ("lower", 0.09), ("settle", 0.04))


def _axis_angle_quat(axis: np.ndarray, angle: float) -> np.ndarray:
    return np.array([math.cos(angle / 2), *(np.sin(angle / 2) * axis)])


def _rot(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis
    c, s, C = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    return np.array([[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                     [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                     [z * x * C - y * s, z * y * C + x * s, c + z * z * C]])


@dataclass(frozen=True)
class PourScript:
    source: ContainerSpec
    target: ContainerSpec
    source_xy: tuple[float, float]
    target_xy: tuple[float, float]
    tilt_deg: float = 130.0
    duration: float = 10.0
    clearance: float = 0.03      # lowest point of the source above the target's rim, metres
    lip_offset: float = 0.6      # lip position: this share of the target's opening radius before its centre

    def __post_init__(self) -> None:
        if not 60.0 <= self.tilt_deg <= 179.0:
            raise ValueError(f"tilt_deg={self.tilt_deg} must lie in [60, 179]")
        if self.duration <= 0:
            raise ValueError(f"duration={self.duration} must be positive")

    @property
    def direction(self) -> np.ndarray:
        d = np.subtract(self.target_xy, self.source_xy)
        return np.array([*(d / np.linalg.norm(d)), 0.0])

    @property
    def tilt_axis(self) -> np.ndarray:
        a = np.cross([0.0, 0.0, 1.0], self.direction)  # tilting about z x d brings the top toward d
        return a / np.linalg.norm(a)

    def _pour_origin(self, theta: float) -> np.ndarray:
        """Body origin when tilted by theta with the lip pivot over the target."""
        s, t, d = self.source, self.target, self.direction
        lip_local = s.rim_radius * d + np.array([0.0, 0.0, s.height])
        drop = max(0.0, s.height * math.cos(theta) + (s.outer_radius - s.rim_radius) * math.sin(theta))
        rim_z = TABLE_HEIGHT + t.height
        lip = np.array([*(np.asarray(self.target_xy) - d[:2] * self.lip_offset * t.opening_radius),
                        rim_z + self.clearance + drop])
        return lip - _rot(self.tilt_axis, theta) @ lip_local

    def phase_at(self, t: float) -> tuple[str, float]:
        """(phase name, progress in [0, 1]) at time t."""
        start = 0.0
        for name, share in PHASES:
            length = share * self.duration
            if t < start + length:
                return name, (t - start) / length
            start += length
        return PHASES[-1][0], 1.0

    def pose(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """World position and quaternion (w, x, y, z) of the source body at time t (seconds)."""
        home = np.array([*self.source_xy, TABLE_HEIGHT])
        up = home.copy()
        up[2] = TABLE_HEIGHT + self.target.height + self.clearance
        above_target = self._pour_origin(0.0)
        up[2] = max(up[2], above_target[2])
        theta_max = math.radians(self.tilt_deg)
        name, tau = self.phase_at(t)
        tau = min(1.0, max(0.0, tau))   # min_jerk's domain: before t = 0 phase_at gives tau < 0
        s = min_jerk(tau)
        theta = 0.0
        if name == "rest":
            pos = home
        elif name == "lift":
            pos = home + s * (up - home)
        elif name == "carry":
            pos = up + s * (above_target - up)
        elif name in ("tilt", "hold", "untilt"):
            theta = theta_max * {"tilt": s, "hold": 1.0, "untilt": 1.0 - s}[name]
            pos = self._pour_origin(theta)
        elif name == "carry_back":
            pos = above_target + s * (up - above_target)
        else:  # lower, settle
            pos = up + min_jerk(tau if name == "lower" else 1.0) * (home - up)
        return np.asarray(pos, float), _axis_angle_quat(self.tilt_axis, theta)


def compatible_pairs(material: str) -> list[tuple[str, str]]:
    """(source, target) pairs whose openings pass the material and whose target can catch the stream."""
    mat = material_spec(material)
    out = []
    for s in CONTAINERS:
        for t in CONTAINERS:
            S, T = container_spec(s), container_spec(t)
            if s != t and fits(S, mat) and fits(T, mat) and T.opening_radius >= 0.55 * S.rim_radius:
                out.append((s, t))
    return out


def randomize_demo(seed: int, *, source: str | None = None, target: str | None = None,
                   material: str | None = None, n_material: int | None = None,
                   duration: float | None = None, camera=None) -> tuple[SceneConfig, PourScript]:
    """A seeded demo: container pair, positions, speed (duration), tilt and material count.

    Any argument given fixes that choice; the rest are drawn from `seed`.
    """
    rng = np.random.default_rng(seed)
    mat_name = material or str(rng.choice(MATERIALS.names()))
    pairs = [p for p in compatible_pairs(mat_name) if (source in (None, p[0]) and target in (None, p[1]))]
    if not pairs:
        src, tgt = source or "cup_small", target or "cup_large"
    else:
        src, tgt = pairs[int(rng.integers(len(pairs)))]
    mat = material_spec(mat_name)
    n = n_material if n_material is not None else int(rng.integers(mat.count_range[0], mat.count_range[1] + 1))
    S, T = container_spec(src), container_spec(tgt)
    side = rng.choice([-1.0, 1.0])          # pour left-to-right or right-to-left in the camera view
    yaw = rng.uniform(-0.6, 0.6)            # direction within +-35 degrees of the table's x axis
    gap = S.rim_radius + T.rim_radius + rng.uniform(0.10, 0.16)
    centre = np.array([0.50 + rng.uniform(-0.04, 0.04), 0.02 + rng.uniform(-0.05, 0.05)])
    d = side * np.array([math.cos(yaw), math.sin(yaw)])
    src_xy, tgt_xy = centre - d * gap / 2, centre + d * gap / 2
    kw = {} if camera is None else {"camera": camera}
    cfg = SceneConfig(source=src, target=tgt, material=mat_name, n_material=n,
                      source_xy=tuple(map(float, src_xy)), target_xy=tuple(map(float, tgt_xy)), **kw)
    script = PourScript(S, T, cfg.source_xy, cfg.target_xy, tilt_deg=float(rng.uniform(110, 150)),
                        duration=float(duration if duration is not None else rng.uniform(9.0, 11.0)))
    return cfg, script
