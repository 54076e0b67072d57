"""Build typed dataclass configs from YAML or dicts; unknown keys fail with a suggestion."""

from __future__ import annotations

import dataclasses
import difflib
import typing
from pathlib import Path
from typing import Any, TypeVar

from lfd.errors import LfdUserError

T = TypeVar("T")


def _suggest(key: str, options: list[str]) -> str:
    close = difflib.get_close_matches(key, options, n=1)
    return f" (did you mean '{close[0]}'?)" if close else f" (known: {', '.join(sorted(options))})"


def from_dict(cls: type[T], data: dict[str, Any], *, where: str = "config") -> T:
    """Instantiate dataclass `cls` from `data`, recursing into nested dataclass fields.

    `where` names the source (a file path) in error messages.
    """
    if not isinstance(data, dict):
        raise LfdUserError(f"{where}: expected a mapping for {cls.__name__}, got {type(data).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        if key not in fields:
            raise LfdUserError(f"{where}: unknown key '{key}' for {cls.__name__}{_suggest(key, list(fields))}")
        hint = hints[key]
        if dataclasses.is_dataclass(hint) and isinstance(value, dict):
            value = from_dict(hint, value, where=f"{where}.{key}")
        elif typing.get_origin(hint) is tuple and isinstance(value, list):
            value = tuple(value)
        kwargs[key] = value
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise LfdUserError(f"{where}: {exc}") from None


def load_yaml(cls: type[T], path: str | Path) -> T:
    import yaml

    path = Path(path)
    if not path.is_file():
        raise LfdUserError(f"{path}: config file not found; pass an existing YAML file")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise LfdUserError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    return from_dict(cls, data, where=str(path))
