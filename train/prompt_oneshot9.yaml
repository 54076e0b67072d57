# The one-shot paper's prompt classifier (seed 003 §3.2) for its nine objects, with the offline
# MiniLM encoder (384 -> 256 -> 9) in place of CLIP (512 -> 256 -> 9; `--encoder clip
# --text-encoder-weights DIR` with a local checkpoint).
#
#   lfd train prompt --config train/prompt_oneshot9.yaml --out outputs/prompt/oneshot9 --results eval/results/prompt_oneshot9
objects: [nut, pen, eraser, screw, screwdriver, spoon, glue_stick, usb_stick, lip_corrector]
encoder: minilm
hidden: 256
epochs: 60
threshold: 0.5               # top probability under it: rejected (no registered object named)
templates_per_object: 400    # of the 3 608 templates: 3 600 object sentences
templates_per_distractor: 30 # outlier exposure: ~3 900 sentences of 130 unregistered objects
seed: 0
