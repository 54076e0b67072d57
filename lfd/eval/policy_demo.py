"""The learning loop in miniature, for `lfd demo`: robot rollouts of the human demo, a tiny
state-based ACT trained on them by lerobot-train, one closed-loop trial of it on the pour env.

    from lfd.eval.policy_demo import demo_policy
    row = demo_policy("lfd-demo/dataset", "lfd-demo/policy", seed=4)
    row["success"], row["rollouts_ok"], row["train_cpu_s"]

Sized to show the loop in about two minutes on a laptop CPU, not to learn the pour: a few hundred
steps on a handful of episodes.  The sized-up recipe and its measured success are in
train/policy_pour_state_act.yaml and eval/results/policies/.
"""

from __future__ import annotations

from pathlib import Path

from lfd.policies.scene_state import POUR_SCENE_NAMES

ROLLOUTS = 2            # scenes the replay demonstrator runs (all kept, successful or not)
STEPS = 150             # lerobot-train steps
TINY_ACT = {   # train/policy_pour_state_act.yaml's inputs and chunks, shrunk: the containers and the clock, no joints
    "policy.input_features": {"observation.environment_state": {"type": "ENV", "shape": [len(POUR_SCENE_NAMES)]}},
    "policy.chunk_size": 10, "policy.n_action_steps": 5, "policy.dim_model": 64, "policy.n_heads": 2,
    "policy.dim_feedforward": 128, "policy.n_encoder_layers": 1, "policy.n_decoder_layers": 1,
    "policy.use_vae": False, "policy.dropout": 0.0, "policy.optimizer_lr": 3e-4}


def demo_policy(dataset: str | Path, out: str | Path, seed: int = 0, rollouts: int = ROLLOUTS,
                steps: int = STEPS) -> dict:
    """Rollouts in OUT/rollouts, the checkpoint in OUT/train, the trial's recording in OUT."""
    from lfd.eval.rollouts import RolloutJob, write_rollouts
    from lfd.eval.runner import Episode, run_trials
    from lfd.models.policy_train import PolicyRecipe, train_policy
    from lfd.policies import PolicyOptions

    out = Path(out)
    job = RolloutJob("pour", "replay", episodes=rollouts, seed=seed + 1, from_dataset=str(dataset), env_state=True,
                     hand_yaw=1)   # every rollout kept: a short demo's replays may all fail, and the demo goes on
    doc = write_rollouts(job, out / "rollouts", progress=True)
    recipe = PolicyRecipe(steps=steps, batch_size=16, seed=seed, log_freq=50, save_freq=steps, lerobot=TINY_ACT)
    trained = train_policy(recipe, out / "rollouts", out / "train", echo=False)
    from lfd.eval.pour import demo_scene

    env_kwargs, meter_kwargs, _ = demo_scene(dataset, 0)
    opts = PolicyOptions(datasets=(Path(dataset),), checkpoint=Path(trained["checkpoint"]))
    trial = run_trials("pour", "lerobot", [Episode(seed + 1000)], opts, env_kwargs=env_kwargs,
                       meter_kwargs=meter_kwargs, rerun_dir=out)[0]
    return {"success": trial.success, "reason": trial.reason, "poured_fraction": trial.metrics.poured_fraction,
            "rollouts_ok": sum(e["success"] for e in doc["episodes"]), "rollouts": rollouts, "steps": steps,
            "train_cpu_s": trained["cpu_s"], "final_loss": trained["losses"][-1][1] if trained["losses"] else None}
