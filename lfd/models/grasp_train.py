"""Train and evaluate one object's CVR-ZS grasp regressor into a model folder (the job behind `lfd train cvrzs`).

    >>> from pathlib import Path
    >>> from lfd.models.grasp_train import CvrzsJob, train_object                       # doctest: +SKIP
    >>> metrics = train_object("/work/gen/oneshot9", "pen", CvrzsJob(), Path("outputs/cvrzs/pen"))  # doctest: +SKIP
    >>> metrics["l1"]["cvrzs"], metrics["l1"]["single"]["mean"]                          # doctest: +SKIP

Model folder (one object):

    config.json              kind, model and train configs, crop size, object, data, crop counts
    member_<i>.safetensors   weights and buffers of member i (best on its validation fold)
    member_<i>.json          its epoch history, finished stages, best validation loss, seconds
    metrics.json             test L1 of every member and combiner, errors in crop px and degrees

Members are saved after every learning-rate stage; `resume=True` loads what is there and trains
only the stages still missing.  The test set is the set's own `test` split; where an object has
none, `data.test_fraction` of its training crops is held out (seeded) before the folds are cut.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import torch

from lfd.errors import LfdUserError
from lfd.models.cvrzs import COMBINERS, CVRZSConfig, MemberState, evaluate_combiners, load_member, save_member
from lfd.models.grasp_data import CropSet, has_split, load_crops
from lfd.models.grasp_regressor import GraspConfig, GraspCVRZS, grasp_errors, normalise


@dataclass(frozen=True)
class DataConfig:
    max_crops: int | None = 2000        # training crops per object: the first N rows of labels.csv
    max_test_crops: int | None = 500    # test crops per object
    test_fraction: float = 0.2          # held out of train (seeded) when the set has no test split

    def __post_init__(self) -> None:
        for name in ("max_crops", "max_test_crops"):
            v = getattr(self, name)
            if v is not None and v < 1:
                raise ValueError(f"{name}={v}: must be at least 1, or null for all")
        if not 0.0 < self.test_fraction < 1.0:
            raise ValueError(f"test_fraction={self.test_fraction}: must be in (0, 1)")


def small_model() -> GraspConfig:
    return GraspConfig(backbone="resnet_tiny", input_size=64)


def small_train() -> CVRZSConfig:
    return CVRZSConfig(k=5, epochs=25, patience=5, batch_size=64)


@dataclass(frozen=True)
class CvrzsJob:
    """A job recipe (train/cvrzs_*.yaml).  The defaults are the small CPU recipe, train/cvrzs_small.yaml."""
    model: GraspConfig = field(default_factory=small_model)
    train: CVRZSConfig = field(default_factory=small_train)
    data: DataConfig = field(default_factory=DataConfig)
    threads: int = 2                                 # torch CPU threads

    def __post_init__(self) -> None:
        if self.threads < 1:
            raise ValueError(f"threads={self.threads}: must be at least 1")

    def to_dict(self) -> dict:
        return asdict(self)


# ---- data ---------------------------------------------------------------------------------------

def subset(crops: CropSet, idx: torch.Tensor) -> CropSet:
    return CropSet(crops.images[idx], crops.grasps[idx], tuple(crops.files[i] for i in idx.tolist()),
                   crops.crop_size)


def load_split(data: str | Path, name: str, job: CvrzsJob) -> tuple[CropSet, CropSet, str]:
    """(train, test, where the test set came from) for object `name`."""
    size = job.model.input_size
    train = load_crops(data, name, "train", size, job.data.max_crops)
    if has_split(data, name, "test"):
        return train, load_crops(data, name, "test", size, job.data.max_test_crops), "test split"
    n_test = max(1, round(job.data.test_fraction * len(train)))
    perm = torch.randperm(len(train), generator=torch.Generator().manual_seed(job.train.seed + 7919))
    test = subset(train, perm[:n_test].sort().values)
    return subset(train, perm[n_test:].sort().values), test, f"{n_test} training crops held out"


# ---- model folder -------------------------------------------------------------------------------

def folder_record(model: GraspCVRZS, job: CvrzsJob, data: str | Path, name: str, train: CropSet) -> dict:
    """config.json: what made the model; a resumed run must match it."""
    return {**model.config_dict(), "object": name, "data": str(Path(data).resolve()),
            "data_config": asdict(job.data), "n_train": len(train)}


def _first_difference(old: dict, new: dict, prefix: str = "") -> str | None:
    for key in sorted(set(old) | set(new)):
        a, b = old.get(key), new.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            found = _first_difference(a, b, f"{prefix}{key}.")
            if found:
                return found
        elif a != b:
            return f"{prefix}{key}: {a!r} then, {b!r} now"
    return None


def open_folder(folder: Path, record: dict, model: GraspCVRZS, resume: bool) -> dict[int, MemberState]:
    """Create the model folder, or (resume) check its config and load the members saved in it."""
    path = folder / "config.json"
    if not path.exists():
        folder.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(record, indent=1))
        return {}
    if not resume:
        raise LfdUserError(f"{folder}: holds a model already; pass --resume to continue it or a new --out")
    diff = _first_difference(json.loads(path.read_text()), json.loads(json.dumps(record)))
    if diff:
        raise LfdUserError(f"{path}: made with other settings ({diff}); use the same settings or a new --out")
    states = {i: load_member(folder, i, m) for i, m in enumerate(model.ensemble.members)}
    return {i: s for i, s in states.items() if s is not None}


# ---- evaluation ---------------------------------------------------------------------------------

def member_outputs(model: GraspCVRZS, images: torch.Tensor, batch: int = 256) -> torch.Tensor:
    """(N, 3, S, S) uint8 at the input size -> (k, N, D), batched through all members at once."""
    model.eval()
    return torch.cat([model.ensemble.forward_all(normalise(images[i:i + batch]))
                      for i in range(0, len(images), batch)], dim=1)


def uncertainty_check(model: GraspCVRZS, preds: torch.Tensor, targets: torch.Tensor) -> dict:
    """Does the spread of the selected models flag the bad outputs?  L1 of the most / least spread halves."""
    comb = model.ensemble.combine(preds, "cvrzs")
    spread = comb.spread.mean(1)                                  # (N,)
    err = (comb.value - targets).abs().mean(1)                    # (N,)
    order = spread.argsort(stable=True)
    half = len(order) // 2
    keep90 = order[: max(1, int(0.9 * len(order)))]
    return {"l1_low_spread_half": float(err[order[:half]].mean()) if half else float("nan"),
            "l1_high_spread_half": float(err[order[half:]].mean()),
            "l1_refuse_top10pct_spread": float(err[keep90].mean()),
            "spearman_spread_error": _spearman(spread, err)}


def _spearman(a: torch.Tensor, b: torch.Tensor) -> float:
    ra, rb = a.argsort().argsort().double(), b.argsort().argsort().double()
    ra, rb = ra - ra.mean(), rb - rb.mean()
    return float((ra * rb).sum() / (ra.norm() * rb.norm()).clamp_min(1e-12))


def per_sample_l1(model: GraspCVRZS, preds: torch.Tensor, targets: torch.Tensor) -> dict[str, list[float]]:
    """Each test crop's L1 (mean over D) per combiner; `single` is the mean over the k members alone,
    so that paired differences between combiners can be bootstrapped over crops."""
    out = {"single": (preds - targets).abs().mean(-1).mean(0)}                      # (N,)
    out.update({name: (model.ensemble.combine(preds, name).value - targets).abs().mean(-1) for name in COMBINERS})
    return {name: [round(float(v), 7) for v in err] for name, err in out.items()}


def evaluate_model(model: GraspCVRZS, test: CropSet) -> dict:
    """Table 1 on this object's test crops, in normalised L1 and in crop px / degrees."""
    preds = member_outputs(model, test.images)                    # (k, N, D)
    targets = model.codec.encode(test.grasps)                     # (N, D)
    out = {"l1": evaluate_combiners(preds, targets), "per_sample_l1": per_sample_l1(model, preds, targets)}
    errors = {name: grasp_errors(model.codec.decode(model.ensemble.combine(preds, name).value), test.grasps)
              for name in COMBINERS}
    members = [grasp_errors(model.codec.decode(p), test.grasps) for p in preds]
    errors["single"] = {key: sum(m[key] for m in members) / len(members) for key in members[0]}
    out["errors"] = errors
    out["uncertainty"] = uncertainty_check(model, preds, targets)
    return out


