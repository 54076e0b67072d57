"""The observation.state layout: pack and unpack are inverse, and agree with constants.STATE_NAMES."""

import numpy as np

from lfd import constants as C
from lfd.datasets.state import ContainerState, pack_state, unpack_state


def _cylinder(rng, n):
    return ContainerState(rng.normal(size=(n, 3)), rng.normal(size=(n, 3)), rng.uniform(0.02, 0.1, n),
                          rng.uniform(0.05, 0.2, n), rng.random(n) < 0.7)


def test_unpack_inverts_pack_on_valid_frames_and_zeros_the_rest():
    rng = np.random.default_rng(0)
    src = _cylinder(rng, 50)
    state = pack_state({"source": src}, 50)
    assert state.shape == (50, len(C.STATE_NAMES)) and state.dtype == np.float32
    got = unpack_state(state)
    ok = src.valid
    for field in ("centre", "axis", "radius", "height"):
        np.testing.assert_array_equal(getattr(got["source"], field)[ok], getattr(src, field)[ok].astype(np.float32))
    np.testing.assert_array_equal(got["source"].valid, ok.astype(np.float32))
    assert not state[~ok].any() and not unpack_state(state)["target"].valid.any()   # absent target: zeros


def test_fields_sit_where_state_names_say():
    state = np.arange(len(C.STATE_NAMES), dtype=np.float32)
    pos = {name: i for i, name in enumerate(C.STATE_NAMES)}
    for role, c in unpack_state(state).items():
        assert list(c.centre) == [pos[f"{role}.c{a}"] for a in "xyz"]
        assert list(c.axis) == [pos[f"{role}.a{a}"] for a in "xyz"]
        assert (c.radius, c.height, c.valid) == (pos[f"{role}.radius"], pos[f"{role}.height"], pos[f"{role}.valid"])
        assert np.ndim(c.radius) == 0                       # one frame: scalars
