"""One trial runner for every task: seeding, stepping, timing, typed trial rows, failure reasons,
and one rerun recording per trial.

    from lfd.eval.runner import Episode, run_trials
    from lfd.policies import PolicyOptions
    trials = run_trials("pour", "replay", [Episode(0), Episode(1)], PolicyOptions(datasets=(ds,)),
                        env_kwargs={"width": 320, "height": 240}, rerun_dir="outputs/rrd")
    trials[0].success, trials[0].reason, trials[0].metrics

A task plugs in with a small module of hooks (`TaskHooks`, registered in TASKS: lfd.eval.pour,
lfd.eval.pick): a `Meter` that reads the environment's `info` (the simulator's truth, for
measurement only) step by step and, at the end, says success, the failure reason and the task's
metrics.  The policy sees only observations; its `report()` may explain a failure, never decide
success.  A trial ends when the policy is done (`act` returns None) or the env truncates.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from lfd.registry import Registry


@dataclass(frozen=True)
class Episode:
    """One trial to run: the env's seed, its reset options, a name for its files."""
    seed: int
    options: dict = field(default_factory=dict)
    name: str = ""

    @property
    def stem(self) -> str:
        return self.name or f"{self.seed}"


@dataclass
class Trial:
    """One trial's row: what every task has, then the task's own metrics and the policy's report."""
    task: str
    policy: str
    seed: int
    success: bool
    reason: str
    steps: int
    cpu_s: float
    metrics: Any                     # the task's metrics dataclass
    report: Any = None               # the policy's own account (its report dataclass)
    options: dict = field(default_factory=dict)
    rrd: str | None = None

    def row(self) -> dict:
        """A flat JSON row: the common fields, the metrics' fields, the report's fields (prefixed
        `policy_` where a name is taken)."""
        out = {k: getattr(self, k) for k in ("task", "policy", "seed", "success", "reason", "steps", "cpu_s", "rrd")}
        out.update(self.options)
        out.update(_fields(self.metrics))
        for k, v in _fields(self.report).items():
            out[k if k not in out else f"policy_{k}"] = v
        return out


def _fields(obj) -> dict:
    """A dataclass's fields as JSON-able values, leaving out those marked `metadata={"row": False}`."""
    if obj is None:
        return {}
    if not dataclasses.is_dataclass(obj):
        return dict(obj)
    out = {}
    for f in dataclasses.fields(obj):
        if f.metadata.get("row", True):
            v = getattr(obj, f.name)
            out[f.name] = v.tolist() if isinstance(v, np.ndarray) else v
    return out


class Meter(Protocol):
    def step(self, info: dict, obs: dict) -> None: ...

    def finish(self, info: dict, report) -> tuple[bool, str, Any]: ...   # success, reason, metrics

    def log(self, info: dict) -> tuple[dict[str, float], dict[str, np.ndarray]]: ...   # scalars, points


class Collector(Protocol):
    """Sees a trial's steps as they happen (a rollout dataset's episode buffer)."""

    def begin(self, task: str, obs: dict) -> None: ...

    def step(self, obs: dict, action: np.ndarray) -> None: ...


@dataclass(frozen=True)
class TaskHooks:
    """A task's part of the runner: its meter and how often to log a step to rerun (~10 Hz)."""
    name: str
    meter: Callable[..., Meter]         # built from the reset's info (and the run's meter_kwargs)
    log_every: int = 3


TASKS: Registry[TaskHooks] = Registry("task")


def run_trial(env, policy, name: str, episode: Episode, hooks: TaskHooks, rrd: Path | None = None,
              meter_kwargs: dict | None = None, collect: Collector | None = None) -> Trial:
    """One seeded trial on `env` (a gymnasium env of lfd.envs) with `policy`; `meter_kwargs` go to
    the task's meter (e.g. the pour's demo path, the DTW reference of a policy that reports none);
    `collect` sees the task text and first observation, then each observation with the action
    taken on it (rollout datasets)."""
    t0 = time.process_time()
    obs, info = env.reset(seed=episode.seed, options=dict(episode.options))
    meter = hooks.meter(info, **(meter_kwargs or {}))
    policy.reset(obs, env.unwrapped.task_description)
    if collect is not None:
        collect.begin(env.unwrapped.task_description, obs)
    rec = _recorder(rrd, hooks.name, name, obs, policy)
    k = 0
    while (action := policy.act(obs)) is not None:
        if collect is not None:
            collect.step(obs, action)
        obs, _, terminated, truncated, info = env.step(action)
        meter.step(info, obs)
        if rec is not None and k % hooks.log_every == 0:
            rec.step(k, obs, *meter.log(info), getattr(policy, "phase", ""), _step_marks(policy))
        k += 1
        if terminated or truncated:
            break
    success, reason, metrics = meter.finish(info, policy.report())
    trial = Trial(hooks.name, name, episode.seed, bool(success), reason, k, round(time.process_time() - t0, 2),
                  metrics, policy.report(), dict(episode.options), None if rrd is None else str(rrd))
    if rec is not None:
        rec.close({k: v for k, v in trial.row().items() if isinstance(v, (bool, int, float, str)) or v is None})
    return trial


