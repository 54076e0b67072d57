# The one-shot paper's nine objects (seed 003 §3.1-3.2: YOLOv8 on 30 000 synthetic images) from
# `lfd augment recipe datasets/oneshot_objects.yaml --out /work/gen/oneshot9`, trained from scratch
# with lfd's CPU-sized `tiny` backend.  Budget: at most 20 CPU-minutes (process CPU time, one
# thread) and at most 70 wall-clock minutes on a shared machine, whichever ends first; the
# acceptance bound is 30 minutes on 2 cores = 60 CPU-minutes.
#
#   lfd train detector --config train/detector_oneshot9.yaml --out outputs/detector/oneshot9
#   lfd eval detector --model outputs/detector/oneshot9 --out eval/results/detector_oneshot9
data: /work/gen/oneshot9/data.yaml
backend: tiny
model: tiny-s
imgsz: 416                 # 640x480 images -> a 416x320 input (rect: true)
rect: true
epochs: 30
batch: 8                   # more updates per CPU-second than 16
lr: 0.002
cpu_budget_min: 20         # stop, with the learning rate annealed, at 20 CPU-minutes
time_budget_min: 70        # ... or at 70 minutes of wall-clock time
max_train_images: 3000     # a seeded subset when the set is larger (the recipe's 30 000)
conf_threshold: 0.5        # absence threshold (seed 003 §3.2)
threads: 1                 # one thread per run: the shared 2-core machine wastes less
seed: 0
