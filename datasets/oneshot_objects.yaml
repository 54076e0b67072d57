# Recipe: the one-shot paper's nine objects (seed 003 §4: nut, pen, eraser, screw, screwdriver,
# spoon, glue stick, USB stick, lip corrector) rendered in the sim's workspace scene, augmented
# to 30,000 train / 3,000 test images (the paper's counts).  Regenerate (about 5 min, ~2.5 GB):
#
#   lfd augment recipe datasets/oneshot_objects.yaml --out sets/oneshot9
#
# which is the same as
#   lfd augment render-defaults --group oneshot9 --out inputs/oneshot9
#   lfd augment generate --objects inputs/oneshot9/objects.yaml --config configs/augment.yaml --seed 0 --out sets/oneshot9
# Smaller sets: add --n 3000 (test = n / 10).  Format: lfd/augment/__init__.py.
description: nine one-shot desk objects, top camera 640x480, 30000 + 3000 images
group: oneshot9
config: ../configs/augment.yaml
seed: 0
n_train: 30000
n_test: 3000
