"""Acceptance against the ground truth of demos recorded by `lfd sim record-demo` (slow).

Ground-truth cylinder of a container: centre = pos + axis * height / 2, axis = R(quat)[:, 2],
radius = outer_radius, height = height.  For a bowl (a frustum) the surface fit's radius is
compared at its narrow end, the base, which is where outer_radius is defined; the enclosing
cylinder is compared with the solid's own minimal enclosing radius, max(outer, rim) radius.
Axes compare sign-free.  Medians over the frames the perception calls valid.

A demo's camera.json is a calibration's estimate (lfd.sim.calibration: 2.5 mm off at the default
distance, up to 7 mm at 1 m), so the perceived cylinders are in the estimated camera's world.  The
bars here are perception's: its cylinders go back through the estimated camera and out through the
true one (`in_true_world`) before they meet the ground truth; the calibration has its own bars.
"""

import json

import numpy as np
import pytest

from lfd.geometry.camera import project, transform_points
from lfd.geometry.rotations import axis_angle
from lfd.perception.frames import read_camera
from lfd.perception.pipeline import perceive_demo
from tests.perception.conftest import SIM_DEMOS, sim_camera

pytestmark = pytest.mark.slow


def quat_axis(q: np.ndarray) -> np.ndarray:
    """Third column of the rotation matrix of unit quaternions (w, x, y, z), (T, 3)."""
    w, x, y, z = q.T
    return np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=1)


def ground_truth(demo):
    gt = json.loads((demo / "groundtruth.json").read_text())
    out = {}
    for role, spec in gt["containers"].items():
        pos = np.array(gt["poses"][role]["pos"])
        axis = quat_axis(np.array(gt["poses"][role]["quat_wxyz"]))
        out[role] = dict(spec, center=pos + axis * spec["height"] / 2, axis=axis, base=pos)
    return out


def in_true_world(tracks, demo, camera):
    """The tracks re-expressed as seen from the true camera (see the module's docstring)."""
    M = camera.world_from_camera @ np.linalg.inv(read_camera(demo).world_from_camera)
    for t in tracks.tracks:
        for c in (t.surface, t.enclosing):
            c.center, c.axis = transform_points(M, c.center), c.axis @ M[:3, :3].T
    return tracks


@pytest.fixture(scope="module")
def results(sim_demos):
    return {name: (in_true_world(perceive_demo(demo), demo, sim_camera(SIM_DEMOS[name][1])), ground_truth(demo), demo)
            for name, demo in sim_demos.items()}


def errors(track, g):
    v = track.valid
    s, e = track.surface, track.enclosing
    narrow = s.radius - 0.5 * s.height * np.abs(s.taper)
    return {
        "centre": np.linalg.norm(s.center[v] - g["center"][v], axis=1),
        "axis_deg": np.degrees(axis_angle(s.axis[v], g["axis"][v])),
        "surface_radius": np.abs(narrow[v] - g["outer_radius"]) / g["outer_radius"],
        "enclosing_radius": np.abs(e.radius[v] - max(g["outer_radius"], g["rim_radius"]))
        / max(g["outer_radius"], g["rim_radius"]),
    }


@pytest.mark.parametrize("name", list(SIM_DEMOS))
def test_cylinders_match_ground_truth(results, name):
    tracks, gt, _ = results[name]
    assert {t.role for t in tracks.tracks} == {"source", "target"}
    for role in ("source", "target"):
        t = tracks.by_role(role)
        err = errors(t, gt[role])
        label = f"{name} {role} ({gt[role]['name']})"
        # at 0.5 m the lifted source leaves the image: those frames are flagged, not fitted
        lost = sum(r.startswith("touches the image border") for r in t.reason) / len(t.reason)
        assert t.valid.mean() >= 0.8 - lost, f"{label}: valid in {t.valid.mean():.0%} of frames"
        assert t.valid.mean() >= 0.5, label
        print(f"{label}: valid {t.valid.mean():.0%}, centre {1e3 * np.median(err['centre']):.1f} mm, "
              f"axis {np.median(err['axis_deg']):.2f} deg, radius surface {100 * np.median(err['surface_radius']):.1f}% "
              f"enclosing {100 * np.median(err['enclosing_radius']):.1f}%")
        assert np.median(err["centre"]) <= 0.005, label
        assert np.median(err["axis_deg"]) <= 3.0, label
        assert np.median(err["surface_radius"]) <= 0.03, label
        assert np.median(err["enclosing_radius"]) <= 0.10, label


