"""The MuJoCo world: scenes, containers, objects, the scripted demonstrator, renders, outcomes.

MuJoCo reads MUJOCO_GL when it is first imported; every lfd.sim module imports mujoco lazily,
after this package has defaulted it to EGL (headless; set MUJOCO_GL=osmesa where EGL is missing).
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
