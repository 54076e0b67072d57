"""lfd/Mobile-v0: what the robot sees and does, and success as seed 002 counts it."""

from __future__ import annotations

import numpy as np

import lfd.envs as E
from lfd.envs import spec as S
from lfd.envs.mobile import ACTION_NAMES, STATE_NAMES


def test_the_robot_sees_rgbd_and_its_calibration_never_its_place():
    """... and the policy's wheel odometry follows its base (`_odometry_follows_the_base_on_an_arc`)."""
    env = E.make("mobile", camera_size=128)
    obs, info = env.reset(seed=1)
    assert set(obs) == {S.PIXELS, S.DEPTH, S.AGENT_POS, S.CAMERA} and obs[S.AGENT_POS].shape == (len(STATE_NAMES),)
    assert set(obs[S.CAMERA]["head"]) == {"K", "dist", "base_from_camera"}          # no world pose: no localisation
    K = obs[S.CAMERA]["head"]["K"]
    assert not np.array_equal(K, env.unwrapped.robot.K) and np.allclose(K, env.unwrapped.robot.K, rtol=0.01, atol=1.0)
    assert info["target_class"] in env.unwrapped.task_description.replace(" ", "_")
    start = np.array(info["robot_xy_yaw"])
    drive = np.r_[obs[S.AGENT_POS][:4], 0.0, 4.0, 4.0]                 # arm held, both wheels forward
    for _ in range(10):
        obs, reward, terminated, truncated, info = env.step(drive)
    moved = np.array(info["robot_xy_yaw"]) - start
    heading = np.array([np.cos(start[2]), np.sin(start[2])])
    assert 0.08 < moved[:2] @ heading < 0.14 and len(ACTION_NAMES) == env.action_space.shape[0]   # ~ r w t = 0.13 m
    _odometry_follows_the_base_on_an_arc(env, obs, info)
    env.close()


def _odometry_follows_the_base_on_an_arc(env, obs, info):
    """mobile_fsm's dead reckoning from the measured wheel speeds tracks the simulated base over 2 s
    of a turning drive within 2 cm and 2 degrees (the truth is read here for the check only)."""
    import math

    from lfd.policies.mobile import MobileFSMPolicy

    x0, y0, yaw0 = info["robot_xy_yaw"]
    policy = MobileFSMPolicy(detector=None)
    policy.odom, policy._k = (0.0, 0.0, 0.0), 0
    drive = np.r_[obs[S.AGENT_POS][:4], 0.0, 3.0, 5.0]
    for _ in range(20):
        obs, *_, info = env.step(drive)
        policy._k += 1
        policy._odometry(obs)
    x, y, yaw = info["robot_xy_yaw"]
    c, s = math.cos(yaw0), math.sin(yaw0)
    truth = (c * (x - x0) + s * (y - y0), -s * (x - x0) + c * (y - y0), (yaw - yaw0 + math.pi) % (2 * math.pi) - math.pi)
    assert math.hypot(truth[0], truth[1]) > 0.15 and truth[2] > 0.2
    assert math.hypot(policy.odom[0] - truth[0], policy.odom[1] - truth[1]) < 0.02
    assert abs(policy.odom[2] - truth[2]) < math.radians(2)


def test_success_is_the_requested_block_let_go_in_the_deposition_zone():
    import mujoco

    env = E.make("mobile", camera_size=64)
    _, info = env.reset(seed=2)
    u = env.unwrapped
    zone = u._arena.zones["deposition"].centre
    name = next(n for n, c in u._arena.blocks.items() if c == info["target_class"])
    adr = u._model.joint(f"{name}_joint").qposadr[0]
    open_fingers = np.r_[u.env_info.home_q, u.robot.finger_open, 0.0, 0.0]
    for place, expect in ((zone, True), ((0.0, 0.0), False)):
        u._data.qpos[adr:adr + 3] = (*place, 0.03)
        mujoco.mj_forward(u._model, u._data)
        for _ in range(5):
            _, reward, terminated, _, info = env.step(open_fingers)
        assert info["is_success"] is expect and terminated is expect and reward == float(expect)
    env.close()


def test_the_runners_meter_names_why_a_trial_failed():
    """A robot that stands still never picks its block: the reason says so."""
    from lfd.eval.runner import TASKS

    env = E.make("mobile", camera_size=64)
    obs, info = env.reset(seed=3)
    meter = TASKS.get("mobile").meter(info)
    for _ in range(3):
        obs, _, _, _, info = env.step(np.r_[obs[S.AGENT_POS][:4], 0.0, 0.0, 0.0])
        meter.step(info, obs)
    success, reason, metrics = meter.finish(info, None)
    assert not success and reason == "not picked" and metrics.zone_distance_m > 2.0 and metrics.path_m < 0.01
    from lfd.policies.mobile import MobileReport

    assert meter.finish(info, MobileReport(state="NAV_BLOCK"))[1] == "not picked (detection: the block not found or lost)"
    assert meter.finish(info, MobileReport(state="NAV_DEPOSITION"))[1].startswith("not picked (depth")
    env.close()
