# CVR-ZS grasp regressors for `lfd eval pick` (eval/pick_recipe.md): the small CPU recipe
# (train/cvrzs_small.yaml) with shorter stages and fewer crops, so an object trains in about
# 2-3 CPU-minutes; k = 5 members on disjoint folds and the Z-score combiner as in §3.3.
#
#   lfd train cvrzs --data /work/gen/oneshot9 --all-objects --config train/pick_cvrzs.yaml --out outputs/pick/cvrzs
model:
  backbone: resnet_tiny
  input_size: 64
  angle_encoding: doubled
train:
  k: 5
  seed: 0
  lr_stages: [0.006, 0.001, 0.0001]
  epochs: 6                      # at most, per stage (small: 25, paper: 100)
  patience: 3
  batch_size: 64
  loss: l1
data:
  max_crops: 600
  max_test_crops: 200
  test_fraction: 0.2
threads: 2
