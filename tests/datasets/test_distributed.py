"""`lfd dataset build --executor ray` on a local Ray cluster started here (`ray.init(num_cpus=2)`):
the same dataset as the local build, a failed shard reported and resumed, a worker killed
mid-shard recovered, a demo no worker can read named before any shard runs."""

from __future__ import annotations

import json
import os
import shutil
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from lfd.cli.main import main
from tests.datasets.conftest import parquet_hash, video_hashes

ray = pytest.importorskip("ray")
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cluster():
    """A local two-CPU cluster for the module; the CLI uses the connection this process holds."""
    from lfd.datasets.distributed import connect

    shutdown = connect(None, 2)
    yield
    shutdown()


def _kill_first_shard_worker(killed: list, limit_s: float = 120) -> None:
    """SIGKILL the first Ray worker seen running a shard (its title is ray::_build_shard), a
    moment after it started: a node losing a worker mid-shard."""
    end = time.monotonic() + limit_s
    while time.monotonic() < end:
        for proc in Path("/proc").glob("[0-9]*"):
            try:
                title = (proc / "cmdline").read_bytes().split(b"\0")[0]
            except OSError:
                continue
            if title.startswith(b"ray::_build_shard"):
                time.sleep(0.5)
                os.kill(int(proc.name), signal.SIGKILL)
                killed.append(int(proc.name))
                return
        time.sleep(0.05)


def _same_dataset(a: Path, b: Path) -> None:
    import av

    assert parquet_hash(a) == parquet_hash(b)
    assert video_hashes(a) == video_hashes(b)    # lerobot's aggregation concatenates the shards' files as its writer does
    for mp4 in sorted(a.glob("videos/**/*.mp4")):  # and so frame for frame
        frames = [[f.to_ndarray() for f in av.open(str(root / mp4.relative_to(a))).decode(video=0)] for root in (a, b)]
        assert len(frames[0]) == len(frames[1]) and all(np.array_equal(x, y) for x, y in zip(*frames))
    for name in ("meta/lfd_calibration.json", "meta/lfd_quality.json", "meta/info.json", "meta/tasks.parquet"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    sa, sb = (json.loads((r / "meta" / "stats.json").read_text()) for r in (a, b))
    assert sa.keys() == sb.keys()
    for key in sa:   # std differs in the 9th digit: the writer's episode stats in memory, the merge's from parquet
        for stat in sa[key]:
            np.testing.assert_allclose(sa[key][stat], sb[key][stat], rtol=1e-7, atol=1e-12, err_msg=f"{key} {stat}")


def _build(demos, out, *extra) -> int:
    return main(["dataset", "build", *map(str, demos), "--out", str(out), "--repo-id", "t/pour", "--no-hands",
                 "--executor", "ray", *extra])


def test_ray_build_equals_local_and_recovers_failed_and_killed_shards(built, small_demos, cluster, tmp_path, capsys):
    local, _ = built
    demos = [tmp_path / d.name for d in small_demos]
    for src, dst in zip(small_demos, demos):
        shutil.copytree(src, dst)
    png = sorted((demos[1] / "depth").glob("*.png"))[20]
    good = png.read_bytes()
    png.write_bytes(good[:100])                           # damaged mid-demo: the probe passes, the shard fails
    out = tmp_path / "ray_ds"
    assert _build(demos, out) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    err = err.strip().splitlines()[-1]                    # after the progress bar: one line
    assert "1 of 3 shards failed" in err and str(demos[1]) in err and png.name in err
    assert "--resume" in err and not out.exists()         # nothing half-written at --out
    cache = tmp_path / "ray_ds.lfd-build"
    assert sorted(p.name for p in cache.glob("shard_*")) == ["shard_00000", "shard_00002"]

    png.write_bytes(good)                                 # fixed; the resumed run builds shard 1 only
    killed: list[int] = []
    killer = threading.Thread(target=_kill_first_shard_worker, args=(killed,))
    killer.start()
    assert _build([f"file://{d}" for d in demos], out, "--resume") == 0
    killer.join()
    assert len(killed) == 1                               # its worker died mid-shard; Ray ran the shard again
    assert not cache.exists()
    summary = json.loads((out / "meta" / "lfd_build.json").read_text())
    assert summary["executor"] == {"kind": "ray", "shards": 3, "demos_per_shard": 1}
    local_copy = tmp_path / "local_same_inputs"           # the local build's report names its inputs' paths
    shutil.copytree(local, local_copy)
    report = json.loads((local_copy / "meta" / "lfd_quality.json").read_text())
    for row, d in zip(report, demos):
        row["source"] = str(d)
    (local_copy / "meta" / "lfd_quality.json").write_text(json.dumps(report, indent=1) + "\n")
    _same_dataset(local_copy, out)


def test_a_demo_no_worker_can_read_is_named_before_any_shard(cluster, small_demos, tmp_path, capsys):
    out = tmp_path / "ds"
    missing = tmp_path / "elsewhere" / "seed9"
    assert _build([small_demos[0], missing], out) == 2
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err and err.count("\n") == 0 and str(missing) in err and "Ray worker at" in err and "every Ray node" in err
    assert not out.exists() and not (tmp_path / "ds.lfd-build").exists()


def test_an_address_where_no_ray_head_answers_is_one_line(small_demos, tmp_path, capsys):
    out = tmp_path / "ds"
    assert _build(small_demos[:1], out, "--address", "127.0.0.1:1") == 2   # a port nothing listens on
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err and err.count("\n") == 0 and "--address 127.0.0.1:1: no Ray head answers" in err
    assert "ray start --head" in err and not out.exists()
