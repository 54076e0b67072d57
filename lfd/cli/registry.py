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


def register_group(sub: argparse._SubParsersAction, name: str, help: str, description: str, dest: str,
                   metavar: str, modules: Iterable[str]) -> None:
    """A verb whose subcommands live in `modules` (`lfd eval TASK`, `lfd train MODEL`); the verb
    alone prints its help and exits 2."""
    p = sub.add_parser(name, help=help, description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    s = p.add_subparsers(dest=dest, metavar=metavar)
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])
    register_modules(s, modules)
