"""Copy the pick chain's trained models into the package (lfd/assets/pick) as the embedded defaults
of `lfd demo`, `lfd eval pick --default-models` and the CI trial test.

    python scripts/embed_pick_models.py --prompt outputs/pick/prompt --detector outputs/detector/oneshot9 \
        --cvrzs outputs/pick/cvrzs --objects pen

The folders are those of eval/pick_recipe.md (all trained from scratch by lfd on the `lfd augment`
set of the sim's one-shot renders).  Weights are stored as float16 (half the size; they load into
float32 modules); configs and metrics are copied as they are.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

ASSETS = Path(__file__).resolve().parents[1] / "lfd" / "assets" / "pick"


def _copy(src: Path, dst: Path) -> None:
    from safetensors.torch import load_file, save_file

    dst.mkdir(parents=True, exist_ok=True)
    for f in sorted(src.iterdir()):
        if f.suffix == ".safetensors":
            weights = {k: (v.half() if v.is_floating_point() else v).contiguous() for k, v in load_file(str(f)).items()}
            save_file(weights, str(dst / f.name))
        elif f.suffix == ".json":
            shutil.copyfile(f, dst / f.name)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--prompt", type=Path, required=True)
    ap.add_argument("--detector", type=Path, required=True)
    ap.add_argument("--cvrzs", type=Path, required=True, help="root of per-object CVR-ZS folders")
    ap.add_argument("--objects", nargs="+", default=["pen"])
    args = ap.parse_args()
    if ASSETS.exists():
        shutil.rmtree(ASSETS)
    _copy(args.prompt, ASSETS / "prompt")
    _copy(args.detector, ASSETS / "detector")
    for name in args.objects:
        _copy(args.cvrzs / name, ASSETS / "cvrzs" / name)
    (ASSETS / "SOURCE.json").write_text(json.dumps(
        {"prompt": str(args.prompt), "detector": str(args.detector), "cvrzs": str(args.cvrzs),
         "objects": args.objects, "recipe": "eval/pick_recipe.md", "dtype": "float16"}, indent=1) + "\n")
    print(f"wrote {ASSETS} ({sum(f.stat().st_size for f in ASSETS.rglob('*') if f.is_file()) / 1e6:.1f} MB)")


if __name__ == "__main__":
    main()
