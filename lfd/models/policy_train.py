"""LeRobot policies trained on lfd datasets by LeRobot's own `lerobot-train` (no training loop of ours).

    from lfd.models.policy_train import PolicyRecipe, train_policy
    recipe = load_yaml(PolicyRecipe, "train/policy_pour_state_act.yaml")
    summary = train_policy(recipe, "outputs/rollouts/pour", "outputs/train/pour_state_act")

A recipe is the policy type, steps, batch size, seed and a mapping of further `lerobot-train`
flags (`policy.dim_model: 128`, ...).  lfd adds what this machine needs: the dataset root read
with pyav, no pretrained backbone (ImageNet weights are not reachable offline), CPU unless
`device` says otherwise, no Hub, no wandb; `processes` > 1 runs it under `accelerate launch` (data
parallel, lerobot's own way: each process takes batch_size samples a step, so the effective batch
is processes x batch_size); `episodes` trains on the dataset's first N episodes (lerobot-train's
`dataset.episodes`: curves of success against the data's size).  The command, its log, a loss
curve (loss.png) and the CPU time of the run (all processes) land in OUT; `resume=True` continues
from OUT's last checkpoint.
"""

from __future__ import annotations

import dataclasses
import json
import re
import resource
import shlex
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from lfd.errors import LfdUserError

POLICY_TYPES = ("act", "diffusion")
LOSS = re.compile(r"\bloss:\s*([0-9.eE+-]+)")
SUMMARY_FILE = "lfd_train.json"


@dataclass(frozen=True)
class PolicyRecipe:
    type: str = "act"
    steps: int = field(default=2000, metadata={"range": (1, 10_000_000)})
    batch_size: int = field(default=32, metadata={"range": (1, 4096)})
    seed: int = field(default=1000, metadata={"range": (0, 2**32 - 1)})
    log_freq: int = field(default=50, metadata={"range": (1, 1_000_000)})
    save_freq: int = field(default=1000, metadata={"range": (1, 10_000_000)})
    num_workers: int = field(default=0, metadata={"range": (0, 64)})
    device: str = "cpu"
    processes: int = field(default=1, metadata={"range": (1, 64)})   # >1: `accelerate launch` of lerobot-train
    episodes: int | None = field(default=None, metadata={"range": (1, 10_000_000)})   # the first N episodes only
    budget_cpu_min: float | None = None   # what the recipe is sized for (stated in results), not enforced
    lerobot: dict = field(default_factory=dict)   # more lerobot-train flags, without the leading --

    def __post_init__(self) -> None:
        if self.type not in POLICY_TYPES:
            raise ValueError(f"type {self.type!r}: choose one of {', '.join(POLICY_TYPES)}")


def _tool(name: str) -> str:
    path = Path(sys.executable).parent / name
    return str(path) if path.exists() else name


def _value(v) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    return json.dumps(v) if isinstance(v, (list, dict)) else str(v)


def check_dataset(root: Path, policy_type: str, episodes: int | None = None) -> dict:
    """The dataset's meta/info.json, or LfdUserError: a policy needs an action and an image or the
    scene state, and `episodes` (the first N) no more than the dataset has."""
    from lfd.datasets.local import check_local

    check_local(root)
    info = json.loads((root / "meta" / "info.json").read_text())
    feats = info["features"]
    has_view = any(k.startswith("observation.images.") for k in feats) or "observation.environment_state" in feats
    if "action" not in feats or "observation.state" not in feats or not has_view:
        raise LfdUserError(f"--dataset {root}: a {policy_type} policy needs action, observation.state and an image "
                           "or observation.environment_state; make one with `lfd dataset rollouts --env-state` "
                           "(or --images)")
    if episodes is not None and episodes > info["total_episodes"]:
        raise LfdUserError(f"--episodes {episodes}: {root} has {info['total_episodes']} episodes; pass at most that")
    if policy_type == "diffusion" and not any(k.startswith("observation.images.") for k in feats):
        raise LfdUserError(f"--dataset {root}: lerobot's diffusion policy needs an image feature; record the "
                           "rollouts with --images")
    return info


