"""`lfd dataset build --executor ray`: demos built as shards on Ray workers, merged by lerobot.

    from lfd.datasets.distributed import build_on_ray
    build_on_ray(["demos/s0", "demos/s1"], "datasets/pour", repo_id="lfd/pour", workers=2)  # a local cluster
    build_on_ray(demos, "datasets/pour", repo_id="lfd/pour", address="auto")              # a running one

Each shard (`shard_size` consecutive demos, input order) is one Ray task: `build_dataset` on the
worker (extraction in the worker's own process, `inline=True`: the cluster runs the shards in
parallel), into the worker's temporary folder, sent back to the driver as a tar through Ray's
object store.  The driver keeps each finished shard in `<ROOT>.lfd-build/shard_NNNNN/`, so
`--resume` builds only the shards a failed or killed run did not finish, and merges the shards
with lerobot's own `aggregate_datasets` into `.<ROOT>.partial/`, renamed to ROOT when complete:
ROOT is never half-written.

Where the workers read the demos: paths every node sees at the same place (shared storage), or
`file://` URLs of such paths (`lfd.cli.args.demo_input`); before any shard runs, each demo is
opened on a worker, so a demo a worker cannot read is named with its node before the long work.
Only the driver needs ROOT's storage.  A worker killed mid-shard is retried by Ray (`retries`);
a shard that still fails is reported with its demos, and the finished ones are kept for
`--resume`.  A user error inside a shard (a damaged demo) is not retried: it would fail again.

The dataset equals `build_dataset`'s of the same inputs: the same data (lerobot's parquet
columns), videos frame for frame (each episode is encoded alone in both; lerobot's aggregation
concatenates the shards' files like its writer concatenates episodes), calibration and quality
report (`tests/datasets/test_distributed.py`).
"""

from __future__ import annotations

import contextlib
import io
import json
import logging
import math
import os
import shutil
import socket
import sys
import tarfile
import tempfile
from pathlib import Path

from lfd.datasets.build import BUILD_FILE, build_cache, build_plan, check_out, check_sources, publish_build
from lfd.datasets.extract import ExtractOptions
from lfd.datasets.remux import resolve_codec
from lfd.errors import LfdUserError
from lfd.fileio import partial_path

OBJECT_STORE_BYTES = 256 * 2**20
"""Object store of a local cluster: a shard's tar is a few MB (10 s of 640x480 RGB-D ~3 MB); Ray's
default (30% of the memory) would reserve ~7 GB here."""
SHARD_TIMEOUT_S = 3600


def auto_shard_size(n_demos: int, cpus: int) -> int:
    """Demos per shard when not given: two shards per CPU of the cluster.  Each shard pays a
    dataset's create and finalize and a merge step (~0.2 s each here), so fewer, larger shards
    are faster (20 two-second demos on 2 CPUs: 42.9 s in shards of 5, 50.6 s in shards of 1),
    while two per CPU still even out shards of unequal length and keep a retry small."""
    return max(1, math.ceil(n_demos / (2 * max(cpus, 1))))


def _ray():
    try:
        import ray
    except ImportError:
        raise LfdUserError("--executor ray: Ray is not installed; pip install 'lfd[ray]' "
                           "(or use the default local executor)") from None
    return ray


def _check_address(address: str) -> None:
    """A quick look before Ray's own connection, which retries for ~20 s before failing."""
    if address == "auto":
        return
    host, sep, port = address.rpartition(":")
    if not sep or not host or not port.isdigit():
        raise LfdUserError(f"--address {address}: give HOST:PORT of a Ray head (ray start --head prints it) or auto")
    try:
        socket.create_connection((host, int(port)), timeout=5).close()
    except OSError as exc:
        raise LfdUserError(f"--address {address}: no Ray head answers there ({exc.strerror or exc}); "
                           "start one with `ray start --head` on that machine, or check the host and port") from None


def connect(address: str | None, workers: int):
    """Ray initialised: a local cluster of `workers` CPUs when `address` is None, else the cluster
    at `address` ("auto": the one `ray start` runs on this machine); a connection this process
    already holds (`ray.init` by the caller) is used as it is.  Returns what undoes it."""
    ray = _ray()
    if address is not None:
        _check_address(address)
    if ray.is_initialized():
        return lambda: None
    kwargs = dict(include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING)
    try:
        if address is None:
            ray.init(num_cpus=workers, object_store_memory=OBJECT_STORE_BYTES, **kwargs)
        else:
            ray.init(address=address, **kwargs)
    except ConnectionError as exc:
        raise LfdUserError(f"--address {address}: {str(exc).splitlines()[0]}; start a cluster with "
                           "`ray start --head` (datasets/README.md, 'Many machines')") from None
    return ray.shutdown


def _probe(path: str):
    """On a worker: the demo opened as `build_dataset` opens it, or the reason it cannot be."""
    from lfd.datasets.sources import open_source

    try:
        return open_source(path), None
    except LfdUserError as exc:
        import ray

        return None, f"{exc} (on the Ray worker at {ray.util.get_node_ip_address()})"


