"""The state-based policies' scene state: the first frame's containers and the robot's clock."""

from __future__ import annotations

import numpy as np
import pytest

from lfd.policies.scene_state import CONTAINER_NAMES, POUR_SCENE_NAMES, with_clock


def test_the_clock_is_the_last_value_and_old_widths_keep_theirs():
    scene = np.arange(len(CONTAINER_NAMES), dtype=np.float32)
    state = with_clock(scene, 45, 1 / 30)
    assert state.dtype == np.float32 and state.shape == (len(POUR_SCENE_NAMES),) and POUR_SCENE_NAMES[-1] == "time_s"
    assert state[-1] == pytest.approx(1.5) and np.array_equal(state[:-1], scene)
    assert with_clock(scene, 45, 1 / 30, width=len(CONTAINER_NAMES)) is scene   # a checkpoint trained without it
    with pytest.raises(ValueError, match="expected 10"):
        with_clock(scene, 0, 1 / 30, width=12)
