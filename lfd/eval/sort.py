"""Brick-sorting trials of seed 004 (Table I): the Panda sorts the bricks of a settled scene into
the bins of their colour or length, perceiving the table again after every action.

    from lfd.eval.sort import run_trial
    row = run_trial("cluttered", "ours", "colour", seed=1000)
    row["failed_grasps"], row["total_failures"], row["sorted"]

Methods: `naive` picks and places every brick it sees, whatever its region's state (the seed's
baseline); `ours` picks the graspable bricks first (no close neighbour and one layer high; a
known length; room for both fingers), those of uncluttered regions before the others, and
otherwise tumbles a piled region (along the smaller extent, then the other axis, then a spread)
or spreads another, then perceives again (`_choose` has the rules that stop it pushing forever;
a brick lying on top of others waits for the tumbles: top-down grasps of such bricks, often
tilted on the layer below, were 5 of the 19 failures on dev piles).  A second pick at a place starts from the next
grasp place (`grasp_pose`'s `first`), and where every brick left was given up a spread moves
them, so they are tried again (MAX_LOOSEN at a place).
After every action the robot waits, still, until the bricks rest (at most SETTLE_S).  Both
methods use the same pick and place (`lfd.policies.sort_primitives.pick_place`); `naive` closes
the fingers at a brick's seen centre, `ours` where they have room (`grasp_pose`), a long brick
at one of its end 2x2 sections (two same-colour bricks seen as one then come apart, one at a
time).  Neither tries a brick out of the arm's reach or one tried twice where it still lies (the
robot's `_Memory` of what it saw).  The policy sees one RGB-D frame per step from the head
camera (the depth noise model applied) through the calibrated camera; the counts come from the
simulator's truth (evaluation only):

- failed grasp: a pick after which no brick reached a bin;
- double grasp: a pick that put two or more bricks in the bins (same / different colour);
- failed pickup: a brick never sorted: out of the arm's reach, fallen off the table, or given up;
- total failures = failed grasps + double grasps + failed pickups (the seed's sum: a double grasp
  of one colour is harmless when sorting by colour but a failure when sorting by length);
- sorted: bricks in the bin of their class at the end (of the scene's bricks);
- occupancy density: bricks per m^2 of the minimal bounding box of all bricks at the start.
Grasps hold by the fingers' contact and friction alone (no weld).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from lfd.sim.bricks import BINS, SORT_KEYS

MAX_ACTIONS_PER_BRICK = 3
SETTLE_S = 1.0           # the longest the robot waits after an action for the bricks to rest
MAX_TRIES = 2            # picks at one place before the robot gives up on a brick still seen there
MAX_PUSHES = 5           # spreads or tumbles of one region before its bricks are picked as seen
MAX_LOOSEN = 2           # spreads at a place where every brick left was given up (then they are tried again)
MAX_STREAK = 10          # spreads or tumbles in a row (anywhere) before the next brick is picked as seen


class _Trial:
    def __init__(self, level: str, seed: int, n_bricks: int, calibration, noise) -> None:
        from lfd.policies.arm import ArmKinematics
        from lfd.sim.bricks import GRIP_KP, GRIP_KV, ROBOT_BASE, make_sort_scene
        from lfd.sim.panda import PandaController
        from lfd.sim.render import CameraRenderer

        self.scene = make_sort_scene(level, seed, n_bricks)
        self.m, self.d = self.scene.model, self.scene.data
        self.ctl, self.arm = PandaController(self.m, self.d, grip_kp=GRIP_KP, grip_kv=GRIP_KV), ArmKinematics(ROBOT_BASE)
        cam = self.scene.camera
        self.renderer = CameraRenderer(self.m, "head", cam.width, cam.height)
        self.cal, self.noise, self.seed, self.frame = calibration, noise, seed, 0
        self.ids = {b.name: self.m.body(b.name).id for b in self.scene.bricks}
        self.drops = Counter()       # the robot's own count of what it has put in each bin (its drop spot)
        self.record = None           # a lfd.eval.sort_record.SortRecorder

    def observe(self):
        from lfd.perception.bricks import perceive_bricks

        rgb = self.renderer.rgb(self.d)
        depth = self.noise.apply(self.renderer.depth(self.d), rgb, fx=self.scene.camera.K[0, 0],
                                 rng=np.random.default_rng([self.seed, 11, self.frame]))
        self.frame += 1
        return perceive_bricks(rgb, depth, self.cal.K, self.cal.world_from_camera)

    def in_bins(self) -> dict[str, str]:
        """Truth: brick name -> the bin it lies in (inside its walls, on its floor or on other bricks
        there, below the height of a brick held over it)."""
        from lfd.sim.bricks import BIN_WALL, TABLE_HEIGHT

        out = {}
        for name, i in self.ids.items():
            p = self.d.xpos[i]
            b = _bin_at(p, margin=0.0)
            if b is not None and p[2] < TABLE_HEIGHT + BIN_WALL[1] + 0.04:
                out[name] = b
        return out

    def run(self, waypoints) -> bool:
        """Execute a primitive, then hold still until the bricks have come to rest (at most SETTLE_S)."""
        from lfd.policies.sort_primitives import run_waypoints
        from lfd.sim.bricks import settle

        rec = self.record
        ok = run_waypoints(self.arm, self.ctl, self.m, self.d, waypoints, on_step=None if rec is None else rec.step)
        hold = None if rec is None else (lambda: rec.step(self.ctl.q, self.d.ctrl[self.ctl.grip_act] / 255.0))
        settle(self.m, self.d, list(self.ids.values()), max_s=self.d.time + SETTLE_S, on_step=hold)
        return ok


def _bin_for(brick, key: str) -> str:
    if key == "colour":
        return SORT_KEYS["colour"].get(brick.colour, "bin_a")
    from lfd.perception.bricks import BRICK_LENGTHS

    studs = brick.studs or min(BRICK_LENGTHS, key=lambda s: abs(BRICK_LENGTHS[s] - brick.size[0]))
    return SORT_KEYS["length"][studs]


def _bin_at(xy, margin: float = 0.02) -> str | None:
    """The bin a point lies over, within `margin` of its walls (the bins stand at known places, as
    in the seed); None over none.  The last such bin, where margins overlap."""
    from lfd.sim.bricks import BIN_HALF

    over = [b for b, (x, y) in BINS.items() if abs(xy[0] - x) < BIN_HALF[0] + margin and abs(xy[1] - y) < BIN_HALF[1] + margin]
    return over[-1] if over else None


def _on_table(seen):
    """The perceived scene without what lies in the bins (sorted bricks stay in view)."""
    keep = [k for k, b in enumerate(seen.bricks) if _bin_at(b.centre[:2]) is None]
    index = {k: i for i, k in enumerate(keep)}
    seen.bricks = [seen.bricks[k] for k in keep]
    regions = []
    for r in seen.regions:
        r.bricks = [index[k] for k in r.bricks if k in index]
        if r.bricks:
            for k in r.bricks:
                seen.bricks[k].region = len(regions)
            regions.append(r)
    seen.regions = regions
    return seen


class _Memory:
    """The robot's own record of where it has acted, from what it saw (never the truth): picks
    tried at a place (within TOL) and pushes (spreads, tumbles) at a region's centre."""

    TOL = 0.025          # m: two bricks side by side are 32 mm apart or more; a brick tried again drifts less

    def __init__(self) -> None:
        self.places: list[list] = []        # [xy, picks, pushes, spreads of bricks given up there]
        self.streak = 0                      # pushes since the last pick

    def _at(self, xy, new: bool = False) -> list:
        xy = np.asarray(xy[:2], float)
        for e in self.places:
            if np.linalg.norm(e[0] - xy) < self.TOL:
                return e
        if new:
            self.places.append([xy, 0, 0, 0])
            return self.places[-1]
        return [xy, 0, 0, 0]

    def picks(self, xy) -> int:
        return self._at(xy)[1]

    def pushes(self, xy) -> int:
        return self._at(xy)[2]

    def loosen(self, xy) -> bool:
        """Whether bricks given up at xy get a spread (MAX_LOOSEN at a place), counted here."""
        e = self._at(xy, new=True)
        e[3] += 1
        return e[3] <= MAX_LOOSEN

    def add(self, xy, picks: int = 0, pushes: int = 0) -> None:
        e = self._at(xy, new=True)
        e[1] += picks
        e[2] += pushes
        self.streak = self.streak + pushes if not picks else 0


