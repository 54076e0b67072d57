# State-based ACT for the pour: observation.environment_state = the two containers lfd's perception
# sees in the first frame + the seconds since the episode began (lfd.policies.scene_state); no
# images and no joints.  Sized for this 2-core CPU machine (<= 60 CPU-min).
# Why no joints: a policy of the measured joints stalled in closed loop (the joint targets lead
# the joints by the controller's lag; a policy that under-predicts the lead moves slower than its
# data and closes the gripper short of the grasp), while the clock is what the demonstrator's plan
# is indexed by (eval/README.md, "Learned policies"; train/policy_pour_joints_act.yaml keeps them).
# Rollouts with one grasp mode (`lfd dataset rollouts ... --hand-yaw +1 --rim-side +1`): the other
# yaw is half a wrist turn away and the other side of the rim a switch as the containers move, modes
# that ACT would average (one yaw, either side: 72 % on fresh seeds; one mode: 92 %, eval/README.md).  Short chunks, no VAE, no dropout: on
# these deterministic rollouts the 30-step chunks, the latent and dropout of ACT's defaults kept
# the loss at ~0.25.
#   lfd train policy --dataset outputs/rollouts/pour_side --config train/policy_pour_state_act.yaml --out outputs/train/pour_state_side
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
  policy.optimizer_lr: 0.0003
