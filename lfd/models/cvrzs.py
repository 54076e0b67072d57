"""CVR-ZS: k regressors trained on k disjoint validation folds, combined by Z-score selection (§3.3).

    >>> import torch
    >>> from lfd.models.cvrzs import CVRZS, CVRZSConfig, evaluate_combiners
    >>> g = torch.manual_seed(0); x = torch.randn(300, 3); y = x @ torch.randn(3, 2)   # (N, 3) -> (N, 2)
    >>> cfg = CVRZSConfig(k=5, lr_stages=(0.01, 0.001), epochs=20, patience=5, batch_size=32)
    >>> ens = CVRZS(lambda i: torch.nn.Linear(3, 2), cfg)       # any factory: member index -> nn.Module
    >>> states = ens.fit(x, y)                                   # k models, each on its own fold
    >>> pred = ens.predict(x[:4])                                # one batched forward pass for all k
    >>> pred.value.shape, pred.spread.shape, pred.selected.shape  # (B, D), (B, D), (B, k)
    (torch.Size([4, 2]), torch.Size([4, 2]), torch.Size([4, 5]))
    >>> sorted(evaluate_combiners(ens.forward_all(x), y))        # the paper's Table 1 rows
    ['cvrzs', 'kmeans', 'mean', 'single']

Folds (Equations 1-6): the training set tau is shuffled with a seeded generator and cut into k
validation slots V_i of sizes differing by at most one; T_i = tau minus V_i.  Hence the V_i are
pairwise disjoint and cover tau, every sample is in exactly k-1 of the T_i (so the T_i cover tau
and, for k >= 2, have an empty common intersection), and T_i, V_i partition tau.

Training (§4): each member is trained with Adam through the learning-rate stages `lr_stages`
(paper: 0.006, 0.001, 0.0001), each stage at most `epochs` epochs (paper: 100) and stopped after
`patience` epochs (paper: 20) without a lower loss on the member's own V_i; every stage restarts
Adam from the best weights so far, and the member keeps its best weights overall.

Combiners (registry `COMBINERS`, each maps (k, B, D) predictions to a `Combined`):
- `mean`: the mean of the k outputs.
- `kmeans`: two clusters; the output is the centroid of the larger one (§4).  With k points the
  K-Means objective is minimised exactly, by enumerating the 2^(k-1) - 1 two-cluster partitions
  (a Lloyd iteration as in scikit-learn finds a local minimum of the same objective).
- `cvrzs`: Equation 7 Z-scores every output column across the k models, Equation 8 sums each
  model's squared Z-scores, Equation 9 keeps the s = k//2 + 1 models with the lowest sums
  ("half plus one": s = (k+1)/2 for odd k, a strict majority for even k), Equation 10 averages them.
  A column whose spread is zero (all k models agree, up to float rounding) carries no outlier
  information: its Z-scores are defined as 0.  Ties in the sum keep the lower model index (stable sort).
Each `Combined` carries the population standard deviation of the models it averaged (`spread`),
so that a caller can refuse an output the ensemble disagrees on.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import torch
from torch import nn

from lfd.errors import LfdUserError
from lfd.registry import Registry

LOSSES: dict[str, Callable[[torch.Tensor, torch.Tensor], torch.Tensor]] = {
    "l1": nn.functional.l1_loss,       # the paper's loss (§4)
    "mse": nn.functional.mse_loss,
    "smooth_l1": nn.functional.smooth_l1_loss,
}


@dataclass(frozen=True)
class CVRZSConfig:
    k: int = 5                                          # members = folds (§3.3: five)
    s: int | None = None                                # models kept by cvrzs; None = k // 2 + 1 (Eq. 9)
    seed: int = 0                                       # folds, member initialisation, batch order
    lr_stages: tuple[float, ...] = (0.006, 0.001, 0.0001)  # Adam learning rates, one stage each (§4)
    epochs: int = 100                                   # at most, per stage (§4)
    patience: int = 20                                  # epochs without a better validation loss (§4)
    batch_size: int = 32
    weight_decay: float = 0.0
    loss: str = "l1"

    def __post_init__(self) -> None:
        check_k(self.k)
        if self.s is not None and not 1 <= self.s <= self.k:
            raise ValueError(f"s={self.s}: must be between 1 and k={self.k}; leave it out for k//2+1")
        if not self.lr_stages or any(not lr > 0 for lr in self.lr_stages):
            raise ValueError(f"lr_stages={self.lr_stages}: need one or more positive learning rates")
        for name in ("epochs", "patience", "batch_size"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name}={getattr(self, name)}: must be at least 1")
        if self.loss not in LOSSES:
            raise ValueError(f"loss='{self.loss}': choose one of {', '.join(LOSSES)}")

    @property
    def n_selected(self) -> int:
        return n_selected(self.k) if self.s is None else self.s


def check_k(k: int, n: int | None = None) -> None:
    """Reject fold counts that cannot make k non-empty, disjoint validation folds of n samples."""
    if not isinstance(k, int) or k < 2:
        raise LfdUserError(f"k={k}: CVR-ZS needs at least 2 folds (the paper uses 5); pass k >= 2")
    if n is not None and k > n:
        raise LfdUserError(f"k={k} folds but only {n} training samples: every validation fold needs a "
                           "sample; lower k or add data")


def n_selected(k: int) -> int:
    """Equation 9: 'the entire half plus one' of the k models."""
    return k // 2 + 1


# ---- folds (Equations 1-6) ----------------------------------------------------------------------

@dataclass(frozen=True)
class Fold:
    train: torch.Tensor   # (|T_i|,) int64 indices into the training set tau, sorted
    val: torch.Tensor     # (|V_i|,) int64, sorted


def make_folds(n: int, k: int, seed: int) -> list[Fold]:
    """k folds of n samples per Equations 1-6: shuffled (seeded), V_i disjoint and covering, T_i = tau \\ V_i."""
    check_k(k, n)
    perm = torch.randperm(n, generator=torch.Generator().manual_seed(seed))  # "previously randomized"
    slots = torch.tensor_split(perm, k)                                       # k slots, sizes differ by <= 1
    return [Fold(torch.cat(slots[:i] + slots[i + 1:]).sort().values, v.sort().values)
            for i, v in enumerate(slots)]


def fold_violations(folds: Sequence[Fold], n: int) -> list[str]:
    """The Equations 1-6 that `folds` break for a training set of n samples (empty when all hold)."""
    def count(idx: list[torch.Tensor]) -> torch.Tensor:
        return torch.bincount(torch.cat(idx), minlength=n)[:n] if idx else torch.zeros(n, dtype=torch.long)

    k = len(folds)
    t, v = count([f.train for f in folds]), count([f.val for f in folds])
    out = []
    if any(((f.train < 0) | (f.train >= n)).any() or ((f.val < 0) | (f.val >= n)).any() for f in folds):
        out.append("an index lies outside the training set")
    if (t == 0).any():
        out.append("Eq. 1: the T_i do not cover the training set")
    if (t == k).any():
        out.append("Eq. 2: a sample is in every T_i")
    if (v == 0).any():
        out.append("Eq. 3: the V_i do not cover the training set")
    if (v > 1).any():
        out.append("Eq. 4: the V_i are not disjoint")
    for i, f in enumerate(folds):
        c = count([f.train, f.val])
        if (c == 0).any():
            out.append(f"Eq. 5: T_{i} and V_{i} together miss a sample")
        if (c > 1).any():
            out.append(f"Eq. 6: T_{i} and V_{i} overlap")
    return out


# ---- combiners (Equations 7-10) -----------------------------------------------------------------

@dataclass(frozen=True)
class Combined:
    value: torch.Tensor      # (B, D) the ensemble output
    spread: torch.Tensor     # (B, D) population std of the models averaged into `value`
    selected: torch.Tensor   # (B, k) bool, the models averaged into `value`


Combiner = Callable[[torch.Tensor], Combined]
COMBINERS: Registry[Combiner] = Registry("combiner")


def masked_mean(preds: torch.Tensor, mask: torch.Tensor) -> Combined:
    """Mean and spread of the models where mask (B, k) is True (Equation 10)."""
    w = mask.T.unsqueeze(-1).to(preds.dtype)             # (k, B, 1)
    n = w.sum(0)                                         # (B, 1)
    mean = (w * preds).sum(0) / n                        # (B, D)
    var = (w * (preds - mean) ** 2).sum(0) / n           # (B, D)
    return Combined(mean, var.sqrt(), mask)


@COMBINERS.register("mean")
def combine_mean(preds: torch.Tensor) -> Combined:
    k, b, _ = preds.shape
    return masked_mean(preds, torch.ones(b, k, dtype=torch.bool, device=preds.device))


def zscores(preds: torch.Tensor) -> torch.Tensor:
    """Equation 7: (k, B, D) -> (k, B, D), each output column standardised across the k models.

    A column with zero spread (relative to float rounding) gets Z = 0: all models agree on it.
    """
    mu = preds.mean(0, keepdim=True)                     # (1, B, D)
    sigma = preds.std(0, correction=0, keepdim=True)     # (1, B, D)
    agree = sigma <= 8 * torch.finfo(preds.dtype).eps * mu.abs().clamp_min(1.0)
    return torch.where(agree, 0.0, (preds - mu) / torch.where(agree, 1.0, sigma))


def zscore_energy(preds: torch.Tensor) -> torch.Tensor:
    """Equation 8: (k, B, D) -> (k, B), each model's sum of squared Z-scores."""
    return (zscores(preds) ** 2).sum(-1)


