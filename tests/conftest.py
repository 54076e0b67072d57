"""Shared test setup: offscreen GL, the shared menagerie and real-data locations."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
REAL_DATA = SHARED / "data" / "real"

os.environ.setdefault("MUJOCO_GL", "egl")
if (SHARED / "menagerie").is_dir():
    os.environ.setdefault("MENAGERIE_ROOT", str(SHARED / "menagerie"))


def real_data(sub: str) -> Path:
    """A folder of ../shared/data/real, or skip the test with a clear message when it is absent."""
    path = REAL_DATA / sub
    if not path.exists():
        pytest.skip(f"real data {path} not present (it lives beside the checkout, not in the repo)")
    return path


def venv_tool(name: str) -> str:
    """A console script installed beside the running Python (the venv may not be on PATH)."""
    import shutil
    import sys

    path = Path(sys.executable).parent / name
    return str(path) if path.exists() else (shutil.which(name) or name)
