"""The manipulation primitives of seed 004 (section V.B) as TCP waypoints for the Panda, from what
perception saw (`lfd.perception.bricks`), never from the simulator:

- `pick_place(brick, bin_xy)`: high above the brick, down to the pre-grasp, a hold, top-down with
  the fingers opened to the brick's width plus GRASP_MARGIN a side (`grasp_width`), closing across
  its short side at mid-height (`grasp_pose` checks that the other bricks' points leave room where
  both fingertips come down, turns a square brick a quarter when they do not, and holds a long one
  at one of its end 2x2 sections: two same-colour bricks seen as one then come apart), lift, carry,
  release over one of the bin's drop spots (`bin_spot`), wait for the brick to fall;
- `spread(region, bricks)`: the brick with the most close neighbours, pushed with the closed
  fingers once along X and then along Y, each towards the nearer side of the region's minimal
  bounding box; the fingers come down clear of the brick's footprint, and a push that would leave
  the workspace (`in_workspace`, PUSH_KEEP inside) or come down on another brick goes the other way;
- `tumble(region, bricks)`: a sweep through waypoints in front of, at and behind the region's
  highest point, the fingertips above the first layer, along the axis of the region's smaller
  extent around that point, towards the middle of the sorting area;
- pushes and tumbles come in and leave CARRY_Z high, straight down and up (a joint-space move
  dips between its ends: a long one swept bricks out of reach); spreads and tumbles end with the
  arm parked out of the head camera's view (`park`).

    from lfd.policies.sort_primitives import pick_place, run_waypoints
    wps = pick_place(seen.bricks[0], (0.30, -0.40), table_z)
    run_waypoints(arm, ctl, model, data, wps)          # lfd.policies.arm.ArmKinematics, PandaController

Heights are above the table (the robot base's z, as the pick's); speeds 0.25 m/s free, 0.1 m/s
near the bricks, free moves no faster than JOINT_SPEED at any joint.  A waypoint list is planned
whole, then executed segment by segment as the pick policy does (straight TCP lines or
joint-space free moves); a list with a segment whose IK misses by more than 3 mm is not executed
at all; `in_workspace` says where top-down grasps work (the robot's own limits).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from lfd.policies.pick import Waypoint, top_down_rot

GRASP_Z = 0.011          # TCP above the table when closing on a brick on the table (19.2 mm tall)
APPROACH_Z = 0.07
LIFT_Z = 0.10
RELEASE_Z = 0.16
CARRY_Z = 0.22           # a carried brick crosses to its bin this high, then comes down to RELEASE_Z: a
                         # joint-space move can dip between its ends, and the bins' walls stand 0.08 m
PUSH_Z = 0.012           # TCP height of a spread push (closed fingers at the brick's mid-height)
PUSH_M = 0.05            # push length
TUMBLE_M = 0.05          # tumble waypoints this far before and after the highest point
PUSH_KEEP = 0.08         # m a pushed brick stays inside the workspace
PUSH_ROW_KEEP = 0.02     # m the row of bricks a push shoves ahead of it stays inside the workspace
PUSH_GRIP = 0.66         # fingers held 6 mm apart by the servo (not squeezed) while pushing (lfd.sim.bricks' gains)
JOINT_SPEED = 1.0        # rad/s: the fastest joint of a free move, so the servos keep up (no sweep on arrival)
REACH = (0.33, 0.79)     # m from the robot's base: top-down grasps nearer fold the arm onto itself, farther miss
WORK_X, WORK_Y = (0.34, 0.78), (-0.22, 0.28)   # the sorting area: the bins lie beyond -0.30 in y, their walls
PARK = (0.24, -0.18, 0.28)   # TCP x, y, height over the table where the arm leaves the camera's view of the area
FINGERTIP = 0.009        # m the fingertips reach below the TCP
FINGER = (0.012, 0.015)  # m: a fingertip's thickness along the closing axis, half its width across it
GRASP_MARGIN = 0.012     # m each finger opens beyond the brick's side
BIN_SPOTS = ((-0.02, -0.035), (0.02, 0.035), (0.02, -0.035), (-0.02, 0.035), (0.0, 0.0))   # drop spots in a bin


def _steps(a, b, speed: float = 0.25) -> int:
    return max(20, int(np.linalg.norm(np.asarray(b) - np.asarray(a)) / speed / 0.01))   # 100 Hz control


def in_workspace(xy, margin: float = 0.0) -> bool:
    """Whether the arm grasps top-down at xy (the robot's own kinematic limits, not the scene's
    truth), `margin` inside the limits."""
    from lfd.sim.scenes.base import ROBOT_BASE

    m = margin
    r = float(np.hypot(xy[0] - ROBOT_BASE[0], xy[1] - ROBOT_BASE[1]))
    return (REACH[0] + m <= r <= REACH[1] - m and WORK_X[0] + m <= xy[0] <= WORK_X[1] - m
            and WORK_Y[0] + m <= xy[1] <= WORK_Y[1] - m)


def bin_spot(bin_xy, k: int) -> np.ndarray:
    """Where the k-th brick is dropped in a bin: the spots in turn, so the bricks do not stack into a tower."""
    return np.asarray(bin_xy, float) + BIN_SPOTS[k % len(BIN_SPOTS)]


def grasp_width(brick) -> float:
    """How far apart the fingers open over a brick: its short side and a margin each side."""
    return float(min(0.08, brick.size[1] + 2 * GRASP_MARGIN))


def base_z(brick, table_z: float) -> float:
    """Height of the brick's underside above the table: 0 on the table, else on another brick."""
    return max(0.0, float(brick.centre[2]) - 0.0192 - table_z)


