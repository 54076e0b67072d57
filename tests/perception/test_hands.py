"""Hands on real photos and the real video with real MediaPipe; model-file resolution and building."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest

from lfd.config import from_dict, load_yaml
from lfd.errors import LfdUserError
from lfd.perception import hand_model
from lfd.perception.hand_identity import SlotAssigner
from lfd.perception.hands import (HandsConfig, ImageHandDetector, SmoothingConfig, VideoHandTracker, detect_image,
                                  iter_frames, open_video, track_video)
from lfd.perception.smoothing import OneEuroFilter, min_cutoff_for_lag
from tests.conftest import REPO, real_data

TIPS = [4, 8]


@pytest.fixture(scope="session")
def hand_model_file() -> Path:
    """The model the tests use: already there (CI runs `lfd models fetch hands`), else fetched now."""
    try:
        return hand_model.resolve_hand_model()
    except LfdUserError:
        try:
            return hand_model.fetch_hand_model(timeout=5.0)
        except LfdUserError as exc:
            pytest.skip(f"hand model unavailable and not fetchable here: {exc}")


@pytest.fixture(scope="session")
def photo_tracks(hand_model_file):
    photos = sorted(real_data("hand_photos").glob("*.jpg"))
    with ImageHandDetector(HandsConfig()) as det:
        return {p.name: detect_image(p, detector=det) for p in photos}


def _video() -> Path:
    return real_data("hand_video") / "human_hand_video.mp4"


# --- photos -----------------------------------------------------------------------------------------

def test_a_hand_in_at_least_36_of_the_40_photos(photo_tracks):
    assert len(photo_tracks) == 40
    found = sum(bool(t.present[0].any()) for t in photo_tracks.values())
    assert found >= 36, f"hands found in {found}/40 photos"


def test_rescue_pass_recovers_photos_the_first_pass_misses(photo_tracks, hand_model_file):
    """The second pass only runs where the first found nothing, so it can only add photos."""
    missed = [n for n, t in photo_tracks.items() if not t.present[0].any()]
    with ImageHandDetector(HandsConfig(rescue=False)) as det:
        plain = {n: detect_image(real_data("hand_photos") / n, detector=det) for n in photo_tracks}
    plain_missed = [n for n, t in plain.items() if not t.present[0].any()]
    assert set(missed) <= set(plain_missed)
    assert len(missed) < len(plain_missed), "the rescue pass found no extra hand"


def _plausibility_problems(track) -> list[str]:
    problems = []
    for s in np.flatnonzero(track.present[0]):
        px, world = track.keypoints_px[0, s], track.keypoints_world[0, s]
        size = np.linalg.norm(px[9] - px[0])                       # wrist to middle knuckle, px
        lo, hi = px.min(0), px.max(0)
        inside = np.clip(hi, 0, [track.width, track.height]) - np.clip(lo, 0, [track.width, track.height])
        if np.prod(inside) < 0.5 * np.prod(hi - lo):                # most of the hand box in the image
            problems.append(f"hand {s}: box {lo.round()}-{hi.round()} mostly outside the image")
        if not (np.all(px >= -size) and np.all(px <= np.array([track.width, track.height]) + size)):
            problems.append(f"hand {s}: a keypoint more than a hand size outside the image")
        if not 4.0 <= size <= max(track.width, track.height):
            problems.append(f"hand {s}: implausible hand size {size:.1f} px")
        # The palm is the rigid part (finger segments shrink when MediaPipe guesses occluded depth):
        # wrist to middle knuckle is ~6 cm (child) to ~11 cm (large adult); the bounds leave margin.
        palm = np.linalg.norm(world[9] - world[0])
        if not 0.04 <= palm <= 0.13:
            problems.append(f"hand {s}: world palm length {palm:.3f} m")
        if not np.isfinite(world).all() or np.abs(world).max() > 0.25:   # hand-centred: within ~a hand
            problems.append(f"hand {s}: world keypoints not hand-centred (max |xyz| {np.abs(world).max():.2f} m)")
        # 2D and 3D outputs must agree: an affine (weak-perspective) camera maps world -> px up to the
        # hand's own depth relief, a fraction of its size for a hand several hand lengths away.
        a = np.c_[world, np.ones(21)]
        fit, *_ = np.linalg.lstsq(a, px, rcond=None)
        rms = np.sqrt(((a @ fit - px) ** 2).sum(1).mean())
        if rms > 0.25 * size:
            problems.append(f"hand {s}: px and world keypoints disagree (affine rms {rms:.1f} px)")
        if not (0.0 <= track.score[0, s] <= 1.0 and track.handedness[0][s] in ("Left", "Right")):
            problems.append(f"hand {s}: handedness {track.handedness[0][s]} score {track.score[0, s]}")
    return problems


def test_photo_detections_are_plausible(photo_tracks):
    problems = {n: p for n, t in photo_tracks.items() if (p := _plausibility_problems(t))}
    assert not problems, problems


def test_absent_slots_are_nan_not_zero(photo_tracks):
    for t in photo_tracks.values():
        absent = ~t.present[0]
        assert np.isnan(t.keypoints_px[0, absent]).all() and np.isnan(t.keypoints_world[0, absent]).all()
        assert np.isfinite(t.keypoints_px[0, ~absent]).all()


def test_same_photo_same_json_bytes(photo_tracks, hand_model_file, tmp_path):
    name = sorted(photo_tracks)[0]
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    photo_tracks[name].save_json(a)
    detect_image(real_data("hand_photos") / name).save_json(b)
    assert a.read_bytes() == b.read_bytes()


# --- video ------------------------------------------------------------------------------------------

@pytest.fixture(scope="session")
def video_track(hand_model_file):
    return track_video(_video(), HandsConfig(), progress=False)


def _median_tip_motion(kp: np.ndarray) -> float:
    """Median over frames of the frame-to-frame motion (px) of thumb and index tips of slot 0."""
    return float(np.nanmedian(np.linalg.norm(np.diff(kp[:, 0, TIPS], axis=0), axis=-1)))


@pytest.mark.slow
def test_video_hand_in_95_percent_of_frames(video_track):
    assert video_track.num_frames >= 600                       # 20.7 s at 30 fps: the whole video
    assert video_track.present.any(axis=1).mean() >= 0.95


@pytest.mark.slow
def test_video_smoothing_reduces_tip_motion(video_track):
    assert _median_tip_motion(video_track.keypoints_px) < _median_tip_motion(video_track.keypoints_px_raw)


@pytest.mark.slow
def test_video_smoothing_lags_no_frame_by_more_than_one(video_track):
    """Re-run the filter on the raw keypoints: it reproduces the output, and each output's mean
    input age (module doc of smoothing.py) is <= 1 frame; cross-correlation agrees."""
    sm = HandsConfig().smoothing
    f = OneEuroFilter(min_cutoff_for_lag(sm.max_lag_frames, video_track.fps), sm.beta_px, sm.d_cutoff)
    age, worst = np.zeros((2, 21, 1)), 0.0
    for n in range(video_track.num_frames):
        y = f(video_track.keypoints_px_raw[n], video_track.time_s[n])
        assert np.array_equal(y, video_track.keypoints_px[n], equal_nan=True)
        age = np.nan_to_num((1.0 - f.alpha) * (age + 1.0))
        worst = max(worst, float(age.max()))
    assert worst <= 1.0 + 1e-9
    raw_v = np.diff(video_track.keypoints_px_raw[:, 0, TIPS], axis=0).reshape(len(video_track.time_s) - 1, -1)
    sm_v = np.diff(video_track.keypoints_px[:, 0, TIPS], axis=0).reshape(raw_v.shape)
    raw_v, sm_v = np.nan_to_num(raw_v), np.nan_to_num(sm_v)
    xcorr = [np.sum(sm_v[k:] * raw_v[:len(raw_v) - k]) for k in range(6)]
    assert int(np.argmax(xcorr)) <= 1


@pytest.mark.slow
def test_video_single_hand_keeps_one_id(video_track):
    present = video_track.present
    assert present[:, 0].mean() >= 0.95 and present[:, 1].mean() <= 0.02


def test_missing_frames_are_marked_absent_and_the_hand_keeps_its_id(hand_model_file):
    """Real frames, then 10 blank frames (no hand), then real frames again."""
    cap, info = open_video(_video())
    frames = [f for _, f in zip(range(40), iter_frames(cap))]
    cap.release()
    blank = np.full_like(frames[0], 128)
    seq = frames[:20] + [blank] * 10 + frames[20:40]
    with VideoHandTracker(HandsConfig(), info.fps) as tr:
        out = [tr.step(f, i) for i, f in enumerate(seq)]
    present = np.array([o.present for o in out])
    assert not present[20:30].any()
    assert np.isnan(np.array([o.keypoints_px for o in out[20:30]])).all()
    assert present[:20, 0].all() and present[30:, 0].all() and not present[:, 1].any()
    assert np.array_equal(out[30].keypoints_px, out[30].keypoints_px_raw, equal_nan=True)  # fresh restart


def test_with_no_hand_in_view_the_search_runs_every_nth_frame(hand_model_file):
    """Real frames 0-19, blank 20-30, real again from 31 (odd): every frame is searched while a
    hand is in view; with none, only every 2nd, so the hand coming back at 31 is found at 32."""
    cap, info = open_video(_video())
    frames = [f for _, f in zip(range(40), iter_frames(cap))]
    cap.release()
    seq = frames[:20] + [np.full_like(frames[0], 128)] * 11 + frames[20:34]
    present, searched = {}, {}
    for every in (1, 2):
        with VideoHandTracker(HandsConfig(search_every=every), info.fps) as tr:
            present[every] = np.array([tr.step(f, i).present[0] for i, f in enumerate(seq)])
            searched[every] = tr.searched
    assert present[1][:20].all() and not present[1][20:31].any() and present[1][31:].all()
    assert searched[1] == len(seq)
    assert present[2][:20].all() and not present[2][20:32].any() and present[2][32:].all()
    assert searched[2] == len(seq) - 6      # 21, 23, 25, 27, 29 and 31 skipped


def test_two_hands_keep_their_ids(hand_model_file):
    """Each frame beside its mirror image: two hands, one per half; ids must not swap."""
    cap, info = open_video(_video())
    frames = [np.hstack([f, f[:, ::-1]]) for _, f in zip(range(45), iter_frames(cap))]
    cap.release()
    cfg = HandsConfig(video_width=1280, smoothing=SmoothingConfig(enabled=False))
    with VideoHandTracker(cfg, info.fps) as tr:
        out = [tr.step(f, i) for i, f in enumerate(frames)]
    both = [o for o in out if o.present.all()]
    assert len(both) >= 0.9 * len(out)
    half = frames[0].shape[1] / 2
    side = np.array([[o.keypoints_px[s, 0, 0] > half for s in range(2)] for o in both])   # wrist x
    assert (side[:, 0] == side[0, 0]).all() and (side[:, 1] == side[0, 1]).all() and side[0, 0] != side[0, 1]


def test_slot_assigner_follows_positions_not_detection_order():
    a = SlotAssigner(2)
    sizes = np.array([40.0, 40.0])
    assert a.assign(np.array([[100.0, 100.0], [500.0, 100.0]]), sizes, ["Left", "Right"]) == [0, 1]
    assert a.assign(np.array([[505.0, 98.0], [103.0, 101.0]]), sizes, ["Right", "Left"]) == [1, 0]
    for _ in range(5):                                     # the right hand leaves for 5 frames
        assert a.assign(np.array([[104.0, 100.0]]), sizes[:1], ["Left"]) == [0]
    assert a.assign(np.array([[520.0, 120.0], [104.0, 100.0]]), sizes, ["Right", "Left"]) == [1, 0]


# --- model file ------------------------------------------------------------------------------------

def test_lookup_order_env_then_cache(monkeypatch, tmp_path):
    monkeypatch.delenv(hand_model.ENV_MODEL, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.delenv(hand_model.ENV_CACHE, raising=False)
    assert hand_model.lookup_path() == tmp_path / "xdg" / "lfd" / "models" / "hand_landmarker.task"
    monkeypatch.setenv(hand_model.ENV_CACHE, str(tmp_path / "c"))
    assert hand_model.lookup_path() == tmp_path / "c" / "models" / "hand_landmarker.task"
    monkeypatch.setenv(hand_model.ENV_MODEL, str(tmp_path / "m.task"))
    assert hand_model.lookup_path() == tmp_path / "m.task"


def test_missing_or_broken_model_names_the_file_and_the_fix(monkeypatch, tmp_path):
    monkeypatch.setenv(hand_model.ENV_MODEL, str(tmp_path / "nope.task"))
    with pytest.raises(LfdUserError, match=r"nope\.task.*lfd models fetch hands"):
        hand_model.resolve_hand_model()
    bad = tmp_path / "bad.task"
    bad.write_bytes(b"not a zip")
    with pytest.raises(LfdUserError, match=r"bad\.task.*not a zip"):
        hand_model.resolve_hand_model(bad)


def _fake_wheel(path: Path) -> dict[str, bytes]:
    """A zip laid out like the mediapipe wheel; the payloads carry the TFLite identifier."""
    payloads = {}
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for i, (entry, member) in enumerate(hand_model.WHEEL_MEMBERS.items()):
            payloads[entry] = b"\x1c\x00\x00\x00TFL3" + bytes(range(256)) * (37 + i)
            z.writestr(member, payloads[entry])
    return payloads


def _assert_aligned_stored(task: Path) -> None:
    raw = task.read_bytes()
    with zipfile.ZipFile(task) as z:
        for info in z.infolist():
            name_len = int.from_bytes(raw[info.header_offset + 26:info.header_offset + 28], "little")
            extra_len = int.from_bytes(raw[info.header_offset + 28:info.header_offset + 30], "little")
            assert info.compress_type == zipfile.ZIP_STORED
            assert (info.header_offset + 30 + name_len + extra_len) % 64 == 0, info.filename


def test_task_built_from_a_wheel_is_stored_aligned_and_deterministic(tmp_path):
    payloads = _fake_wheel(tmp_path / "mp.whl")
    dest = tmp_path / "models" / "hand_landmarker.task"
    logs: list[str] = []
    hand_model.fetch_hand_model(dest, wheel=tmp_path / "mp.whl", log=logs.append)
    _assert_aligned_stored(dest)
    with zipfile.ZipFile(dest) as z:
        assert {n: z.read(n) for n in z.namelist()} == payloads
    first = dest.read_bytes()
    hand_model.fetch_hand_model(dest, wheel=tmp_path / "mp.whl", force=True, log=logs.append)
    assert dest.read_bytes() == first
    assert list(dest.parent.iterdir()) == [dest]           # no temporary left behind
    assert any("already present" in m for m in [*logs, *_fetch_again(dest, tmp_path)])


def _fetch_again(dest: Path, tmp_path: Path) -> list[str]:
    logs: list[str] = []
    hand_model.fetch_hand_model(dest, wheel=tmp_path / "mp.whl", log=logs.append)
    return logs


def test_a_wheel_without_hand_models_is_a_user_error(tmp_path):
    with zipfile.ZipFile(tmp_path / "other.whl", "w") as z:
        z.writestr("mediapipe/__init__.py", "")
    with pytest.raises(LfdUserError, match=r"other\.whl"):
        hand_model.fetch_hand_model(tmp_path / "m.task", wheel=tmp_path / "other.whl", log=lambda m: None)
    assert not (tmp_path / "m.task").exists()


def test_the_model_in_use_is_a_valid_aligned_bundle(hand_model_file):
    hand_model.check_task_file(hand_model_file)
    _assert_aligned_stored(hand_model_file)


def test_configs_hands_yaml_is_the_default_config_and_typos_fail(tmp_path):
    assert load_yaml(HandsConfig, REPO / "configs" / "hands.yaml") == HandsConfig()
    typo = tmp_path / "typo.yaml"
    typo.write_text("smoothing:\n  beta_pix: 0.1\n")
    with pytest.raises(LfdUserError, match="did you mean 'beta_px'"):
        load_yaml(HandsConfig, typo)
    with pytest.raises(LfdUserError, match="max_lag_frames"):
        from_dict(HandsConfig, {"smoothing": {"max_lag_frames": 0}})
