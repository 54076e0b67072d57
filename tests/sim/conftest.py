"""Small real recordings made once per session."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def short_demo(tmp_path_factory):
    """A 1.5 s scripted demo (seed 2) recorded by the real recorder."""
    from lfd.sim.record import record_demo

    out = tmp_path_factory.mktemp("demo") / "seed2"
    record_demo(out, seed=2, duration=1.5)
    return out
