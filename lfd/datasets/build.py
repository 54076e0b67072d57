"""`lfd dataset build`: demo folders and videos -> one LeRobot v3 dataset, one episode per input.

    from lfd.datasets.build import build_dataset
    build_dataset(["demos/s0", "demos/s1"], "datasets/pour", repo_id="lfd/pour", workers=2)

Two stages per episode.  Extraction (perception, hands) caches each episode's arrays in
`<ROOT>.lfd-build/` as it finishes; with `--workers N > 1` it runs for all episodes in N processes
first, with one worker it runs just before each episode is written and hands over its decoded
frames, so they are decoded once.  Writing goes through lerobot's own
`LeRobotDataset` (create, add_frame, save_episode, finalize) in input order into
`.<ROOT>.partial/`, which is renamed to ROOT only when complete: the result does not depend on the
number of workers, and `--resume` after an interruption (kill -9 included) reuses the cached
episodes and writes the same dataset as an uninterrupted build.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict
from pathlib import Path

import numpy as np

from lfd import constants as C
from lfd.datasets.calibration import write_dataset_calibration
from lfd.datasets.extract import EpisodeData, ExtractOptions, extract_episode
from lfd.datasets.features import build_features, depth_encoder
from lfd.datasets.sources import Source, open_source
from lfd.errors import LfdUserError

BUILD_FILE = "meta/lfd_build.json"
QUEUE = 30  # frames buffered per video stream before add_frame waits for the encoder
KEEP_FRAMES = 900  # a single-worker build keeps an episode's decoded frames up to this length (~2 GB at 640x480)


def _plan(sources: list[Source], repo_id: str, task: str | None, opts: ExtractOptions) -> dict:
    return {"repo_id": repo_id, "task": task, "inputs": [str(s.path.resolve()) for s in sources],
            "options": asdict(opts), "format": 1}


def _check_sources(sources: list[Source]) -> None:
    first = sources[0]
    for s in sources[1:]:
        if s.kind != first.kind:
            raise LfdUserError(f"{s.path}: is a {s.kind} but {first.path} is a {first.kind}; "
                               "build demo folders and plain videos into separate datasets")
        if (s.width, s.height) != (first.width, first.height) or s.fps != first.fps:
            raise LfdUserError(f"{s.path}: {s.width}x{s.height}@{s.fps:g} differs from {first.path} "
                               f"({first.width}x{first.height}@{first.fps:g}); one dataset has one camera format")


def _check_out(out: Path, plan: dict) -> bool:
    """True when `out` already holds this very build."""
    if not out.exists() or (out.is_dir() and not any(out.iterdir())):
        return False
    manifest = out / BUILD_FILE
    if manifest.is_file() and json.loads(manifest.read_text()).get("plan") == plan:
        return True
    raise LfdUserError(f"{out}: already holds a different dataset (or other files); choose a new --out or delete it")


def _cache(out: Path, plan: dict, resume: bool) -> Path:
    cache = out.parent / f"{out.name}.lfd-build"
    plan_file = cache / "plan.json"
    if cache.exists() and not (resume and plan_file.is_file() and json.loads(plan_file.read_text()) == plan):
        shutil.rmtree(cache)
    cache.mkdir(parents=True, exist_ok=True)
    plan_file.write_text(json.dumps(plan, indent=1))
    return cache


def _extract_to(args: tuple[str, str, ExtractOptions]) -> str:
    path, dest, opts = args
    extract_episode(path, opts).save(Path(dest))
    return dest


def _cache_files(sources, cache: Path) -> list[Path]:
    return [cache / f"episode_{i:06d}.npz" for i in range(len(sources))]


def _extract_parallel(sources, files, opts: ExtractOptions, workers: int, progress: bool) -> None:
    """All missing episodes in `workers` processes (each caches its result as it finishes)."""
    from tqdm import tqdm

    todo = [(str(s.path), str(f), opts) for s, f in zip(sources, files) if not f.exists()]
    frames = {str(s.path): s.n_frames for s in sources}
    bar = tqdm(total=sum(frames[t[0]] for t in todo), unit="frame", desc="extract", disable=not progress)
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for job, _ in zip(todo, pool.map(_extract_to, todo)):
            bar.update(frames[job[0]])
    bar.close()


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

    def __init__(self, sources, tmp: Path, plan: dict, progress: bool) -> None:
        from lerobot.datasets.lerobot_dataset import LeRobotDataset
        from tqdm import tqdm

        first = sources[0]
        feats = build_features(first.width, first.height, first.has_depth)
        self.ds = LeRobotDataset.create(plan["repo_id"], fps=int(round(first.fps)), features=feats, root=tmp,
                                        use_videos=True, streaming_encoding=True, encoder_queue_maxsize=QUEUE,
                                        depth_encoder=depth_encoder())
        self.plan, self.report = plan, []
        self.bar = tqdm(total=sum(s.n_frames for s in sources), unit="frame", desc="write", disable=not progress)

    def episode(self, src, ep: EpisodeData, frames=None) -> None:
        """Write one episode; `frames` are its decoded (rgb, depth) pairs if kept, else re-decoded."""
        task = self.plan["task"] or src.task or "demonstration"
        for i, (rgb, depth) in enumerate(frames if frames is not None else src.frames()):
            frame = {C.OBS_IMAGE: rgb, C.OBS_HANDS: ep.hands[i], "task": task}
            if src.has_depth:
                frame[C.OBS_DEPTH] = depth[..., None]
                frame[C.OBS_STATE], frame[C.ACTION] = ep.state[i], ep.action[i]
            _wait_for_encoder(self.ds, QUEUE - 2)
            self.ds.add_frame(frame)
            self.bar.update()
        self.ds.save_episode()
        self.report.append({"episode_index": len(self.report), "source": str(src.path), "task": task,
                            "hash": episode_hash(ep), **ep.quality})

    def finish(self) -> list[dict]:
        self.bar.close()
        self.ds.finalize()
        return self.report


def _write_all(sources, files, tmp: Path, plan: dict, opts: ExtractOptions, workers: int, progress: bool):
    """With one worker, extract and write episode by episode, reusing each episode's decoded frames
    (decoding once instead of twice); with more, extract all in processes, then write in order."""
    if workers > 1:
        _extract_parallel(sources, files, opts, workers, progress)
    writer = _Writer(sources, tmp, plan, progress)
    for src, f in zip(sources, files):
        if f.exists():
            writer.episode(src, EpisodeData.load(f))
            continue
        keep = [] if src.n_frames <= KEEP_FRAMES else None
        ep = extract_episode(src.path, opts, keep=keep)
        ep.save(f)
        writer.episode(src, ep, keep)
    return writer.finish()


def build_dataset(demos: list[str | Path], out: str | Path, repo_id: str, task: str | None = None,
                  workers: int = 1, resume: bool = False, opts: ExtractOptions | None = None,
                  progress: bool = True) -> dict:
    """Build (or resume) the dataset; returns the summary also written to meta/lfd_build.json."""
    if not demos:
        raise LfdUserError("no inputs; pass demo folders or videos")
    if workers < 1:
        raise LfdUserError(f"--workers {workers}: must be >= 1")
    out, opts = Path(out), opts or ExtractOptions()
    sources = [open_source(d) for d in demos]
    _check_sources(sources)
    plan = _plan(sources, repo_id, task, opts)
    if _check_out(out, plan):
        return json.loads((out / BUILD_FILE).read_text())
    cache = _cache(out, plan, resume)
    files = _cache_files(sources, cache)
    tmp = out.parent / f".{out.name}.partial"
    shutil.rmtree(tmp, ignore_errors=True)
    report = _write_all(sources, files, tmp, plan, opts, workers, progress)
    write_dataset_calibration(tmp, [{C.CAMERA_NAME: s.calibration} if s.calibration else {} for s in sources])
    summary = {"plan": plan, "episodes": len(sources), "frames": sum(s.n_frames for s in sources),
               "flagged": [r["episode_index"] for r in report if r.get("flagged")], "report": report}
    (tmp / C.QC_FILE).write_text(json.dumps(report, indent=1) + "\n")
    (tmp / BUILD_FILE).write_text(json.dumps(summary, indent=1) + "\n")
    if out.exists():
        out.rmdir()  # empty: checked by _check_out
    tmp.rename(out)
    shutil.rmtree(cache, ignore_errors=True)
    return summary
