# The blocks5 detector for the mobile testbed (seed 002 §5.1: YOLOv5s at 416 x 416, 5 classes,
# trained on its simulator's own images): lfd's CPU-sized `tiny` backend from scratch on head-camera
# views of seeded testbeds, boxes from the renderer's segmentation (lfd.sim.arena_views).
#
#   lfd sim arena-views --images 700 --seed 50000 --out outputs/mobile/views     # ~1.2 s a view
#   lfd train detector --config train/detector_arena.yaml --out outputs/mobile/detector
#   lfd eval detector --model outputs/mobile/detector --data outputs/mobile/views/data.yaml --out eval/results/detector_arena
# View seeds 50000+ are apart from every trial's seed (the trials' testbeds are never trained on).
# Budget: 35 CPU-minutes (two threads) or 25 wall-clock minutes, whichever ends first.  At 20
# CPU-minutes (one thread, 16 epochs) the test views gave mAP50 0.68 and recall 0.61 at conf 0.5,
# red cubes and spheres missed most: too few for the controller to keep its block in sight.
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