def _launcher(recipe: PolicyRecipe) -> list[str]:
    """lerobot-train itself, or under lerobot's own multi-process way: `accelerate launch
    --multi_gpu` (torchrun's processes; on a CPU-only machine accelerate joins them with gloo;
    `--cpu` would run a single process)."""
    train = _tool("lerobot-train")
    if recipe.processes == 1:
        return [train]
    return [_tool("accelerate"), "launch", "--multi_gpu", "--num_machines=1", "--mixed_precision=no",
            "--dynamo_backend=no", f"--num_processes={recipe.processes}", train]


def command(recipe: PolicyRecipe, root: Path, out: Path, resume: bool) -> list[str]:
    """The lerobot-train command line for `recipe` on the dataset at `root`, writing OUT."""
    if resume:
        cfg = out / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
        if not cfg.is_file():
            raise LfdUserError(f"--resume: {out} has no checkpoint to continue ({cfg} missing); run without --resume")
        return [*_launcher(recipe), f"--config_path={cfg}", "--resume=true", f"--steps={recipe.steps}"]
    from lfd.datasets.local import repo_id_of

    flags = {"dataset.repo_id": repo_id_of(root), "dataset.root": str(root), "dataset.video_backend": "pyav",
             "policy.type": recipe.type, "policy.device": recipe.device, "policy.push_to_hub": False,
             "steps": recipe.steps, "batch_size": recipe.batch_size, "seed": recipe.seed,
             "log_freq": recipe.log_freq, "save_freq": recipe.save_freq, "num_workers": recipe.num_workers,
             "wandb.enable": False, "output_dir": str(out), "job_name": out.name}
    if recipe.episodes is not None:
        flags["dataset.episodes"] = list(range(recipe.episodes))
    if recipe.type == "act":
        flags["policy.pretrained_backbone_weights"] = None      # offline: no ImageNet weights
    if recipe.type == "diffusion":
        flags.update({"policy.pretrained_backbone_weights": None, "policy.use_group_norm": True})
    flags.update(recipe.lerobot)
    return [*_launcher(recipe), *(f"--{k}={_value(v)}" for k, v in flags.items())]


def losses(log: str, log_freq: int, first_step: int = 0) -> list[tuple[int, float]]:
    """(step, loss) from lerobot-train's progress lines, one every `log_freq` steps."""
    values = [float(m.group(1)) for line in log.splitlines() if "smpl:" in line and (m := LOSS.search(line))]
    return [(first_step + log_freq * (i + 1), v) for i, v in enumerate(values)]