def _remove_orphans() -> None:
    """Temporary shard folders of workers that are gone (a kill -9 runs no cleanup)."""
    for d in Path(tempfile.gettempdir()).glob("lfd-shard-*-*"):
        pid = d.name.split("-")[2]
        if pid.isdigit() and not Path(f"/proc/{pid}").exists():
            shutil.rmtree(d, ignore_errors=True)


def _build_shard(paths: list[str], repo_id: str, task: str | None, opts: ExtractOptions, video_codec: str):
    """On a worker: the shard built in a temporary folder, returned as ("ok", tar bytes) or
    ("user_error", message)."""
    from lfd.datasets.build import build_dataset

    _remove_orphans()
    with tempfile.TemporaryDirectory(prefix=f"lfd-shard-{os.getpid()}-") as tmp:
        root = Path(tmp) / "ds"
        try:
            build_dataset(paths, root, repo_id, task, opts=opts, progress=False, video_codec=video_codec, inline=True)
        except LfdUserError as exc:
            return "user_error", str(exc)
        buf = io.BytesIO()
        with tarfile.open(fileobj=buf, mode="w") as tar:
            tar.add(root, arcname="ds")
        return "ok", buf.getvalue()


def _unpack(data: bytes, dest: Path) -> None:
    """The shard's tar into `dest`, through a temporary sibling (a kill leaves no half shard)."""
    tmp = dest.parent / f".{dest.name}.partial"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(tmp, filter="data")
    os.replace(tmp / "ds", dest)
    tmp.rmdir()


def _shard_done(shard: Path) -> bool:
    return (shard / BUILD_FILE).is_file()


def _run_shards(ray, shards: list[list[str]], dirs: list[Path], job: dict, retries: int, progress: bool) -> list[str]:
    """Every shard not yet in its folder, on the cluster; returns one line per failed shard."""
    from tqdm import tqdm

    build = ray.remote(num_cpus=1, max_retries=retries, retry_exceptions=True)(_build_shard)
    todo = {build.remote(s, **job): k for k, s in enumerate(shards) if not _shard_done(dirs[k])}
    import lerobot.datasets.aggregate  # noqa: F401 - the merge's import, while the workers build

    failed, bar = [], tqdm(total=len(shards), initial=len(shards) - len(todo), unit="shard", desc="ray",
                           disable=not progress)
    while todo:
        ready, _ = ray.wait(list(todo), num_returns=1, timeout=SHARD_TIMEOUT_S)
        if not ready:
            failed += [f"{', '.join(shards[k])}: no result within {SHARD_TIMEOUT_S} s" for k in todo.values()]
            break
        k = todo.pop(ready[0])
        try:
            kind, payload = ray.get(ready[0])
        except Exception as exc:   # noqa: BLE001 - any Ray or worker failure, after its retries
            kind, payload = "error", f"{type(exc).__name__}: {str(exc).strip().splitlines()[-1][:300]}"
        if kind == "ok":
            _unpack(payload, dirs[k])
        else:
            failed.append(f"{', '.join(shards[k])}: {payload}" + ("" if kind == "user_error" else
                          f" (after {retries + 1} tries)"))
        bar.update()
    bar.close()
    return failed


def _layout(cache: Path, demos: list[str], size: int) -> list[list[str]]:
    """The demos cut into shards of `size`; a resumed build keeps the cut its cache was made with
    (an automatic size depends on the cluster, and the finished shards are folders by index)."""
    path = cache / "shards.json"
    if path.is_file():
        return json.loads(path.read_text())
    shards = [demos[i:i + size] for i in range(0, len(demos), size)]
    path.write_text(json.dumps(shards, indent=1))
    return shards


def _stat_array(value, feature: dict, stat: str):
    """An episode's stat as lerobot's writer holds it: parquet gives an image feature's (C, 1, 1)
    back as nested object arrays (as lerobot's dataset_tools also undoes)."""
    import numpy as np

    if isinstance(value, np.ndarray) and value.dtype == object:
        value = np.array([np.asarray(v).ravel()[0] for v in value], dtype=np.float64)
    value = np.asarray(value)
    if feature["dtype"] in ("image", "video") and stat != "count":
        value = value.reshape(-1, 1, 1)
    return value


def restat(root: Path) -> None:
    """meta/stats.json again from the merged episodes' own stats, in episode order, as lerobot's
    writer aggregates them.  lerobot 0.6.1's aggregate_datasets shifts each episode's stats of
    index, episode_index and task_index but aggregates the dataset's from the sources' unshifted
    ones (the merged `index` would end at a shard's length)."""
    import glob

    import pandas as pd
    from lerobot.datasets.compute_stats import aggregate_stats
    from lerobot.datasets.io_utils import write_stats

    features = json.loads((root / "meta" / "info.json").read_text())["features"]
    files = sorted(glob.glob(str(root / "meta" / "episodes" / "*" / "*.parquet")))
    episodes = pd.concat([pd.read_parquet(f) for f in files]).sort_values("episode_index")
    stats = None
    for _, row in episodes.iterrows():
        ep: dict = {}
        for col, value in row.items():
            if col.startswith("stats/"):
                _, name, stat = col.split("/")
                ep.setdefault(name, {})[stat] = _stat_array(value, features[name], stat)
        stats = ep if stats is None else aggregate_stats([stats, ep])
    write_stats(stats, root)


