"""Small real recordings made once per session."""

from __future__ import annotations

import pytest

from tests.conftest import made_once


@pytest.fixture(scope="session")
def short_demo(tmp_path_factory):
    """A 1.5 s scripted demo (seed 2) recorded by the real recorder."""
    from lfd.sim.record import record_demo

    return made_once(tmp_path_factory, "short_demo", lambda root: record_demo(root / "seed2", seed=2, duration=1.5)) / "seed2"