def grasp_pose(brick, points: np.ndarray, table_z: float, min_points: int = 3,
               first: int = 0) -> tuple[float, float] | None:
    """(yaw, along) to grasp the brick at: the fingers closing across it at `yaw`, `along` metres
    from its centre along its long side, with both fingertips' footprints, at `grasp_width`, free
    of `points` (the other bricks' points, world) above where the fingertips come down to; None
    when every such place is blocked (a neighbour where a finger would come down).  A brick
    longer than two studs is held at the middle of one of its end 2x2 sections, its centre the
    last resort: two same-colour bricks that touch end to end are seen as one (the seed's
    clustering), and a grasp at the seen centre closed on both across their seam (a double
    grasp), while one at an end holds one of them (a true long brick holds there as well).  A
    two-stud brick is held at its centre, at its own yaw or turned a quarter.  `first`: the
    place to try first, counted in that order (a retry after a failed pick: the next one)."""
    from lfd.perception.bricks import BRICK_WIDTH

    points = np.asarray(points)
    tips = table_z + base_z(brick, table_z) + GRASP_Z - FINGERTIP
    rel = points[points[:, 2] > tips, :2] - np.asarray(brick.centre[:2])
    rel = rel[np.hypot(*rel.T) < 0.09 + brick.size[0] / 2]
    w = grasp_width(brick)
    end = brick.size[0] / 2 - BRICK_WIDTH / 2 if brick.size[0] > 1.5 * BRICK_WIDTH else 0.0
    places = ([(0, end), (0, -end), (0, 0.0)] if end else
              [(0, 0.0)] + ([(1, 0.0)] if brick.studs == 2 else []))
    first %= len(places)
    places = places[first:] + places[:first]
    for k, along in places:
        yaw = brick.yaw + k * np.pi / 2
        u = rel @ [-np.sin(yaw), np.cos(yaw)]            # along the closing axis
        v = rel @ [np.cos(yaw), np.sin(yaw)] - along
        half = brick.size[1 - k] / 2
        blocked = (np.abs(u) > half + 0.002) & (np.abs(u) < w / 2 + FINGER[0]) & (np.abs(v) < FINGER[1])
        if blocked.sum() < min_points:
            return float(yaw), float(along)
    return None


