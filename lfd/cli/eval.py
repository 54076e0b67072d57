"""`lfd eval TASK`: evaluate a trained model or a policy; each task's subcommand lives in its own module.

    lfd eval detector --model outputs/detector/blocks5 --data /work/gen/blocks5/data.yaml
    lfd eval --help

A task adds itself with one line in SUBCOMMANDS: name -> module defining `register(subparsers)`
(which calls `set_defaults(func=run)`).  A module that is not there yet is skipped, so the verb
works while other tasks ("pick", "pour") are still being written.
"""

from __future__ import annotations

import argparse

from lfd.cli.registry import register_group

# subcommand -> module; the order is the order shown in `lfd eval --help`.
SUBCOMMANDS: dict[str, str] = {
    "compare": "lfd.cli.eval_compare",
    "detector": "lfd.cli.eval_detector",
    "mobile": "lfd.cli.eval_mobile",
    "pick": "lfd.cli.eval_pick",
    "pour": "lfd.cli.eval_pour",
    "run": "lfd.cli.eval_run",
    "sort": "lfd.cli.eval_sort",
    "speech": "lfd.cli.eval_speech",
}


def register(sub: argparse._SubParsersAction) -> None:
    register_group(sub, "eval", "evaluate a model or policy (detector, ...)", __doc__, "eval_task", "TASK",
                   SUBCOMMANDS.values())
