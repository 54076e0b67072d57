"""The mobile controller's states and recoveries, one transition at a time (seed 002, Figure 4.3)."""

from __future__ import annotations

import math

import pytest

from lfd.policies.mobile_fsm import BlockSeen, Command, MobileFSM, Percept, Recovery, State, TagSeen

DT = 0.1
FAR_REPO = Percept(tags={0: TagSeen(forward=2.0, lateral=0.0)})


def _at(state: State) -> MobileFSM:
    fsm = MobileFSM("red_cube")
    fsm._set(state)
    return fsm


def test_it_drives_at_the_repository_tag_and_stops_at_0_3_m():
    fsm = MobileFSM("red_cube")
    cmd = fsm.step(Percept(tags={0: TagSeen(forward=2.0, lateral=0.2)}), DT)    # the tag right of centre
    assert cmd.v > 0 and cmd.omega < 0 and fsm.state is State.NAV_REPOSITORY
    for _ in range(round(fsm.cfg.lost_grace_s / DT) + 1):                          # the other zone's tag: not it
        cmd = fsm.step(Percept(tags={1: TagSeen(2.0, 0.0)}), DT)
    assert cmd.v == 0 and fsm.recovery is Recovery.ROTATE
    assert fsm.step(Percept(tags={0: TagSeen(forward=0.29, lateral=0.0)}), DT).v == 0
    assert fsm.state is State.NAV_BLOCK and fsm.recovery is Recovery.BACK_OFF     # out of the zone first
    backs = [fsm.step(Percept(), DT).v for _ in range(round(fsm.cfg.survey_back_s / DT))]
    assert all(v < 0 for v in backs[:-1]) and fsm.step(Percept(), DT).omega != 0     # then the search turns


def test_a_tag_seen_off_its_normal_is_approached_along_the_normal():
    """The tag straight ahead 2 m away, its face turned 40 deg to the robot's left: the robot
    steers left of it (towards the normal's line), never more than aim_off_max off the tag."""
    fsm = MobileFSM("red_cube")
    n = (-math.sin(math.radians(40)), -math.cos(math.radians(40)))         # towards the viewer, tilted left
    turned = fsm.step(Percept(tags={0: TagSeen(2.0, 0.0, normal=n)}), DT)
    plain = MobileFSM("red_cube").step(Percept(tags={0: TagSeen(2.0, 0.0)}), DT)
    assert plain.omega == 0 and 0 < turned.omega <= fsm.cfg.k_heading * fsm.cfg.aim_off_max + 1e-9


def test_far_off_the_repository_tags_normal_it_lines_up_at_the_aisle_by_odometry_first():
    """The same tag with the base's odometry: it drives to the aisle's mouth 0.7 m out on the
    normal (ahead and to the left), even with the tag out of view, then turns back to where the
    tag was (right), then approaches as before; on the normal's line it goes straight in."""
    fsm = MobileFSM("red_cube")
    n = (-math.sin(math.radians(40)), -math.cos(math.radians(40)))
    tag = TagSeen(2.0, 0.0, normal=n)
    cmd = fsm.step(Percept(tags={0: tag}, odom=(0.0, 0.0, 0.0)), DT)
    assert cmd.v > 0 and cmd.omega > 0
    aisle = (2.0 + fsm.cfg.camera_ahead + 0.7 * n[1], -0.7 * n[0])       # the normal in the odometry frame: (forward, -right)
    assert fsm.step(Percept(odom=(0.5 * aisle[0], 0.5 * aisle[1], 0.3)), DT).v > 0   # tag out of view: still going
    assert fsm.recovery is Recovery.NONE
    turn = fsm.step(Percept(odom=(*aisle, 0.0)), DT)
    assert turn.v == 0 and turn.omega < 0
    facing = math.atan2(-aisle[1], 2.0 + fsm.cfg.camera_ahead - aisle[0])
    seen = TagSeen(math.hypot(aisle[1], 2.0 + fsm.cfg.camera_ahead - aisle[0]), 0.0, normal=(0.0, -1.0))
    cmd = fsm.step(Percept(tags={0: seen}, odom=(*aisle, facing)), DT)
    assert cmd == MobileFSM("red_cube").step(Percept(tags={0: seen}), DT) and cmd.v > 0
    straight = MobileFSM("red_cube")
    on_line = TagSeen(2.0, 0.0, normal=(0.0, -1.0))
    assert straight.step(Percept(tags={0: on_line}, odom=(0.0, 0.0, 0.0)), DT) == \
        MobileFSM("red_cube").step(Percept(tags={0: on_line}), DT)


def test_a_lost_tag_rotates_until_it_is_back():
    fsm = MobileFSM("red_cube")
    cmd = fsm.step(Percept(), DT)
    assert fsm.recovery is Recovery.ROTATE and cmd.v == 0 and cmd.omega > 0
    fsm.step(FAR_REPO, DT)
    assert fsm.recovery is Recovery.NONE and fsm.state is State.NAV_REPOSITORY


def test_a_target_missed_briefly_keeps_the_last_command_then_rotates_towards_where_it_was():
    fsm = _at(State.NAV_BLOCK)
    seen = fsm.step(Percept(blocks=(BlockSeen("red_cube", 400, 0.8),)), DT)       # right of centre: turning right
    grace = round(fsm.cfg.lost_grace_s / DT)
    assert all(fsm.step(Percept(), DT) == seen for _ in range(grace)) and fsm.recovery is Recovery.NONE
    cmd = fsm.step(Percept(), DT)
    assert fsm.recovery is Recovery.ROTATE and cmd.omega < 0 and cmd.v == 0


