# Laptop-sized augment run for smoke tests: 40 + 8 images, PNG, no jitter.
#   lfd augment generate --objects inputs/blocks5/objects.yaml --config configs/augment_debug.yaml --out /tmp/blocks_debug
n_train: 40
n_test: 8
objects_per_image: [1, 3]
brightness: [0.0, 0.0]
contrast: [1.0, 1.0]
image_format: png
