"""`lfd hands`: hand keypoints and grasp points from an image or a video (MediaPipe HandLandmarker).

    lfd models fetch hands                                   # once: the model file
    lfd hands photo.jpg --out photo_hands.json --overlay photo_hands.png
    lfd hands demo.mp4 --out demo_hands.json --overlay demo_hands.mp4
    lfd hands demo.mp4 --out demo_hands.json --config configs/hands.yaml --no-smooth
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from lfd.cli.args import MAX_FRAMES, integer, out_file
from lfd.errors import LfdUserError

DESCRIPTION = """\
Find up to two hands per image or video frame with MediaPipe's HandLandmarker and write, per
hand: 21 keypoints in pixels, 21 world keypoints in metres (hand-centred), handedness, score,
and the grasp (X, Y, M, A) from the thumb and index tips (Duque-Domingo et al. 2024, 3.3).  The JSON
schema is in lfd/perception/hands.py.

Images: a second pass on tiles and brightened copies finds small or dark hands.  Videos: hands
keep their id across frames, keypoints are smoothed causally (lag <= 1 frame), frames without a
hand are marked present=false.  --overlay draws points, skeleton and grasp (arrow thumb -> index,
ring at the centre) for checking by eye: PNG/JPG for an image, MP4/AVI for a video.

The model file comes from --model, the config's model_path, $LFD_HAND_MODEL or the lfd cache
(`lfd models fetch hands`).  Examples:

  lfd hands photo.jpg --out photo.json --overlay photo.png
  lfd hands demo.mp4 --out demo.json --overlay demo.mp4
"""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("hands", help="hand keypoints and grasp points from an image or video",
                       description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("input", type=Path, metavar="IMAGE_OR_VIDEO",
                   help="a .jpg/.png/... image or a .mp4/.avi/.mov/... video")
    p.add_argument("--out", required=True, type=out_file(".json"), help="keypoints JSON to write")
    p.add_argument("--overlay", type=out_file(".png", ".jpg", ".jpeg", ".mp4", ".avi"), default=None,
                   help="also draw the hands: .png/.jpg for an image, .mp4/.avi for a video")
    p.add_argument("--config", type=Path, default=None, help="YAML with HandsConfig fields (configs/hands.yaml)")
    p.add_argument("--model", type=Path, default=None, help="hand_landmarker.task to use")
    p.add_argument("--num-hands", type=integer(1, 8), default=None, help="most hands per frame (default 2)")
    p.add_argument("--video-width", type=integer(0, 7680), default=None,
                   help="resize video frames to this width for detection (default 640; 0 = native)")
    p.add_argument("--search-every", type=integer(1, 1000), default=None,
                   help="videos: while no hand is in view, look on every n-th frame only (default 2; "
                        "1 = every frame); a hand coming into view is found up to n-1 frames late")
    p.add_argument("--no-smooth", action="store_true", help="videos: keep MediaPipe's raw keypoints")
    p.add_argument("--no-rescue", action="store_true", help="images: skip the second pass for missed hands")
    p.add_argument("--max-frames", type=integer(1, MAX_FRAMES), default=None, help="videos: stop after this many frames")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.set_defaults(func=run)


def _config(args: argparse.Namespace):
    from lfd.config import load_yaml
    from lfd.perception.hands import HandsConfig

    cfg = load_yaml(HandsConfig, args.config) if args.config else HandsConfig()
    changes = {k: v for k, v in {"model_path": str(args.model) if args.model else None,
                                 "num_hands": args.num_hands, "video_width": args.video_width,
                                 "search_every": args.search_every}.items()
               if v is not None}
    if args.no_rescue:
        changes["rescue"] = False
    if args.no_smooth:
        changes["smoothing"] = dataclasses.replace(cfg.smoothing, enabled=False)
    try:
        return dataclasses.replace(cfg, **changes)
    except ValueError as exc:
        raise LfdUserError(f"command line: {exc}") from None


def _kind(path: Path) -> str:
    from lfd.perception.hands import IMAGE_SUFFIXES, VIDEO_SUFFIXES

    suffix = path.suffix.lower()
    if suffix in IMAGE_SUFFIXES:
        return "image"
    if suffix in VIDEO_SUFFIXES:
        return "video"
    raise LfdUserError(f"{path}: unknown input type '{suffix}'; pass an image "
                       f"({' '.join(IMAGE_SUFFIXES)}) or a video ({' '.join(VIDEO_SUFFIXES)})")


def _check_outputs(args: argparse.Namespace, kind: str) -> None:
    allowed = (".png", ".jpg", ".jpeg") if kind == "image" else (".mp4", ".avi")
    if args.overlay and args.overlay.suffix.lower() not in allowed:
        raise LfdUserError(f"{args.overlay}: a {kind} overlay must end in {' or '.join(allowed)}")


def _image_overlay(track, image: Path, out: Path) -> None:
    import cv2

    from lfd.perception.hand_draw import draw_track_frame
    from lfd.perception.hands import read_image

    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), draw_track_frame(read_image(image), track, 0)):
        raise LfdUserError(f"{out}: cannot write the overlay image; check the folder is writable")


def run(args: argparse.Namespace) -> int:
    from lfd.perception.hands import detect_image, track_video

    kind = _kind(args.input)
    _check_outputs(args, kind)
    cfg = _config(args)
    if kind == "image":
        track = detect_image(args.input, cfg)
        if args.overlay:
            _image_overlay(track, args.input, args.overlay)
    else:
        track = track_video(args.input, cfg, overlay=args.overlay, progress=not args.quiet,
                            max_frames=args.max_frames)
    track.save_json(args.out)
    if not args.quiet:
        seen = int(track.present.any(axis=1).sum())
        print(f"{args.input}: {track.num_frames} frame(s), a hand in {seen} "
              f"({100.0 * seen / max(track.num_frames, 1):.1f} %); wrote {args.out}"
              + (f" and {args.overlay}" if args.overlay else ""))
    return 0