def pick_place(brick, bin_xy, table_z: float, start=None, yaw: float | None = None,
               open_grip: float = 1.0, along: float = 0.0) -> list[Waypoint]:
    """High above the brick, down to the pre-grasp, descend, close across it (across its short side,
    or at `yaw`; `along` m from its centre along its long side, see `grasp_pose`), lift, carry,
    release over `bin_xy` (see `bin_spot`), wait for the fingers to open and the brick to fall.
    `open_grip`: the gripper command over the brick (see `grasp_width`)."""
    c = np.asarray(brick.centre, float) + along * np.array([np.cos(brick.yaw), np.sin(brick.yaw), 0.0])
    yaw = brick.yaw if yaw is None else yaw
    close_dir = np.array([-np.sin(yaw), np.cos(yaw)])       # across the long axis
    R = top_down_rot(close_dir)
    under = base_z(brick, table_z)
    above = np.array([c[0], c[1], table_z + under + APPROACH_Z])
    low = np.array([c[0], c[1], table_z + under + GRASP_Z])
    lift = np.array([c[0], c[1], table_z + LIFT_Z + under])
    drop = np.array([bin_xy[0], bin_xy[1], table_z + RELEASE_Z])
    Rb = top_down_rot(np.array([0.0, 1.0]))
    high = np.array([c[0], c[1], table_z + RELEASE_Z])
    start = high if start is None else np.asarray(start, float)
    g = open_grip
    carry = np.r_[c[:2], table_z + CARRY_Z]
    over = np.r_[drop[:2], table_z + CARRY_Z]
    return [Waypoint(high, R, g, _steps(start, high), "pre-grasp", joint_space=True),
            Waypoint(above, R, g, _steps(high, above), "approach"),
            Waypoint(above, R, g, 20, "hold"),
            Waypoint(low, R, g, _steps(above, low, 0.1), "descend"),
            Waypoint(low, R, g, 15, "settle"),
            Waypoint(low, R, 0.0, 60, "close"),
            Waypoint(lift, R, 0.0, _steps(low, lift, 0.1), "lift"),
            Waypoint(carry, R, 0.0, _steps(lift, carry, 0.2), "raise"),
            Waypoint(over, Rb, 0.0, _steps(carry, over), "carry", joint_space=True),
            Waypoint(drop, Rb, 0.0, _steps(over, drop, 0.2), "lower"),
            Waypoint(drop, Rb, 0.0, 30, "hold"),
            Waypoint(drop, Rb, 1.0, 40, "release"),
            Waypoint(drop, Rb, 1.0, 80, "drop")]          # the fingers open slowly: wait until it has fallen


def park(table_z: float, grip: float = PUSH_GRIP) -> Waypoint:
    """Out of the head camera's view of the sorting area (it looks from across the table), so the
    next perception sees every brick."""
    return Waypoint(np.array([PARK[0], PARK[1], table_z + PARK[2]]), top_down_rot(np.array([0.0, 1.0])), grip, 60,
                    "park", joint_space=True)


def _box_sides(region) -> tuple[np.ndarray, np.ndarray]:
    (cx, cy), (w, h), _ = region.box
    return np.array([cx, cy]), np.array([w, h])


def _extent(brick, d) -> float:
    """Half the brick's footprint (its seen top face) along the unit direction d."""
    a = np.array([np.cos(brick.yaw), np.sin(brick.yaw)])
    return float(abs(d @ a) * brick.size[0] / 2 + abs(d[0] * a[1] - d[1] * a[0]) * brick.size[1] / 2)


def _landing_clear(xy, points, radius: float = 0.015) -> bool:
    """Whether the closed fingertips come down at xy on the table, not on a brick (`points`: the cloud)."""
    return points is None or not (np.hypot(*(np.asarray(points)[:, :2] - xy).T) < radius).any()


def _push(start_xy, direction, table_z: float, behind: float, length: float = PUSH_M) -> list[Waypoint]:
    """The closed fingers down `behind` + 12 mm behind start_xy (clear of the brick), then along
    `direction` to `length` beyond it."""
    d = np.array([direction[0], direction[1]], float)
    d /= np.linalg.norm(d)
    R = top_down_rot(np.array([-d[1], d[0]]))    # fingers closed, their flat across the push
    back = np.r_[start_xy - (behind + 0.012) * d, table_z + PUSH_Z]
    end = np.r_[start_xy + length * d, table_z + PUSH_Z]
    return _high_in_and_out(back, [Waypoint(end, R, PUSH_GRIP, _steps(back, end, 0.08), "push")], R, table_z, "push")


