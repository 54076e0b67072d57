# Recipe: the construction thesis's five blocks (seed 002 Table 4.1: red cube, red cylinder, red
# sphere, green cube, green cylinder) rendered in the sim's workspace scene and augmented with the
# thesis's brightness changes and mirroring (seed 002 §5.1) plus the one-shot paper's rotations.
#
#   lfd augment recipe datasets/blocks_objects.yaml --out sets/blocks5
#
# Format: lfd/augment/__init__.py.
description: five construction blocks, top camera 640x480, 30000 + 3000 images
group: blocks5
config: ../configs/augment.yaml
seed: 0
n_train: 30000
n_test: 3000
