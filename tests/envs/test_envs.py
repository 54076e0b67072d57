"""The gymnasium environments: registration, observations lerobot can read, determinism under a
seed (also through a vector env's autoreset), camera rate, and what a policy can and cannot see."""

from __future__ import annotations

import hashlib

import gymnasium as gym
import numpy as np
import pytest

import lfd.envs as E
from lfd.envs import spec as S

SMALL = {"pour": {"width": 64, "height": 48}, "pick": {}, "mobile": {"camera_size": 64}}


def _leaves(obs, path=""):
    if isinstance(obs, dict):
        for k, v in obs.items():
            yield from _leaves(v, f"{path}/{k}")
    else:
        yield path, obs


def _digest(*objs) -> str:
    h = hashlib.sha256()
    for obj in objs:
        for path, v in sorted(_leaves(obj), key=lambda x: x[0]):
            h.update(path.encode())
            h.update(np.ascontiguousarray(v).tobytes() if isinstance(v, np.ndarray) else repr(v).encode())
    return h.hexdigest()


def test_tasks_register_with_gymnasium_and_lerobot():
    from lfd.envs.lerobot import LfdEnvConfig

    assert E.ENVS.names() == ["mobile", "pick", "pour"]
    for task in E.ENVS.names():
        assert E.ENVS.get(task) in gym.registry
        cfg = LfdEnvConfig(task=task)
        assert cfg.gym_id == E.ENVS.get(task) and cfg.package_name == "lfd.envs"
        assert {f.type.name for f in cfg.features.values()} == {"ACTION", "STATE", "VISUAL"}


@pytest.mark.parametrize("task", ["pour", "pick", "mobile"])
def test_reset_gives_lerobots_keys_and_the_same_scene_for_a_seed(task):
    env = E.make(task, **SMALL[task])
    obs, info = env.reset(seed=7)
    u = env.unwrapped
    assert env.observation_space.contains(obs)
    assert isinstance(info["is_success"], bool) and not info["is_success"]
    assert isinstance(u.task_description, str) and u.task_description
    assert u._max_episode_steps > 0 and u.metadata["render_fps"] == round(1 / u.env_info.control_dt)
    for cam, rgb in obs[S.PIXELS].items():
        assert rgb.dtype == np.uint8 and rgb.ndim == 3 and rgb.shape[2] == 3 and cam in obs[S.CAMERA]
    again, info2 = env.reset(seed=7)
    assert _digest(obs) == _digest(again)
    other, _ = env.reset(seed=8)
    assert _digest(other) != _digest(obs)
    env.close()


def test_vector_env_autoreset_replays_the_same_bytes():
    """lerobot seeds a vector env once; the episodes after autoreset must replay exactly too."""
    from gymnasium.vector import AutoresetMode

    def rollout() -> tuple[str, list]:
        vec = gym.vector.SyncVectorEnv([lambda: E.make("pour", max_episode_steps=3, **SMALL["pour"])],
                                       autoreset_mode=AutoresetMode.SAME_STEP)
        obs, info = vec.reset(seed=[5])
        action = np.r_[obs[S.AGENT_POS][0, :7] + 0.05, 0.0][None]
        digests, scenes = [_digest(obs)], [vec.call("scene_seed")[0]]
        for _ in range(7):
            obs, reward, term, trunc, info = vec.step(action)
            digests.append(_digest(obs, {"reward": reward, "trunc": trunc}))
            scenes.append(vec.call("scene_seed")[0])
        vec.close()
        return hashlib.sha256("".join(digests).encode()).hexdigest(), scenes

    a, scenes = rollout()
    b, again = rollout()
    assert a == b and scenes == again
    assert scenes[0] == 5 and len(set(scenes)) == 3      # seeded, then two autoreset scenes of their own