def _step_marks(policy) -> list:
    """What the policy saw in this step's frame, for a camera on a moving base (none by default)."""
    marks = getattr(policy, "step_marks", None)
    return [] if marks is None else marks()


def _recorder(rrd, task: str, policy: str, obs: dict, p):
    if rrd is None:
        return None
    from lfd.viz.recorder import TrialRecorder

    rec = TrialRecorder(rrd, f"lfd-{task}-{policy}-{Path(rrd).stem}")
    rec.cameras(obs)
    rec.marks(p.marks())
    return rec


def run_trials(task: str, policy: str, episodes: Sequence[Episode], options=None, *, env_kwargs: dict | None = None,
               rerun_dir: str | Path | None = None, progress: bool = False,
               on_trial: Callable[[list[Trial]], None] | None = None, policy_obj=None,
               meter_kwargs: dict | None = None, collect: Collector | None = None,
               camera_every: int | None = None) -> list[Trial]:
    """Every episode with one env and one policy (`policy` a POLICIES name; `policy_obj` an
    already built policy under that name).  `on_trial` gets the rows so far after each trial, so
    a run cut short keeps what it measured."""
    from tqdm import tqdm

    import lfd.envs
    from lfd.policies import make_policy

    hooks = TASKS.get(task)
    env = lfd.envs.make(task, **(env_kwargs or {}))
    trials: list[Trial] = []
    try:
        if policy_obj is None:
            policy_obj = make_policy(policy, env.unwrapped.env_info, options)
        # frames only as often as the policy looks (or as a rollout dataset records them)
        env.unwrapped.camera_every = policy_obj.camera_every if camera_every is None else camera_every
        for ep in tqdm(episodes, desc=f"eval {task} {policy}", disable=not progress):
            rrd = None if rerun_dir is None else Path(rerun_dir) / f"{task}_{policy}_{ep.stem}.rrd"
            trials.append(run_trial(env, policy_obj, policy, ep, hooks, rrd, meter_kwargs, collect))
            if on_trial is not None:
                on_trial(trials)
    finally:
        env.close()
    return trials


def _worker_init(threads: int) -> None:
    import torch

    torch.set_num_threads(threads)


def _run_chunk(args: tuple) -> list[Trial]:
    """One chunk of episodes; with `record` (a RecordSpec and a folder) recorded as the chunk's
    dataset `part_<index>` there (lfd.eval.trial_record), the env rendering every step."""
    task, policy, episodes, options, kwargs, index = args
    kwargs = dict(kwargs)
    record = kwargs.pop("record", None)
    if record is None:
        return run_trials(task, policy, episodes, options, **kwargs)
    from lfd.eval.trial_record import record_chunk

    spec, folder = record
    return record_chunk(spec, Path(folder) / f"part_{index:03d}", lambda collect, keep: run_trials(
        task, policy, episodes, options, collect=collect, on_trial=keep, camera_every=1, **kwargs))


def run_trials_parallel(task: str, policy: str, episodes: Sequence[Episode], options=None, *, workers: int = 2,
                        progress: bool = False, **kwargs) -> list[Trial]:
    """`run_trials` over `workers` processes (spawned, each with its own env and policy, torch
    threads shared out), in chunks of a few episodes; the rows come back in episode order, so the
    page is the one a single process writes (but for cpu_s).  The per-trial hooks (`on_trial`,
    `collect`, `policy_obj`) live in this process, so they take one process; `record` (see
    `_run_chunk`) records each chunk where it runs."""
    import concurrent.futures as cf
    import multiprocessing as mp
    import os

    from tqdm import tqdm

    if workers <= 1 or len(episodes) <= 1:
        return _run_chunk((task, policy, list(episodes), options, {**kwargs, "progress": progress}, 0))
    if any(kwargs.get(k) is not None for k in ("on_trial", "collect", "policy_obj")):
        raise ValueError("on_trial, collect and policy_obj need one process (workers=1)")
    size = max(1, min(5, -(-len(episodes) // workers)))
    chunks = [list(episodes[i:i + size]) for i in range(0, len(episodes), size)]
    threads = max(1, (os.cpu_count() or 1) // workers)
    done: dict[int, list[Trial]] = {}
    with cf.ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=_worker_init,
                                initargs=(threads,)) as pool, \
            tqdm(total=len(episodes), desc=f"eval {task} {policy} ({workers} workers)", disable=not progress) as bar:
        futures = {pool.submit(_run_chunk, (task, policy, c, options, kwargs, i)): i for i, c in enumerate(chunks)}
        for f in cf.as_completed(futures):
            done[futures[f]] = f.result()
            bar.update(len(done[futures[f]]))
    return [t for i in range(len(chunks)) for t in done[i]]
