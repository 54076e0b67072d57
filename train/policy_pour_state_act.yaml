# State-based ACT for the pour: observation.state (9 joints) + observation.environment_state (the two
# containers lfd's perception sees in the first frame), no images.  Sized for this 2-core CPU machine.
# Rollouts with one hand yaw (`lfd dataset rollouts ... --hand-yaw +1`): the other yaw is half a
# wrist turn away, a second mode that ACT would average.
#   lfd train policy --dataset outputs/rollouts/pour_state --config train/policy_pour_state_act.yaml --out outputs/train/pour_state_act
type: act
steps: 10000
batch_size: 32
seed: 1000
log_freq: 100
save_freq: 1000
num_workers: 0
budget_cpu_min: 60
lerobot:
  policy.chunk_size: 30
  policy.n_action_steps: 1              # with temporal ensembling: a chunk every step, overlapping chunks averaged
  policy.temporal_ensemble_coeff: 0.01  # ACT's own (Zhao et al. 2023): w_i = exp(-0.01 i), the oldest first
  policy.dim_model: 128
  policy.n_heads: 4
  policy.dim_feedforward: 512
  policy.n_encoder_layers: 2
  policy.n_decoder_layers: 1
  policy.latent_dim: 16
  policy.n_vae_encoder_layers: 2
  policy.optimizer_lr: 0.0003