def _grasps(seen, method: str, memory: _Memory) -> dict:
    """Per seen brick the (yaw, along) to grasp it at (`grasp_pose`), None where the fingers have no
    room (`ours`); `naive` grasps each as seen, at its centre across its short side."""
    from lfd.policies.sort_primitives import grasp_pose
    from lfd.sim.bricks import TABLE_HEIGHT

    if method == "naive":
        return {k: (b.yaw, 0.0) for k, b in enumerate(seen.bricks)}
    owner = np.full(len(seen.points), -1)
    for k, b in enumerate(seen.bricks):
        owner[b.points] = k
    return {k: grasp_pose(b, seen.points[(owner >= 0) & (owner != k)], TABLE_HEIGHT, first=memory.picks(b.centre))
            for k, b in enumerate(seen.bricks)}


def _choose(seen, method: str, memory: _Memory, grasps: dict) -> tuple[str, object]:
    """The next action: ("pick", brick) | ("spread", region) | ("tumble", region) | ("none", None).
    Never a brick out of the arm's reach or one tried MAX_TRIES times where it still lies.  `naive`
    picks the first seen.  `ours` picks a graspable brick (a known length, room for both fingers:
    `grasps[k]` not None; and no close neighbour and one layer high), those of uncluttered regions
    first; else tumbles a piled region or spreads another that holds bricks it cannot grasp; it
    picks as seen in a region of one brick of a known length, after MAX_PUSHES at one region, or
    after MAX_STREAK pushes in a row: a brick with room for the fingers and a known length first,
    then the highest.  Where every brick left was given up, it spreads their region (MAX_LOOSEN
    times at a place) before it stops."""
    from lfd.perception.bricks import PILED_HEIGHT
    from lfd.policies.sort_primitives import in_workspace

    ok = [k for k, b in enumerate(seen.bricks) if memory.picks(b.centre) < MAX_TRIES and in_workspace(b.centre[:2])]
    if method == "naive" or not seen.regions:
        return ("pick", seen.bricks[ok[0]]) if ok else ("none", None)
    order = ("uncluttered", "cluttered", "piled")
    state = {k: seen.regions[seen.bricks[k].region].state if seen.bricks[k].region >= 0 else "uncluttered" for k in ok}
    def free(b, k) -> bool:      # flat or on its side, with no close neighbour
        return grasps[k] is not None and bool(b.studs) and b.neighbours == 0 and b.top < PILED_HEIGHT

    free_ks = [k for k in ok if free(seen.bricks[k], k)]
    if free_ks:
        return "pick", seen.bricks[min(free_ks, key=lambda k: order.index(state[k]))]
    for r, region in sorted(enumerate(seen.regions), key=lambda e: -order.index(e[1].state)):
        members = [k for k in ok if seen.bricks[k].region == r]
        if not members:
            continue
        alone = len(region.bricks) == 1 and seen.bricks[members[0]].studs   # on its side, or tilted: no push helps
        if alone or memory.pushes(region.box[0]) >= MAX_PUSHES or memory.streak >= MAX_STREAK:
            k = max(members, key=lambda k: (grasps[k] is not None and bool(seen.bricks[k].studs), seen.bricks[k].top))
            return "pick", seen.bricks[k]
        return ("tumble" if region.state == "piled" else "spread"), region
    if ok:
        return "pick", seen.bricks[ok[0]]
    for b in seen.bricks:        # given up where they lie: a spread moves them, and they are tried again
        if b.region >= 0 and in_workspace(b.centre[:2]) and memory.loosen(b.centre):
            return "spread", seen.regions[b.region]
    return "none", None


