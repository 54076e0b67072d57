"""Graspable objects built from primitive geoms at their real sizes, registered by name.

Two groups: the one-shot paper's nine desk objects (seed 003 §4: nut, pen, eraser, screw,
screwdriver, spoon, glue stick, USB stick, lip corrector) and the construction thesis's five blocks
(seed 002 Table 4.1).  Each object has its MJCF body and its true grasp, so one-shot renders
(lfd.sim.scenes.workspace) and pick-and-place evaluation share one definition.

    from lfd.sim.objects import OBJECTS, object_spec, object_body, group_names
    spec = object_spec("screwdriver"); print(spec.extent, spec.mass, spec.grasp_width)
    xml = object_body(spec, "screwdriver", xy=(0.45, 0.0), yaw=0.3, z=0.75)
    group_names("blocks5")   # ['red_cube', 'red_cylinder', 'red_sphere', 'green_cube', 'green_cylinder']

Object frame: origin on the supporting surface below the centre of the footprint, +x along the
object's long side, +z up; the object lies in its resting pose (pens, screws and cylinders on
their side).  Sizes in metres, masses in kilograms.  The grasp is a two-finger pinch, as the
thumb and index tip of a human demonstrator (seed 003 §3.1) or the Panda's two fingers: `grasp_centre`
(object frame) is the midpoint of the two fingertips, `grasp_width` their distance, `grasp_yaw`
the direction thumb -> index about +z (0 = along +x).  Blocks' masses assume wood (600 kg/m^3);
Table 4.1 gives sizes only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lfd.registry import Registry

GROUPS = ("oneshot9", "blocks5")
ONESHOT9 = ("nut", "pen", "eraser", "screw", "screwdriver", "spoon", "glue_stick", "usb_stick", "lip_corrector")
BLOCKS5 = ("red_cube", "red_cylinder", "red_sphere", "green_cube", "green_cylinder")
_Q_ALONG_X = "0.7071068 0 0.7071068 0"   # quaternion turning a geom's z axis onto +x (cylinders)


@dataclass(frozen=True)
class Part:
    """One primitive, MuJoCo half sizes: `kind` box | cylinder (axis along +x) | disc (a cylinder with
    its axis along +z) | sphere | ellipsoid."""
    kind: str
    size: tuple[float, ...]
    pos: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    yaw: float = 0.0          # rotation about +z (hexagon faces)
    visual: bool = False      # drawn only (no contact, no mass): paint such as the nut's hole

    @property
    def volume(self) -> float:
        s = self.size
        if self.kind == "box":
            return 8 * s[0] * s[1] * s[2]
        if self.kind in ("cylinder", "disc"):
            return math.pi * s[0] ** 2 * 2 * s[1]
        if self.kind == "sphere":
            return 4 / 3 * math.pi * s[0] ** 3
        return 4 / 3 * math.pi * s[0] * s[1] * s[2]

    @property
    def half_height(self) -> float:
        return {"cylinder": self.size[0], "sphere": self.size[0], "disc": self.size[-1]}.get(self.kind, self.size[-1])

    def half_extent_xy(self) -> tuple[float, float]:
        """Half extents along the object's x and y (for footprints)."""
        s = self.size
        if self.kind == "cylinder":
            hx, hy = s[1], s[0]
        elif self.kind in ("sphere", "disc"):
            hx = hy = s[0]
        else:
            hx, hy = s[0], s[1]
        c, si = abs(math.cos(self.yaw)), abs(math.sin(self.yaw))
        return hx * c + hy * si, hx * si + hy * c


@dataclass(frozen=True)
class ObjectSpec:
    name: str
    group: str
    description: str
    mass: float
    parts: tuple[Part, ...]
    grasp_centre: tuple[float, float, float]
    grasp_width: float
    grasp_yaw: float

    def __post_init__(self) -> None:
        if self.group not in GROUPS:
            raise ValueError(f"object {self.name}: group {self.group!r} is not one of {GROUPS}")
        if not any(not p.visual for p in self.parts):
            raise ValueError(f"object {self.name}: needs at least one solid part")

    @property
    def extent(self) -> tuple[float, float, float]:
        """Full size along the object's x, y, z (axis-aligned bounds of its parts)."""
        xs = [(p.pos[0] - p.half_extent_xy()[0], p.pos[0] + p.half_extent_xy()[0]) for p in self.parts]
        ys = [(p.pos[1] - p.half_extent_xy()[1], p.pos[1] + p.half_extent_xy()[1]) for p in self.parts]
        top = max(p.pos[2] + p.half_height for p in self.parts)
        return (max(x[1] for x in xs) - min(x[0] for x in xs), max(y[1] for y in ys) - min(y[0] for y in ys), top)

    @property
    def rgba(self) -> tuple[float, float, float, float]:
        """The colour of the largest part (what a detector mostly sees)."""
        return max(self.parts, key=lambda p: p.volume).rgba


OBJECTS: Registry[ObjectSpec] = Registry("object")


def _add(spec: ObjectSpec) -> ObjectSpec:
    return OBJECTS.register(spec.name)(spec)


