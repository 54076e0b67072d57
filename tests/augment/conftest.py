"""Real one-shot inputs rendered once per session from the sim, and a small generated set."""

from __future__ import annotations

from pathlib import Path

import pytest

from lfd.augment.config import AugmentConfig

SMALL = AugmentConfig(n_train=20, n_test=4)


@pytest.fixture(scope="session")
def shots():
    """The empty mat and each of the 14 default objects alone on it, with the sim's truth."""
    from lfd.sim.objects import BLOCKS5, ONESHOT9
    from lfd.sim.scenes.workspace import render_oneshot

    return render_oneshot(ONESHOT9 + BLOCKS5)


def write_set(out: Path, shots, names) -> Path:
    """A registration folder for `names` (render-defaults' writer), returning its YAML."""
    from lfd.augment.registration import write_registration

    objects = {n: {"rgb": shots.objects[n].rgb, "tips": shots.objects[n].tips_px, "truth_mask": shots.objects[n].mask}
               for n in names}
    return write_registration(out, shots.background, objects, shots.workspace_px)


@pytest.fixture(scope="session")
def oneshot9(tmp_path_factory, shots) -> Path:
    from lfd.sim.objects import ONESHOT9

    return write_set(tmp_path_factory.mktemp("oneshot9"), shots, ONESHOT9)


@pytest.fixture(scope="session")
def prepared9(oneshot9):
    from lfd.augment.registration import load_registration, prepare_objects

    return prepare_objects(load_registration(oneshot9), SMALL.subtract)


@pytest.fixture(scope="session")
def small_set(tmp_path_factory, oneshot9) -> Path:
    """20 train + 4 test images of the nine objects, one process."""
    from lfd.augment.generate import generate

    out = tmp_path_factory.mktemp("sets") / "w1"
    generate(oneshot9, out, SMALL, seed=7, workers=1)
    return out
