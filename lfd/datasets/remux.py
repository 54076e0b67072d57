"""`--video-codec copy`: the input's RGB stream goes into the LeRobot dataset as it is, no re-encode.

    from lfd.datasets.remux import copy_problem, stream_facts
    why = copy_problem([stream_facts(p, fps) for p in videos])   # None: every input can be copied

lerobot decodes H.264, HEVC and AV1 in MP4, and its own concatenation of episodes into one video
file is a remux too, so an input already in one of these codecs needs no second encode (what the
build spent most of its main-process CPU on: 2.5 CPU-s of SVT-AV1 for a 10 s 640x480 demo).  A
stream is copied only where lerobot then reads it back frame for frame and fast enough to train on:

- frame i at i / fps to within lerobot's timestamp tolerance (1e-4 s), with the integer fps lerobot
  stores (constant frame rate; 29.97 fps phone clips are re-encoded);
- yuv420p, one of those codecs, and the same codec parameters (`extradata`: H.264's SPS/PPS)
  for every input of the build, since lerobot concatenates the episodes' streams into one file;
- a key frame at least every `MAX_COPY_GOP` frames.  lerobot's loader seeks to the key frame
  before each sample and decodes forward: a 300-frame clip with x264's default GOP of 250 took
  144 ms per random frame against 6.3 ms for lerobot's AV1 (GOP 2), 14 ms with GOP 10 (what `lfd
  sim record-demo` writes) and 20 ms with GOP 30 (`eval/README.md`, "Dataset build").

Anything else is encoded with AV1, lerobot's default, and the build says why (a note, and
`rgb_not_copied` in meta/lfd_build.json).  The copy
is checked after the remux: as many packets as frames were written and the duration lerobot
reads (its episode's `to_timestamp`) theirs, or the build stops.
Stats of the RGB frames are lerobot's own (its `RunningQuantileStats` on the same downsampled
frames its encoder thread would have seen), so `meta/stats.json` is as with an encoder.
"""

from __future__ import annotations

import queue
import sys
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

COPY_CODECS = ("h264", "hevc", "av1")
MAX_COPY_GOP = 30
TOLERANCE_S = 1e-4   # lerobot's default `tolerance_s` between a frame's timestamp and the one asked


@dataclass(frozen=True)
class StreamFacts:
    """What deciding on a copy needs, read from the packets (no decoding)."""

    path: Path
    codec: str
    pix_fmt: str
    extradata: bytes
    frames: int
    max_gop: int
    worst_time_error_s: float   # max over frames of |pts_i - i / fps|


def stream_facts(video: Path, fps: int) -> StreamFacts:
    import av

    with av.open(str(video)) as c:
        s = c.streams.video[0]
        pk = sorted((p.pts, p.is_keyframe) for p in c.demux(s) if p.size and p.pts is not None)
        tb = s.time_base
        first = pk[0][0] if pk else 0
        err = max((abs(float((pts - first) * tb) - i / fps) for i, (pts, _) in enumerate(pk)), default=0.0)
        keys = [i for i, (_, key) in enumerate(pk) if key] + [len(pk)]
        gop = max((b - a for a, b in zip(keys, keys[1:])), default=len(pk))
        if keys[0] != 0:
            gop = len(pk)   # no key frame first: nothing before the first key frame can be decoded
        return StreamFacts(Path(video), s.codec_context.name, s.codec_context.format.name if s.codec_context.format
                           else "", bytes(s.codec_context.extradata or b""), len(pk), gop, err)


