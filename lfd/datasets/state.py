"""The `observation.state` layout, packed and unpacked in one place: per container (source, then
target; `constants.CONTAINER_ROLES`) the 9 `constants.CYLINDER_FIELDS` (centre (m, world), unit axis
(world), radius (m), height (m), valid 1/0), 18 float32 numbers a frame.

    import numpy as np
    from lfd.datasets.state import ContainerState, pack_state, unpack_state
    n = 4
    src = ContainerState(np.zeros((n, 3)), np.tile([0.0, 0.0, 1.0], (n, 1)), np.full(n, 0.04), np.full(n, 0.1),
                         np.ones(n, bool))
    state = pack_state({"source": src}, n)        # (4, 18) float32; the absent target is zeros, valid 0
    unpack_state(state)["source"].radius          # (4,) float32 view of state[:, 6]
    unpack_state(state[0])["target"].valid        # a float32 scalar for one frame: 0.0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfd.constants import CONTAINER_ROLES, CYLINDER_FIELDS, STATE_NAMES

WIDTH = len(CYLINDER_FIELDS)   # numbers per container
_F = CYLINDER_FIELDS.index
_CENTRE, _AXIS = slice(_F("cx"), _F("cz") + 1), slice(_F("ax"), _F("az") + 1)
_RADIUS, _HEIGHT, _VALID = _F("radius"), _F("height"), _F("valid")


@dataclass(frozen=True)
class ContainerState:
    """One container's cylinder over frames (leading axes ...) or in one frame (no leading axis)."""
    centre: np.ndarray    # (..., 3) world, m
    axis: np.ndarray      # (..., 3) world, unit
    radius: np.ndarray    # (...) m
    height: np.ndarray    # (...) m
    valid: np.ndarray     # (...) 1/0 as stored (bool accepted when packing)


def pack_state(containers: dict[str, ContainerState], n: int) -> np.ndarray:
    """(n, 18) float32 state of n frames from {role: its (n, ...) cylinder}; frames that are not
    valid, and roles that are absent, are zeros with valid = 0."""
    state = np.zeros((n, len(STATE_NAMES)), np.float32)
    for k, role in enumerate(CONTAINER_ROLES):
        c = containers.get(role)
        if c is None:
            continue
        ok = np.asarray(c.valid, bool)
        block = np.concatenate([c.centre, c.axis, c.radius[:, None], c.height[:, None], ok[:, None].astype(float)],
                               axis=1)
        state[:, k * WIDTH:(k + 1) * WIDTH] = np.where(ok[:, None], block, 0.0)
    return state


def unpack_state(state: np.ndarray) -> dict[str, ContainerState]:
    """{role: ContainerState} of (..., 18) state rows; its fields are views of `state` (numpy
    scalars for a single (18,) row)."""
    state = np.asarray(state)
    out = {}
    for k, role in enumerate(CONTAINER_ROLES):
        c = state[..., k * WIDTH:(k + 1) * WIDTH]
        # [()] turns the 0-d arrays of a single row into scalars and leaves arrays as they are
        out[role] = ContainerState(c[..., _CENTRE], c[..., _AXIS], c[..., _RADIUS][()], c[..., _HEIGHT][()],
                                   c[..., _VALID][()])
    return out
