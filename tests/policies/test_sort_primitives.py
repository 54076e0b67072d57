"""The sorting primitives' geometry (seed 004, section V.B), from seen bricks alone: where the
fingers may come down, where pushes and tumbles go, what the robot remembers of tried places."""

from __future__ import annotations

import numpy as np
import pytest

from lfd.perception.bricks import SeenBrick, SeenRegion
from lfd.policies.sort_primitives import (FINGERTIP, PUSH_KEEP, base_z, grasp_pose, grasp_width, in_workspace,
                                          pick_place, spread, tumble)

TABLE = 0.75


def _brick(xy, yaw=0.0, studs=2, top=0.024, z=TABLE + 0.0195) -> SeenBrick:
    length = {2: 0.0318, 4: 0.0638, 6: 0.0958}[studs]
    return SeenBrick("red", studs, np.array([xy[0], xy[1], z]), yaw, (length, 0.0318), np.arange(0), top)


def _face(xy, half=(0.016, 0.016), z=TABLE + 0.019, step=0.003) -> np.ndarray:
    """Points of a brick's top face (world), as the cloud holds them."""
    u, v = np.meshgrid(np.arange(-half[0], half[0], step), np.arange(-half[1], half[1], step))
    return np.c_[xy[0] + u.ravel(), xy[1] + v.ravel(), np.full(u.size, z)]


def test_a_lone_brick_is_grasped_at_its_own_yaw():
    b = _brick((0.55, 0.05), yaw=0.3, studs=4)
    assert grasp_pose(b, np.zeros((0, 3)), TABLE)[0] == pytest.approx(0.3)
    assert grasp_width(b) == pytest.approx(0.0318 + 0.024)


def test_a_neighbour_under_a_finger_blocks_the_grasp_and_a_square_brick_turns():
    b = _brick((0.55, 0.05), yaw=0.0, studs=2)                 # fingers close along y: they come down at y +- 28 mm
    beside = _face((0.55, 0.05 + 0.045))                       # a brick 13 mm beyond its side, under a finger
    assert grasp_pose(b, beside, TABLE) == pytest.approx((np.pi / 2, 0.0))   # turned: the fingers close along x instead
    long = _brick((0.55, 0.05), yaw=0.0, studs=4)
    assert grasp_pose(long, beside, TABLE) is None              # a 2x4 cannot be grasped along its length
    far = _face((0.55, 0.05 + 0.08))
    assert grasp_pose(long, far, TABLE)[0] == pytest.approx(0.0)


def test_a_long_brick_is_held_at_an_end_section_so_two_seen_as_one_come_apart():
    """Two same-colour 2x2s end to end are seen as one 2x4: the fingers close at the middle of an
    end 2x2 section (16 mm from the seen centre), not across the seam; the other end or the
    centre where a neighbour blocks a finger there."""
    long = _brick((0.55, 0.05), yaw=0.0, studs=4)
    yaw, along = grasp_pose(long, np.zeros((0, 3)), TABLE)
    assert yaw == pytest.approx(0.0) and along == pytest.approx(0.0638 / 2 - 0.0318 / 2)
    assert grasp_pose(_brick((0.55, 0.05), studs=2), np.zeros((0, 3)), TABLE) == (0.0, 0.0)
    beside_end = _face((0.55 + 0.016, 0.05 + 0.045))          # under a finger at the +x end only
    assert grasp_pose(long, beside_end, TABLE)[1] == pytest.approx(-along)
    wps = pick_place(long, (0.30, -0.40), TABLE, yaw=yaw, along=along)
    assert np.allclose(next(w for w in wps if w.phase == "close").pos[:2], (0.55 + along, 0.05))


def test_the_layer_below_a_brick_on_top_does_not_block_its_grasp():
    top = _brick((0.55, 0.05), studs=4, z=TABLE + 0.0195 + 0.0192, top=0.043)
    assert base_z(top, TABLE) == pytest.approx(0.0195, abs=1e-3)
    below = _face((0.55, 0.05 + 0.04), half=(0.05, 0.02))      # the first layer, under where the fingers stop
    assert grasp_pose(top, below, TABLE)[0] == pytest.approx(0.0)
    assert grasp_pose(_brick((0.55, 0.05), studs=4), below, TABLE) is None   # they block a brick on the table


def test_the_workspace_keeps_off_the_robot_and_the_bins():
    assert in_workspace((0.55, 0.05))
    assert not in_workspace((0.25, 0.0))      # folds the arm onto itself
    assert not in_workspace((0.55, -0.28))    # a finger on a bin's wall
    assert not in_workspace((0.90, 0.0))      # out of reach
    assert in_workspace((0.40, 0.0)) and not in_workspace((0.40, 0.0), margin=PUSH_KEEP)


