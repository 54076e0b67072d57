# Detector for `lfd eval pick` (eval/pick_recipe.md): the oneshot9 recipe (train/detector_oneshot9.yaml)
# at a 14-minute wall-clock budget on 2 shared CPU cores, so the whole pick chain trains in under an hour.
#
#   lfd train detector --config train/pick_detector.yaml --out outputs/pick/detector
data: /work/gen/oneshot9/data.yaml
backend: tiny
model: tiny-s
imgsz: 416
epochs: 30
batch: 16
lr: 0.002
time_budget_min: 14        # stop and anneal at 14 min (wall clock)
max_train_images: 3000
conf_threshold: 0.5        # absence threshold (seed 003 §3.2)
threads: 2
seed: 0
