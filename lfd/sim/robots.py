"""Robot models from mujoco-menagerie, served offline through MENAGERIE_ROOT when needed.

Resolution order for the Franka Emika Panda: `$MENAGERIE_ROOT/franka_emika_panda/panda.xml` when
the variable is set, otherwise the `mujoco-menagerie` package's cache.  Nothing downloads at run
time: `lfd models fetch panda` fills that cache when a user asks.  When neither has the model the
error says what to set or run.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

from lfd.errors import LfdUserError

PANDA = "franka_emika_panda"
PANDA_PREFIX = "panda/"
# Joint configuration used as the robot's home pose (the menagerie keyframe "home").
PANDA_HOME = (0.0, 0.0, 0.0, -1.57079, 0.0, 1.57079, -0.7853)


def panda_lookup_path() -> Path:
    """Where panda.xml is looked up (it may not be there): under $MENAGERIE_ROOT, else in
    mujoco-menagerie's cache."""
    root = os.environ.get("MENAGERIE_ROOT")
    if root:
        return Path(root) / PANDA / "panda.xml"
    import mujoco_menagerie as mm

    return mm.Cache().model_path(mm.get(PANDA)) / "panda.xml"


def panda_xml_path() -> Path:
    """Path of the menagerie panda.xml, or an LfdUserError naming MENAGERIE_ROOT."""
    path, root = panda_lookup_path(), os.environ.get("MENAGERIE_ROOT")
    if root:
        if path.is_file():
            return path
        raise LfdUserError(
            f"MENAGERIE_ROOT={root}: no {PANDA}/panda.xml there; point MENAGERIE_ROOT at a "
            "mujoco_menagerie checkout (a folder holding franka_emika_panda/)"
        )
    import mujoco_menagerie as mm

    if mm.Cache().is_cached(mm.get(PANDA)):   # published whole (its sentinel), not half-downloaded
        return path
    raise LfdUserError(f"robot model {PANDA} is not on this machine; set MENAGERIE_ROOT to a mujoco_menagerie "
                       "checkout (e.g. MENAGERIE_ROOT=../shared/menagerie) or run `lfd models fetch panda`")


def fetch_panda() -> Path:
    """Download the Panda into mujoco-menagerie's cache (`lfd models fetch panda`)."""
    import mujoco_menagerie as mm

    try:
        return Path(mm.get(PANDA).path()) / "panda.xml"
    except Exception as exc:  # noqa: BLE001 - any download failure means the same to a user
        raise LfdUserError(f"robot model {PANDA}: download failed ({type(exc).__name__}: "
                           f"{str(exc).splitlines()[0][:120] if str(exc) else ''}); set MENAGERIE_ROOT to a "
                           "mujoco_menagerie checkout instead") from None


def attach_panda(spec, pos: tuple[float, float, float]) -> None:
    """Attach the Panda (with its hand) to `spec`'s world at `pos`, names prefixed with 'panda/'."""
    import mujoco

    panda = mujoco.MjSpec.from_file(str(panda_xml_path()))
    frame = spec.worldbody.add_frame(pos=list(pos))
    frame.attach_body(panda.body("link0"), PANDA_PREFIX, "")


@functools.cache
def panda_model(base: tuple[float, float, float]):
    """The Panda alone (no scene), its base at `base`: the robot's own description, for kinematics
    and joint limits (MjModel, names prefixed 'panda/')."""
    import mujoco

    spec = mujoco.MjSpec.from_string('<mujoco><option integrator="implicitfast"/></mujoco>')
    attach_panda(spec, tuple(float(v) for v in base))
    return spec.compile()