def _high_in_and_out(start, sweep: list[Waypoint], R, table_z: float, name: str) -> list[Waypoint]:
    """A push or tumble `sweep` from `start`: the arm comes in CARRY_Z high (a joint-space move dips
    between its ends, down to the table on a long one, and swept bricks out of reach), straight
    down, then the sweep, and straight up CARRY_Z high again."""
    g = PUSH_GRIP
    high, above = np.r_[start[:2], table_z + CARRY_Z], np.r_[start[:2], table_z + APPROACH_Z]
    out = np.r_[sweep[-1].pos[:2], table_z + CARRY_Z]
    return [Waypoint(high, R, g, 80, f"{name}-above", joint_space=True),
            Waypoint(above, R, g, _steps(high, above, 0.2), f"{name}-approach"),
            Waypoint(start, R, g, _steps(above, start, 0.1), f"{name}-down"),
            *sweep,
            Waypoint(out, R, g, _steps(sweep[-1].pos, out, 0.2), f"{name}-up")]


def _row_ahead(xy, d, bricks, half: float, across: float) -> float:
    """How far ahead of xy (a pushed brick's centre, `half` and `across` its extents along and
    across d) along unit d lies the farthest centre of the row it shoves: the bricks in its
    path, each within a push's travel of the one before (0: none).  The fingers stop PUSH_M past
    the brick's centre, so they move it PUSH_M + `half`, and the row ahead as far: the row, not
    the brick alone, must stay within reach."""
    side = np.array([-d[1], d[0]])
    path = []
    for b in bricks:
        rel = np.asarray(b.centre[:2], float) - xy
        ahead = float(rel @ d)
        if ahead > 0 and abs(float(rel @ side)) < across + _extent(b, side):
            path.append((ahead, _extent(b, d)))
    front, farthest = half, 0.0
    for ahead, ext in sorted(path):
        if ahead - ext - front > PUSH_M + half:     # a gap the push does not close
            break
        front, farthest = max(front, ahead + ext), ahead
    return farthest


def _push_sign(xy, d, preferred: float, behind: float, points, bricks=(), across: float = 0.0) -> float:
    """The push's sign along d: the preferred one unless it leaves the workspace (the pushed
    brick, or the row of `bricks`, the seen ones, it shoves ahead: `across` is its half width)
    or its fingers would come down on a brick, and the other one is free of both; 0 (no push)
    when both leave the workspace."""
    def stays(s: float) -> bool:
        row = _row_ahead(xy, s * d, bricks, behind, across)
        return (in_workspace(xy + s * PUSH_M * d, PUSH_KEEP)
                and (row == 0 or in_workspace(xy + s * (row + PUSH_M + behind) * d, PUSH_ROW_KEEP)))

    ok = [s for s in (preferred, -preferred) if stays(s)]
    clear = [s for s in ok if _landing_clear(xy - s * (behind + 0.012) * d, points)]
    return (clear or ok or [0.0])[0]


def _spread_pushes(b, bricks, centre, table_z: float, points) -> list[list[Waypoint]]:
    """`spread`'s pushes of brick b: along X, then along Y (none along an axis where both ways
    leave the workspace)."""
    others = None if points is None else np.delete(np.asarray(points), b.points, axis=0)
    xy = np.asarray(b.centre[:2], float)
    ex, ey = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    bx, by = _extent(b, ex), _extent(b, ey)
    rest = [o for o in bricks if o is not b]
    sx = _push_sign(xy, ex, 1.0 if xy[0] >= centre[0] else -1.0, bx, others, rest, by)   # the nearer side: the one it is closer to
    xy2 = xy + sx * PUSH_M * ex
    sy = _push_sign(xy2, ey, 1.0 if xy[1] >= centre[1] else -1.0, by, others, rest, bx)
    return ([_push(xy, sx * ex, table_z, bx)] if sx else []) + ([_push(xy2, sy * ey, table_z, by)] if sy else [])


