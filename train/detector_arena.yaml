# The blocks5 detector for the mobile testbed (seed 002 §5.1: YOLOv5s at 416 x 416, 5 classes,
# trained on its simulator's own images): lfd's CPU-sized `tiny` backend from scratch on head-camera
# views of seeded testbeds, boxes from the renderer's segmentation (lfd.sim.arena_views).
#
#   lfd sim arena-views --images 700 --seed 50000 --out outputs/mobile/views     # ~1.2 s a view
#   lfd train detector --config train/detector_arena.yaml --out outputs/mobile/detector
#   lfd eval detector --model outputs/mobile/detector --data outputs/mobile/views/data.yaml --out eval/results/detector_arena
# View seeds 50000+ are apart from every trial's seed (the trials' testbeds are never trained on).
# Budget: 35 CPU-minutes (two threads) or 25 wall-clock minutes, whichever ends first (it ran 22
# epochs).  Test views (eval/results/detector_arena): mAP50 0.66, recall 0.58 at conf 0.5 (red
# cubes and far, small blocks missed most); 20 CPU-minutes on one thread gave 0.68 / 0.61, no
# worse.  The controller reads it at conf 0.3 and only near the repository.  Embedded as
# lfd/assets/mobile/detector (the default of `lfd eval mobile`).
data: outputs/mobile/views/data.yaml
backend: tiny
model: tiny-s
imgsz: 416
rect: true                 # the views are square: a 416 x 416 input
epochs: 40
batch: 8
lr: 0.002
cpu_budget_min: 35
time_budget_min: 25
conf_threshold: 0.5
threads: 2
seed: 0
