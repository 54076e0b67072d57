"""The papers' own numbers that lfd's results tables print beside ours (one place, cited).

    from lfd.eval.papers import CVRZS_TABLE1, PICK_TABLE3
"""

# seed 003 (one-shot grasping), Table 1: L1 on normalised outputs, pooled over the nine objects
CVRZS_TABLE1 = {"single": 0.0578, "mean": 0.0505, "kmeans": 0.0490, "cvrzs": 0.0482}
# seed 003, Table 2: L1 per object (without, with CVR-ZS)
CVRZS_TABLE2 = {"nut": (0.0788, 0.0694), "pen": (0.0476, 0.0370), "eraser": (0.0700, 0.0611),
                "screw": (0.0592, 0.0522), "screwdriver": (0.0655, 0.0372), "spoon": (0.0397, 0.0328),
                "glue_stick": (0.0523, 0.0473), "usb_stick": (0.0517, 0.0475), "lip_corrector": (0.0552, 0.0499)}
# seed 003, Table 3: pick-and-place success over 20 trials on a real Niryo Ned (rubber = eraser)
PICK_TABLE3 = {"nut": 0.90, "pen": 0.90, "eraser": 0.70, "screw": 0.85, "screwdriver": 0.90, "spoon": 0.75,
               "glue_stick": 0.80, "usb_stick": 0.65, "lip_corrector": 0.80}
# seed 002 (vision-only mobile pick and place), Simulations 1-2: 50 Gazebo trials each, open-loop arm
MOBILE_SEED002 = {"rgbd": (34, 50), "mono": (23, 50)}
