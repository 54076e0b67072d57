# State-based ACT for the pour with the joints: observation.state (9 joints) + the
# observation.environment_state of train/policy_pour_state_act.yaml (the perceived containers and
# the clock); everything else as there.  The comparison row of eval/README.md, "Learned policies":
# the joints are what a policy of the robot state stalls on in closed loop.
#   lfd train policy --dataset outputs/rollouts/pour_clock --config train/policy_pour_joints_act.yaml --out outputs/train/pour_joints_act
type: act
steps: 6000
batch_size: 64
seed: 1000
log_freq: 100
save_freq: 2000
num_workers: 1
budget_cpu_min: 60
lerobot:
  policy.input_features: {"observation.state": {"type": "STATE", "shape": [9]}, "observation.environment_state": {"type": "ENV", "shape": [11]}}
  policy.chunk_size: 10
  policy.n_action_steps: 5
  policy.dim_model: 256
  policy.n_heads: 8
  policy.dim_feedforward: 1024
  policy.n_encoder_layers: 4
  policy.n_decoder_layers: 1
  policy.dropout: 0.0
  policy.use_vae: false
  policy.optimizer_lr: 0.0003