def _act(trial: _Trial, action: str, target, seen, key: str, counts: Counter, grasps: dict) -> bool:
    """Execute one primitive; False when the arm could not reach it."""
    from lfd.policies.sort_primitives import bin_spot, grasp_width, pick_place, spread, tumble
    from lfd.sim.bricks import TABLE_HEIGHT

    if action == "pick":
        b = _bin_for(target, key)
        k = next(i for i, seen_brick in enumerate(seen.bricks) if seen_brick is target)
        yaw, along = grasps.get(k) or (None, 0.0)       # None: picked as seen, though the fingers lack room
        wps = pick_place(target, bin_spot(BINS[b], trial.drops[b]), TABLE_HEIGHT, start=trial.ctl.tcp()[0], yaw=yaw,
                         open_grip=trial.ctl.grip_for(grasp_width(target)), along=along)
        ok = trial.run(wps)
        trial.drops[b] += ok
        return ok
    counts[action + "s"] += 1
    blocked = {k for k in target.bricks if grasps.get(k) is None}
    if action == "spread":
        return trial.run(spread(target, seen.bricks, TABLE_HEIGHT, prefer=blocked, points=seen.points))
    for axis in (None, "y", "x"):          # the smaller extent first, then the other axis, then a spread
        if trial.run(tumble(target, seen.bricks, TABLE_HEIGHT, axis=axis)):
            return True
    return trial.run(spread(target, seen.bricks, TABLE_HEIGHT, prefer=blocked, points=seen.points))