def test_camera_every_sets_the_frame_rate():
    env = E.make("pour", camera_every=0, **SMALL["pour"])
    obs, _ = env.reset(seed=1)
    target = np.r_[obs[S.AGENT_POS][:7] + [-0.8, 0.9, 0.0, 0.6, 0.0, 0.0, 0.0], 1.0]   # into the camera's view
    for _ in range(30):
        moved, *_ = env.step(target)
    assert np.array_equal(moved[S.PIXELS]["front"], obs[S.PIXELS]["front"])      # the frame of the reset
    assert not np.array_equal(moved[S.AGENT_POS], obs[S.AGENT_POS])
    env.unwrapped.camera_every = 1
    seen, *_ = env.step(target)
    assert not np.array_equal(seen[S.PIXELS]["front"], obs[S.PIXELS]["front"])   # the arm moved in view
    env.close()


def test_observations_are_arrays_and_the_calibration_is_an_estimate():
    """Nothing a policy receives is the simulator: only arrays, and the camera as calibrated."""
    from lfd.envs.pick import CAMERA as TOP
    from lfd.sim.scenes.workspace import top_camera

    for task, cam, true in (("pick", TOP, top_camera()), ("pour", "front", None)):
        env = E.make(task, **SMALL[task])
        obs, info = env.reset(seed=0)
        for path, v in _leaves(obs):
            assert isinstance(v, np.ndarray) and v.dtype.kind in "uif", (path, type(v))
        assert set(obs) == {S.PIXELS, S.AGENT_POS, S.EE_POSE, S.CAMERA} | ({S.DEPTH} if task == "pour" else set())
        true = true or env.unwrapped._camera_cfg
        est = obs[S.CAMERA][cam]
        assert not np.array_equal(est["K"], true.K) and not np.array_equal(est["world_from_camera"], true.world_from_camera)
        assert np.allclose(est["world_from_camera"][:3, 3], true.world_from_camera[:3, 3], atol=0.03)
        env.close()


@pytest.mark.parametrize("kwargs, match", [({"source": "mug"}, "unknown container"), ({"layout": "left"}, "layout"),
                                           ({"control_hz": 0.0}, "control_hz"), ({"max_episode_steps": 0}, "max_episode_steps")])
def test_bad_pour_settings_name_the_field(kwargs, match):
    with pytest.raises(Exception, match=match):
        E.make("pour", **kwargs)


def test_actions_must_be_finite():
    env = E.make("pour", **SMALL["pour"])
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not finite"):
        env.step(np.full(8, np.nan))
    env.close()


def test_the_pour_envs_depth_has_the_sensors_noise():
    """With `depth_noise`, live depth frames go through lfd.sim.depth_noise (seeded per scene and
    frame) instead of being the simulator's perfect depth."""
    noisy, clean = (E.make("pour", depth_noise=n, **SMALL["pour"]) for n in ("default", None))
    d, d0 = (env.reset(seed=2)[0][S.DEPTH]["front"] for env in (noisy, clean))
    both = (d > 0) & (d0 > 0)
    assert 0 < np.median(np.abs(d - d0)[both]) < 0.01 and (d == 0).sum() > (d0 == 0).sum()
    assert np.array_equal(d, noisy.reset(seed=2)[0][S.DEPTH]["front"])
    noisy.close(), clean.close()


@pytest.mark.parametrize("seed", [644, 646])
def test_a_bowl_under_the_depth_noise_is_found_standing_at_its_height(seed):
    """The flared bowl's wall under the sensor's noise (dev seeds where the normals-gated surface
    fit kept under 10 points, and the fit that did converge leaned ~20 deg): found, upright, its
    height within 1 cm of its 65 mm (lfd.perception.containers.stand_upright and the refit)."""
    from lfd.policies.pour import observe

    env = E.make("pour", source="bowl", target="cup_large", depth_noise="default", width=320, height=240)
    obs, _ = env.reset(seed=seed)
    live = observe(obs[S.PIXELS]["front"], obs[S.DEPTH]["front"], S.camera_from_obs(obs, "front"))
    env.close()
    bowl = min(live, key=lambda c: c.height)
    assert len(live) == 2 and abs(bowl.height - 0.065) < 0.01 and abs(bowl.axis @ [0, 0, 1]) > np.cos(np.radians(3))
