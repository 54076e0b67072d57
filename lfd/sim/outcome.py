"""Where the pouring material is: in the source, in the target, spilled, or still in flight.

A piece counts as inside a container when its centre, expressed in the container's frame (origin
at the base centre, +z the axis), lies between the base and the rim (plus one piece radius) and
within the inner radius at that height.  A piece inside neither that rests at or below table height
(plus 1.5 radii) is spilled; anything else is in flight.  Evaluations call this at any step.
"""

from __future__ import annotations

import numpy as np

from lfd.sim.containers import ContainerSpec


def inside_container(points: np.ndarray, pos: np.ndarray, rot: np.ndarray, spec: ContainerSpec,
                     piece_radius: float) -> np.ndarray:
    """(N,) bool: which world points lie inside the container at pose (pos, rot: 3x3 world-from-body)."""
    local = (points - pos) @ rot  # (N, 3) in the container frame
    z = local[:, 2]
    radial = np.hypot(local[:, 0], local[:, 1])
    inner = np.array([spec.inner_radius_at(max(0.0, float(zz))) for zz in z])
    return (z > 0.0) & (z < spec.height + piece_radius) & (radial < inner + 0.25 * piece_radius)


def material_counts(model, data, scene) -> dict[str, int]:
    """Counts of pieces in source / target / spilled / in_flight for a compiled `Scene` state."""
    from lfd.sim.scenes import TABLE_HEIGHT

    ids = [model.body(n).id for n in scene.material_bodies]
    pts = data.xpos[ids] if ids else np.zeros((0, 3))
    r = scene.material.radius
    masks = {}
    for role, spec in scene.containers.items():
        bid = model.body(role).id
        masks[role] = inside_container(pts, data.xpos[bid], data.xmat[bid].reshape(3, 3), spec, r)
    in_source = masks["source"]
    in_target = masks["target"] & ~in_source
    rest = ~(in_source | in_target)
    spilled = rest & (pts[:, 2] < TABLE_HEIGHT + 1.5 * r)
    return {
        "source": int(in_source.sum()),
        "target": int(in_target.sum()),
        "spilled": int(spilled.sum()),
        "in_flight": int((rest & ~spilled).sum()),
    }