def _score_pick(trial: _Trial, before: dict, counts: Counter) -> bool:
    """Count the pick's outcome from the truth; False when it was a failed grasp."""
    after = trial.in_bins()
    new = [n for n in after if n not in before]
    colours = {b.name: b.colour for b in trial.scene.bricks}
    if not new:
        counts["failed_grasps"] += 1
    elif len(new) > 1:
        counts["double_same" if len({colours[n] for n in new}) == 1 else "double_different"] += 1
    return bool(new)


STATE_COLOURS = {"uncluttered": (60, 200, 90), "cluttered": (240, 160, 30), "piled": (220, 50, 50)}


def _log_step(rec, k: int, seen, action: str, target) -> None:
    """One perception and the action it led to: the brick points coloured by their region's state,
    each brick's top-face centre with its colour, length class and state, the primitive."""
    if rec is None:
        return
    rr, r = rec.rr, rec.rec
    r.set_time("action", sequence=k)
    state_of = np.full(len(seen.points), "", dtype=object)
    for reg in seen.regions:
        for b in reg.bricks:
            state_of[seen.bricks[b].points] = reg.state
    colours = np.array([STATE_COLOURS.get(st, (150, 150, 150)) for st in state_of], np.uint8).reshape(-1, 3)
    r.log("world/bricks/points", rr.Points3D(seen.points, colors=colours, radii=0.0015))
    labels = [f"{b.colour} 2x{b.studs or '?'} {seen.regions[b.region].state if b.region >= 0 else ''}" for b in seen.bricks]
    r.log("world/bricks/centres", rr.Points3D([b.centre for b in seen.bricks], radii=0.004, labels=labels))
    what = action if action in ("none",) else (f"pick {target.colour} 2x{target.studs or '?'} at "
                                               f"{np.round(target.centre[:2], 3).tolist()}" if action == "pick"
                                               else f"{action} a {target.state} region of {len(target.bricks)} bricks")
    r.log("action", rr.TextLog(what))


def density(trial: _Trial) -> float:
    import cv2

    from lfd.sim.bricks import brick_corners

    pts = np.concatenate([brick_corners(trial.d.xpos[trial.ids[b.name]][:2], b.yaw, b.length)
                          for b in trial.scene.bricks]).astype(np.float32)
    (_, _), (w, h), _ = cv2.minAreaRect(pts)
    return len(trial.scene.bricks) / float(w * h)