def spread(region, bricks, table_z: float, prefer=(), points=None) -> list[Waypoint]:
    """The most-connected brick (of equals, one in `prefer`, then one of no known length) pushed
    along X, then along Y, towards the nearer box sides, or away from them where it or the row
    of bricks it shoves ahead would leave the arm's reach or the fingers would come down on
    another brick (`points`: the cloud); where every push of that brick would leave the
    workspace, the next most-connected one."""
    centre, _ = _box_sides(region)
    order = sorted(region.bricks, key=lambda k: (bricks[k].neighbours, k in prefer, bricks[k].studs == 0, -k), reverse=True)
    pushes = []
    for k in order:
        pushes = _spread_pushes(bricks[k], bricks, centre, table_z, points)
        if pushes:
            break
    return [w for p in pushes for w in p] + [park(table_z)]


def tumble(region, bricks, table_z: float, axis: str | None = None) -> list[Waypoint]:
    """A sweep through the region's highest point, the fingertips above the first layer, along the
    axis (x or y) in which the region's bricks around that point extend less, towards the middle
    of the sorting area; then the arm parks out of view."""
    top = max(region.bricks, key=lambda k: bricks[k].top)
    p = np.asarray(bricks[top].centre[:2], float)
    if axis is None:
        near = [np.asarray(bricks[k].centre[:2]) for k in region.bricks
                if np.linalg.norm(np.asarray(bricks[k].centre[:2]) - p) < 0.08]
        ext = np.ptp(np.array(near), axis=0) if len(near) > 1 else np.array([0.0, 1.0])
        axis = "x" if ext[0] <= ext[1] else "y"
    d = np.array([1.0, 0.0]) if axis == "x" else np.array([0.0, 1.0])
    middle = np.array([np.mean(WORK_X), np.mean(WORK_Y)])
    if np.dot(middle - p, d) < 0:               # towards the middle of the sorting area, not out of reach
        d = -d
    z = table_z + 0.0192 + FINGERTIP + 0.004    # the fingertips through the second layer, above the first
    R = top_down_rot(np.array([-d[1], d[0]]))
    a, b = np.r_[p - TUMBLE_M * d, z], np.r_[p + TUMBLE_M * d, z]
    g = PUSH_GRIP
    half = _steps(a, b, 0.16) // 2
    sweep = [Waypoint(np.r_[p, z], R, g, half, "tumble"), Waypoint(b, R, g, half, "tumble")]
    return _high_in_and_out(a, sweep, R, table_z, "tumble") + [park(table_z)]


def run_waypoints(arm, ctl, model, data, waypoints: list[Waypoint], substeps: int = 5, ik_ok: float = 0.003,
                  on_step=None) -> bool:
    """Execute waypoints on the simulated Panda (IK on the robot's own kinematics, `arm`); the
    whole list is planned first: False when a segment cannot be reached, and then nothing moves.
    `on_step(q_target, grip)`: called after every control step (a recorder)."""
    import mujoco

    from lfd.policies.cvrzs_pick import joint_segment, line_segment

    q = ctl.q.copy()
    cur = ctl.tcp()
    grip = float(data.ctrl[ctl.grip_act] / 255.0)
    moves = []
    for wp in waypoints:
        plan = joint_segment(arm, q, wp) if wp.joint_space else line_segment(arm, q, cur, wp)
        slow = int(np.abs(plan.q[-1] - q).max() / JOINT_SPEED / 0.01)
        if wp.joint_space and slow > wp.steps:        # re-timed so no joint turns faster than JOINT_SPEED
            plan = joint_segment(arm, q, replace(wp, steps=slow))
        if plan.worst > ik_ok:
            return False
        moves.append((plan.q, np.linspace(grip, wp.grip, len(plan.q) + 1)[1:]))
        q, cur, grip = plan.q[-1], (wp.pos, wp.rot), wp.grip
    for qs, grips in moves:
        for qi, g in zip(qs, grips):
            ctl.command(qi, g)
            for _ in range(substeps):
                mujoco.mj_step(model, data)
            if on_step is not None:
                on_step(qi, g)
    return True
