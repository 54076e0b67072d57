# Detector for `lfd eval pick` on a busy 2-core machine (eval/pick_recipe.md): the oneshot9 recipe
# (train/detector_oneshot9.yaml, 20 CPU-minutes) cut to 10 CPU-minutes or 25 wall-clock minutes,
# whichever ends first, so the whole pick chain trains and evaluates inside an hour.
#
#   lfd train detector --config train/pick_detector.yaml --out outputs/pick/detector
data: /work/gen/oneshot9/data.yaml
backend: tiny
model: tiny-s
imgsz: 416                 # 640x480 images -> a 416x320 input (rect: true)
rect: true
epochs: 30
batch: 8                   # more updates per CPU-second than 16
lr: 0.002
cpu_budget_min: 10         # stop, with the learning rate annealed, at 10 CPU-minutes
time_budget_min: 25        # ... or at 25 minutes of wall-clock time
max_train_images: 3000
conf_threshold: 0.5        # absence threshold (seed 003 §3.2)
threads: 2
seed: 0