def _row(trial: _Trial, level: str, method: str, key: str, seed: int, counts: Counter, occupancy: float,
         sim_s: float) -> dict:
    """The trial's Table I counts, from the simulator's truth at its end."""
    from lfd.sim.bricks import TABLE_HEIGHT

    final = trial.in_bins()
    truth = {b.name: b for b in trial.scene.bricks}
    right = sum(final.get(n) == SORT_KEYS[key][b.colour if key == "colour" else b.studs] for n, b in truth.items())
    fallen = sum(trial.d.xpos[i][2] < TABLE_HEIGHT - 0.05 for i in trial.ids.values())
    row = {"level": level, "method": method, "by": key, "seed": seed, "bricks": len(truth),
           "failed_grasps": counts["failed_grasps"], "double_same": counts["double_same"],
           "double_different": counts["double_different"], "failed_pickups": len(truth) - len(final),
           "fallen": int(fallen), "sorted": int(right), "wrong_bin": len(final) - int(right), "picks": counts["picks"],
           "spreads": counts["spreads"], "tumbles": counts["tumbles"], "density": round(occupancy, 1),
           "sim_s": round(sim_s, 2)}
    row["total_failures"] = row["failed_grasps"] + row["double_same"] + row["double_different"] + row["failed_pickups"]
    row["sim_s_per_brick"] = round(row["sim_s"] / max(len(final), 1), 2)
    return row


def _rerun(rrd: str | None, method: str):
    if rrd is None:
        return None
    from lfd.sim.bricks import TABLE_HEIGHT
    from lfd.viz.recorder import TrialRecorder

    rec = TrialRecorder(rrd, f"lfd-sort-{method}")
    rec.rec.log("world/table", rec.rr.Boxes3D(centers=[[0.45, 0.0, TABLE_HEIGHT - 0.01]], half_sizes=[[0.5, 0.55, 0.01]],
                                              colors=[(130, 128, 122)]), static=True)
    return rec


def run_trial(level: str, method: str, key: str, seed: int, n_bricks: int = 24, calibration=None, noise=None,
              rrd: str | None = None, record=None) -> dict:
    """One trial; returns its Table I counts (see the module's docstring); `rrd`: a rerun recording
    of every perception (points by region state, bricks) and action, and the counts; `record`: a
    `lfd.eval.sort_record.SortRecorder` that gets the trial as one LeRobot episode."""
    from lfd.sim.bricks import HEAD_CAMERA
    from lfd.sim.calibration import calibrate_sensor
    from lfd.sim.depth_noise import load_depth_noise

    trial = _Trial(level, seed, n_bricks, calibration or calibrate_sensor(HEAD_CAMERA), noise or load_depth_noise("default"))
    counts, memory, t0 = Counter(), _Memory(), trial.d.time
    occupancy, rec = density(trial), _rerun(rrd, method)
    if record is not None:
        trial.record = record
        record.begin(trial, f"sort the bricks by {key} into their bins")
    for k in range(MAX_ACTIONS_PER_BRICK * n_bricks):
        seen = _on_table(trial.observe())
        grasps = _grasps(seen, method, memory)
        action, target = _choose(seen, method, memory, grasps)
        _log_step(rec, k, seen, action, target)
        if action == "none":
            break
        before = trial.in_bins()
        reached = _act(trial, action, target, seen, key, counts, grasps)
        if action != "pick":
            memory.add(target.box[0], pushes=1)
            continue
        memory.add(target.centre, picks=1 if reached else MAX_TRIES)    # unplannable: never tried again
        if reached:
            counts["picks"] += 1
            _score_pick(trial, before, counts)
    row = _row(trial, level, method, key, seed, counts, occupancy, trial.d.time - t0)
    trial.renderer.close()
    if rec is not None:
        rec.close(row)
    if record is not None:
        record.end(row)
    return row


SEED_TABLE_I = {"uncluttered": {"naive": 13, "ours": 1}, "cluttered": {"naive": 15, "ours": 4},
                "piled": {"naive": 13, "ours": 2}}   # failures of 24