def plot_losses(points: list[tuple[int, float]], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    if points:
        ax.plot([p[0] for p in points], [p[1] for p in points])
        ax.set_yscale("log")
    ax.set_xlabel("step")
    ax.set_ylabel("training loss")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


EXIT_GRACE_S = 60     # after "End of training", how long the launched processes get to exit


def _wait(proc: subprocess.Popen, seconds: float) -> int | None:
    try:
        return proc.wait(seconds)
    except subprocess.TimeoutExpired:
        return None


def train_policy(recipe: PolicyRecipe, root: str | Path, out: str | Path, resume: bool = False,
                 echo: bool = True) -> dict:
    """Run lerobot-train; returns (and writes OUT/lfd_train.json) the command, steps, CPU time, losses."""
    root, out = Path(root), Path(out)
    total = check_dataset(root, recipe.type, recipe.episodes)["total_episodes"]
    if out.exists() and any(out.iterdir()) and not resume:
        raise LfdUserError(f"--out {out}: exists and is not empty; pass --resume to continue it, or a new folder")
    cmd = command(recipe, root, out, resume)
    if out.is_dir() and not any(out.iterdir()):
        out.rmdir()    # lerobot-train makes OUT itself and refuses one that exists
    before = _read_summary(out) if resume else {}
    log_lines: list[str] = []
    t0, c0 = time.monotonic(), _children_cpu()
    ended, hung = threading.Event(), threading.Event()
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) as proc:
        def watchdog() -> None:
            """Under torchrun a rank has hung at exit after the end of training (once, in the suite):
            stop the launch when it has not exited EXIT_GRACE_S after the end."""
            ended.wait()
            if _wait(proc, EXIT_GRACE_S) is None:
                hung.set()
                proc.terminate()

        if recipe.processes > 1:
            threading.Thread(target=watchdog, daemon=True).start()
        for line in proc.stdout:
            log_lines.append(line)
            if "End of training" in line:
                ended.set()
            if echo and ("smpl:" in line or "End of training" in line):
                print(line.rstrip(), flush=True)
    ended.set()
    log = "".join(log_lines)
    final = out / "checkpoints" / "last" / "pretrained_model" / "model.safetensors"
    if hung.is_set() and final.is_file():
        log += (f"\nlfd: training ended and its checkpoint is written, but a process had not exited {EXIT_GRACE_S} s "
                "later; it was stopped\n")
        proc.returncode = 0
    out.mkdir(parents=True, exist_ok=True)
    (out / "lerobot_train.log").write_text(log)
    if proc.returncode != 0:
        tail = [ln for ln in log.splitlines() if ln.strip()][-1:] or ["(no output)"]
        raise LfdUserError(f"lerobot-train failed (exit {proc.returncode}): {tail[0][:200]}; see {out / 'lerobot_train.log'}")
    points = before.get("losses", []) + losses(log, recipe.log_freq, before.get("steps_done", 0))
    plot_losses(points, out / "loss.png", f"{recipe.type} on {root.name}")
    summary = {"command": before.get("command", shlex.join(cmd)),   # the first run's; resumes listed below
               "resumed": before.get("resumed", []) + ([shlex.join(cmd)] if resume else []),
               "dataset": str(root), "recipe": dataclasses.asdict(recipe),
               "episodes_trained": recipe.episodes or total,
               "steps_done": recipe.steps, "wall_s": round(before.get("wall_s", 0) + time.monotonic() - t0, 1),
               "cpu_s": round(before.get("cpu_s", 0) + _children_cpu() - c0, 1), "losses": points,
               "checkpoint": str(out / "checkpoints" / "last" / "pretrained_model")}
    (out / SUMMARY_FILE).write_text(json.dumps(summary, indent=1) + "\n")
    return summary


def training_record(checkpoint: str | Path) -> dict | None:
    """What trained a checkpoint that `train_policy` wrote (OUT/checkpoints/<step>/pretrained_model):
    steps, CPU and wall seconds, the final loss, the dataset and how many of its episodes; None for
    a checkpoint made elsewhere."""
    out = Path(checkpoint).parents[2]          # as given: a relative path stays relative in results
    s = _read_summary(out)
    if not s:                                  # given through a link: the summary is beside the real checkpoint
        out = Path(checkpoint).resolve().parents[2]
        s = _read_summary(out)
    if not s:
        return None
    episodes = s.get("episodes_trained")
    if episodes is None:     # a summary written before episodes_trained: the dataset's count, if it is still there
        info = Path(s["dataset"]) / "meta" / "info.json"
        episodes = json.loads(info.read_text())["total_episodes"] if info.is_file() else None
    return {"train_dir": str(out), "steps": s["steps_done"], "cpu_s": s["cpu_s"], "wall_s": s["wall_s"],
            "final_loss": s["losses"][-1][1] if s["losses"] else None, "dataset": s["dataset"],
            "episodes_trained": episodes, "recipe": s["recipe"]}


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _read_summary(out: Path) -> dict:
    path = out / SUMMARY_FILE
    return json.loads(path.read_text()) if path.is_file() else {}