def object_spec(name: str) -> ObjectSpec:
    return OBJECTS.get(name)


def group_names(group: str) -> list[str]:
    """Object names of one group, in registration order (the class order of generated datasets)."""
    if group not in GROUPS:
        from lfd.errors import LfdUserError

        raise LfdUserError(f"unknown object group '{group}'; choose one of: {', '.join(GROUPS)}")
    return list(ONESHOT9 if group == "oneshot9" else BLOCKS5)


def _fmt(values) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _part_xml(p: Part, body: str, k: int, mass: float) -> str:
    kind, size = ("cylinder" if p.kind == "disc" else p.kind), p.size
    orient = f'quat="{_Q_ALONG_X}"' if p.kind == "cylinder" else f'euler="0 0 {p.yaw:.6g}"'
    physics = ('contype="0" conaffinity="0" mass="0" group="1"' if p.visual
               else f'mass="{mass:.9g}" class="object"')
    return (f'<geom name="{body}_g{k}" type="{kind}" size="{_fmt(size)}" pos="{_fmt(p.pos)}" {orient} '
            f'rgba="{_fmt(p.rgba)}" {physics}/>')


def object_body(spec: ObjectSpec, body: str, xy: tuple[float, float], yaw: float, z: float,
                free: bool = True) -> str:
    """MJCF `<body>` of `spec` resting at (xy, z) turned by `yaw` (rad) about world +z.

    Mass is split over the solid parts by volume, so the body's total is `spec.mass`.  Geoms use
    the default class "object" (lfd.sim.scenes.workspace defines its contact parameters).
    """
    solid = sum(p.volume for p in spec.parts if not p.visual)
    geoms = "".join(_part_xml(p, body, k, spec.mass * p.volume / solid) for k, p in enumerate(spec.parts))
    joint = f'<freejoint name="{body}_joint"/>' if free else ""
    return (f'<body name="{body}" pos="{xy[0]:.6f} {xy[1]:.6f} {z:.6f}" euler="0 0 {yaw:.6f}">'
            f"{joint}{geoms}</body>")


def grasp_tips_object(spec: ObjectSpec) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """(thumb, index) fingertip points of the true grasp in the object frame (metres)."""
    cx, cy, cz = spec.grasp_centre
    hx, hy = 0.5 * spec.grasp_width * math.cos(spec.grasp_yaw), 0.5 * spec.grasp_width * math.sin(spec.grasp_yaw)
    return (cx - hx, cy - hy, cz), (cx + hx, cy + hy, cz)


# --- the one-shot paper's nine objects (common sizes of each kind of thing) ----------------------

STEEL, DARK = (0.55, 0.56, 0.6, 1.0), (0.08, 0.08, 0.09, 1.0)
HALF_PI = math.pi / 2


def _cyl(r: float, half_len: float, x: float, rgba, z: float | None = None) -> Part:
    return Part("cylinder", (r, half_len), (x, 0.0, r if z is None else z), rgba)


def _nut() -> ObjectSpec:
    # M10 hex nut: 17 mm across flats, 8 mm thick; a hexagon is the union of three boxes whose
    # long side (across flats) turns by 60 degrees; the hole is painted dark on top.
    a, t, side = 0.0085, 0.004, 0.0085 / math.cos(math.pi / 6)
    faces = tuple(Part("box", (side / 2, a, t), (0.0, 0.0, t), (0.42, 0.43, 0.47, 1.0), yaw=k * math.pi / 3)
                  for k in range(3))
    hole = Part("disc", (0.005, 0.0002), (0.0, 0.0, 2 * t + 0.0002), DARK, visual=True)
    return ObjectSpec("nut", "oneshot9", "M10 hex nut, 17 mm across flats, 8 mm thick", 0.011,
                      faces + (hole,), (0.0, 0.0, t), 2 * a, HALF_PI)


def _pen() -> ObjectSpec:
    r = 0.0045
    return ObjectSpec("pen", "oneshot9", "ballpoint pen, 145 mm x 9 mm, blue with a dark cap", 0.010,
                      (_cyl(r, 0.0525, -0.02, (0.1, 0.25, 0.85, 1.0)),
                       _cyl(r, 0.02, 0.0525, (0.05, 0.08, 0.3, 1.0)),
                       Part("box", (0.015, 0.0012, 0.0008), (0.045, 0.0, 2 * r + 0.0005), (0.05, 0.08, 0.3, 1.0))),
                      (0.0, 0.0, r), 2 * r, HALF_PI)


def _eraser() -> ObjectSpec:
    return ObjectSpec("eraser", "oneshot9", "rubber eraser, 50 x 22 x 12 mm, pink with a white sleeve", 0.020,
                      (Part("box", (0.025, 0.011, 0.006), (0.0, 0.0, 0.006), (0.95, 0.5, 0.6, 1.0)),
                       Part("box", (0.012, 0.0112, 0.0062), (0.008, 0.0, 0.0062), (0.96, 0.96, 0.93, 1.0))),
                      (-0.012, 0.0, 0.006), 0.022, HALF_PI)


