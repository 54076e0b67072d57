"""Scenes: MJCF builders registered by name.  Each returns a `Scene` (model XML + assets + layout).

    from lfd.sim.scenes import SCENES, SceneConfig, build_scene
    scene = build_scene("pour", SceneConfig())
    model = scene.compile()

`base` holds what every scene shares (the table, `SceneConfig`, `Scene`, the `SCENES` registry);
one module per scene registers it: `pour` ("pour", "panda_pour"), `workspace` ("workspace": the
one-shot mat and its renders), `pick` ("pick": the Panda, the mat and a bin).  Importing this
package imports them all, so `SCENES` is complete.

Frames: world z up, the table top at `TABLE_HEIGHT`; a container body's origin is its base centre.
"""

from lfd.sim.scenes.base import (_HEADER, CAMERA_NAME, HAND, ROBOT_BASE, SCENES, TABLE_CENTRE, TABLE_HALF,
                                 TABLE_HEIGHT, Scene, SceneConfig, _table, build_scene)
from lfd.sim.scenes import pour, workspace, pick  # each registers its scenes in SCENES

__all__ = ["CAMERA_NAME", "HAND", "ROBOT_BASE", "SCENES", "TABLE_CENTRE", "TABLE_HALF", "TABLE_HEIGHT", "Scene",
           "SceneConfig", "_HEADER", "_table", "build_scene", "pick", "pour", "workspace"]