def test_the_approach_to_a_block_never_crawls_below_v_min():
    fsm = _at(State.NAV_BLOCK)
    cmd = fsm.step(Percept(blocks=(BlockSeen("red_cube", 207.5, fsm.cfg.grasp_depth + 0.012),)), DT)
    assert cmd.v == fsm.cfg.v_min and fsm.state is State.NAV_BLOCK
    fsm.step(Percept(blocks=(BlockSeen("red_cube", 207.5, fsm.cfg.grasp_depth + 0.008),)), DT)
    assert fsm.state is State.PICK


def test_a_block_too_near_to_range_backs_the_base_away_even_off_centre_and_is_not_picked():
    fsm = _at(State.NAV_BLOCK)
    cmd = fsm.step(Percept(blocks=(BlockSeen("red_cube", 300, fsm.cfg.grasp_depth, near=True),)), DT)
    assert cmd.v == fsm.cfg.near_back_v < 0 and cmd.omega < 0 and fsm.state is State.NAV_BLOCK
    fsm.step(Percept(blocks=(BlockSeen("red_cube", 207.5, fsm.cfg.grasp_depth, near=True),)), DT)
    assert fsm.state is State.NAV_BLOCK                       # centred at the grasp depth, but not ranged: no pick
    fsm.step(Percept(blocks=(BlockSeen("red_cube", 207.5, fsm.cfg.grasp_depth),)), DT)
    assert fsm.state is State.PICK


def test_a_block_too_close_at_the_image_edge_backs_the_base_away_as_it_turns():
    fsm = _at(State.NAV_BLOCK)       # beside the base: in view only at the edge, below it once centred (dev seed 213)
    cmd = fsm.step(Percept(blocks=(BlockSeen("red_cube", 20, 0.14),)), DT)
    assert cmd.v == fsm.cfg.near_back_v < 0 and cmd.omega > 0 and fsm.state is State.NAV_BLOCK
    cmd = fsm.step(Percept(blocks=(BlockSeen("red_cube", 300, fsm.cfg.grasp_depth + 0.1),)), DT)
    assert cmd.v == 0 and cmd.omega < 0                       # off-centre and farther than reach: turn only


@pytest.mark.parametrize("state", [State.NAV_REPOSITORY, State.NAV_BLOCK, State.NAV_DEPOSITION])
def test_a_wall_ahead_backs_it_off_then_the_state_goes_on(state):
    fsm = _at(state)
    wall = Percept(tags={0: TagSeen(2.0, 0.0), 1: TagSeen(2.0, 0.0)}, wall_ahead=0.2)
    assert fsm.step(wall, DT).v < 0 and fsm.recovery is Recovery.BACK_OFF
    steps = 0
    while fsm.recovery is Recovery.BACK_OFF:
        assert fsm.step(FAR_REPO, DT).v < 0 or fsm.recovery is not Recovery.BACK_OFF
        steps += 1
    assert steps == pytest.approx(fsm.cfg.back_off_s / DT, abs=1) and fsm.state is state


def test_near_its_tag_the_wall_is_expected():
    fsm = MobileFSM("red_cube")
    fsm.step(Percept(tags={0: TagSeen(forward=0.4, lateral=0.0)}, wall_ahead=0.2), DT)
    assert fsm.recovery is Recovery.NONE


def test_a_lost_block_rotates_and_eq_4_1_turns_to_it():
    fsm = _at(State.NAV_BLOCK)
    fsm.step(Percept(blocks=(BlockSeen("green_cube", 100, 0.8),)), DT)      # another class: not it
    assert fsm.recovery is Recovery.ROTATE
    cmd = fsm.step(Percept(blocks=(BlockSeen("red_cube", 207.5 - 1.8, 0.8),)), DT)
    assert fsm.recovery is Recovery.NONE and cmd.omega == pytest.approx(1.8 / 45)    # eq. 4.1, unclamped
    cmd = fsm.step(Percept(blocks=(BlockSeen("red_cube", 400, 0.8),)), DT)
    assert cmd.omega == -0.05 and cmd.v == 0                                  # clamped; off-centre: no driving
    cmd = fsm.step(Percept(blocks=(BlockSeen("red_cube", 2 * 400, 0.8),), image_width=832), DT)
    assert cmd.omega == -0.05                                                 # the same error on an 832 px image


def test_a_centred_block_in_reach_is_picked_then_carried_to_the_deposition_zone():
    fsm = _at(State.NAV_BLOCK)
    assert fsm.step(Percept(blocks=(BlockSeen("red_cube", 210, 0.9),)), DT).v > 0
    assert fsm.step(Percept(blocks=(BlockSeen("red_cube", 210, fsm.cfg.grasp_depth - 0.05),)), DT).v < 0   # too near
    cmd = fsm.step(Percept(blocks=(BlockSeen("red_cube", 210, fsm.cfg.grasp_depth),)), DT)
    assert fsm.state is State.PICK and cmd.arm == "pick" and cmd.v == 0
    assert fsm.step(Percept(arm_done=False), DT).arm is None and fsm.state is State.PICK
    fsm.step(Percept(arm_done=True), DT)
    assert fsm.state is State.NAV_DEPOSITION


def test_at_the_deposition_tag_it_places_and_is_done():
    fsm = _at(State.NAV_DEPOSITION)
    assert fsm.step(Percept(tags={1: TagSeen(forward=1.0, lateral=0.0)}), DT).v > 0
    fsm.step(Percept(tags={1: TagSeen(forward=0.19, lateral=0.0)}), DT)
    assert fsm.state is State.PLACE
    assert fsm.step(Percept(), DT).arm == "place"
    fsm.step(Percept(arm_done=True), DT)
    assert fsm.state is State.DONE and fsm.step(Percept(), DT) == Command()
    assert [s for s, _ in fsm.transitions] == [State.NAV_REPOSITORY, State.NAV_DEPOSITION, State.PLACE, State.DONE]
