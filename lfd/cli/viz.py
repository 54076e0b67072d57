"""`lfd viz`: one dataset episode as a rerun recording (image, depth, container points and
cylinders, hand keypoints, state and action over a frame timeline).

    lfd viz datasets/pour --episode 0 --save ep0.rrd     # then: rerun ep0.rrd
    lfd viz datasets/pour --episode 0                    # opens the viewer (or serves it, headless)
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lfd.cli.args import integer, out_file


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("viz", help="view a dataset episode in rerun", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("root", type=Path, help="dataset root (from `lfd dataset build`)")
    p.add_argument("--episode", type=integer(0, 10**7), default=0, help="episode index")
    p.add_argument("--save", type=out_file(".rrd"), default=None, help="write an .rrd file instead of opening the viewer")
    p.set_defaults(func=run)


def run(args) -> int:
    import os

    from lfd.viz.episode import log_episode

    if args.save:
        n = log_episode(args.root, args.episode, save=args.save)
        print(f"wrote {args.save} ({n} frames); view it with: rerun {args.save}")
        return 0
    headless = not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY")
    if headless:
        import rerun as rr

        n = log_episode(args.root, args.episode)
        url = rr.serve_web_viewer(open_browser=False)
        print(f"no display: serving the rerun web viewer ({n} frames) at {url}; Ctrl-C to stop")
        import time

        while True:
            time.sleep(1)
    log_episode(args.root, args.episode, spawn=True)
    return 0