def select_lowest(energy: torch.Tensor, s: int) -> torch.Tensor:
    """(k, B) energies -> (B, k) mask of the s lowest per column; ties keep the lower index."""
    order = torch.sort(energy, dim=0, stable=True).indices[:s]          # (s, B)
    mask = torch.zeros(energy.shape[::-1], dtype=torch.bool, device=energy.device)  # (B, k)
    return mask.scatter_(1, order.T, True)


@COMBINERS.register("cvrzs")
def combine_cvrzs(preds: torch.Tensor, s: int | None = None) -> Combined:
    """Equations 7-10 on (k, B, D) predictions; s defaults to k // 2 + 1."""
    k = preds.shape[0]
    s = n_selected(k) if s is None else s
    return masked_mean(preds, select_lowest(zscore_energy(preds), s))


MAX_KMEANS_K = 12   # 2^(k-1) - 1 partitions are enumerated: 2,047 at k = 12


def two_partitions(k: int, device: torch.device | None = None) -> torch.Tensor:
    """(P, k) bool: every split of k models into two non-empty clusters, model 0 always in the first."""
    if k > MAX_KMEANS_K:
        raise LfdUserError(f"k={k}: the kmeans combiner enumerates 2^(k-1) partitions and allows "
                           f"k <= {MAX_KMEANS_K}; use the cvrzs or mean combiner")
    codes = torch.arange(2 ** (k - 1), device=device) * 2 + 1                # odd: model 0 in cluster A
    codes = codes[codes < 2 ** k - 1]                                     # drop "everyone in A"
    return (codes[:, None] >> torch.arange(k, device=device)) & 1 == 1    # (P, k)