def _region(bricks) -> SeenRegion:
    import cv2

    pts = np.array([b.centre[:2] for b in bricks], np.float32)
    return SeenRegion("cluttered", list(range(len(bricks))), 1, 0.024, cv2.minAreaRect(np.r_[pts, pts + 0.001]))


def test_a_push_comes_down_clear_of_the_pushed_brick_and_stays_in_reach():
    long = _brick((0.60, 0.05), yaw=0.0, studs=6)
    long.neighbours = 2
    other = _brick((0.52, 0.05))
    wps = spread(_region([long, other]), [long, other], TABLE)
    downs = [w for w in wps if w.phase == "push-down"]
    assert len(downs) == 2 and wps[-1].phase == "park"
    along_x = downs[0].pos[:2] - long.centre[:2]
    assert abs(along_x[0]) >= 0.0958 / 2 + 0.012 - 1e-9      # behind its end, not on top of it
    assert all(in_workspace(w.pos[:2]) for w in wps if w.phase == "push")


def test_a_push_never_shoves_a_row_of_bricks_out_of_reach():
    # pushed along +x (its side of the region), a row of touching bricks ahead would end past the
    # sorting area's far edge (x 0.78): the push goes the other way; with a row on both sides, none
    pushed = _brick((0.62, 0.05))
    pushed.neighbours = 3
    row = [_brick((0.62 + 0.033 * k, 0.05)) for k in (1, 2, 3)]
    back = [_brick((0.55, -0.05))]
    wps = spread(_region([pushed, *row, *back]), [pushed, *row, *back], TABLE)
    x_push = [w for w in wps if w.phase == "push"][0]
    assert x_push.pos[0] < pushed.centre[0]
    alone = spread(_region([pushed, back[0]]), [pushed, back[0]], TABLE)
    assert [w for w in alone if w.phase == "push"][0].pos[0] > pushed.centre[0]   # no row: its own side
    behind = [_brick((0.62 - 0.033 * k, 0.05)) for k in (1, 2, 3, 4, 5, 6, 7, 8)]
    both = spread(_region([pushed, *row, *behind]), [pushed, *row, *behind], TABLE)
    assert all(abs(w.pos[1] - 0.05) > 1e-9 or w.phase == "park" for w in both if w.phase == "push")  # y push only


def test_a_tumble_passes_above_the_first_layer_towards_the_middle():
    low, high = _brick((0.62, 0.05), studs=4), _brick((0.62, 0.06), z=TABLE + 0.039, top=0.044)
    region = _region([low, high])
    region.state = "piled"
    wps = tumble(region, [low, high], TABLE, axis="x")
    sweep = [w for w in wps if w.phase == "tumble"]
    assert all(w.pos[2] - FINGERTIP > TABLE + 0.0192 for w in sweep)   # fingertips above the lower brick
    assert sweep[-1].pos[0] < sweep[0].pos[0]                           # x = 0.62 lies past the middle: it sweeps back


def test_the_robot_remembers_a_tried_place_when_the_brick_was_nudged():
    from lfd.eval.sort import _Memory

    memory = _Memory()
    memory.add((0.55, 0.05), picks=1)
    memory.add((0.56, 0.06), picks=1)               # the same brick, nudged 14 mm by the first try
    assert memory.picks((0.555, 0.052)) == 2 and memory.picks((0.60, 0.05)) == 0
    memory.add((0.60, 0.05), pushes=1)
    assert memory.streak == 1
    memory.add((0.60, 0.05), picks=1)
    assert memory.streak == 0


def test_pushes_and_tumbles_come_in_and_leave_high_and_go_down_straight():
    """A joint-space move dips between its ends (one from the park pose down to a push swept the
    far row of a dev trial off the table): each ends CARRY_Z high, and the arm goes down to the
    bricks and back up on vertical lines."""
    from lfd.policies.sort_primitives import CARRY_Z

    long = _brick((0.60, 0.05), yaw=0.0, studs=6)
    long.neighbours = 2
    other = _brick((0.52, 0.05))
    low, high = _brick((0.62, 0.05), studs=4), _brick((0.62, 0.06), z=TABLE + 0.039, top=0.044)
    piled = _region([low, high])
    piled.state = "piled"
    for wps in (spread(_region([long, other]), [long, other], TABLE), tumble(piled, [low, high], TABLE, axis="x")):
        assert all(w.pos[2] >= TABLE + CARRY_Z - 1e-9 for w in wps if w.joint_space)
        for prev, w in zip(wps, wps[1:]):
            if w.phase.endswith(("-approach", "-up")):
                assert np.allclose(prev.pos[:2], w.pos[:2])                 # straight down, straight up
        assert sum(w.joint_space for w in wps) == sum(w.phase.endswith("-above") for w in wps) + 1   # + the park
