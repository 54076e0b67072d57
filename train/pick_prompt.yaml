# Prompt classifier for `lfd eval pick` (eval/pick_recipe.md): the oneshot9 recipe
# (train/prompt_oneshot9.yaml) with fewer sentences per object, so it trains in about a minute.
#
#   lfd train prompt --config train/pick_prompt.yaml --out outputs/pick/prompt
objects: [nut, pen, eraser, screw, screwdriver, spoon, glue_stick, usb_stick, lip_corrector]
encoder: minilm
hidden: 256
epochs: 60
threshold: 0.5
templates_per_object: 200
templates_per_distractor: 15
seed: 0
