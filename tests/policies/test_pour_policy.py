"""Pour policy pieces: action integration, alignment, role matching, grasps, retrieval."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lfd.policies.pour import (Cyl, DemoRef, aligned_start, grasp_candidates, match_roles, reference_path, shape_kind,
                               task_roles,
                               top_radius, MAX_OPENING)


def _demo(src=Cyl(np.array([0.3, 0.1, 0.8]), np.array([0, 0, 1.0]), 0.048, 0.1),
          tgt=Cyl(np.array([0.55, 0.0, 0.81]), np.array([0, 0, 1.0]), 0.058, 0.12), n=10):
    return DemoRef(src, tgt, np.zeros((n, 3)), np.zeros((n, 3)), 30.0, None, np.zeros((8, 8, 3), np.uint8))


def test_reference_path_integrates_actions():
    n = 20
    disp = np.tile([0.01, 0.0, 0.002], (n, 1))
    rv = np.tile([0.0, 0.05, 0.0], (n, 1))
    c, R = reference_path(np.array([0.3, 0.0, 0.8]), disp, rv)
    assert c.shape == (n, 3) and R.shape == (n, 3, 3)
    # action t takes frame t to t+1: frame k is the start plus k actions
    np.testing.assert_allclose(c[-1], [0.3 + 0.01 * (n - 1), 0.0, 0.8 + 0.002 * (n - 1)])
    angle = np.linalg.norm(Rotation.from_matrix(R[-1]).as_rotvec())
    assert angle == pytest.approx(0.05 * (n - 1))


def test_aligned_start_keeps_demo_offset_and_own_height():
    demo = _demo()
    src = Cyl(np.array([0.4, -0.2, 0.8]), np.array([0, 0, 1.0]), 0.048, 0.1)
    tgt = Cyl(np.array([0.6, 0.05, 0.81]), np.array([0, 0, 1.0]), 0.058, 0.12)
    s = aligned_start(src, tgt, demo)
    np.testing.assert_allclose(s[:2] - tgt.center[:2], demo.source.center[:2] - demo.target.center[:2])
    assert s[2] == pytest.approx(src.center[2])


def test_match_roles_by_size_either_order():
    demo = _demo()
    small = Cyl(np.array([0.6, 0.1, 0.8]), np.array([0, 0, 1.0]), 0.049, 0.099)
    large = Cyl(np.array([0.3, 0.0, 0.81]), np.array([0, 0, 1.0]), 0.057, 0.121)
    assert match_roles([small, large], demo) == (small, large)
    assert match_roles([large, small], demo) == (small, large)
    with pytest.raises(ValueError):
        match_roles([small], demo)


def test_the_task_words_choose_the_roles_where_sizes_would_not():
    demo = _demo()                                   # cup_small -> cup_large by size
    up = np.array([0, 0, 1.0])
    small = Cyl(np.array([0.6, 0.1, 0.8]), up, 0.049, 0.099, top_radius=0.05)
    large = Cyl(np.array([0.3, 0.0, 0.81]), up, 0.057, 0.121, top_radius=0.058)
    bottle = Cyl(np.array([0.4, 0.2, 0.84]), up, 0.042, 0.17, top_radius=0.027)
    bowl = Cyl(np.array([0.5, -0.1, 0.79]), up, 0.075, 0.066, top_radius=0.085)
    assert [shape_kind(c) for c in (small, large, bottle, bowl)] == ["cup", "cup", "bottle", "bowl"]
    noisy_bottle = Cyl(bottle.center, up, 0.038, 0.168, top_radius=0.04)   # noise hid the neck (seen)
    assert shape_kind(noisy_bottle) == "bottle"
    assert task_roles("pour the beads from the cup large into the cup small") == (("cup", 1), ("cup", -1))
    assert task_roles("pour the beads into the bowl") is None          # no source named: sizes decide
    assert task_roles("pour from the thing into the bowl") is None
    # the larger cup into the smaller: sizes alone take it the other way round
    assert match_roles([small, large], demo) == (small, large)
    assert match_roles([small, large], demo, "pour the beads from the large cup into the small mug") == (large, small)
    assert match_roles([bowl, bottle], demo, "pour from the bowl into the bottle") == (bowl, bottle)
    assert match_roles([bottle, bowl], demo, "pour from the bowl to the bottle") == (bowl, bottle)
    # two alike: the one whose contents show is the source (beads seen in a bowl), a pixel or two is not
    full, empty = replace(bowl, contents=0.12), replace(bowl, center=np.array([0.3, 0.1, 0.79]), radius=0.074)
    assert match_roles([empty, full], demo, "pour the beads from the bowl into the bowl") == (full, empty)
    speck = replace(empty, contents=0.004)
    by_size = match_roles([bowl, empty], demo, "from the bowl into the bowl")[0] is bowl
    assert (match_roles([bowl, speck], demo, "from the bowl into the bowl")[0] is bowl) == by_size
    # a kind that is not in view: the size rule, as without a task
    assert match_roles([small, large], demo, "pour from the bottle into the bowl") == (small, large)


def test_grasps_pinch_the_rim_or_take_a_narrow_top_whole():
    cup = Cyl(np.zeros(3), np.array([0, 0, 1.0]), 0.048, 0.1, top_radius=0.048)
    for name, g in grasp_candidates(cup, np.array([1.0, 0, 0])):
        assert name.startswith("rim")
        assert np.hypot(*g.pos[:2]) == pytest.approx(0.046)          # on the wall, inside the outer surface
        np.testing.assert_allclose(g.rot[:, 2], [0, 0, -1])           # top-down approach
        assert abs(g.rot[:, 1] @ g.pos / 0.046) == pytest.approx(1)   # fingers close across the wall
        np.testing.assert_allclose(g.rot.T @ g.rot, np.eye(3), atol=1e-12)
    names = lambda **kw: [n for n, _ in grasp_candidates(cup, np.array([1.0, 0, 0]), **kw)]  # noqa: E731
    # the hand's +y axis out of the cup: side- with yaw -1, side+ with yaw +1
    assert names() == ["rim side- yaw-1", "rim side+ yaw+1"]
    for name, g in grasp_candidates(cup, np.array([1.0, 0, 0])):
        assert g.rot[:, 1] @ g.pos > 0
    assert names(yaws=(1.0,)) == ["rim side+ yaw+1"]
    assert names(yaws=(1.0,), sides=(1.0,)) == ["rim side+ yaw+1"]
    assert names(yaws=(1.0,), sides=(-1.0,)) == ["rim side- yaw+1"]   # what the caller asked for, if only that
    neck = Cyl(np.zeros(3), np.array([0, 0, 1.0]), 0.042, 0.17, top_radius=0.026)
    assert len(grasp_candidates(neck, np.array([0, 1.0, 0]), sides=(1.0,))) == 4   # a neck is taken whole
    for name, g in grasp_candidates(neck, np.array([0, 1.0, 0])):
        assert name.startswith("neck") and np.hypot(*g.pos[:2]) == 0.0
        assert 2 * neck.top_radius < MAX_OPENING
        assert abs(g.rot[:, 2] @ [1.0, 0, 0]) == pytest.approx(1.0)   # level, coming in across the pour (+y)
        assert abs(g.rot[:, 1] @ [0, 1.0, 0]) == pytest.approx(1.0)   # the fingers close along the pour


def test_a_bottle_is_tilted_until_its_shoulder_lets_the_material_out():
    from lfd.policies.pour import FLOW_SLOPE, needed_tilt

    cup = Cyl(np.zeros(3), np.array([0, 0, 1.0]), 0.048, 0.1, top_radius=0.048)
    assert needed_tilt(cup) == 0.0                       # a cup empties over its rim: the demo's tilt
    bottle = Cyl(np.zeros(3), np.array([0, 0, 1.0]), 0.042, 0.17, top_radius=0.026, shoulder=0.03)
    assert needed_tilt(bottle) == pytest.approx(np.pi / 2 + np.arctan2(0.016, 0.03) + FLOW_SLOPE)
    steep = replace(bottle, shoulder=0.06)
    assert needed_tilt(steep) < needed_tilt(bottle)      # a longer shoulder is less of a step


def test_shoulder_height_from_a_bottle_profile():
    from lfd.policies.pour import shoulder_height

    rng = np.random.default_rng(0)
    z = rng.uniform(0, 0.17, 6000)                # base at 0; body to 0.095, shoulder to 0.125, neck
    phi = rng.uniform(0, np.pi, 6000)
    r = np.interp(z, [0, 0.095, 0.125, 0.17], [0.042, 0.042, 0.026, 0.026])
    pts = np.c_[r * np.cos(phi), r * np.sin(phi), z]
    bottle = Cyl(np.array([0, 0, 0.085]), np.array([0, 0, 1.0]), 0.042, 0.17, top_radius=0.026)
    assert shoulder_height(pts, bottle) == pytest.approx(0.03, abs=0.011)


def test_top_radius_sees_a_bottle_neck():
    rng = np.random.default_rng(0)
    z = rng.uniform(0, 0.17, 4000)
    phi = rng.uniform(0, np.pi, 4000)            # the near half, as one camera sees it
    r = np.where(z > 0.125, 0.026, 0.042)
    pts = np.c_[r * np.cos(phi), r * np.sin(phi), z]
    cyl = Cyl(np.array([0, 0, 0.085]), np.array([0, 0, 1.0]), 0.042, 0.17)
    assert top_radius(pts, cyl) == pytest.approx(0.026, abs=0.001)


def test_dinobot_retrieves_the_matching_image():
    from lfd.policies.dinobot import descriptor, retrieve

    rng = np.random.default_rng(1)
    a = rng.integers(0, 255, (48, 64, 3), dtype=np.uint8)
    b = np.zeros_like(a)
    b[..., 0] = 200                                  # a red image
    da, db = _demo(), _demo()
    da.first_rgb, db.first_rgb = a, b
    noisy = np.clip(b.astype(int) + rng.integers(-10, 10, b.shape), 0, 255).astype(np.uint8)
    assert retrieve(noisy, [da, db]) is db
    assert descriptor(a) @ descriptor(a) == pytest.approx(1.0)


def test_a_neck_off_the_bodys_fitted_axis_has_its_own_circle():
    """Under the depth noise the body's fitted axis lies up to 12 mm off the neck's centre: the
    radial distances from it (`top_radius`) widen the 26 mm neck past the whole grasp's 32 mm, the
    neck's own circle (`neck_circle`) does not."""
    from lfd.policies.pour import WHOLE_TOP_MAX, neck_circle

    def neck_radius(pts, cyl):
        return neck_circle(pts, cyl)[0]

    rng = np.random.default_rng(0)
    z = rng.uniform(0, 0.17, 4000)
    phi = rng.uniform(0, np.pi, 4000)            # the near half, as one camera sees it
    r = np.where(z > 0.125, 0.026, 0.042)
    centre = np.where(z[:, None] > 0.125, [0.010, 0.004], [0.0, 0.0])   # the neck 11 mm off the body's axis
    pts = np.c_[centre + r[:, None] * np.c_[np.cos(phi), np.sin(phi)], z] + rng.normal(0, 0.0015, (4000, 3))
    cyl = Cyl(np.array([0, 0, 0.085]), np.array([0, 0, 1.0]), 0.042, 0.17)
    assert top_radius(pts, cyl) > WHOLE_TOP_MAX
    assert neck_radius(pts, cyl) == pytest.approx(0.026, abs=0.002) and neck_radius(pts, cyl) < WHOLE_TOP_MAX
    assert np.isnan(neck_radius(pts[z < 0.1], cyl))   # nothing seen in the top slab


