# The state-based ACT of policy_pour_state_act.yaml with the learning rate annealed (cosine, to 0
# over the run, 200 warm-up steps) instead of held at 3e-4: that recipe's loss flattened at ~0.09
# from step ~4500 at the constant rate.  The optimizer is ACT's preset spelled out (AdamW, weight
# decay 1e-4, gradients clipped at 10), because lerobot takes a scheduler only with
# use_policy_training_preset false.  Measured (eval/README.md, "Learned policies"): loss 0.050
# (the constant rate: 0.09) but 12/20 on the dev seeds 200-219 (the constant rate: 13/20): the
# better fit does not pour better, so policy_pour_state_act.yaml stays the headline.
#   lfd train policy --dataset outputs/rollouts/pour_clock --config train/policy_pour_state_act_cosine.yaml --out outputs/train/pour_state_act_cosine
type: act
steps: 6000
batch_size: 64
seed: 1000
log_freq: 100
save_freq: 2000
num_workers: 1
budget_cpu_min: 60
lerobot:
  policy.input_features: {"observation.environment_state": {"type": "ENV", "shape": [11]}}
  policy.chunk_size: 10
  policy.n_action_steps: 5
  policy.dim_model: 256
  policy.n_heads: 8
  policy.dim_feedforward: 1024
  policy.n_encoder_layers: 4
  policy.n_decoder_layers: 1
  policy.dropout: 0.0
  policy.use_vae: false
  use_policy_training_preset: false
  optimizer.type: adamw
  optimizer.lr: 0.0003
  optimizer.weight_decay: 0.0001
  optimizer.grad_clip_norm: 10.0
  scheduler.type: cosine_annealing_with_warmup
  scheduler.num_warmup_steps: 200