def copy_problem(facts: list[StreamFacts]) -> str | None:
    """Why these inputs' RGB streams cannot be copied into one dataset, or None when they can."""
    ref = facts[0]
    for f in facts:
        why = None
        if f.codec not in COPY_CODECS:
            why = f"{f.codec}, not one of {', '.join(COPY_CODECS)}"
        elif f.pix_fmt != "yuv420p":
            why = f"pixel format {f.pix_fmt}, not yuv420p"
        elif f.worst_time_error_s > TOLERANCE_S:
            why = f"frame times off the constant frame rate by up to {1000 * f.worst_time_error_s:.1f} ms"
        elif f.max_gop > MAX_COPY_GOP:
            why = (f"key frames up to {f.max_gop} frames apart (copied only when <= {MAX_COPY_GOP}: training reads "
                   "frames at random, each from the key frame before it)")
        elif (f.codec, f.extradata) != (ref.codec, ref.extradata):
            why = f"codec parameters differ from {ref.path}'s (one video file holds every episode)"
        if why:
            return f"{f.path}: {why}"
    return None


def resolve_codec(sources, requested: str) -> tuple[str, str | None]:
    """The RGB codec a build of `sources` (`Source`s) writes for `--video-codec requested`, and
    why a requested copy became AV1 (None when it did not; else also said on stderr)."""
    if requested != "copy":
        return requested, None
    why = copy_problem([s.stream for s in sources])
    if why:
        print(f"lfd: note: the RGB is encoded as AV1, not copied: {why}", file=sys.stderr)
    return ("av1", why) if why else ("copy", None)


def remux(src: Path, dst: Path) -> int:
    """The video stream of `src` into an MP4 at `dst`, packets as they are but for their times,
    which start at 0; returns their count."""
    import av

    with av.open(str(src)) as i:   # the first frame's time: lerobot reads frame k at k / fps from 0
        first = min((p.pts for p in i.demux(i.streams.video[0]) if p.pts is not None), default=0)
    n = 0
    with av.open(str(src)) as i, av.open(str(dst), "w", format="mp4") as o:
        s = i.streams.video[0]
        out = o.add_stream_from_template(s)
        rate = s.average_rate or s.guessed_rate
        step = int(round(1 / (rate * s.time_base))) if rate else 0
        for p in i.demux(s):
            if p.dts is None:   # the demuxer's end-of-stream flush packet
                continue
            if not p.duration:   # else MP4 gives the last frame no duration and decoders drop it
                p.duration = step
            p.pts, p.dts = p.pts - first, p.dts - first
            p.stream = out
            o.mux(p)
            n += 1
    return n


def _frame_stats(tracker, frame: np.ndarray) -> None:
    """lerobot's encoder thread's per-frame stats update (video_utils._CameraEncoderThread.run)."""
    from lerobot.datasets.compute_stats import auto_downsample_height_width

    small = auto_downsample_height_width(frame.transpose(2, 0, 1))
    tracker.update(small.transpose(1, 2, 0).reshape(-1, small.shape[0]))


class _CopyThread(threading.Thread):
    """Stands where lerobot's encoder thread of the RGB stream would: takes the same frames from
    the same queue for the stats, then remuxes the source video at the episode's end."""

    def __init__(self, source: Path, video_path: Path, fps: int, frames: queue.Queue, results: queue.Queue,
                 stop: threading.Event) -> None:
        super().__init__(daemon=True)
        self.source, self.video_path, self.fps = source, video_path, fps
        self.frames, self.results, self.stop = frames, results, stop

    def run(self) -> None:
        from lerobot.datasets.compute_stats import RunningQuantileStats
        from lerobot.datasets.video_utils import get_video_duration_in_s

        tracker, n = RunningQuantileStats(), 0
        try:
            while True:
                try:
                    frame = self.frames.get(timeout=1)
                except queue.Empty:
                    if self.stop.is_set():
                        return
                    continue
                if frame is None:
                    break
                _frame_stats(tracker, frame)
                n += 1
            packets = remux(self.source, self.video_path)
            seconds = get_video_duration_in_s(self.video_path)   # lerobot's: the episode's to_timestamp
            if packets != n or abs(seconds - n / self.fps) > TOLERANCE_S:
                raise RuntimeError(f"{self.source}: copied {packets} packets, {seconds:.4f} s, for {n} frames "
                                   f"written at {self.fps} fps")
            self.results.put(("ok", tracker.get_statistics() if n >= 2 else None))
        except Exception as exc:   # lerobot's protocol: finish_episode raises it in the main thread
            self.results.put(("error", f"{type(exc).__name__}: {exc}"))


