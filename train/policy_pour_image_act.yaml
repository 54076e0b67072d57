# Image-based ACT for the pour: the front camera at 128 x 96 (rollouts recorded with
# `--images --image-size 128x96`) and observation.state (9 joints), no scene state.  ResNet-18
# from scratch (no ImageNet weights offline), shrunk transformer, chunks as the state recipe.
# Sized for this 2-core CPU machine (<= 60 CPU-min): about one pass over 80 scenes' frames.
# Measured (eval/README.md): 50.9 CPU-min on 76 one-mode rollouts; 0/50 on fresh seeds (not grasped).
#   lfd train policy --dataset outputs/rollouts/img_s --config train/policy_pour_image_act.yaml --out outputs/train/pour_image_act
type: act
steps: 2500
batch_size: 16
seed: 1000
log_freq: 50
save_freq: 500
num_workers: 1
budget_cpu_min: 60
lerobot:
  policy.input_features: {"observation.state": {"type": "STATE", "shape": [9]}, "observation.images.front": {"type": "VISUAL", "shape": [3, 96, 128]}}
  policy.chunk_size: 10
  policy.n_action_steps: 5
  policy.dim_model: 256
  policy.n_heads: 8
  policy.dim_feedforward: 1024
  policy.n_encoder_layers: 2
  policy.n_decoder_layers: 1
  policy.dropout: 0.0
  policy.use_vae: false
  policy.optimizer_lr: 0.0001
  policy.optimizer_lr_backbone: 0.0001
