"""Generate an augmented set from registered objects: images, YOLO labels, grasps, crops, manifest.

    from lfd.augment.config import AugmentConfig
    from lfd.augment.generate import generate
    summary = generate("objects/objects.yaml", "out/set", AugmentConfig(n_train=200, n_test=20), seed=0, workers=2)

Every image draws from its own generator, seeded by (seed, split, index), so the output is the
same whatever the number of worker processes.  The set is written in `.NAME.partial` beside `out`
and renamed when complete; bad input fails before anything is written.  Each finished chunk of
images is recorded there, so `resume=True` (`--resume`) continues an interrupted run with the
same bytes as an uninterrupted one.  Layout and formats:
lfd/augment/__init__.py.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import shutil
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from lfd.augment import writers as W
from lfd.augment.config import AugmentConfig
from lfd.augment.registration import PreparedObjects, Registration, load_registration, prepare_objects
from lfd.errors import LfdUserError
from lfd.fileio import atomic_write, check_out_dir, partial_path, publish
from lfd.geometry.crop import crop_window, square_crop, to_crop

SPLIT_CODE = {"train": 0, "test": 1}
CHUNK = 50          # images per task handed to a worker
FORMAT, VERSION = "lfd.augment", 1


def image_rng(seed: int, split: str, index: int) -> np.random.Generator:
    return np.random.default_rng([seed, SPLIT_CODE[split], index])


def check_room(prep: PreparedObjects, cfg: AugmentConfig) -> None:
    """Every object must fit the workspace region at the smallest scale for some allowed rotation."""
    import cv2

    x0, y0, x1, y1 = prep.region
    rw, rh = x1 - x0, y1 - y0
    for obj in prep.objects:
        hull = cv2.convexHull(np.argwhere(obj.rgba[..., 3] > 0)[:, ::-1].astype(np.float32)).reshape(-1, 2)
        pts = np.concatenate([hull + d for d in ((0, 0), (1, 0), (0, 1), (1, 1))]) * cfg.scale[0]  # pixel corners
        angles = np.radians(np.arange(cfg.rotation_deg[0], cfg.rotation_deg[1] + 1e-9, 1.0))
        fits = False
        for a in angles:
            c, s = math.cos(a), math.sin(a)
            xs, ys = pts[:, 0] * c - pts[:, 1] * s, pts[:, 0] * s + pts[:, 1] * c
            if np.ptp(xs) + 2 <= rw and np.ptp(ys) + 2 <= rh:
                fits = True
                break
        if not fits:
            h, w = obj.rgba.shape[:2]
            raise LfdUserError(f"{prep.registration.source}: object '{obj.name}': no room: its {w}x{h} px mask does "
                               f"not fit the {rw}x{rh} px workspace region at scale {cfg.scale[0]} for any allowed "
                               "rotation; enlarge 'workspace' or lower the scale range")


# --- one image ------------------------------------------------------------------------------------

def _encode(img: np.ndarray, cfg: AugmentConfig, bgr: bool) -> bytes:
    import cv2

    bgr = img if bgr else cv2.cvtColor(img, cv2.COLOR_RGB2BGR)
    if cfg.image_format == "jpg":
        ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, cfg.jpeg_quality])
    else:
        ok, buf = cv2.imencode(".png", bgr, [cv2.IMWRITE_PNG_COMPRESSION, cfg.png_compression])
    return buf.tobytes()


def render_one(prep: PreparedObjects, cfg: AugmentConfig, seed: int, split: str, index: int, root: Path) -> dict:
    """Compose image `index` of `split`, write its image, label and crops under `root`; return its rows.

    `rgb` below holds BGR when `prep.bgr` (the workers' copy); only the encoder cares.
    """
    from lfd.augment.compose import compose_image
    from lfd.perception.grasp import tips_to_grasp

    rgb, instances, skipped = compose_image(prep, cfg, image_rng(seed, split, index))
    h, w = rgb.shape[:2]
    stem = f"{index:06d}"
    (root / "images" / split / f"{stem}.{cfg.image_format}").write_bytes(_encode(rgb, cfg, prep.bgr))
    yolo, grasps, crops = [], [], []
    for inst in instances:
        yolo.append(W.yolo_line(inst.class_id, inst.box, w, h))
        g = tips_to_grasp(inst.tips[0], inst.tips[1])
        grasps.append([stem, inst.name, str(inst.class_id), *map(W.px, g[:3]), W.rad(g[3]),
                       *map(W.px, inst.tips.ravel()), *map(str, inst.box)])
        win = crop_window(inst.box, cfg.crop_margin)
        crop_file = f"{stem}.{cfg.image_format}"
        (root / "crops" / split / inst.name / crop_file).write_bytes(_encode(square_crop(rgb, win, cfg.crop_size), cfg, prep.bgr))
        ct = to_crop(inst.tips, win, cfg.crop_size)
        gc = tips_to_grasp(ct[0], ct[1])
        crops.append((inst.name, [crop_file, stem, *map(W.px, gc[:3]), W.rad(gc[3]), *map(str, win)]))
    (root / "labels" / split / f"{stem}.txt").write_text("".join(line + "\n" for line in yolo))
    return {"grasps": grasps, "crops": crops, "skipped": skipped, "n": len(instances)}


# --- workers --------------------------------------------------------------------------------------

_JOB: tuple | None = None


def _init(job: tuple) -> None:
    import cv2

    global _JOB
    cv2.setNumThreads(1)   # the processes are the parallelism; threads would only contend for the cores
    _JOB = job


def _work(task: tuple[str, int, int]) -> list[dict]:
    prep, cfg, seed, root = _JOB
    split, start, stop = task
    return [render_one(prep, cfg, seed, split, i, root) for i in range(start, stop)]


def _tasks(cfg: AugmentConfig) -> list[tuple[str, int, int]]:
    return [(split, s, min(s + CHUNK, n)) for split, n in cfg.splits.items() for s in range(0, n, CHUNK)]


def _chunk_file(done: Path, task: tuple[str, int, int]) -> Path:
    return done / f"{task[0]}-{task[1]:07d}-{task[2]:07d}.json"


def _run_all(job: tuple, cfg: AugmentConfig, workers: int, progress: bool, done: Path) -> dict[str, list[dict]]:
    """Render every chunk not yet recorded in `done` (one JSON of rows per chunk); all rows, in order."""
    from tqdm import tqdm

    tasks = _tasks(cfg)
    rows_of = {t: json.loads(_chunk_file(done, t).read_text()) for t in tasks if _chunk_file(done, t).is_file()}
    todo = [t for t in tasks if t not in rows_of]
    bar = tqdm(total=sum(cfg.splits.values()), initial=sum(b - a for _, a, b in rows_of), unit="img",
               desc="augment", disable=not progress)
    pool = None
    if workers <= 1:
        _init(job)
        outputs = map(_work, todo)
    else:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        # spawn: no fork of a parent holding OpenCV / tqdm threads; a worker that dies raises
        # BrokenProcessPool here instead of hanging the run
        pool = ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=_init, initargs=(job,))
        outputs = pool.map(_work, todo)   # ordered: rows come back in index order
    try:
        for task, rows in zip(todo, outputs):
            text = json.dumps(rows)
            atomic_write(_chunk_file(done, task), text)
            rows_of[task] = json.loads(text)   # the same rows whether rendered now or resumed
            bar.update(task[2] - task[1])
    finally:
        bar.close()
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    results: dict[str, list[dict]] = {s: [] for s in cfg.splits}
    for task in tasks:
        results[task[0]].extend(rows_of[task])
    return results


# --- the set --------------------------------------------------------------------------------------

def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _make_dirs(root: Path, prep: PreparedObjects, cfg: AugmentConfig) -> None:
    for split in cfg.splits:
        for sub in ("images", "labels"):
            (root / sub / split).mkdir(parents=True)
        for name in prep.names:
            (root / "crops" / split / name).mkdir(parents=True)
    (root / "grasps").mkdir()


def _copy_registration(reg: Registration, prep: PreparedObjects, dest: Path) -> None:
    """Copy the registration (YAML rewritten to local names) and write each cut-out."""
    import cv2
    import yaml

    dest.mkdir()
    (dest / "cutouts").mkdir()
    names: dict[str, str] = {}

    def local(rel: str | None) -> str | None:
        if rel is None:
            return None
        src = reg.path(rel)
        if str(src) not in names:
            names[str(src)] = f"{len(names):02d}_{src.name}"
            shutil.copyfile(src, dest / names[str(src)])
        return names[str(src)]

    doc = {"background": local(reg.background), "workspace": list(prep.region),
           "grasp_tolerance_px": reg.grasp_tolerance_px, "objects": []}
    for entry, obj in zip(reg.objects, prep.objects):
        e = {k: v for k, v in dataclasses.asdict(entry).items() if v is not None}
        for key in ("image", "hand_photo", "background", "truth_mask"):
            if key in e:
                e[key] = local(e[key])
        doc["objects"].append(e)
        cv2.imwrite(str(dest / "cutouts" / f"{obj.name}.png"), cv2.cvtColor(obj.rgba, cv2.COLOR_RGBA2BGRA))
    (dest / "objects.yaml").write_text(yaml.safe_dump({k: v for k, v in doc.items() if v is not None},
                                                      sort_keys=False))


def _object_record(reg: Registration, entry, obj) -> dict:
    from lfd.perception.grasp import tips_to_grasp

    tips = obj.tips + np.asarray(obj.origin, float)
    g = tips_to_grasp(tips[0], tips[1])
    h, w = obj.rgba.shape[:2]
    return {"name": obj.name, "class": obj.class_id, "image_sha256": _sha256(reg.path(entry.image)),
            "mask_area_px": int(obj.mask.sum()), "box": [obj.origin[0], obj.origin[1], obj.origin[0] + w,
                                                        obj.origin[1] + h],
            "grasp": [round(float(v), 4) for v in g[:3]] + [round(float(g[3]), 6)],
            "grasp_source": obj.info["grasp_source"], "grasp_snapped_px": obj.info["grasp_snapped_px"],
            "otsu_threshold": round(obj.info["otsu"], 6)}


def _write_tables(root: Path, prep: PreparedObjects, results: dict[str, list[dict]]) -> dict:
    counts = {}
    for split, rows in results.items():
        grasps = [g for r in rows for g in r["grasps"]]
        (root / "grasps" / f"{split}.csv").write_text(W.csv_text(W.GRASP_COLUMNS, grasps))
        for name in prep.names:
            crop_rows = [c for r in rows for n, c in r["crops"] if n == name]
            (root / "crops" / split / name / "labels.csv").write_text(W.csv_text(W.CROP_COLUMNS, crop_rows))
        inst = Counter(g[1] for g in grasps)
        skipped = Counter(n for r in rows for n in r["skipped"])
        counts[split] = {"images": len(rows), "instances": sum(inst.values()),
                         "per_object": {n: inst.get(n, 0) for n in prep.names},
                         "skipped_no_room": {n: skipped.get(n, 0) for n in prep.names}}
    return counts


JOB_FILE, DONE_DIR = ".lfd-job.json", ".lfd-chunks"   # inside the partial folder only


def _work_folder(out: Path, job: dict, resume: bool) -> Path:
    """The partial folder: continued when `resume` and it was started with the same job."""
    tmp = partial_path(out, keep=resume, resume_flag="--resume")
    if tmp.exists():
        started = json.loads((tmp / JOB_FILE).read_text()) if (tmp / JOB_FILE).is_file() else None
        if started != job:
            raise LfdUserError(f"{tmp}: was started with another seed, config or registration; run without "
                               "--resume to start over")
        print(f"lfd: note: resuming {tmp} ({len(list((tmp / DONE_DIR).glob('*.json')))} chunks done)",
              file=sys.stderr)
        return tmp
    tmp.mkdir()
    (tmp / JOB_FILE).write_text(json.dumps(job))
    (tmp / DONE_DIR).mkdir()
    return tmp


def generate_prepared(prep: PreparedObjects, out: str | Path, cfg: AugmentConfig, seed: int = 0,
                      workers: int = 1, progress: bool = False, resume: bool = False) -> dict:
    """Write the set for already prepared objects (see `generate`); returns the manifest."""
    out = Path(out)
    check_out_dir(out)
    check_room(prep, cfg)
    records = [_object_record(prep.registration, e, o) for e, o in zip(prep.registration.objects, prep.objects)]
    job = json.loads(json.dumps({"seed": seed, "config": dataclasses.asdict(cfg), "objects": records}))
    tmp = _work_folder(out, job, resume)
    try:
        if not (tmp / "images").exists():
            _make_dirs(tmp, prep, cfg)
        shutil.rmtree(tmp / "objects", ignore_errors=True)
        _copy_registration(prep.registration, prep, tmp / "objects")
        results = _run_all((prep.for_workers(), cfg, seed, tmp), cfg, workers, progress, tmp / DONE_DIR)
        manifest = {"format": FORMAT, "version": VERSION, "seed": seed, "config": dataclasses.asdict(cfg),
                    "image_size": [int(prep.background.shape[1]), int(prep.background.shape[0])],
                    "workspace": list(prep.region), "classes": prep.names, "objects": records,
                    "counts": _write_tables(tmp, prep, results)}
        (tmp / "data.yaml").write_text(W.data_yaml(prep.names))
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
        shutil.rmtree(tmp / DONE_DIR)
        (tmp / JOB_FILE).unlink()
        publish(tmp, out)
    except KeyboardInterrupt:
        print(f"lfd: note: finished chunks kept in {tmp}; --resume continues", file=sys.stderr)
        raise
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return manifest


def generate(objects: str | Path, out: str | Path, cfg: AugmentConfig, seed: int = 0, workers: int = 1,
             progress: bool = False, resume: bool = False) -> dict:
    """Registration file -> augmented set in `out` (new or empty).  Returns the manifest."""
    check_out_dir(Path(out))
    reg = load_registration(objects)
    return generate_prepared(prepare_objects(reg, cfg.subtract), out, cfg, seed, workers, progress, resume)
