# lfd augment generator: the defaults (lfd/augment/config.py documents every field).
#   lfd augment generate --objects inputs/oneshot9/objects.yaml --config configs/augment.yaml --seed 0 --out sets/oneshot9
n_train: 30000                 # seed 003 §3.1: 30,000 training and 3,000 evaluation images
n_test: 3000
objects_per_image: [1, 5]      # each registered object at most once per image
rotation_deg: [-180.0, 180.0]
scale: [0.8, 1.0]              # "reduced scaling": a fixed top camera never sees objects larger
flip_h: 0.5
flip_v: 0.5
brightness: [-30.0, 30.0]      # seed 002 §5.1: brightness changes (0-255 levels added)
contrast: [0.8, 1.2]
placement_tries: 50
image_format: jpg              # PNG costs 30 ms per 640x480 image here, JPEG 2 ms
jpeg_quality: 95
png_compression: 1
crop_size: 128                 # CVR-ZS regression crops, 128 x 128
crop_margin: 0.15
subtract:
  ssim_sigma: 1.5
  denoise_sigma: 1.5
  open_px: 1
  close_px: 2
  min_dissimilarity: 0.15
  min_area_px: 12
  refine_rim: true
  rim_min_difference: 12
