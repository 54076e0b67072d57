"""`lfd dataset build`: demo folders and videos -> one LeRobot v3 dataset, one episode per input.

    from lfd.datasets.build import build_dataset
    build_dataset(["demos/s0", "demos/s1"], "datasets/pour", repo_id="lfd/pour", workers=2)

Extraction and writing overlap.  Each episode's extraction parts (`containers`: RGB-D perception
-> state and action, its frames observed in two chunks in parallel; `hands`: MediaPipe) run in
processes, `--workers N` episodes at a time, and cache their arrays in `<ROOT>.lfd-build/` as
they finish.  Meanwhile this process decodes the episode's frames and feeds them to lerobot's
own `LeRobotDataset` (create, add_frame, save_episode, finalize), whose encoder threads compress
the videos; the extracted features are filled into lerobot's episode buffer once their parts are
done, just before `save_episode`.
Episodes are written in input order into `.<ROOT>.partial/`, which is renamed to ROOT only when
complete: the result does not depend on the number of workers, and `--resume` after an
interruption (kill -9 included) reuses the cached parts and writes the same dataset as an
uninterrupted build.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict
from pathlib import Path

import numpy as np

from lfd import constants as C
from lfd.datasets.calibration import write_dataset_calibration
from lfd.datasets.extract import (EpisodeData, ExtractOptions, PartResult, assemble, container_chunks, containers_result,
                                 episode_parts, extract_part)
from lfd.datasets.features import VIDEO_CODECS, build_features, depth_encoder, rgb_encoder
from lfd.datasets.local import save_episode_quietly
from lfd.datasets.remux import copying_encoder, resolve_codec, settle_copied_info
from lfd.datasets.sources import Source, open_source
from lfd.errors import LfdUserError
from lfd.fileio import partial_path

BUILD_FILE = "meta/lfd_build.json"
QUEUE = 30  # frames buffered per video stream before add_frame waits for the encoder
ENCODER_THREADS = 1
"""Threads per video encoder.  One: encoders write different bytes for different thread counts
(x264, x265), so a machine's core count or --workers would change the dataset's files; and on
2 cores shared with the extraction processes one thread spends less CPU (SVT-AV1 at 2 threads
and x265's pools cost ~10% more here)."""


def build_plan(inputs: list[Path], repo_id: str, task: str | None, opts: ExtractOptions, video_codec: str) -> dict:
    """What a build is of: equal plans, equal datasets (whatever the workers or the executor)."""
    return {"repo_id": repo_id, "task": task, "inputs": [str(Path(p).resolve()) for p in inputs],
            "options": asdict(opts), "video_codec": video_codec, "format": 1}


def check_sources(sources: list[Source]) -> None:
    first = sources[0]
    for s in sources[1:]:
        if s.kind != first.kind:
            raise LfdUserError(f"{s.path}: is a {s.kind} but {first.path} is a {first.kind}; "
                               "build demo folders and plain videos into separate datasets")
        if (s.width, s.height) != (first.width, first.height) or s.fps != first.fps:
            raise LfdUserError(f"{s.path}: {s.width}x{s.height}@{s.fps:g} differs from {first.path} "
                               f"({first.width}x{first.height}@{first.fps:g}); one dataset has one camera format")


def check_out(out: Path, plan: dict) -> bool:
    """True when `out` already holds this very build."""
    if not out.exists() or (out.is_dir() and not any(out.iterdir())):
        return False
    manifest = out / BUILD_FILE
    if manifest.is_file() and json.loads(manifest.read_text()).get("plan") == plan:
        return True
    raise LfdUserError(f"{out}: already holds a different dataset (or other files); choose a new --out or delete it")


def build_cache(out: Path, plan: dict, resume: bool) -> Path:
    cache = out.parent / f"{out.name}.lfd-build"
    plan_file = cache / "plan.json"
    if cache.exists() and not (resume and plan_file.is_file() and json.loads(plan_file.read_text()) == plan):
        why = "its inputs or options differ" if resume else "--resume reuses its extracted episodes"
        print(f"lfd: note: removing {cache}, left by an interrupted build ({why})", file=sys.stderr)
        shutil.rmtree(cache)
    cache.mkdir(parents=True, exist_ok=True)
    plan_file.write_text(json.dumps(plan, indent=1))
    return cache


def _extract_to(args: tuple[Source, str, ExtractOptions, str]) -> str:
    src, dest, opts, part = args
    extract_part(src, opts, part).save(Path(dest))
    return dest


CHUNK_NICE = 10
"""Niceness of the container-chunk processes.  Theirs is the work that splits; the main process
(decoding, lerobot's encoders) and the hands process are sequential.  On 2 cores the chunks so
take the CPU the others leave, and the sequential work, the critical path, is not slowed by
sharing the cores four ways."""


def _lower_priority(nice: int) -> None:
    try:
        os.nice(nice)
    except (AttributeError, OSError):   # no os.nice (Windows) or not allowed: run as is
        pass


def _one_blas_thread():
    """The BLAS on one thread in extraction: the processes are the parallelism, and per frame the
    arrays are small, so a second BLAS thread only spins (container perception of 150 frames:
    3.4 CPU-s instead of 3.6, and no slower).  Set in each extraction process as it starts, and
    around the inline extraction, so that every executor computes with the same thread count.
    (OpenCV's threads stay: its `setNumThreads` hangs in a forked child whose parent used them.)
    Returns what puts the previous count back."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(1, user_api="blas").restore_original_limits


def _extraction_process(nice: int) -> None:
    _one_blas_thread()
    if nice:
        _lower_priority(nice)


def _observe(args: tuple[Source, ExtractOptions, int, int]):
    from lfd.datasets.containers import observe_containers

    return observe_containers(*args)


class _ChunkedContainers:
    """An episode's containers part observed in chunks, each in a pool process; the chunks are
    merged (tracking and smoothing, ~10 ms) in this process as soon as the last one is done, and
    the part is cached at `dest` then, so a resumed build reuses it."""

    def __init__(self, pool, src: Source, opts: ExtractOptions, dest: Path, chunks: int) -> None:
        import threading

        self._src, self._opts, self._dest = src, opts, dest
        self._lock, self._left, self._done, self._error = threading.Lock(), chunks, threading.Event(), None
        self._futures = [pool.submit(_observe, (src, opts, k, chunks)) for k in range(chunks)]
        for f in self._futures:
            f.add_done_callback(self._chunk_done)

    def _chunk_done(self, _future) -> None:
        with self._lock:
            self._left -= 1
            if self._left:
                return
        try:   # a callback's exception would be logged and lost: keep it for result()
            containers_result(self._src, self._opts, [f.result() for f in self._futures]).save(self._dest)
        except BaseException as exc:
            self._error = exc
        finally:
            self._done.set()

    def result(self) -> None:
        self._done.wait()
        if self._error is not None:
            raise self._error


class _Inline:
    """An executor that runs each call at once in this process (`build_dataset(inline=True)`:
    a Ray shard, where the cluster runs the shards in parallel and a fork of a Ray worker, with
    its gRPC threads, is not safe)."""

    def submit(self, fn, *args):
        from concurrent.futures import Future

        f = Future()
        try:
            f.set_result(fn(*args))
        except BaseException as exc:   # raised again by result(), where a pool's would be
            f.set_exception(exc)
        return f

    def shutdown(self, cancel_futures: bool = False) -> None:
        pass


def _mp_context():
    """fork where there is one (Linux): children start at once with the modules already imported,
    and before lerobot's encoder threads exist (the writer is made after the pools); the threads
    alive then are the BLAS and OpenMP pools of numpy and torch, which handle a fork, and the
    first pool's manager and queue threads when the second forks, whose locks its children
    never take.  Elsewhere spawn (callers then need the `if __name__ == "__main__":` guard)."""
    import multiprocessing as mp

    return mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")


def _part_file(cache: Path, episode: int, part: str) -> Path:
    return cache / f"episode_{episode:06d}.{part}.npz"


def episode_hash(ep: EpisodeData) -> str:
    h = hashlib.sha256()
    for arr in (ep.state, ep.action, ep.hands):
        if arr is not None:
            h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()[:16]


def _wait_for_encoder(ds, limit: int) -> None:
    """Back-pressure for lerobot's streaming encoder, which drops a frame when its queue is full
    (it is built for live recording; an offline build must never lose frames).  Reads the
    encoder's queues (lerobot 0.6.1 internals)."""
    import time

    enc = getattr(getattr(ds, "writer", None), "_streaming_encoder", None)
    if enc is not None and not getattr(enc, "_episode_active", True):
        return  # queues are made by the episode's first frame
    queues = list(getattr(enc, "_frame_queues", {}).values())
    if not queues:
        raise RuntimeError("lerobot's streaming encoder queues not found (lerobot internals changed?); "
                           "refusing to build: frames could be dropped silently")
    while any(q.qsize() >= limit for q in queues):
        time.sleep(0.002)


class _Writer:
    """lerobot's LeRobotDataset in write mode, fed one episode at a time in input order."""

    def __init__(self, sources, tmp: Path, plan: dict, progress: bool, codec: str) -> None:
        import datasets
        from lerobot.datasets.lerobot_dataset import LeRobotDataset
        from tqdm import tqdm

        self._hf_bars = datasets.is_progress_bar_enabled()   # lerobot's per-episode "Map" bars: ours is enough
        datasets.disable_progress_bars()

        first = sources[0]
        feats = build_features(first.width, first.height, first.has_depth)
        os.environ.setdefault("SVT_LOG", "1")   # SVT-AV1: errors only, not its 20-line banner per episode
        import av

        # lerobot hands FFmpeg its own terminal logger back after each encode, at FFmpeg's INFO level:
        # the concatenation of episodes then prints "moving the moov atom ..."; errors only
        av.logging.set_libav_level(av.logging.ERROR)
        self.ds = LeRobotDataset.create(plan["repo_id"], fps=int(round(first.fps)), features=feats, root=tmp,
                                        use_videos=True, streaming_encoding=True, encoder_queue_maxsize=QUEUE,
                                        rgb_encoder=rgb_encoder("av1" if codec == "copy" else codec),
                                        depth_encoder=depth_encoder(), encoder_threads=ENCODER_THREADS,
                                        video_backend="pyav")   # what lfd reads with; skips the torchcodec probe
        self._copy = None
        if codec == "copy":   # the RGB stream remuxed from each input, the depth encoded as before
            w = self.ds.writer
            w._streaming_encoder = self._copy = copying_encoder(w._streaming_encoder, C.OBS_IMAGE)
            w._rgb_encoder = None   # info.json: the stream's own facts, no settings of an encoder not used
        self.plan, self.report = plan, []
        self.bar = tqdm(total=sum(s.n_frames for s in sources), unit="frame", desc="write", disable=not progress)

    def episode(self, src, result) -> None:
        """Write one episode: its frames go to lerobot's encoder at once, with zeros for the
        extracted features, which `result()` (perception, running in other processes meanwhile)
        then fills into the episode buffer before lerobot saves the episode."""
        task = self.plan["task"] or src.task or "demonstration"
        hands0 = np.zeros(len(C.HANDS_NAMES), np.float32)
        state0, action0 = np.zeros(len(C.STATE_NAMES), np.float32), np.zeros(len(C.ACTION_NAMES), np.float32)
        n = 0
        if self._copy is not None:
            self._copy.source = src.video
        for rgb, depth in src.frames():
            frame = {C.OBS_IMAGE: rgb, C.OBS_HANDS: hands0, "task": task}
            if src.has_depth:
                frame[C.OBS_DEPTH] = depth[..., None]
                frame[C.OBS_STATE], frame[C.ACTION] = state0, action0
            _wait_for_encoder(self.ds, QUEUE - 2)
            self.ds.add_frame(frame)
            self.bar.update()
            n += 1
        self.bar.set_postfix_str("waiting for perception")
        ep: EpisodeData = result()
        self.bar.set_postfix_str("")
        buf = self.ds.writer.episode_buffer  # lists of per-frame values until save_episode stacks them
        if buf["size"] != n or n != ep.n_frames:
            raise RuntimeError(f"{src.path}: wrote {n} frames but perception saw {ep.n_frames}")
        buf[C.OBS_HANDS] = list(ep.hands)
        if src.has_depth:
            buf[C.OBS_STATE], buf[C.ACTION] = list(ep.state), list(ep.action)
        save_episode_quietly(self.ds)
        self.report.append({"episode_index": len(self.report), "source": str(src.path), "task": task,
                            "hash": episode_hash(ep), **ep.quality})

    def finish(self) -> list[dict]:
        self.bar.close()
        self.ds.finalize()
        if self._copy is not None:
            settle_copied_info(self.ds.meta.root)
        return self.report

    def close(self) -> None:
        """Give HF datasets its progress bars back (after a failed build too)."""
        import datasets

        if self._hf_bars:
            datasets.enable_progress_bars()


def _write_all(sources, cache: Path, tmp: Path, plan: dict, opts: ExtractOptions, workers: int, progress: bool,
               inline: bool = False, codec: str = "av1"):
    """Perception runs in processes (each episode's parts in parallel, `containers` in
    `container_chunks` processes and `hands` in one; `workers` episodes at a time) while this
    process decodes the frames once more and lerobot encodes them; each episode is saved, in
    input order, as soon as its parts are done."""
    jobs = [{p: _part_file(cache, i, p) for p in episode_parts(s, opts)} for i, s in enumerate(sources)]
    todo = [(s, p, f) for s, parts in zip(sources, jobs) for p, f in parts.items() if not f.exists()]
    chunked = [(s, f) for s, p, f in todo if p == "containers"]
    single = [(s, p, f) for s, p, f in todo if p != "containers"]
    pools, restore = [], (_one_blas_thread() if inline else lambda: None)

    def pool(n: int, nice: int = 0) -> ProcessPoolExecutor | _Inline:
        if inline:
            return _Inline()
        pools.append(ProcessPoolExecutor(max_workers=n, mp_context=_mp_context(),
                                         initializer=_extraction_process, initargs=(nice,)))
        return pools[-1]

    pending = {}
    if chunked:   # `workers` episodes at a time
        per_episode = max(container_chunks(s) for s, _ in chunked)
        cpool = pool(min(sum(container_chunks(s) for s, _ in chunked), workers * per_episode), CHUNK_NICE)
        pending |= {f: _ChunkedContainers(cpool, s, opts, f, container_chunks(s)) for s, f in chunked}
    if single:
        spool = pool(min(len(single), workers))
        pending |= {f: spool.submit(_extract_to, (s, str(f), opts, p)) for s, p, f in single}

    def result(src, parts):
        def wait() -> EpisodeData:
            for f in parts.values():
                if f in pending:
                    pending[f].result()  # a worker's error surfaces here
            return assemble(src, opts, {p: PartResult.load(f) for p, f in parts.items()})
        return wait

    writer = None
    try:
        writer = _Writer(sources, tmp, plan, progress, codec)
        for src, parts in zip(sources, jobs):
            writer.episode(src, result(src, parts))
        return writer.finish()
    finally:
        if writer is not None:
            writer.close()
        for p in pools:
            p.shutdown(cancel_futures=True)
        restore()


def publish_build(tmp: Path, out: Path, plan: dict, sources: list[Source], report: list[dict], **extra) -> dict:
    """lfd's metadata beside lerobot's in the finished `tmp` (calibration, quality report, the
    build summary with `extra` keys), then `tmp` renamed to `out`; returns the summary."""
    write_dataset_calibration(tmp, [{C.CAMERA_NAME: s.calibration} if s.calibration else {} for s in sources])
    summary = {"plan": plan, "episodes": len(sources), "frames": sum(s.n_frames for s in sources),
               "flagged": [r["episode_index"] for r in report if r.get("flagged")], "report": report, **extra}
    (tmp / C.QC_FILE).write_text(json.dumps(report, indent=1) + "\n")
    (tmp / BUILD_FILE).write_text(json.dumps(summary, indent=1) + "\n")
    if out.exists():
        out.rmdir()  # empty: checked by check_out
    tmp.rename(out)
    return summary


def build_dataset(demos: list[str | Path], out: str | Path, repo_id: str, task: str | None = None,
                  workers: int = 1, resume: bool = False, opts: ExtractOptions | None = None,
                  progress: bool = True, video_codec: str = "copy", inline: bool = False) -> dict:
    """Build (or resume) the dataset; returns the summary also written to meta/lfd_build.json.
    `video_codec`: the RGB video's, one of `features.VIDEO_CODECS` (see there for the trade);
    `inline`: extraction in this process, before the writing (no process pools; same dataset)."""
    if not demos:
        raise LfdUserError("no inputs; pass demo folders or videos")
    if workers < 1:
        raise LfdUserError(f"--workers {workers}: must be >= 1")
    if video_codec not in VIDEO_CODECS:
        raise LfdUserError(f"--video-codec {video_codec}: choose one of {', '.join(VIDEO_CODECS)}")
    out, opts = Path(out), opts or ExtractOptions()
    sources = [open_source(d) for d in demos]
    check_sources(sources)
    plan = build_plan([s.path for s in sources], repo_id, task, opts, video_codec)
    if check_out(out, plan):
        return json.loads((out / BUILD_FILE).read_text())
    codec, why = resolve_codec(sources, video_codec)
    cache = build_cache(out, plan, resume)
    tmp = partial_path(out)
    report = _write_all(sources, cache, tmp, plan, opts, workers, progress, inline, codec)
    summary = publish_build(tmp, out, plan, sources, report, rgb_codec=codec, rgb_not_copied=why)
    shutil.rmtree(cache, ignore_errors=True)
    return summary
