"""Contract tests over the whole scene and container registries (dm_control style)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from lfd.sim.containers import CONTAINERS, MATERIALS, container_spec, fits, material_spec
from lfd.sim.scenes import SCENES, SceneConfig, build_scene


def _step(model, data, seconds: float) -> None:
    for _ in range(int(round(seconds / model.opt.timestep))):
        mujoco.mj_step(model, data)


def _warnings(data) -> dict[int, int]:
    return {i: int(data.warning[i].number) for i in range(len(data.warning)) if data.warning[i].number}


@pytest.mark.parametrize("scene", SCENES.names())
def test_scene_compiles_steps_and_is_deterministic(scene):
    states = []
    for _ in range(2):
        sc = build_scene(scene, SceneConfig(n_material=10))
        model = sc.compile()
        data = mujoco.MjData(model)
        if model.nkey:
            mujoco.mj_resetDataKeyframe(model, data, 0)
        _step(model, data, 1.0)
        assert not _warnings(data), f"{scene}: MuJoCo warnings {_warnings(data)}"
        assert np.all(np.isfinite(data.qpos))
        states.append(data.qpos.copy())
    np.testing.assert_array_equal(states[0], states[1])


@pytest.mark.parametrize("container", CONTAINERS.names())
def test_every_container_as_source_and_target_holds_material(container):
    """Each container compiles in both roles, steps 1 s warning-free, and keeps material inside."""
    from lfd.sim.outcome import material_counts

    other = "cup_large" if container != "cup_large" else "cup_small"
    mats = [m for m in MATERIALS.names() if fits(container_spec(container), material_spec(m))]
    assert mats, f"{container} fits no material"
    n = min(12, material_spec(mats[-1]).count_range[1])
    for role in ("source", "target"):
        pair = {"source": container, "target": other} if role == "source" else {"source": other, "target": container}
        cfg = SceneConfig(**pair, material=mats[-1], n_material=n, source_xy=(0.35, 0.05), target_xy=(0.62, 0.0))
        sc = build_scene("pour", cfg)
        model = sc.compile()
        data = mujoco.MjData(model)
        _step(model, data, 1.0)
        assert not _warnings(data)
        counts = material_counts(model, data, sc)
        assert sum(counts.values()) == n
        if role == "source":  # watertight: nothing leaks through the walls or base while standing
            assert counts["source"] == n, counts


def test_registry_rejects_unknown_and_duplicate_names():
    from lfd.errors import LfdUserError

    with pytest.raises(LfdUserError, match="did you mean 'cup_small'"):
        container_spec("cup_smal")
    with pytest.raises(ValueError, match="registered twice"):
        CONTAINERS.register("bowl")(container_spec("bowl"))
