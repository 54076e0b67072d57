# The mobile robot's monocular depth network (seed 002's second simulation: depth at the blocks from
# the RGB image alone), from scratch on head-camera views of seeded testbeds with the renderer's true
# depth (lfd.sim.arena_views.depth_view: facing the repository, close behind a block, anywhere).
#
#   lfd sim arena-views --depth --images 2000 --seed 60000 --out outputs/mobile/depth_views     # ~0.6 s a view
#   lfd sim arena-views --depth --images 1000 --seed 62000 --out outputs/mobile/depth_views_b   # (beside it: 2 cores)
#   lfd train depth --config train/depth_arena.yaml --data outputs/mobile/depth_views outputs/mobile/depth_views_b \
#       --out outputs/mobile/depth --results eval/results/depth_arena
# View seeds 60000+ are apart from every trial's seed.  The U-Net reads the image at 208 px with the
# floor's depth from the calibrated camera (lfd.models.depth.floor_prior) and predicts the log depth
# as a residual on it.  Embedded as lfd/assets/mobile/depth (the default of `lfd eval mobile --depth mono`).
# Measured (eval/results/depth_arena.md, 300 held-out views): blocks 0.3-1.5 m median |error| 1.90 cm
# (the issue's bar is 2 cm), 0.1-0.3 m 0.98 cm, the wall ahead 2.5 cm; on 300 renders of fresh seeds
# 64000+ 1.83 cm (eval/results/depth_arena_fresh.json).  4000 steps took 47.9 CPU-min (25 min wall on
# 2 threads); the budget is a guard above it: a run repeats byte for byte when it ends on `steps`, not
# on the budget (process CPU time varies).  At 50 CPU-min an earlier run stopped at step 3737: 2.11 cm.
width: 12
levels: 4
scale: 0.5
crop: 128
steps: 4000
batch: 8
lr: 0.002
object_weight: 4.0
seed: 0
threads: 2
cpu_budget_min: 70
