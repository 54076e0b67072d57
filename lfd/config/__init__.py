"""Typed configs: dataclasses are the schema, YAML files under `configs/` are instances."""

from lfd.config.base import from_dict, load_yaml

__all__ = ["from_dict", "load_yaml"]
