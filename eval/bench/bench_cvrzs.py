"""CVR-ZS inference latency: one member vs all k = 5 in one vmap'd pass vs k sequential calls.

    .venv/bin/python eval/bench/bench_cvrzs.py                       # both recipes, batch 1, 8, 32
    .venv/bin/python eval/bench/bench_cvrzs.py --threads 1 --batch 1 8 --configs small

Members are untrained (latency does not depend on the weights), in eval mode, under no_grad; the
input is already preprocessed.  The ensemble time includes the Z-score selection (Eq. 7-10).
Each cell is the median of --repeats timed calls after two warm-up calls, the three variants
timed in turn within each repeat.  The acceptance target is ensemble / one <= 2 at the same batch.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

CONFIGS = {"small": ("resnet_tiny", 64), "paper": ("resnet34", 128)}   # train/cvrzs_{small,paper}.yaml


def interleaved_ms(fns: list, repeats: int) -> list[float]:
    """Median ms of each function, timed in turn within every repeat so that a change in the
    machine's load (shared cores) hits all of them alike."""
    for fn in fns:
        fn(), fn()
    times = [[] for _ in fns]
    for _ in range(repeats):
        for fn, t in zip(fns, times):
            t0 = time.perf_counter()
            fn()
            t.append(time.perf_counter() - t0)
    return [1000 * statistics.median(t) for t in times]


def bench(name: str, batches: list[int], k: int, repeats: int) -> list[str]:
    import torch

    from lfd.models.cvrzs import CVRZSConfig
    from lfd.models.grasp_regressor import GraspConfig, GraspCVRZS

    backbone, size = CONFIGS[name]
    model = GraspCVRZS(GraspConfig(backbone=backbone, input_size=size), CVRZSConfig(k=k)).eval()
    ens, one = model.ensemble, model.ensemble.members[0]
    rows = []
    for b in batches:
        x = torch.randn(b, 3, size, size)
        with torch.no_grad():
            t_one, t_ens, t_seq = interleaved_ms(
                [lambda: one(x), lambda: ens.predict(x), lambda: ens.combine(ens.forward_sequential(x))], repeats)
        rows.append(f"| {name} ({backbone}, {size}x{size}) | {b} | {t_one:.2f} | {t_ens:.2f} | {t_seq:.2f} "
                    f"| {t_ens / t_one:.2f}x | {t_seq / t_one:.2f}x |")
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    ap.add_argument("--batch", nargs="+", type=int, default=[1, 8, 32])
    ap.add_argument("--k", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()

    import torch

    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    print(f"torch {torch.__version__}, {platform.processor() or platform.machine()}, {args.threads} threads, "
          f"k = {args.k}, load average {os.getloadavg()[0]:.2f}")
    print("| recipe | batch | one member, ms | k members, vmap + CVR-ZS, ms | k sequential + CVR-ZS, ms "
          "| vmap / one | sequential / one |")
    print("|---|---|---|---|---|---|---|")
    for name in args.configs:
        for row in bench(name, args.batch, args.k, args.repeats):
            print(row, flush=True)


if __name__ == "__main__":
    main()
