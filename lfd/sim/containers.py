"""Containers and pouring materials built from primitive geoms, registered by name.

Every container is a body whose origin is the centre of its base and whose local +z is its axis.
Walls are rings of overlapping boxes (no gap a bead could pass), the base a cylinder, so the
containers are watertight for the registered materials.  Sizes in metres, masses in kilograms.

    from lfd.sim.containers import CONTAINERS, container_spec
    spec = container_spec("cup_small"); print(spec.outer_radius, spec.height)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lfd.registry import Registry


SHOULDER = 0.03  # bottles: height of the conical shoulder between body and neck, metres


@dataclass(frozen=True)
class ContainerSpec:
    name: str
    kind: str              # "cup" | "bottle" | "bowl": Table 9.3 groups cups vs bottles
    outer_radius: float    # radius of the body's outer wall (the ground-truth cylinder's radius)
    height: float          # base to rim, along the axis
    wall: float            # wall thickness
    opening_radius: float  # inner radius of the opening material passes through
    rgba: tuple[float, float, float, float]
    mass: float = 0.15
    neck_radius: float = 0.0   # bottles: outer radius of the neck
    neck_height: float = 0.0   # bottles: neck length (part of `height`)
    flare: float = 0.0         # bowls: extra radius at the rim relative to the base

    @property
    def inner_radius(self) -> float:
        return self.outer_radius - self.wall

    @property
    def rim_radius(self) -> float:
        """Outer radius at the rim (the neck for a bottle, the flared rim for a bowl)."""
        if self.neck_height:
            return self.neck_radius
        return self.outer_radius + self.flare

    def inner_radius_at(self, z: float) -> float:
        """Inner radius at height z above the base (for material counting)."""
        if self.neck_height:  # body, then a 3 cm shoulder narrowing to the neck
            z_shoulder = self.height - self.neck_height - SHOULDER
            share = min(1.0, max(0.0, (z - z_shoulder) / SHOULDER))
            return self.inner_radius + share * (self.opening_radius - self.inner_radius)
        return self.inner_radius + self.flare * max(0.0, min(1.0, z / self.height))


@dataclass(frozen=True)
class MaterialSpec:
    name: str
    radius: float
    mass: float
    rgba: tuple[float, float, float, float]
    count_range: tuple[int, int]   # (min, max) pieces in a randomized demo


CONTAINERS: Registry[ContainerSpec] = Registry("container")
MATERIALS: Registry[MaterialSpec] = Registry("material")

for _spec in (
    ContainerSpec("cup_small", "cup", 0.048, 0.100, 0.004, 0.044, (0.85, 0.15, 0.15, 1.0)),
    ContainerSpec("cup_large", "cup", 0.058, 0.120, 0.004, 0.054, (0.15, 0.35, 0.85, 1.0), mass=0.2),
    ContainerSpec("bottle", "bottle", 0.042, 0.170, 0.004, 0.022, (0.15, 0.7, 0.3, 1.0), mass=0.25,
                  neck_radius=0.026, neck_height=0.045),
    ContainerSpec("bowl", "bowl", 0.065, 0.065, 0.004, 0.081, (0.9, 0.75, 0.2, 1.0), mass=0.25, flare=0.02),
):
    CONTAINERS.register(_spec.name)(_spec)

for _mat in (
    # a ping-pong ball is 40 mm, 2.7 g
    MaterialSpec("pingpong", 0.020, 0.0027, (1.0, 0.55, 0.1, 1.0), (2, 4)),
    MaterialSpec("beads", 0.0065, 0.0008, (0.6, 0.2, 0.8, 1.0), (20, 40)),
):
    MATERIALS.register(_mat.name)(_mat)


def container_spec(name: str) -> ContainerSpec:
    return CONTAINERS.get(name)


def material_spec(name: str) -> MaterialSpec:
    return MATERIALS.get(name)


def fits(container: ContainerSpec, material: MaterialSpec) -> bool:
    """Whether the material can pass through the container's opening with some clearance."""
    return container.opening_radius >= 1.6 * material.radius


def _ring(prefix: str, r_mid: float, z0: float, z1: float, thick: float, n: int, rgba: str,
          tilt: float = 0.0) -> list[str]:
    """Boxes around a circle of radius r_mid from height z0 to z1, each tilted outward by `tilt` rad."""
    half_len = 0.5 * (z1 - z0) / math.cos(tilt)
    half_w = r_mid * math.tan(math.pi / n) * 1.15 + 0.5 * thick * math.tan(math.pi / n)  # overlap
    zc = 0.5 * (z0 + z1)
    geoms = []
    for i in range(n):
        phi = 2 * math.pi * i / n
        x, y = r_mid * math.cos(phi), r_mid * math.sin(phi)
        # q = qz(phi) * qy(tilt): local x radial, y tangent, z along the wall leaning outward by tilt
        cz, sz, cy, sy = math.cos(phi / 2), math.sin(phi / 2), math.cos(tilt / 2), math.sin(tilt / 2)
        quat = (cz * cy, -sz * sy, cz * sy, sz * cy)
        geoms.append(
            f'<geom name="{prefix}_{i}" type="box" size="{thick / 2:.5f} {half_w:.5f} {half_len:.5f}" '
            f'pos="{x:.5f} {y:.5f} {zc:.5f}" quat="{" ".join(f"{q:.6f}" for q in quat)}" '
            f'rgba="{rgba}" class="container"/>'
        )
    return geoms


def container_geoms(spec: ContainerSpec, prefix: str, n_segments: int = 24) -> str:
    """MJCF geoms of one container, in its body frame (origin at base centre, +z up)."""
    rgba = " ".join(f"{c:g}" for c in spec.rgba)
    t = spec.wall
    r_mid = spec.outer_radius - t / 2
    geoms = [
        f'<geom name="{prefix}_base" type="cylinder" size="{spec.outer_radius:.5f} {t / 2:.5f}" '
        f'pos="0 0 {t / 2:.5f}" rgba="{rgba}" class="container"/>'
    ]
    if spec.neck_height:  # bottle: body, conical shoulder, neck
        shoulder = SHOULDER
        z_body = spec.height - spec.neck_height - shoulder
        geoms += _ring(f"{prefix}_wall", r_mid, 0.0, z_body, t, n_segments, rgba)
        r_neck_mid = spec.neck_radius - t / 2
        tilt = -math.atan2(r_mid - r_neck_mid, shoulder)  # leans inward
        geoms += _ring(f"{prefix}_shoulder", 0.5 * (r_mid + r_neck_mid), z_body, z_body + shoulder,
                       t, n_segments, rgba, tilt)
        geoms += _ring(f"{prefix}_neck", r_neck_mid, z_body + shoulder, spec.height, t, n_segments // 2 + 4,
                       rgba)
    elif spec.flare:  # bowl: walls leaning outward
        tilt = math.atan2(spec.flare, spec.height)
        geoms += _ring(f"{prefix}_wall", r_mid + spec.flare / 2, 0.0, spec.height, t, n_segments, rgba, tilt)
    else:
        geoms += _ring(f"{prefix}_wall", r_mid, 0.0, spec.height, t, n_segments, rgba)
    return "\n".join(geoms)