@contextlib.contextmanager
def no_bars(off: bool):
    """lerobot's own tqdm bars of the aggregation ("Copy data and videos"), off with ours."""
    import functools
    import types

    import lerobot.datasets.aggregate as agg

    before = agg.tqdm
    if off:
        agg.tqdm = types.SimpleNamespace(tqdm=functools.partial(before.tqdm, disable=True))
    try:
        yield
    finally:
        agg.tqdm = before


def aggregate(roots: list[Path], repo_ids: list[str], repo_id: str, out: Path, progress: bool) -> None:
    """lerobot's aggregate_datasets of `roots` into `out` (the Hub off, FFmpeg's notices and,
    with `progress` off, lerobot's bars quiet), then meta/stats.json again (`restat`)."""
    import av
    from lerobot.datasets.aggregate import aggregate_datasets

    from lfd.datasets.local import hub_offline
    from lfd.datasets.remux import check_same_streams, settle_copied_info

    check_same_streams(roots)
    av.logging.set_libav_level(av.logging.ERROR)   # not FFmpeg's "moving the moov atom" per file
    with hub_offline(), no_bars(not progress):
        aggregate_datasets(repo_ids, repo_id, roots=roots, aggr_root=out)
    restat(out)
    settle_copied_info(out)


def _merge(dirs: list[Path], out: Path, plan: dict, sources, shards_of: int, progress: bool, **extra) -> dict:
    """The shards through lerobot's aggregate_datasets, then lfd's own metadata, as the local build."""
    from lfd.datasets.local import check_local

    for d in dirs:
        check_local(d)
    tmp = partial_path(out)
    aggregate(dirs, [plan["repo_id"]] * len(dirs), plan["repo_id"], tmp, progress)
    report = []
    for d in dirs:
        for row in json.loads((d / BUILD_FILE).read_text())["report"]:
            report.append({**row, "episode_index": len(report)})
    return publish_build(tmp, out, plan, sources, report,
                         executor={"kind": "ray", "shards": len(dirs), "demos_per_shard": shards_of}, **extra)


def build_on_ray(demos: list[str | Path], out: str | Path, repo_id: str, task: str | None = None,
                 resume: bool = False, opts: ExtractOptions | None = None, progress: bool = True,
                 video_codec: str = "copy", address: str | None = None, workers: int = 2,
                 shard_size: int | None = None, retries: int = 2) -> dict:
    """`build_dataset`'s dataset, built on Ray (see the module's docstring); returns its summary."""
    if not demos:
        raise LfdUserError("no inputs; pass demo folders or videos")
    out, opts = Path(out), opts or ExtractOptions()
    demos = [str(d) for d in demos]
    plan = build_plan([Path(d) for d in demos], repo_id, task, opts, video_codec)
    if check_out(out, plan):
        return json.loads((out / BUILD_FILE).read_text())
    shutdown = connect(address, workers)
    try:
        ray = _ray()
        probe = ray.remote(num_cpus=1)(_probe)
        opened = ray.get([probe.remote(d) for d in demos])
        bad = [why for _, why in opened if why]
        if bad:
            more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
            raise LfdUserError(f"{bad[0]}{more}; demos must be on a path every Ray node sees (or file:// URLs of one)")
        sources = [s for s, _ in opened]
        check_sources(sources)
        codec, why = resolve_codec(sources, video_codec)   # one for all shards: their videos are concatenated
        cache = build_cache(out, plan, resume)
        shards = _layout(cache, demos, shard_size or auto_shard_size(len(demos), int(ray.cluster_resources().get("CPU", 1))))
        shard_size = len(shards[0])
        dirs = [cache / f"shard_{k:05d}" for k in range(len(shards))]
        job = {"repo_id": repo_id, "task": task, "opts": opts, "video_codec": codec}
        failed = _run_shards(ray, shards, dirs, job, retries, progress)
        if failed:
            more = f"; {len(failed) - 1} more in the log above" if len(failed) > 1 else ""
            for line in failed[1:]:
                print(f"lfd: shard failed: {line}", file=sys.stderr)
            raise LfdUserError(f"{len(failed)} of {len(shards)} shards failed: {failed[0]}{more}; fix them and "
                               f"rerun with --resume (the {len(shards) - len(failed)} built are kept in {cache})")
        summary = _merge(dirs, out, plan, sources, shard_size, progress, rgb_codec=codec, rgb_not_copied=why)
    finally:
        shutdown()
    shutil.rmtree(cache, ignore_errors=True)
    return summary
