"""Build typed dataclass configs from YAML or dicts; unknown keys fail with a suggestion."""

from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from pathlib import Path, PurePath
from typing import Any, TypeVar

from lfd.errors import LfdUserError

T = TypeVar("T")


def _suggest(key: str, options: list[str]) -> str:
    close = difflib.get_close_matches(key, options, n=1)
    return f" (did you mean '{close[0]}'?)" if close else f" (known: {', '.join(sorted(options))})"


MAX_YAML_BYTES = 1_000_000   # configs are hand-written; a bigger file is not one
MAX_DEPTH = 16               # the deepest lfd config nests 3 levels


def _type_name(hint: Any) -> str:
    return getattr(hint, "__name__", None) or str(hint).replace("typing.", "")


def _check(hint: Any, value: Any, where: str) -> Any:
    """`value` as field type `hint` wants it, or LfdUserError naming `where` (the field's path)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is Any or hint is object:
        return value
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for member in (a for a in args if a is not type(None)):
            try:
                return _check(member, value, where)
            except LfdUserError as exc:
                errors.append(exc)
        raise errors[0] if len(errors) == 1 else LfdUserError(
            f"{where}: expected {' or '.join(_type_name(a) for a in args)}, got {value!r}")
    if origin is typing.Literal:
        if value not in args:
            raise LfdUserError(f"{where}: {value!r} is not one of {', '.join(map(repr, args))}")
        return value
    if dataclasses.is_dataclass(hint):
        return value if isinstance(value, hint) else from_dict(hint, value, where=where)
    if origin is tuple or hint is tuple:
        if not isinstance(value, (list, tuple)):
            raise LfdUserError(f"{where}: expected a list, got {value!r}")
        if args and args[-1] is not Ellipsis and len(args) != len(value):
            raise LfdUserError(f"{where}: expected {len(args)} values, got {len(value)}")
        items = args[:1] * len(value) if args and args[-1] is Ellipsis else args or (Any,) * len(value)
        return tuple(_check(h, v, f"{where}[{i}]") for i, (h, v) in enumerate(zip(items, value)))
    if origin in (list, dict) or hint in (list, dict):
        want = origin or hint
        if not isinstance(value, want):
            raise LfdUserError(f"{where}: expected a {'list' if want is list else 'mapping'}, got {value!r}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise LfdUserError(f"{where}: expected true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise LfdUserError(f"{where}: expected a whole number, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise LfdUserError(f"{where}: expected a number, got {value!r}")
        if not math.isfinite(value):
            raise LfdUserError(f"{where}: must be a finite number, got {value!r}")
        return float(value) if isinstance(value, int) else value
    if hint is str:
        if not isinstance(value, str):
            raise LfdUserError(f"{where}: expected text, got {value!r}")
        return value
    if hint is Path or (isinstance(hint, type) and issubclass(hint, PurePath)):
        if not isinstance(value, (str, PurePath)):
            raise LfdUserError(f"{where}: expected a path, got {value!r}")
        return value
    return value


def _in_range(f: dataclasses.Field, value: Any, where: str) -> None:
    """A field may state its range: `field(default=..., metadata={"range": (lo, hi)})` (None = open)."""
    lo, hi = f.metadata.get("range", (None, None))
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            span = f"[{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}]"
            raise LfdUserError(f"{where}: {value!r} is outside {span}")


def from_dict(cls: type[T], data: dict[str, Any], *, where: str = "config") -> T:
    """Instantiate dataclass `cls` from `data`, recursing into nested dataclass fields.

    Each value is checked against its field's type (int, float, str, bool, tuples, unions,
    literals, nested dataclasses) and stated range; `where` names the source (a file path) and
    the message gives the field's path, e.g. `configs/augment.yaml: subtract.blur: expected a
    whole number, got 3.5`.
    """
    if not isinstance(data, dict):
        raise LfdUserError(f"{where}: expected a mapping for {cls.__name__}, got {type(data).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        if key not in fields:
            raise LfdUserError(f"{where}: unknown key '{key}' for {cls.__name__}{_suggest(str(key), list(fields))}")
        at = f"{where}.{key}" if ": " in where else f"{where}: {key}"
        kwargs[key] = _check(hints[key], value, at)
        _in_range(fields[key], kwargs[key], at)
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise LfdUserError(f"{where}: {exc}") from None


def _depth(value: Any, limit: int, level: int = 0) -> int:
    if level > limit:
        return level
    if isinstance(value, dict):
        return max((_depth(v, limit, level + 1) for v in value.values()), default=level + 1)
    if isinstance(value, list):
        return max((_depth(v, limit, level + 1) for v in value), default=level + 1)
    return level


def read_yaml(path: str | Path) -> Any:
    """A YAML file's data, within lfd's size and nesting limits; LfdUserError names the file."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise LfdUserError(f"{path}: config file not found; pass an existing YAML file")
    if path.stat().st_size > MAX_YAML_BYTES:
        raise LfdUserError(f"{path}: {path.stat().st_size} bytes; a config is at most {MAX_YAML_BYTES} bytes")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise LfdUserError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    except RecursionError:
        raise LfdUserError(f"{path}: nested too deeply; a config nests at most {MAX_DEPTH} levels") from None
    except UnicodeDecodeError:
        raise LfdUserError(f"{path}: not a text file; pass a YAML config") from None
    if _depth(data, MAX_DEPTH) > MAX_DEPTH:
        raise LfdUserError(f"{path}: nested too deeply; a config nests at most {MAX_DEPTH} levels")
    return data


def load_yaml(cls: type[T], path: str | Path) -> T:
    data = read_yaml(path)
    return from_dict(cls, {} if data is None else data, where=str(path))
