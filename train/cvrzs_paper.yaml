# CVR-ZS grasp regressors as in seed 003 §3.3 and §4 (a GPU recipe: hours on 2 CPU cores):
#   lfd train cvrzs --data /work/gen/oneshot9 --all-objects --config train/cvrzs_paper.yaml --out outputs/cvrzs_paper
# The paper fine-tunes ImageNet weights; none can be downloaded here, so the backbone starts from
# random weights unless --pretrained-weights PATH gives a local torchvision resnet34 state dict.
model:
  backbone: resnet34
  input_size: 128
  angle_encoding: doubled        # `scaled` gives the paper's literal four outputs (A jumps at 0/180 deg)
  pretrained_weights: null
train:
  k: 5
  seed: 0
  lr_stages: [0.006, 0.001, 0.0001]
  epochs: 100
  patience: 20
  batch_size: 32
  loss: l1
data:
  max_crops: null                # every training crop
  max_test_crops: null
  test_fraction: 0.2
threads: 2
