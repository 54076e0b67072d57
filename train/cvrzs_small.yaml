# CVR-ZS grasp regressors, the small CPU recipe (the defaults of `lfd train cvrzs`):
#   lfd train cvrzs --data /work/gen/oneshot9 --object pen --config train/cvrzs_small.yaml
# A 0.3 M-parameter ResNet at 64x64 instead of ResNet-34 at 128x128, and shorter stages, so that
# k = 5 members of one object train in minutes on 2 cores.  Same folds, schedule shape and combiners.
model:
  backbone: resnet_tiny          # lfd/models/backbones.py; the paper's is resnet34
  input_size: 64                 # crops (128 px from lfd augment) are resized to 64x64
  angle_encoding: doubled        # ((1 + cos 2A)/2, (1 + sin 2A)/2); `scaled` is the paper's 4 outputs
train:
  k: 5                           # members = disjoint validation folds (§3.3)
  seed: 0
  lr_stages: [0.006, 0.001, 0.0001]   # §4's Adam schedule
  epochs: 25                     # at most, per stage (paper: 100)
  patience: 5                    # (paper: 20)
  batch_size: 64
  loss: l1
data:
  max_crops: 2000                # training crops per object
  max_test_crops: 500
  test_fraction: 0.2             # used only where the set has no test split
threads: 2
