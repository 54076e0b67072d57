"""CVR-ZS itself: folds (Eq. 1-6), the Z-score selection (Eq. 7-10), the other combiners, training on
a non-image (tabular) regressor, batched inference and bad input."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import torch
from torch import nn

from lfd.errors import LfdUserError
from lfd.models.cvrzs import (
    COMBINERS, CVRZS, CVRZSConfig, Fold, combine_cvrzs, combine_kmeans, combine_mean, evaluate_combiners,
    fold_violations, make_folds, mean_loss, n_selected, zscores,
)


pytestmark = pytest.mark.usefixtures("one_torch_thread")   # tests/models/conftest.py


# ---- folds -------------------------------------------------------------------------------------

@pytest.mark.parametrize("n,k", [(10, 2), (101, 5), (7, 7), (1000, 3)])
def test_folds_disjoint_covering_and_balanced(n, k):
    folds = make_folds(n, k, seed=3)
    assert fold_violations(folds, n) == []
    sizes = [len(f.val) for f in folds]
    assert max(sizes) - min(sizes) <= 1 and sum(sizes) == n
    for f in folds:
        assert set(f.train.tolist()) == set(range(n)) - set(f.val.tolist())   # T_i = tau \ V_i


def test_folds_are_seeded_and_shuffled():
    a, b, c = make_folds(50, 5, 0), make_folds(50, 5, 0), make_folds(50, 5, 1)
    assert all(torch.equal(x.val, y.val) for x, y in zip(a, b))
    assert any(not torch.equal(x.val, y.val) for x, y in zip(a, c))
    assert not torch.equal(a[0].val, torch.arange(10))             # shuffled, not the first tenth


def test_fold_check_catches_broken_folds():
    n = 6
    overlap = [Fold(torch.tensor([2, 3, 4, 5]), torch.tensor([0, 1, 2])), Fold(torch.tensor([0, 1]), torch.tensor([2, 3, 4, 5]))]
    missing = [Fold(torch.tensor([3, 4]), torch.tensor([0, 1, 2])), Fold(torch.tensor([0, 1, 2]), torch.tensor([3, 4]))]
    assert any("Eq. 4" in v for v in fold_violations(overlap, n))
    assert any("Eq. 6" in v for v in fold_violations(overlap, n))
    assert any("Eq. 3" in v for v in fold_violations(missing, n))
    assert any("Eq. 5" in v for v in fold_violations(missing, n))


@pytest.mark.parametrize("n,k,needle", [(10, 1, "k=1"), (10, 0, "k=0"), (4, 5, "only 4 training samples")])
def test_bad_k(n, k, needle):
    with pytest.raises(LfdUserError, match=needle):
        make_folds(n, k, 0)


def test_config_rejects_bad_fields():
    with pytest.raises(LfdUserError, match="k=1"):
        CVRZSConfig(k=1)
    with pytest.raises(ValueError, match="s=6"):
        CVRZSConfig(k=5, s=6)
    with pytest.raises(ValueError, match="lr_stages"):
        CVRZSConfig(lr_stages=())


# ---- Z-score selection (Equations 7-10) ----------------------------------------------------------

def reference_cvrzs(preds: np.ndarray, s: int) -> tuple[np.ndarray, np.ndarray]:
    """Equations 7-10 written out per sample with numpy: (k, B, D) -> (B, D) value, (B, k) mask."""
    k, b, _ = preds.shape
    value, mask = np.zeros(preds.shape[1:]), np.zeros((b, k), bool)
    for j in range(b):
        p = preds[:, j]                                                       # (k, D)
        sd = p.std(0)
        z = np.where(sd > 0, (p - p.mean(0)) / np.where(sd > 0, sd, 1), 0)    # Eq. 7
        keep = np.argsort((z ** 2).sum(1), kind="stable")[:s]                 # Eq. 8, 9
        mask[j, keep] = True
        value[j] = p[keep].mean(0)                                            # Eq. 10
    return value, mask


def test_outlier_model_is_dropped():
    g = torch.Generator().manual_seed(0)
    preds = 0.5 + 0.01 * torch.randn(5, 1, 4, generator=g)       # (k, B, D): four models agree...
    preds[3] += torch.tensor([0.3, -0.2, 0.25, 0.4])             # ...model 3 does not
    out = combine_cvrzs(preds)
    assert not out.selected[0, 3] and int(out.selected.sum()) == 3
    assert (out.value - 0.5).abs().max() < 0.03                  # the outlier moved nothing
    assert (combine_mean(preds).value - 0.5).abs().max() > 0.04  # while it moves the plain mean


@pytest.mark.parametrize("k", [3, 5, 7, 9, 4, 6])
def test_s_is_half_plus_one(k):
    preds = torch.randn(k, 8, 4, generator=torch.Generator().manual_seed(k))
    s = combine_cvrzs(preds).selected.sum(1)
    assert n_selected(k) == k // 2 + 1
    assert (s == k // 2 + 1).all()
    if k % 2:
        assert (s == (k + 1) // 2).all()                         # Equation 9 for odd k


def test_matches_reference_equations():
    preds = torch.rand(5, 64, 4, generator=torch.Generator().manual_seed(1), dtype=torch.float64)
    value, mask = reference_cvrzs(preds.numpy(), 3)
    out = combine_cvrzs(preds)
    assert np.array_equal(out.selected.numpy(), mask)
    np.testing.assert_allclose(out.value.numpy(), value, rtol=0, atol=1e-12)


def test_ties_keep_lower_index():
    col = torch.tensor([1.0, -1.0, 1.0, -1.0, 0.0])              # energies 1, 1, 1, 1, 0: a four-way tie
    preds = col.view(5, 1, 1).repeat(1, 1, 2)                    # (5, 1, 2)
    assert combine_cvrzs(preds).selected[0].tolist() == [True, True, False, False, True]
    swapped = preds[[1, 0, 3, 2, 4]]                             # the same values, other owners
    assert combine_cvrzs(swapped).selected[0].tolist() == [True, True, False, False, True]


def test_zero_spread_is_zero_z_and_finite():
    same = torch.full((5, 3, 4), 0.25)
    out = combine_cvrzs(same)
    assert torch.equal(zscores(same), torch.zeros_like(same))
    assert torch.equal(out.value, torch.full((3, 4), 0.25)) and torch.equal(out.spread, torch.zeros(3, 4))
    assert out.selected[:, :3].all() and not out.selected[:, 3:].any()


def test_constant_column_does_not_change_the_choice():
    preds = torch.rand(5, 16, 3, generator=torch.Generator().manual_seed(2))
    with_const = torch.cat([preds, torch.full((5, 16, 1), 0.7)], -1)        # an output all models agree on
    assert torch.equal(combine_cvrzs(with_const).selected, combine_cvrzs(preds).selected)


def test_selection_is_invariant_to_output_units():
    preds = torch.rand(5, 32, 4, generator=torch.Generator().manual_seed(4), dtype=torch.float64)
    scaled = preds * torch.tensor([1.0, 1000.0, 0.01, 3.0], dtype=torch.float64) + 5.0  # Eq. 7 standardises
    assert torch.equal(combine_cvrzs(scaled).selected, combine_cvrzs(preds).selected)


def test_spread_is_std_of_selected_models():
    preds = torch.rand(5, 10, 4, generator=torch.Generator().manual_seed(5), dtype=torch.float64)
    out = combine_cvrzs(preds)
    for j in range(10):
        chosen = preds[out.selected[j], j]                        # (s, D)
        torch.testing.assert_close(out.spread[j], chosen.std(0, correction=0))


# ---- K-Means and the evaluation table ----------------------------------------------------------

def reference_kmeans(points: np.ndarray) -> np.ndarray:
    """Brute force over every 2-partition: the lowest-SSE split's larger cluster's centroid."""
    k = len(points)
    best = None
    for r in range(1, k // 2 + 1):
        for a in itertools.combinations(range(k), r):
            b = [i for i in range(k) if i not in a]
            sse = sum(((points[list(c)] - points[list(c)].mean(0)) ** 2).sum() for c in (a, b))
            if best is None or sse < best[0] - 1e-12:
                best = (sse, a, b)
    _, a, b = best
    return points[list(b if len(b) > len(a) else a)].mean(0)


def test_kmeans_majority_centroid_matches_brute_force():
    preds = torch.rand(5, 40, 3, generator=torch.Generator().manual_seed(6), dtype=torch.float64)
    out = combine_kmeans(preds)
    for j in range(40):
        np.testing.assert_allclose(out.value[j].numpy(), reference_kmeans(preds[:, j].numpy()), atol=1e-12)
    assert (out.selected.sum(1) >= 3).all()


def test_kmeans_two_groups():
    preds = torch.tensor([[0.1], [0.12], [0.9], [0.11], [0.95]]).view(5, 1, 1)
    out = combine_kmeans(preds)
    assert out.selected[0].tolist() == [True, True, False, True, False]
    assert float(out.value) == pytest.approx(0.11)


def test_registry_and_table_rows():
    assert COMBINERS.names() == ["cvrzs", "kmeans", "mean"]
    preds = torch.rand(5, 20, 4, generator=torch.Generator().manual_seed(7))
    target = torch.rand(20, 4, generator=torch.Generator().manual_seed(8))
    table = evaluate_combiners(preds, target)
    members = [float((p - target).abs().mean()) for p in preds]
    assert table["single"]["members"] == pytest.approx(members)
    assert table["single"]["std"] == pytest.approx(float(np.std(members, ddof=1)))
    assert table["mean"] == pytest.approx(float((preds.mean(0) - target).abs().mean()))


# ---- generic training: an MLP on a tabular set -------------------------------------------------

def tabular(n: int = 400, seed: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    x = torch.rand(n, 4, generator=g) * 2 - 1                                      # (N, 4)
    y = torch.stack([torch.sin(2 * x[:, 0]) + x[:, 1] * x[:, 2], x[:, 3] ** 2 - x[:, 0]], 1)  # (N, 2)
    return x, y + 0.02 * torch.randn(y.shape, generator=g)


def mlp(i: int) -> nn.Module:
    return nn.Sequential(nn.Linear(4, 32), nn.ReLU(), nn.Linear(32, 32), nn.ReLU(), nn.Linear(32, 2))


CFG = CVRZSConfig(k=5, lr_stages=(0.01, 0.001), epochs=25, patience=5, batch_size=64, seed=0)


@pytest.fixture(scope="module")
def trained():
    before = torch.get_num_threads()
    torch.set_num_threads(1)          # module scope runs before the one_torch_thread fixture
    x, y = tabular()
    ens = CVRZS(mlp, CFG)
    states = ens.fit(x[:300], y[:300])
    torch.set_num_threads(before)
    return ens, states, x, y


def test_mlp_ensemble_learns(trained):
    ens, _, x, y = trained
    xt, yt = x[300:], y[300:]
    baseline = float((y[:300].mean(0) - yt).abs().mean())                 # predict the training mean
    table = evaluate_combiners(ens.forward_all(xt), yt)
    assert table["single"]["mean"] < 0.5 * baseline
    assert table["cvrzs"] < table["single"]["mean"] and table["mean"] < table["single"]["mean"]


def test_each_member_keeps_its_best_validation_weights(trained):
    ens, states, x, y = trained
    for model, fold, st in zip(ens.members, make_folds(300, CFG.k, CFG.seed), states):
        best = min(r["val_loss"] for r in st.history)
        assert st.best_val == best and st.stages_done == len(CFG.lr_stages)
        assert mean_loss(model, x[:300], y[:300], fold.val, "l1", 64) == pytest.approx(best, rel=1e-5)


def test_early_stopping_follows_patience(trained):
    _, states, _, _ = trained
    for st in states:
        best = float("inf")
        for stage in range(len(CFG.lr_stages)):
            rows = [r for r in st.history if r["stage"] == stage]
            stale = 0
            for r in rows:
                stale = 0 if r["val_loss"] < best else stale + 1
                best = min(best, r["val_loss"])
            assert len(rows) == CFG.epochs or stale == CFG.patience


def test_training_is_deterministic():
    x, y = tabular(120, seed=1)
    cfg = CVRZSConfig(k=3, lr_stages=(0.01,), epochs=3, patience=3)
    a, b = CVRZS(mlp, cfg), CVRZS(mlp, cfg)
    a.fit(x, y), b.fit(x, y)
    for ma, mb in zip(a.members, b.members):
        assert all(torch.equal(p, q) for p, q in zip(ma.state_dict().values(), mb.state_dict().values()))
    assert not torch.equal(a.members[0][0].weight, a.members[1][0].weight)      # members differ


def test_batched_forward_matches_sequential(trained):
    ens, _, x, _ = trained
    torch.testing.assert_close(ens.forward_all(x[:50]), ens.forward_sequential(x[:50]), rtol=1e-5, atol=1e-6)
    out = ens.predict(x[:50])
    assert out.value.shape == (50, 2) and out.spread.shape == (50, 2) and out.selected.shape == (50, 5)


def test_bad_targets():
    x, y = tabular(60)
    y[17, 1] = float("nan")
    with pytest.raises(LfdUserError, match="row 17"):
        CVRZS(mlp, CFG).fit(x, y)
    with pytest.raises(LfdUserError, match="does not match"):
        CVRZS(mlp, CFG).fit(x, y[:10])
    with pytest.raises(LfdUserError, match="only 3 training samples"):
        CVRZS(mlp, CFG).fit(x[:3], tabular(3)[1])
