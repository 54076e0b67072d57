"""`lfd predict`: detect objects in an image; with a prompt, find the object the prompt asks for.

    lfd predict --image scene.jpg --detector outputs/detector/oneshot9 --prompt-model outputs/prompt/oneshot9 "pick up the pen"
    lfd predict --image scene.jpg --detector outputs/detector/oneshot9            # every detection, drawn

Seed 003 §3.2: the prompt classifier names an object (or rejects the prompt, confidence under its
threshold); the detector's best box of that class is taken when its confidence reaches the
absence threshold (--conf, default the detector's), else the object counts as not present.  The
drawn image goes to --out (default <image>_pred.png); one line on stdout says what was found.
Exit status: 0 found (or no prompt), 1 rejected prompt or object not present, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from lfd.cli.args import in_file, out_file, real


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("predict", help="detect objects; with a prompt, the one it asks for, drawn",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("prompt", nargs="?", default=None, help='what to pick, e.g. "pick up the pen"')
    p.add_argument("--image", type=in_file, required=True, help="image file (BGR/RGB, any size)")
    p.add_argument("--detector", type=Path, required=True, help="model folder from `lfd train detector`")
    p.add_argument("--prompt-model", type=Path, default=None, help="model folder from `lfd train prompt`")
    p.add_argument("--text-encoder-weights", default=None, help="override the prompt model's encoder folder")
    p.add_argument("--conf", type=real(0, 1), default=None, help="absence threshold (default: the detector's)")
    p.add_argument("--out", type=out_file(".png", ".jpg", ".jpeg"), default=None, help="drawn image (default <image>_pred.png)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import cv2

    from lfd.errors import LfdUserError
    from lfd.models.detector.backends import load_detector
    from lfd.models.detector.data import read_image
    from lfd.models.detector.plots import draw_detections

    out = args.out
    if out is None:
        from lfd.cli.args import check_writable

        out = check_writable(args.image.with_name(args.image.stem + "_pred.png"), "--out (default)", folder=False)
    if args.prompt is not None and args.prompt_model is None:
        raise LfdUserError("a prompt needs --prompt-model DIR (from `lfd train prompt`)")
    target = _classify(args) if args.prompt is not None else None
    det = load_detector(args.detector)
    conf = json.loads((args.detector / "config.json").read_text())["config"]["conf_threshold"] if args.conf is None else args.conf
    img = read_image(args.image)
    boxes, scores, cls = det.predict([img], conf=0.001)[0]
    result, keep = _select(target, det.names, boxes, scores, cls, conf)
    ok, buf = cv2.imencode(out.suffix, draw_detections(img, (boxes[keep], scores[keep], cls[keep]), det.names))
    from lfd.fileio import atomic_write

    atomic_write(out, buf.tobytes())   # raises (one line, exit 2) where it cannot be written
    result["image_out"] = str(out)
    print(json.dumps(result) if args.json else result["message"])
    return 0 if result["found"] else 1


def _classify(args: argparse.Namespace) -> dict:
    from lfd.models.prompt import PromptClassifier, check_prompt

    check_prompt(args.prompt, "prompt (command line)")
    clf = PromptClassifier.load(args.prompt_model, args.text_encoder_weights)
    r = clf.classify([args.prompt])[0]
    return {"prompt": args.prompt, "object": r.object, "prompt_confidence": r.confidence, "best_guess": r.best}


def _select(target: dict | None, names: list[str], boxes, scores, cls, conf: float):
    """What to report and which detections to draw (indices)."""
    import numpy as np

    above = np.nonzero(scores >= conf)[0]
    if target is None:
        found = [f"{names[c]} {s:.2f}" for c, s in zip(cls[above], scores[above])]
        return {"found": True, "detections": len(above), "message": f"{len(above)} detections: {', '.join(found)}"}, above
    if target["object"] is None:
        return {**target, "found": False, "message": f"prompt rejected: no registered object (best guess "
                f"{target['best_guess']} at {target['prompt_confidence']:.2f})"}, above
    c = names.index(target["object"]) if target["object"] in names else -1
    of_class = np.nonzero(cls == c)[0]
    best = of_class[np.argmax(scores[of_class])] if len(of_class) else None
    if best is None or scores[best] < conf:
        s = 0.0 if best is None else float(scores[best])
        return {**target, "found": False, "message": f"{target['object']} not present (best detection {s:.2f} "
                f"< absence threshold {conf:g})"}, np.zeros(0, np.int64)
    box = [round(float(v), 1) for v in boxes[best]]
    return {**target, "found": True, "box_xyxy": box, "detection_confidence": float(scores[best]),
            "message": f"{target['object']} at {box} (detection {scores[best]:.2f}, prompt {target['prompt_confidence']:.2f})"}, np.array([best])
