"""`lfd`: one console script, one subcommand per pipeline stage.

    lfd --help
    lfd sim scenes
    lfd demo

Verb modules are imported to build their parsers; they keep heavy imports (torch, mujoco,
mediapipe, lerobot) inside their `run` functions so that `lfd --help` stays instant.
"""

from __future__ import annotations

import argparse
import os
import sys

from lfd import __version__
from lfd.cli.args import LfdParser
from lfd.cli.registry import register_modules
from lfd.errors import LfdUserError

# verb -> module defining `register(subparsers)`; the order is the order shown in --help.
VERBS: dict[str, str] = {
    "demo": "lfd.cli.demo",
    "sim": "lfd.cli.sim",
    "perceive": "lfd.cli.perceive",
    "dataset": "lfd.cli.dataset",
    "viz": "lfd.cli.viz",
    "hands": "lfd.cli.hands",
    "augment": "lfd.cli.augment",
    "train": "lfd.cli.train",
    "eval": "lfd.cli.eval",
    "predict": "lfd.cli.predict",
    "listen": "lfd.cli.listen",
    "models": "lfd.cli.models",
}


def build_parser() -> argparse.ArgumentParser:
    parser = LfdParser(
        prog="lfd",
        description="Learning from demonstration: demo recordings -> LeRobot datasets -> models -> "
        "evaluation on simulated robots in MuJoCo, viewable in rerun.",
        epilog="Run `lfd VERB --help` for the flags of one verb. User errors exit with status 2.",
    )
    parser.add_argument("--version", action="version", version=f"lfd {__version__}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    register_modules(sub, VERBS.values())
    return parser


def command_line(args: argparse.Namespace) -> str:
    """The command as it was given (`lfd ...`), for the top of a results page."""
    import shlex

    return "lfd " + " ".join(shlex.quote(a) for a in getattr(args, "argv", []))


def _close_bars() -> None:
    """Close progress bars still drawn, so an error starts on a line of its own, not inside a bar."""
    tqdm = sys.modules.get("tqdm")
    for bar in list(getattr(getattr(tqdm, "tqdm", None), "_instances", ()) or ()):
        bar.close()


def _fail(message: str) -> int:
    _close_bars()
    print(f"lfd: error: {message}", file=sys.stderr)
    return 2


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:   # --help (0) or a bad flag (2, its one line already printed)
        return exc.code if isinstance(exc.code, int) else 2
    args.argv = argv
    func = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return 2
    try:
        return int(func(args) or 0)
    except LfdUserError as exc:
        return _fail(str(exc))
    except OSError as exc:
        if exc.filename is None:
            raise
        # the machine said no to a path the user gave (permissions, a full disk, a file where a
        # folder should be): their input, so one line and the fix, not a traceback
        return _fail(f"{exc.filename}: {exc.strerror}; check the path and that it can be written")
    except MemoryError:
        return _fail("out of memory; ask for less (a smaller --n, --workers or --max-frames)")
    except KeyboardInterrupt:
        _close_bars()
        print("lfd: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        os._exit(0)


def run() -> None:
    """The `lfd` command: `main`, then a quick exit.  Python's last garbage collection at exit
    walks every object that torch, lerobot and transformers made (~0.8 s here after a dataset
    build); `gc.freeze()` moves them out of its reach.  Files are closed and atexit handlers run
    as always; the memory goes back with the process."""
    import gc

    code = main()
    gc.freeze()
    sys.exit(code)


if __name__ == "__main__":
    run()
