"""Policies: observations in, end-effector plans out (never the simulator's truth).

- `pour`: the thesis's one-shot pour (§6.2 alignment of the source to the target as in the demo's
  first frame, §6.3 replay of the demo's per-step displacements and rotational changes).
- `dinobot`: the §5 baseline (retrieve the most similar demo by a global image descriptor, replay
  its trajectory relative to the grasped object, no alignment to the target).
"""