def _screw() -> ObjectSpec:
    # 4 x 40 mm wood screw, 8 mm head, drawn coaxial: in physics it tips (3 deg) onto its point
    return ObjectSpec("screw", "oneshot9", "4 x 40 mm screw with an 8 mm head, brass", 0.004,
                      (_cyl(0.002, 0.0185, 0.0015, (0.78, 0.62, 0.2, 1.0), z=0.004),
                       _cyl(0.004, 0.0015, -0.0185, (0.7, 0.55, 0.18, 1.0))),
                      (0.0, 0.0, 0.004), 0.004, HALF_PI)


def _screwdriver() -> ObjectSpec:
    r = 0.014
    return ObjectSpec("screwdriver", "oneshot9", "screwdriver, 200 mm: red 28 mm handle, 6 mm steel shaft", 0.080,
                      (_cyl(r, 0.0475, -0.0525, (0.8, 0.1, 0.08, 1.0)),
                       _cyl(0.003, 0.0525, 0.0475, STEEL, z=r)),
                      (-0.0525, 0.0, r), 2 * r, HALF_PI)


def _spoon() -> ObjectSpec:
    return ObjectSpec("spoon", "oneshot9", "plastic spoon, 160 mm, orange: 50 x 35 mm bowl", 0.012,
                      (Part("box", (0.055, 0.006, 0.0015), (-0.025, 0.0, 0.0015), (0.95, 0.45, 0.05, 1.0)),
                       Part("ellipsoid", (0.025, 0.0175, 0.006), (0.055, 0.0, 0.006), (0.95, 0.45, 0.05, 1.0))),
                      (-0.04, 0.0, 0.0015), 0.012, HALF_PI)


def _glue_stick() -> ObjectSpec:
    r = 0.012
    return ObjectSpec("glue_stick", "oneshot9", "glue stick, 100 mm x 24 mm, purple body, white cap", 0.035,
                      (_cyl(r, 0.035, -0.015, (0.5, 0.2, 0.7, 1.0)),
                       _cyl(r, 0.015, 0.035, (0.95, 0.95, 0.95, 1.0))),
                      (-0.015, 0.0, r), 2 * r, HALF_PI)


def _usb_stick() -> ObjectSpec:
    return ObjectSpec("usb_stick", "oneshot9", "USB stick, 55 x 20 x 9 mm black body, 12 mm metal plug", 0.010,
                      (Part("box", (0.0215, 0.010, 0.0045), (-0.006, 0.0, 0.0045), (0.1, 0.1, 0.11, 1.0)),
                       Part("box", (0.0065, 0.006, 0.00225), (0.022, 0.0, 0.00225), STEEL)),
                      (-0.006, 0.0, 0.0045), 0.020, HALF_PI)


def _lip_corrector() -> ObjectSpec:
    # the paper's "lip corrector", read as a correction-tape roller: a flat body with a tip
    return ObjectSpec("lip_corrector", "oneshot9", "correction-tape roller, 90 x 30 x 16 mm, cyan, white tip", 0.025,
                      (Part("box", (0.039, 0.015, 0.008), (-0.006, 0.0, 0.008), (0.1, 0.7, 0.78, 1.0)),
                       Part("box", (0.006, 0.008, 0.004), (0.039, 0.0, 0.004), (0.97, 0.97, 0.97, 1.0))),
                      (-0.006, 0.0, 0.008), 0.030, HALF_PI)


# --- the construction thesis's five blocks (Table 4.1) --------------------------------------------

RED, GREEN, WOOD = (0.85, 0.1, 0.1, 1.0), (0.1, 0.65, 0.2, 1.0), 600.0


def _cube(name: str, rgba) -> ObjectSpec:
    h = 0.02
    return ObjectSpec(name, "blocks5", "4 x 4 x 4 cm cube", WOOD * 0.04 ** 3, (Part("box", (h, h, h), (0, 0, h), rgba),),
                      (0.0, 0.0, h), 2 * h, HALF_PI)


def _cylinder(name: str, rgba) -> ObjectSpec:
    # lying on its side, so that from above it is a 10 x 5 cm bar, not a disc like the sphere
    r, half = 0.025, 0.05
    return ObjectSpec(name, "blocks5", "cylinder, radius 2.5 cm, length 10 cm, lying", WOOD * math.pi * r * r * 2 * half,
                      (_cyl(r, half, 0.0, rgba),), (0.0, 0.0, r), 2 * r, HALF_PI)


def _sphere(name: str, rgba) -> ObjectSpec:
    r = 0.025
    return ObjectSpec(name, "blocks5", "sphere, radius 2.5 cm", WOOD * 4 / 3 * math.pi * r ** 3,
                      (Part("sphere", (r,), (0, 0, r), rgba),), (0.0, 0.0, r), 2 * r, HALF_PI)


for _spec in (_nut(), _pen(), _eraser(), _screw(), _screwdriver(), _spoon(), _glue_stick(), _usb_stick(),
              _lip_corrector(), _cube("red_cube", RED), _cylinder("red_cylinder", RED), _sphere("red_sphere", RED),
              _cube("green_cube", GREEN), _cylinder("green_cylinder", GREEN)):
    _add(_spec)
