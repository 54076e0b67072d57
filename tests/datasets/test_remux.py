"""`--video-codec copy`: which input streams are copied, and why the others are encoded."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from lfd.datasets.remux import MAX_COPY_GOP, copy_problem, remux, stream_facts


def _video(path, n=40, fps=30, gop=10, crf="20", times=None, codec="libx264", pix_fmt="yuv420p"):
    """A small test clip written by PyAV's FFmpeg; `times` (seconds) overrides frame i at i / fps."""
    import av

    rng = np.random.default_rng(0)
    with av.open(str(path), "w") as c:
        s = c.add_stream(codec, rate=fps)
        s.width, s.height, s.pix_fmt = 64, 48, pix_fmt
        s.options = {"g": str(gop), "crf": crf}
        s.codec_context.time_base = Fraction(1, 15360)
        for i in range(n):
            f = av.VideoFrame.from_ndarray(rng.integers(0, 255, (48, 64, 3), dtype=np.uint8), format="rgb24")
            f.pts, f.time_base = round((times[i] if times else i / fps) * 15360), Fraction(1, 15360)
            for pk in s.encode(f):
                c.mux(pk)
        for pk in s.encode():
            c.mux(pk)
    return path


def test_a_short_gop_constant_rate_h264_is_copied_packet_for_packet(tmp_path):
    a, b = _video(tmp_path / "a.mp4"), _video(tmp_path / "b.mp4", n=25)
    facts = [stream_facts(a, 30), stream_facts(b, 30)]
    assert copy_problem(facts) is None and facts[0].frames == 40 and facts[0].max_gop <= 10
    assert remux(a, tmp_path / "copy.mp4") == 40
    from lfd.perception.frames import decode_rgb

    for x, y in zip(decode_rgb(a), decode_rgb(tmp_path / "copy.mp4"), strict=True):
        np.testing.assert_array_equal(x, y)


def test_a_stream_that_starts_late_is_copied_to_start_at_0(tmp_path):
    import av

    late = _video(tmp_path / "late.mp4", times=[0.5 + i / 30 for i in range(40)])
    assert copy_problem([stream_facts(late, 30)]) is None
    remux(late, tmp_path / "copy.mp4")
    with av.open(str(tmp_path / "copy.mp4")) as c:
        times = [float(f.time) for f in c.decode(video=0)]
    np.testing.assert_allclose(times, np.arange(40) / 30, atol=1e-4)   # where lerobot looks for frame k


@pytest.mark.parametrize("kind", ["gop", "rate", "fps", "params"])
def test_what_lerobot_could_not_read_back_or_train_on_is_encoded(tmp_path, kind):
    ok = _video(tmp_path / "ok.mp4")
    bad = {"gop": lambda p: _video(p, gop=MAX_COPY_GOP + 10),
           "rate": lambda p: _video(p, times=[i / 30 + (0.004 if i % 7 == 3 else 0) for i in range(40)]),
           "fps": lambda p: _video(p, fps=Fraction(30000, 1001)),        # 29.97 fps, stored by lerobot as 30
           "params": lambda p: _video(p, pix_fmt="yuv444p")}[kind](tmp_path / "bad.mp4")
    why = copy_problem([stream_facts(ok, 30), stream_facts(bad, 30)])
    want = {"gop": f"key frames up to {MAX_COPY_GOP + 10} frames apart", "rate": "off the constant frame rate",
            "fps": "off the constant frame rate", "params": "pixel format yuv444p"}[kind]
    assert why is not None and why.startswith(str(tmp_path / "bad.mp4")) and want in why, why