# ---- the job ------------------------------------------------------------------------------------

def train_object(data: str | Path, name: str, job: CvrzsJob, folder: Path, resume: bool = False,
                 on_epoch: Callable[[int, dict], None] | None = None) -> dict:
    """Train (or resume) object `name`'s ensemble into `folder`, evaluate it, write metrics.json."""
    train, test, test_source = load_split(data, name, job)
    model = GraspCVRZS(job.model, job.train, train.crop_size)
    states = open_folder(folder, folder_record(model, job, data, name, train), model, resume)
    members = model.ensemble.members
    states = model.ensemble.fit(train.images, model.codec.encode(train.grasps), prepare=normalise, states=states,
                                on_epoch=on_epoch, on_stage=lambda i, st: save_member(folder, i, members[i], st))
    metrics = {"object": name, "n_train": len(train), "n_test": len(test), "test": test_source,
               **evaluate_model(model, test),
               "members": [{"epochs": len(s.history), "best_val_l1": s.best_val, "seconds": s.seconds}
                           for s in states]}
    (folder / "metrics.json").write_text(json.dumps(metrics, indent=1))
    return metrics


def with_overrides(job: CvrzsJob, **sections: dict) -> CvrzsJob:
    """`job` with fields of its sections replaced, e.g. with_overrides(job, train={"k": 3})."""
    parts = {name: replace(getattr(job, name), **values) for name, values in sections.items() if values}
    return replace(job, **parts)