def settle_copied_info(root: Path) -> None:
    """meta/info.json of a dataset with copied streams: their encoder settings unknown (null), as
    lerobot's aggregation writes them for streams without, in one key order (lerobot's comes from
    a frozenset's, which changes with the process's string hashing), so that a build and a merge of
    its parts write the same bytes.  Streams lerobot encoded are left as they are."""
    import json

    from lerobot.configs import VIDEO_ENCODER_INFO_KEYS
    from lerobot.datasets.io_utils import write_json

    path = root / "meta" / "info.json"
    info = json.loads(path.read_text())
    settings = sorted(VIDEO_ENCODER_INFO_KEYS - {"video.video_backend"})
    for ft in info["features"].values():
        v = ft.get("info") or {}
        if ft.get("dtype") != "video" or any(v.get(k) is not None for k in settings):
            continue
        stream = {k: x for k, x in v.items() if k not in VIDEO_ENCODER_INFO_KEYS}
        ft["info"] = stream | {k: None for k in settings} | {"video.video_backend": "pyav"}
    write_json(info, path)


def check_same_streams(roots: list[Path]) -> None:
    """lerobot concatenates the merged datasets' video files by remuxing, which needs one codec
    and the same codec parameters in all: a copied H.264 and an encoded AV1 cannot share a file."""
    import json

    import av

    from lfd.errors import LfdUserError

    ref = None
    for root in roots:
        info = json.loads((root / "meta" / "info.json").read_text())
        streams = {}
        for key, ft in info["features"].items():
            if ft.get("dtype") == "video":
                f = root / info["video_path"].format(video_key=key, chunk_index=0, file_index=0)
                with av.open(str(f)) as c:
                    cc = c.streams.video[0].codec_context
                    streams[key] = (cc.name, bytes(cc.extradata or b""))
        if ref is None:
            ref = (root, streams)
        elif streams != ref[1]:
            raise LfdUserError(f"{root}: its videos are not in the codec (or codec settings) of {ref[0]}'s; "
                               "rebuild both with the same --video-codec (av1 always matches)")


def copying_encoder(base, rgb_key: str):
    """lerobot's streaming encoder `base` (its settings), but for `rgb_key` the source's stream is
    copied; set `.source` to the episode's video before its first frame."""
    from lerobot.datasets.video_utils import StreamingVideoEncoder

    class CopyingEncoder(StreamingVideoEncoder):
        source: Path | None = None

        def start_episode(self, video_keys, temp_dir, depth_video_keys=None) -> None:
            super().start_episode([k for k in video_keys if k != rgb_key], temp_dir, depth_video_keys)
            if rgb_key not in video_keys:
                return
            if self.source is None:
                raise RuntimeError("copying encoder: no source video set for the episode")
            frames, results, stop = queue.Queue(maxsize=self.queue_maxsize), queue.Queue(maxsize=1), threading.Event()
            path = Path(tempfile.mkdtemp(dir=temp_dir)) / f"{rgb_key.replace('/', '_')}_copy.mp4"
            thread = _CopyThread(self.source, path, self.fps, frames, results, stop)
            thread.start()
            self._frame_queues[rgb_key], self._result_queues[rgb_key] = frames, results
            self._threads[rgb_key], self._stop_events[rgb_key], self._video_paths[rgb_key] = thread, stop, path

    enc = CopyingEncoder(fps=base.fps, rgb_encoder=base._rgb_encoder, depth_encoder=base._depth_encoder,
                         queue_maxsize=base.queue_maxsize, encoder_threads=base._encoder_threads)
    return enc

