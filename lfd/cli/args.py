"""Checked flag types for every verb: bounded integers, finite floats in range, seeds, repo ids,
devices, and output paths probed for writability before any work starts.

    p.add_argument("--n", type=integer(1, MAX_IMAGES, "images (~10 h of generation here)"))
    p.add_argument("--conf", type=real(0, 1))
    p.add_argument("--seed", type=SEED, default=0)
    p.add_argument("--out", type=out_file(".png"), required=True)

A bad value ends in argparse's error path, which `LfdParser` prints as one line naming the flag
(`lfd augment generate: error: argument --n: ...`) with exit status 2.  String defaults go
through the same type, so a default output folder is checked too.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import tempfile
from collections.abc import Callable
from pathlib import Path

from lfd.errors import LfdUserError

SEED_MAX = 2**32 - 1
# Upper bounds of sizes, with the reason a user reads when one is hit.
MAX_IMAGES = 1_000_000      # augment sets: ~40 GB of JPEGs and ~10 h at the measured 30 images/s
MAX_TRIALS = 10_000         # evaluations: ~1 trial/s at best; split longer runs by --seed
MAX_FRAMES = 10_000_000     # frame limits: a day of 30 fps video is 2.6 M frames
MAX_SECONDS = 600.0         # recorded demos: 10 min at 30 fps is 18 000 RGB-D frames (~6 GB of depth PNGs)
MAX_WORKERS = 64            # processes: each holds its own models (0.3-1 GB)


class LfdParser(argparse.ArgumentParser):
    """argparse with lfd's error path: one line on stderr, naming the verb, the flag and the fix,
    and exit status 2 (argparse's default prints the whole usage first)."""

    def error(self, message: str):  # noqa: D401 - argparse's hook
        hint = f" (see `{self.prog} --help`)" if "required" in message or "invalid choice" in message else ""
        self.exit(2, f"{self.prog}: error: {message}{hint}\n")


def integer(lo: int, hi: int | None = None, why: str = "") -> Callable[[str], int]:
    """An int in [lo, hi]; `why` says what the upper limit protects (shown when it is hit)."""

    def parse(text: str) -> int:
        try:
            value = int(text, 10)
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None
        if value < lo:
            raise argparse.ArgumentTypeError(f"{value}: must be >= {lo}")
        if hi is not None and value > hi:
            raise argparse.ArgumentTypeError(f"{value}: at most {hi}" + (f" ({why})" if why else ""))
        return value

    parse.__name__ = "integer"
    return parse


def real(lo: float | None = None, hi: float | None = None, *, lo_open: bool = False, why: str = "") -> Callable[[str], float]:
    """A finite float in [lo, hi] (or (lo, hi] with `lo_open`): nan and inf never pass."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{text}: must be a finite number")
        if lo is not None and (value <= lo if lo_open else value < lo):
            raise argparse.ArgumentTypeError(f"{text}: must be {'>' if lo_open else '>='} {lo:g}")
        if hi is not None and value > hi:
            raise argparse.ArgumentTypeError(f"{text}: at most {hi:g}" + (f" ({why})" if why else ""))
        return value

    parse.__name__ = "real"
    return parse


SEED = integer(0, SEED_MAX, "seeds are 32-bit")

_REPO_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,95}/[A-Za-z0-9][A-Za-z0-9._-]{0,95}$")


def repo_id(text: str) -> str:
    """A Hugging Face style `owner/name`: one slash, no `..`, no path tricks."""
    if not _REPO_ID.match(text) or ".." in text:
        raise argparse.ArgumentTypeError(f"'{text}' is not a dataset name; use owner/name, e.g. lfd/pour "
                                         "(letters, digits, . _ -; one slash; no ..)")
    return text


HAND_YAW_HELP = ("pour planners: keep one hand yaw (+1 or -1) in every scene; default 0, whichever the IK "
                 "tracks best per scene.  The yaws differ by half a turn of the wrist: a rollout "
                 "demonstrator with one yaw gives a learned policy one mode to learn.  A rim pinch keeps "
                 "the hand's +y out of the cup, so one yaw also fixes the side of the rim (+1: side+)")


RIM_SIDE_HELP = ("pour planners: keep one side of the rim (+1 or -1) in every scene; default 0, whichever the "
                 "IK tracks best per scene.  Like --hand-yaw: one side gives a learned policy one mode to learn")


def _one_of_two(what: str):
    """+1 or -1 keeps one of the planner's two `what`s in every scene; 0 lets it choose per scene."""
    def parse(text: str) -> int:
        if text not in ("+1", "1", "-1", "0"):
            raise argparse.ArgumentTypeError(f"{text!r}: choose +1 or -1 (or 0: either {what}, per scene)")
        return int(text)
    return parse


hand_yaw, rim_side = _one_of_two("yaw"), _one_of_two("side")


def image_size(text: str) -> tuple[int, int]:
    """WIDTHxHEIGHT in pixels, e.g. 128x96 (each 16..4096)."""
    w, sep, h = text.lower().partition("x")
    if not sep or not w.isdigit() or not h.isdigit() or not (16 <= int(w) <= 4096 and 16 <= int(h) <= 4096):
        raise argparse.ArgumentTypeError(f"{text!r}: give WIDTHxHEIGHT in pixels, each 16..4096, e.g. 128x96")
    return int(w), int(h)


def device(text: str) -> str:
    """cpu, cuda or cuda:N; cuda only where torch sees a GPU (checked when asked for)."""
    if text == "cpu":
        return text
    if not re.fullmatch(r"cuda(:\d+)?", text):
        raise argparse.ArgumentTypeError(f"'{text}': use cpu, cuda or cuda:N")
    import torch

    if not torch.cuda.is_available():
        raise argparse.ArgumentTypeError(f"{text}: torch sees no CUDA GPU on this machine; use --device cpu")
    index = int(text.partition(":")[2] or 0)
    if index >= torch.cuda.device_count():
        raise argparse.ArgumentTypeError(f"{text}: this machine has {torch.cuda.device_count()} CUDA device(s)")
    return text


def check_writable(path: Path, what: str = "", *, folder: bool) -> Path:
    """Raise LfdUserError unless `path` can be written as a file (folder=False) or a folder: not an
    existing entry of the other kind, under a real folder, and that folder accepts a new file
    (probed by creating one: os.access says yes to root even on read-only filesystems).  `what`
    (e.g. "--out (default)") starts the message; argparse's types leave it out, argparse names the flag."""
    path = Path(path).expanduser()
    head = f"{what} {path}" if what else str(path)
    if path.exists() and folder != path.is_dir():
        kind = "a folder" if path.is_dir() else "a file"
        raise LfdUserError(f"{head}: is {kind}; pass {'a folder' if folder else 'a file name'}")
    here = path if folder and path.is_dir() else path.parent
    while not here.exists() and here != here.parent:
        here = here.parent
    if not here.is_dir():
        raise LfdUserError(f"{head}: {here} is a file, not a folder; pass a path under a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".lfd-write-probe-", dir=here)
    except OSError as exc:
        raise LfdUserError(f"{head}: cannot write in {here} ({exc.strerror}); pass a path you can "
                           "write to") from None
    os.close(fd)
    os.unlink(probe)
    return path


def _writable(path: Path, folder: bool) -> Path:
    """`check_writable` as an argparse type: its error becomes argparse's (one line, the flag named)."""
    try:
        return check_writable(path, folder=folder)
    except LfdUserError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _out(folder: bool, suffixes: tuple[str, ...]) -> Callable[[str], Path]:
    def parse(text: str) -> Path:
        path = Path(text)
        if suffixes and path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(f"{text}: must end in {' or '.join(suffixes)}")
        return _writable(path, folder)

    parse.__name__ = "output folder" if folder else "output file"
    return parse


def out_file(*suffixes: str) -> Callable[[str], Path]:
    """An output file path (optionally with one of `suffixes`), writable before work starts."""
    return _out(False, tuple(s.lower() for s in suffixes))


def out_dir(text: str) -> Path:
    """An output folder (existing or to be made), writable before work starts."""
    return _out(True, ())(text)


def out_stem(text: str) -> Path:
    """A results stem: STEM.md and STEM.json are written beside each other."""
    path = Path(text)
    _writable(path.with_suffix(".md"), folder=False)
    return path


def in_file(text: str) -> Path:
    """An input file that exists (a folder or a missing path is named with the fix)."""
    path = Path(text).expanduser()
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: is a folder; pass a file")
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"{text}: no such file")
    return path


def demo_input(text: str) -> Path:
    """A demo folder or video: a path, or a file:// URL of one (`lfd dataset build`'s inputs; for
    `--executor ray` a path every node sees).  Other URL schemes are refused with the fix."""
    from urllib.parse import unquote, urlparse

    if "://" not in text:
        return Path(text)
    url = urlparse(text)
    if url.scheme != "file":
        raise argparse.ArgumentTypeError(f"{text}: only file:// URLs are read (a path every node sees); "
                                         "download it first and pass the path")
    if url.netloc not in ("", "localhost"):
        raise argparse.ArgumentTypeError(f"{text}: a file:// URL names no host (file:///path); mount that "
                                         "machine's folder and pass its path")
    return Path(unquote(url.path))


def add_asr_arguments(p, what: str = "recognize with") -> None:
    """The recognizer flags of the commands that hear speech (`lfd listen`, `lfd eval speech`,
    `lfd eval pick`): `--asr-model` and `--agree-with-grammar` (checked by
    lfd.speech.whisper.check_asr)."""
    p.add_argument("--asr-model", default=None, metavar="whisper|DIR",
                   help=f"{what} a local Whisper model: `whisper` (after `lfd models fetch whisper`) or a CTranslate2 "
                        "Whisper folder (default: PocketSphinx with the command grammar)")
    p.add_argument("--agree-with-grammar", action="store_true",
                   help="with --asr-model: also hear the command with PocketSphinx's grammar; an object stands where "
                        "both recognizers pick it or one picks it and the other none, never where they pick two")
