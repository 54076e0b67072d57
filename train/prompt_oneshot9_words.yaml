# The one-shot paper's prompt classifier (seed 003 §3.2) for its nine objects, with the offline
# MiniLM encoder (384 -> 256 -> 9) in place of CLIP, trained also on other names and descriptions
# of the objects (issue #23), evaluated on held-out descriptive commands.
#
#   lfd train prompt --config train/prompt_oneshot9_words.yaml --out outputs/prompt/oneshot9_words --results eval/results/prompt_oneshot9_words
objects: [nut, pen, eraser, screw, screwdriver, spoon, glue_stick, usb_stick, lip_corrector]
encoder: minilm
hidden: 256
epochs: 60
threshold: 0.6               # top probability under it: rejected (no registered object named)
templates_per_object: 400    # of the 3 608 templates: 3 600 object sentences
templates_per_distractor: 30 # outlier exposure: ~3 900 sentences of 130 unregistered objects
catalogue_per_name: 15       # and ~8 000 of ImageNet's and COCO's other object names
mined_outliers: 300          # and the 300 vocabulary words nearest the names (hard outliers)
compound_per_name: 6         # and ~7 000 of things named after a name's word: glue gun, pen holder (1 175)
seed: 0
# Other names and descriptions: the head trains on them as on the names.  Written from what each
# object is, after eval/prompts/oneshot9_descriptive.yaml was committed, never copied from it; the
# last ones of each object on 2026-12-22 after the development files' errors had been read, before
# oneshot9_descriptive_fresh.yaml was first evaluated.
templates_per_description: 60
# Each held-out set is used once, for the reported numbers, and is a development set from then:
# oneshot9_descriptive_fresh.yaml (2026-12-24: right 0.970, wrong 0.020, unknown rejected 0.861);
# fresh2 (2026-12-25, before the compounds and the 0.6 threshold: right 0.922, wrong 0.033,
# unknown rejected 0.775); fresh3 (2026-12-25, with them, before the classifier dropped clauses of
# what is not wanted: right 0.889, wrong 0.022, unknown rejected 0.900, the reported numbers).  The
# compounds and the threshold were chosen on the four sets before fresh3 (333 commands, 118
# unknown): right 0.946 -> 0.919, wrong 0.018 -> 0.015, unknown rejected 0.864 -> 0.924; the
# dropped negations ("the screw, not the screwdriver") after fresh3's errors were read (same sets:
# right 0.925, wrong 0.012).  All five are development sets now.  The next held-out set,
# oneshot9_descriptive_fresh4.yaml (90 known, 40 unknown, no command shared with the other five),
# was written on 2026-12-25 before any further change and has not been scored: put it first in
# `commands:` for its one use, after the next change.
commands: [eval/prompts/oneshot9_descriptive_fresh3.yaml, eval/prompts/oneshot9_descriptive_fresh2.yaml,
           eval/prompts/oneshot9_descriptive_fresh.yaml, eval/prompts/oneshot9_descriptive.yaml,
           eval/prompts/oneshot9_descriptive_dev.yaml]
words:
  - name: nut
    aliases: [hex nut, hexagon nut, threaded nut, steel nut]
    descriptions: [hexagonal metal fastener, metal part with a threaded hole that screws onto a bolt,
                   fastener that tightens onto a bolt, six-sided nut for a bolt, nut you screw onto a bolt by hand,
                   ring with a thread inside that goes on a bolt, hexagon-shaped fastener with a hole, what a bolt is tightened with at its end]
  - name: pen
    aliases: [ballpoint pen, ballpoint, biro, ink pen, rollerball pen]
    descriptions: [thing for writing in ink, thing people write on paper with, writing instrument,
                   pen for writing notes, something i can take notes with, tool for writing a letter, stick of ink to scribble with]
  - name: eraser
    aliases: [rubber, pencil eraser, india rubber, rubber eraser]
    descriptions: [block that rubs out pencil marks, thing for removing pencil writing,
                   soft rubber for erasing mistakes, something to erase pencil lines, thing to rub out a mistake in pencil]
  - name: screw
    aliases: [wood screw, machine screw, phillips screw, slotted screw]
    descriptions: [threaded metal pin with a head that is driven into wood, pointed fastener with a spiral thread,
                   small fastener you turn into a hole, screw for fixing things to a wall,
                   fastener that a screwdriver drives into wood, small threaded spike, spiral metal pin you turn in]
  - name: screwdriver
    aliases: [driver, phillips screwdriver, flathead screwdriver, flat screwdriver, turnscrew, screw driver]
    descriptions: [hand tool for driving screws in and out, tool with a handle and a shaft that turns screws,
                   tool to tighten or loosen a screw, tool you need to screw or unscrew something,
                   something for tightening screws, tool you turn screws with, tool for undoing screws,
                   what you use to unscrew a screw, tool whose tip fits the head of a screw]
  - name: spoon
    aliases: [teaspoon, tablespoon, soup spoon, dessert spoon]
    descriptions: [utensil for stirring and eating, cutlery with a small bowl at the end,
                   kitchen utensil for scooping soup or sugar, something to stir tea with, thing for eating cereal and yogurt]
  - name: glue_stick
    aliases: [glue, pritt stick, gluestick, paper glue, adhesive stick]
    descriptions: [solid glue in a twist-up tube, stick for gluing paper, something that sticks paper together, something for sticking paper, thing to glue a photo into an album]
  - name: usb_stick
    aliases: [usb drive, flash drive, thumb drive, memory stick, pen drive, usb key, usb flash drive]
    descriptions: [small storage device that plugs into a computer, stick for carrying files between computers,
                   portable memory for files, something to save my files on, stick you plug into a laptop to copy files]
  - name: lip_corrector
    aliases: [correction pen, correction fluid, tipp-ex, white-out, liquid paper, corrector, correction tape]
    descriptions: [pen of white fluid that covers ink mistakes, thing that paints over writing errors,
                   white correction liquid for typos, something to white out a typo, pen that covers mistakes with white]