@COMBINERS.register("kmeans")
def combine_kmeans(preds: torch.Tensor) -> Combined:
    """The centroid of the larger of the two K-Means clusters (the exact minimum of the objective).

    Equal sizes (even k) keep the tighter cluster, then the one holding model 0.
    """
    x = preds.double()                                                   # cancellation in sums of squares
    parts = two_partitions(x.shape[0], x.device).double()                # (P, k)
    sse_a, sse_b = _sse(parts, x), _sse(1 - parts, x)                    # (P, B) each
    best = (sse_a + sse_b).argmin(0)                                     # (B,) first minimum: deterministic
    in_a = parts[best] > 0.5                                             # (B, k)
    size_a = in_a.sum(1)
    a_wins = (size_a * 2 > x.shape[0]) | ((size_a * 2 == x.shape[0])
                                          & (sse_a.gather(0, best[None])[0] <= sse_b.gather(0, best[None])[0]))
    return masked_mean(preds, torch.where(a_wins[:, None], in_a, ~in_a))


def _sse(parts: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
    """(P, k) cluster indicator, (k, B, D) points -> (P, B) within-cluster sum of squares."""
    n = parts.sum(1, keepdim=True)                                       # (P, 1)
    total = torch.einsum("pk,kbd->pbd", parts, x)                        # (P, B, D)
    squares = parts @ (x ** 2).sum(-1)                                   # (P, B)
    return squares - (total ** 2).sum(-1) / n


# ---- evaluation -----------------------------------------------------------------------------------

def l1(pred: torch.Tensor, target: torch.Tensor) -> float:
    """Mean element-wise absolute difference (the paper's L1)."""
    return float((pred - target).abs().mean())


def evaluate_combiners(preds: torch.Tensor, targets: torch.Tensor,
                       combiners: Sequence[str] = ("mean", "kmeans", "cvrzs"),
                       metric: Callable[[torch.Tensor, torch.Tensor], float] = l1) -> dict:
    """The paper's Table 1 on one test set: every member alone (mean, sample std) and each combiner.

    preds: (k, N, D) member outputs; targets: (N, D).
    """
    members = [metric(p, targets) for p in preds]
    spread = float(torch.tensor(members).std()) if len(members) > 1 else 0.0
    out: dict = {"single": {"mean": sum(members) / len(members), "std": spread, "members": members}}
    for name in combiners:
        out[name] = metric(COMBINERS.get(name)(preds).value, targets)
    return out


# ---- training -------------------------------------------------------------------------------------

@dataclass
class MemberState:
    """What is needed to resume one member: its epoch history and the stages it has finished."""
    history: list[dict] = field(default_factory=list)   # per epoch: stage, epoch, lr, train_loss, val_loss
    stages_done: int = 0
    best_val: float = math.inf
    seconds: float = 0.0                                  # wall time spent training, all sessions

    def to_dict(self) -> dict:
        return asdict(self)


Prepare = Callable[[torch.Tensor], torch.Tensor]


def _identity(x: torch.Tensor) -> torch.Tensor:
    return x


def check_targets(inputs: torch.Tensor, targets: torch.Tensor) -> None:
    if targets.ndim != 2 or len(targets) != len(inputs):
        raise LfdUserError(f"targets: shape {tuple(targets.shape)} does not match {len(inputs)} inputs; "
                           "pass (N, D) targets, one row per input")
    bad = (~torch.isfinite(targets)).any(1).nonzero().flatten()
    if len(bad):
        raise LfdUserError(f"targets: {len(bad)} rows hold NaN or inf (first: row {int(bad[0])}); "
                           "fix or drop those labels")


def _batches(idx: torch.Tensor, size: int, gen: torch.Generator | None) -> list[torch.Tensor]:
    order = idx[torch.randperm(len(idx), generator=gen)] if gen is not None else idx
    out = list(torch.split(order, size))
    if len(out) > 1 and len(out[-1]) == 1:     # a batch of one breaks BatchNorm in training mode
        out[-2] = torch.cat(out[-2:])
        out.pop()
    return out


def mean_loss(model: nn.Module, inputs: torch.Tensor, targets: torch.Tensor, idx: torch.Tensor,
              loss: str, batch_size: int, prepare: Prepare = _identity) -> float:
    """The per-element loss of `model` (in eval mode) over inputs[idx]."""
    model.eval()
    total = 0.0
    with torch.no_grad():
        for b in _batches(idx, batch_size, None):
            total += float(LOSSES[loss](model(prepare(inputs[b])), targets[b], reduction="sum"))
    return total / (len(idx) * targets.shape[1])


def _train_epoch(model: nn.Module, opt: torch.optim.Optimizer, inputs: torch.Tensor, targets: torch.Tensor,
                 idx: torch.Tensor, cfg: CVRZSConfig, gen: torch.Generator, prepare: Prepare) -> float:
    model.train()
    total = 0.0
    for b in _batches(idx, cfg.batch_size, gen):
        loss = LOSSES[cfg.loss](model(prepare(inputs[b])), targets[b])
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        total += float(loss.detach()) * len(b)
    return total / len(idx)


def _run_stage(model: nn.Module, inputs: torch.Tensor, targets: torch.Tensor, fold: Fold, cfg: CVRZSConfig,
               member: int, stage: int, state: MemberState, prepare: Prepare,
               on_epoch: Callable[[dict], None] | None) -> None:
    lr = cfg.lr_stages[stage]
    opt = torch.optim.Adam(model.parameters(), lr=lr, weight_decay=cfg.weight_decay)
    best = copy.deepcopy(model.state_dict())
    stale = 0
    for epoch in range(cfg.epochs):
        gen = torch.Generator().manual_seed(((cfg.seed * 1009 + member) * 1009 + stage) * 100_003 + epoch)
        train = _train_epoch(model, opt, inputs, targets, fold.train, cfg, gen, prepare)
        val = mean_loss(model, inputs, targets, fold.val, cfg.loss, cfg.batch_size, prepare)
        if val < state.best_val:      # early stopping on the member's own V_i
            state.best_val, best, stale = val, copy.deepcopy(model.state_dict()), 0
        else:
            stale += 1
        row = {"stage": stage, "epoch": epoch, "lr": lr, "train_loss": train, "val_loss": val}
        state.history.append(row)
        if on_epoch is not None:
            on_epoch(row)
        if stale >= cfg.patience:
            break
    model.load_state_dict(best)


def fit_member(model: nn.Module, inputs: torch.Tensor, targets: torch.Tensor, fold: Fold, cfg: CVRZSConfig,
               member: int = 0, prepare: Prepare = _identity, state: MemberState | None = None,
               on_epoch: Callable[[dict], None] | None = None,
               on_stage: Callable[[MemberState], None] | None = None) -> MemberState:
    """Train one member on T_i with early stopping on V_i through the learning-rate stages.

    `state` resumes after its finished stages; `on_stage` is called after each stage (checkpoints).
    """
    state = state or MemberState()
    for stage in range(state.stages_done, len(cfg.lr_stages)):
        t0 = time.perf_counter()
        _run_stage(model, inputs, targets, fold, cfg, member, stage, state, prepare, on_epoch)
        state.stages_done = stage + 1
        state.seconds += time.perf_counter() - t0
        if on_stage is not None:
            on_stage(state)
    return state


def build_member(factory: Callable[[int], nn.Module], i: int, seed: int) -> nn.Module:
    """Member i, initialised from its own seed without touching the global RNG."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed * 1000 + i)
        return factory(i)


# ---- the ensemble ---------------------------------------------------------------------------------

class CVRZS(nn.Module):
    """k members built by `factory(i)`, trained on the folds of `make_folds`, run as one vmap'd pass."""

    def __init__(self, factory: Callable[[int], nn.Module], cfg: CVRZSConfig | None = None) -> None:
        super().__init__()
        self.cfg = cfg or CVRZSConfig()
        self.members = nn.ModuleList(build_member(factory, i, self.cfg.seed) for i in range(self.cfg.k))
        self._stacked: tuple[nn.Module, dict, dict] | None = None

    def folds(self, n: int) -> list[Fold]:
        return make_folds(n, self.cfg.k, self.cfg.seed)

    def fit(self, inputs: torch.Tensor, targets: torch.Tensor, prepare: Prepare = _identity,
            states: dict[int, MemberState] | None = None,
            on_epoch: Callable[[int, dict], None] | None = None,
            on_stage: Callable[[int, MemberState], None] | None = None) -> list[MemberState]:
        """Train every member on its fold; `states` (member -> MemberState) resumes finished stages."""
        check_targets(inputs, targets)
        states = dict(states or {})
        out = []
        for i, (model, fold) in enumerate(zip(self.members, self.folds(len(inputs)))):
            out.append(fit_member(model, inputs, targets, fold, self.cfg, i, prepare, states.get(i),
                                  None if on_epoch is None else lambda row, i=i: on_epoch(i, row),
                                  None if on_stage is None else lambda st, i=i: on_stage(i, st)))
        self.refresh()
        return out

    def refresh(self) -> None:
        """Forget the stacked copy of the weights (call after changing a member by hand)."""
        self._stacked = None

    def train(self, mode: bool = True) -> CVRZS:
        self.refresh()
        return super().train(mode)

    def _stack(self) -> tuple[nn.Module, dict, dict]:
        if self._stacked is None:
            params, buffers = torch.func.stack_module_state(list(self.members))  # each (k, ...)
            base = copy.deepcopy(self.members[0]).to("meta").eval()                # the shape, no storage
            self._stacked = (base, params, buffers)
        return self._stacked

    def forward_all(self, x: torch.Tensor) -> torch.Tensor:
        """(B, ...) -> (k, B, D): all members in one vmap'd forward pass, in eval mode."""
        base, params, buffers = self._stack()

        def one(p: dict, b: dict, inp: torch.Tensor) -> torch.Tensor:
            return torch.func.functional_call(base, (p, b), (inp,))

        with torch.no_grad():
            return torch.vmap(one, in_dims=(0, 0, None))(params, buffers, x)

    def forward_sequential(self, x: torch.Tensor) -> torch.Tensor:
        """(B, ...) -> (k, B, D) by k separate calls: the reference `forward_all` must match."""
        with torch.no_grad():
            return torch.stack([m.eval()(x) for m in self.members])

    def combine(self, preds: torch.Tensor, combiner: str = "cvrzs") -> Combined:
        """(k, B, D) member outputs -> one `Combined` (cvrzs keeps this ensemble's s)."""
        if combiner == "cvrzs":
            return combine_cvrzs(preds, self.cfg.n_selected)
        return COMBINERS.get(combiner)(preds)

    def predict(self, x: torch.Tensor, combiner: str = "cvrzs") -> Combined:
        return self.combine(self.forward_all(x), combiner)      # (k, B, D) -> (B, D)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.predict(x).value


# ---- checkpoints ----------------------------------------------------------------------------------

def save_member(folder: Path, i: int, model: nn.Module, state: MemberState) -> None:
    """member_i.safetensors (weights and buffers) + member_i.json (history), each written atomically."""
    import json

    from safetensors.torch import save_file

    folder.mkdir(parents=True, exist_ok=True)
    tmp = folder / f".member_{i}.safetensors.tmp"
    save_file({k: v.detach().contiguous() for k, v in model.state_dict().items()}, str(tmp))
    tmp.replace(folder / f"member_{i}.safetensors")
    tmp = folder / f".member_{i}.json.tmp"
    tmp.write_text(json.dumps(state.to_dict(), indent=1))
    tmp.replace(folder / f"member_{i}.json")


def load_member(folder: Path, i: int, model: nn.Module) -> MemberState | None:
    """Load member i's weights into `model` and return its state, or None if it was never saved."""
    import json

    from safetensors.torch import load_file

    weights, meta = folder / f"member_{i}.safetensors", folder / f"member_{i}.json"
    if not (weights.is_file() and meta.is_file()):
        return None
    try:
        model.load_state_dict(load_file(str(weights)))
    except RuntimeError as exc:
        raise LfdUserError(f"{weights}: does not fit this model ({str(exc).splitlines()[0]}); "
                           "train into a new folder or use the config saved beside it") from None
    return MemberState(**json.loads(meta.read_text()))
