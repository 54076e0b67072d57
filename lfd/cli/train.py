"""`lfd train MODEL`: train one of lfd's models; each model's subcommand lives in its own module.

    lfd train cvrzs --data /work/gen/oneshot9 --object pen --config train/cvrzs_small.yaml
    lfd train cvrzs --help

A model adds itself with one line in SUBCOMMANDS: name -> module defining `register(subparsers)`
(which calls `set_defaults(func=run)`).  A module that is not there yet is skipped, so the verb
works while other models are still being written.
"""

from __future__ import annotations

import argparse

from lfd.cli.registry import register_group

# subcommand -> module; the order is the order shown in `lfd train --help`.
SUBCOMMANDS: dict[str, str] = {
    "cvrzs": "lfd.cli.train_cvrzs",
    "detector": "lfd.cli.train_detector",
    "prompt": "lfd.cli.train_prompt",
    "policy": "lfd.cli.train_policy",
    "depth": "lfd.cli.train_depth",
}


def register(sub: argparse._SubParsersAction) -> None:
    register_group(sub, "train", "train a model (cvrzs grasp regressors, detector, prompt, LeRobot policy, mobile depth)", __doc__, "train_model", "MODEL",
                   SUBCOMMANDS.values())
