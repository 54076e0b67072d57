"""Subcommands registered from modules named in a dict, skipping modules not written yet."""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Iterable


def register_modules(sub: argparse._SubParsersAction, modules: Iterable[str]) -> None:
    """Call `register(sub)` of each module; a module that does not exist is skipped, while an
    import error inside an existing module is raised."""
    for module in modules:
        try:
            importlib.import_module(module).register(sub)
        except ModuleNotFoundError as exc:
            if exc.name != module:
                raise