COLUMNS = ("failed_grasps", "double_same", "double_different", "failed_pickups", "total_failures", "sorted",
           "wrong_bin", "spreads", "tumbles", "density", "sim_s_per_brick")


def _run_job(args: tuple) -> dict:
    return run_trial(*args)


def _in_processes(jobs: list[tuple], workers: int, progress: bool) -> list[dict]:
    """`run_trial` of each job in `workers` spawned processes (each trial depends on its seed
    alone: the rows are those of one process), in the jobs' order."""
    import concurrent.futures as cf
    import multiprocessing as mp

    from tqdm import tqdm

    rows: dict[int, dict] = {}
    with cf.ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool, \
            tqdm(total=len(jobs), desc=f"trials ({workers} workers)", disable=not progress) as bar:
        futures = {pool.submit(_run_job, job): i for i, job in enumerate(jobs)}
        for f in cf.as_completed(futures):
            rows[futures[f]] = f.result()
            bar.update()
    return [rows[i] for i in range(len(jobs))]


def run_trials(levels, methods, keys, trials: int, seed: int, n_bricks: int = 24, progress: bool = True,
               rerun_dir: str | None = None, record_root: str | None = None, workers: int = 1) -> list[dict]:
    """Every (level, method, key) over seeds seed..seed+trials-1: the same scenes for both methods;
    with `rerun_dir` one sort_<level>_<method>_<key>_<seed>.rrd per trial; with `record_root` the
    trials as a LeRobot dataset there (`lfd.eval.sort_record`; one process); `workers` > 1 runs
    the trials in that many processes (the same rows)."""
    from tqdm import tqdm

    from lfd.errors import LfdUserError
    from lfd.sim.bricks import HEAD_CAMERA
    from lfd.sim.calibration import calibrate_sensor
    from lfd.sim.depth_noise import load_depth_noise

    jobs = [(lv, m, k, seed + i) for lv in levels for k in keys for m in methods for i in range(trials)]
    if workers > 1 and record_root is not None:
        raise LfdUserError("--record writes one dataset from one process: drop --workers (or --record)")
    cal, noise = calibrate_sensor(HEAD_CAMERA), load_depth_noise("default")
    def rrd(lv, m, k, s):
        return None if rerun_dir is None else str(Path(rerun_dir) / f"sort_{lv}_{m}_{k}_{s}.rrd")

    if workers > 1 and len(jobs) > 1:
        return _in_processes([(lv, m, k, s, n_bricks, cal, noise, rrd(lv, m, k, s)) for lv, m, k, s in jobs],
                             workers, progress)
    record = None
    if record_root is not None:
        from lfd.eval.sort_record import SortRecorder

        record = SortRecorder(record_root)
    try:
        rows = [run_trial(lv, m, k, s, n_bricks, cal, noise, rrd(lv, m, k, s), record)
                for lv, m, k, s in tqdm(jobs, desc="trials", disable=not progress)]
    except BaseException:
        if record is not None:       # nothing half-written: the partial dataset goes
            record.discard()
        raise
    if record is not None:
        record.close()
    return rows


def markdown(rows: list[dict]) -> str:
    """Means per (scene, key, method) beside the seed's Table I."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["level"], r["by"], r["method"]), []).append(r)
    head = "| scene | by | method | trials | " + " | ".join(COLUMNS) + " | seed's Table I failures |"
    lines = [head, "|" + "---|" * (len(COLUMNS) + 5)]
    for (level, key, method), rs in groups.items():
        means = [np.mean([r[c] for r in rs]) for c in COLUMNS]
        paper = SEED_TABLE_I.get(level, {}).get(method, "")
        lines.append(f"| {level} | {key} | {method} | {len(rs)} | " + " | ".join(f"{v:.1f}" for v in means)
                     + f" | {paper} |")
    lines += ["", "Means over the trials (failures and bricks of 24; `wrong_bin`: bricks in another class's bin, not "
              "in the seed's sum).  The seed's numbers are single PR2 runs (naive 13 / 15 / 13, ours 1 / 4 / 2 failures)."]
    return "\n".join(lines)