def test_the_neck_grasp_centres_on_the_necks_own_circle():
    """The whole grasp of a neck 11 mm off the body's fitted axis closes on the neck's centre
    (`neck_circle`'s offset, `Cyl.top_offset`), not on the body's axis."""
    from lfd.policies.pour import neck_circle

    rng = np.random.default_rng(1)
    z = rng.uniform(0.125, 0.17, 1500)
    phi = rng.uniform(0, np.pi, 1500)
    ring = np.array([0.010, 0.004]) + 0.026 * np.c_[np.cos(phi), np.sin(phi)]
    pts = np.c_[ring, z] + rng.normal(0, 0.0015, (1500, 3))
    cyl = Cyl(np.array([0, 0, 0.085]), np.array([0, 0, 1.0]), 0.042, 0.17)
    r, offset = neck_circle(pts, cyl)
    assert r == pytest.approx(0.026, abs=0.002)
    assert offset[:2] == pytest.approx([0.010, 0.004], abs=0.002) and abs(offset[2]) < 1e-9
    assert np.all(neck_circle(pts[:5], cyl)[1] == 0.0)   # too few points: no offset
    src = replace(cyl, top_radius=r, top_offset=offset)
    for name, pose in grasp_candidates(src, np.array([1.0, 0.0, 0.0])):
        assert name.startswith("neck") and pose.pos[:2] == pytest.approx(offset[:2], abs=1e-12)