def test_invalid_frames_hold_no_cylinder_and_the_source_tilts(results):
    for tracks, gt, _ in results.values():
        for t in tracks.tracks:
            bad = ~t.valid
            assert np.isnan(t.surface.center[bad]).all() and np.isnan(t.enclosing.radius[bad]).all()
            assert all(r != "ok" for r, b in zip(t.reason, bad) if b)
        src = tracks.by_role("source")
        true_tilt = np.degrees(np.arccos(np.clip(gt["source"]["axis"][:, 2], -1, 1)))
        seen = np.degrees(src.trajectory.tilt)
        if src.valid.all():
            # seen throughout, sign continuity carries the axis past 90 deg (the script tilts
            # 110-150 deg): the tilt is signed right
            assert true_tilt.max() > 100 and abs(np.nanmax(seen) - true_tilt.max()) < 3
        else:
            # across a gap of > 90 deg of turn (at 0.5 m the source leaves the image) no
            # cylinder can tell its ends apart: only the sign-free tilt is defined
            fold = lambda t: np.minimum(t, 180 - t)
            assert np.nanmax(np.abs(fold(seen[src.valid]) - fold(true_tilt[src.valid]))) < 3


def _silhouette(cam, centre, axis, radius, height, shape):
    """Filled convex hull of a solid cylinder's projection (GT occlusion estimate)."""
    import cv2

    a = axis / np.linalg.norm(axis)
    e1 = np.cross(a, [1.0, 0, 0]) if abs(a[0]) < 0.9 else np.cross(a, [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    th = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    ring = radius * (np.outer(np.cos(th), e1) + np.outer(np.sin(th), e2))
    pts = np.vstack([centre + ring + a * height / 2, centre + ring - a * height / 2])
    cam_pts = transform_points(np.linalg.inv(cam.world_from_camera), pts)
    uv = project(cam.K, cam_pts).round().astype(np.int32)
    mask = np.zeros(shape, np.uint8)
    cv2.fillConvexPoly(mask, cv2.convexHull(uv), 1)
    return mask.astype(bool), float(cam_pts[:, 2].mean())


def test_partly_hidden_containers_are_flagged_or_still_right(results):
    """Where the ground truth puts part of a container behind the other in the image, it is
    either flagged invalid or its fit is still right: never a guess from the visible remains.
    (Scripted pours hide at most ~15% of a container; heavy occlusion is covered by the exact
    ray-cast scenes of test_containers.py.)"""
    checked = 0
    for tracks, gt, demo in results.values():
        cam = read_camera(demo)
        shape = (cam.height, cam.width)
        for k in range(tracks.n_frames):
            sil = {r: _silhouette(cam, g["center"][k], g["axis"][k], max(g["outer_radius"], g["rim_radius"]),
                                  g["height"], shape) for r, g in gt.items()}
            (m_s, z_s), (m_t, z_t) = sil["source"], sil["target"]
            far, m_far, m_near = ("target", m_t, m_s) if z_s < z_t else ("source", m_s, m_t)
            if (m_far & m_near).sum() < 0.05 * m_far.sum():
                continue
            checked += 1
            t = tracks.by_role(far)
            if t.valid[k]:
                assert np.linalg.norm(t.surface.center[k] - gt[far]["center"][k]) < 0.01, f"{demo.name} {k}"
                assert np.degrees(axis_angle(t.surface.axis[k], gt[far]["axis"][k])) < 5, f"{demo.name} {k}"
    assert checked > 0   # seed 0's pour hides ~12% of the bowl behind the cup


def test_same_demo_same_tracks(sim_demos):
    demo = sim_demos["seed0"]
    a, b = perceive_demo(demo, limit=20), perceive_demo(demo, limit=20)
    for ta, tb in zip(a.tracks, b.tracks):
        assert np.array_equal(ta.valid, tb.valid)
        np.testing.assert_array_equal(ta.surface.center, tb.surface.center)
        np.testing.assert_array_equal(ta.enclosing.radius, tb.enclosing.radius)


def test_a_table_that_returns_no_depth_is_the_known_plane(sim_demos, tmp_path):
    """A glossy or dark table top gives a depth sensor nothing: RANSAC then has no table (or takes
    another surface); with the table's known height (`segmenter.depth.table_z`, a robot's own
    table) both containers are still found, upright, in >= 95% of the frames."""
    import dataclasses
    import shutil

    import cv2

    from lfd.perception.config import PerceptionConfig
    from lfd.sim.scenes.base import TABLE_HEIGHT

    demo = tmp_path / "no_table"
    shutil.copytree(sim_demos["seed3"], demo)
    true = sim_camera(SIM_DEMOS["seed3"][1])
    scale = json.loads((demo / "camera.json").read_text())["depth_scale"]
    for png in sorted((demo / "depth").glob("*.png")):
        raw = cv2.imread(str(png), cv2.IMREAD_UNCHANGED)
        v, u = np.nonzero(raw > 0)
        z = raw[v, u] * scale
        pts = np.stack([(u - true.K[0, 2]) * z / true.K[0, 0], (v - true.K[1, 2]) * z / true.K[1, 1], z], 1)
        height = transform_points(true.world_from_camera, pts)[:, 2] - TABLE_HEIGHT
        raw[v[height < 0.004], u[height < 0.004]] = 0                      # the table top returns nothing
        cv2.imwrite(str(png), raw)
    cfg = PerceptionConfig()
    known = dataclasses.replace(cfg, segmenter=dataclasses.replace(
        cfg.segmenter, depth=dataclasses.replace(cfg.segmenter.depth, table_z=TABLE_HEIGHT)))
    tracks = perceive_demo(demo, known)
    assert {t.role for t in tracks.tracks} == {"source", "target"}
    for t in tracks.tracks:
        assert t.valid.mean() >= 0.95, (t.role, t.valid.mean(), set(t.reason))
    target = tracks.by_role("target")
    assert np.median(np.degrees(axis_angle(target.surface.axis[target.valid], np.array([0.0, 0.0, 1.0])))) < 3


def test_the_held_and_tilted_source_is_seen_within_a_cm_and_5_degrees(results):
    """Issue #18's bar for containers in the hand: in the frames where the source is in the air
    (lifted off the table) and tilted 0-120 deg, its centre within 1 cm and its axis within 5 deg
    in >= 90% of them (a frame the perception calls invalid counts as a miss)."""
    from lfd.sim.scenes.base import TABLE_HEIGHT

    hits, n = 0, 0
    for name, (tracks, gt, _) in results.items():
        t, g = tracks.by_role("source"), gt["source"]
        tilt = np.degrees(np.arccos(np.clip(g["axis"][:, 2], -1, 1)))
        held = (g["base"][:, 2] > TABLE_HEIGHT + 0.01) & (tilt <= 120)
        centre = np.linalg.norm(t.surface.center - g["center"], axis=1)
        axis = np.degrees(axis_angle(t.surface.axis, g["axis"]))
        ok = t.valid & (centre <= 0.01) & (axis <= 5.0)
        print(f"{name}: {ok[held].sum()} of {held.sum()} held frames within 1 cm and 5 deg")
        hits, n = hits + int(ok[held].sum()), n + int(held.sum())
    assert n >= 50 and hits / n >= 0.9, (hits, n)
