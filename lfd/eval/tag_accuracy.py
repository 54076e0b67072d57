"""AprilTag pose accuracy from the mobile robot's head camera against the testbed's truth (seed 002's
tags: tag36h11, 18 cm), over distances 1-3 m, sideways offsets and headings, per camera size and
with or without the upright prior.

    python -m lfd.eval.tag_accuracy --out eval/results/tags

Each view puts the robot facing the repository's tag from `distance` metres (camera to wall),
`offset` metres to the side, turned by `heading` rad; views where the tag is out of the image are
counted as not seen.  Errors: the tag's position (cm) and orientation (degrees) in the camera frame.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace

import numpy as np

DISTANCES = (1.0, 1.5, 2.0, 2.5, 3.0)
SIDEWAYS = ((0.0, 0.0), (0.3, 0.0), (-0.4, -0.15), (0.2, 0.25), (-0.2, 0.05), (0.1, -0.1))
SIZES = (416, 832)


def view_errors(distance: float, offset: float, heading: float, size: int) -> dict:
    """One view: the tag's truth and what the detector made of it, free and upright."""
    import mujoco

    from lfd.perception.tags import detect_tags
    from lfd.sim.arena import HALF, REPOSITORY, TAG_SIZE, make_arena, testbed_zones
    from lfd.sim.mobile_robot import ROBOT, camera_up
    from lfd.sim.render import CameraRenderer

    robot = replace(ROBOT, camera_size=size)
    y = testbed_zones()[REPOSITORY].centre[1] + offset          # the repository's tag hangs there
    arena = make_arena(0, robot=robot, start=(HALF[0] - distance - robot.camera_pos[0], y, heading))
    model = arena.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with CameraRenderer(model, "robot/head", size, size) as r:
        rgb = r.rgb(data)
        truth = np.linalg.inv(r.world_from_camera(model, data)) @ arena.tags[0].world_from_tag
    row = {"distance": distance, "offset": offset, "heading": heading, "size": size}
    for name, up in (("free", None), ("upright", camera_up(robot))):
        found = [t for t in detect_tags(rgb, robot.K, TAG_SIZE, up=up) if t.id == 0]
        if not found:
            row[name] = None
            continue
        T = found[0].camera_from_tag
        R = T[:3, :3].T @ truth[:3, :3]
        row[name] = {"cm": float(100 * np.linalg.norm(T[:3, 3] - truth[:3, 3])),
                     "deg": math.degrees(math.acos(float(np.clip((np.trace(R) - 1) / 2, -1, 1))))}
    return row


def summary(rows: list[dict]) -> list[list]:
    """Per camera size, prior and distance: views seen, worst and median position / angle errors."""
    out = []
    for size in SIZES:
        for prior in ("free", "upright"):
            for d in DISTANCES:
                errs = [r[prior] for r in rows if r["size"] == size and r["distance"] == d]
                seen = [e for e in errs if e is not None]
                if not seen:
                    out.append([size, prior, d, f"0/{len(errs)}", "-", "-", "-", "-"])
                    continue
                cm, deg = np.array([e["cm"] for e in seen]), np.array([e["deg"] for e in seen])
                out.append([size, prior, d, f"{len(seen)}/{len(errs)}", f"{np.median(cm):.2f}", f"{cm.max():.2f}",
                            f"{np.median(deg):.2f}", f"{deg.max():.2f}"])
    return out


def main(argv: list[str] | None = None) -> int:
    from lfd.eval.report import md_table, write_report

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="eval/results/tags", help="results stem: OUT.md, OUT.json")
    args = p.parse_args(argv)
    rows = [view_errors(d, off, yaw, size) for size in SIZES for d in DISTANCES for off, yaw in SIDEWAYS]
    lines = md_table(["camera px", "pose solve", "distance (m)", "seen", "position median (cm)", "position worst (cm)",
                      "angle median (deg)", "angle worst (deg)"], summary(rows))
    body = "\n".join(["Tag36h11, 18 cm, the repository's tag from the head camera (60 deg field of view); "
                      f"{len(SIDEWAYS)} views per distance (sideways offsets and headings; a view with the tag out "
                      "of the image is not seen).  'upright' solves the pose with the tag hanging upright (world "
                      "up from the robot's camera mount), 'free' without.", "", *lines])
    write_report(args.out, "AprilTag pose accuracy (seed 002's tags)", "python -m lfd.eval.tag_accuracy --out "
                 f"{args.out}", body, {"rows": rows})
    print(f"{len(rows)} views -> {args.out}.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
