"""Bad input: a clear error naming the object and the reason, and nothing written."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from lfd.errors import LfdUserError
from tests.augment.conftest import SMALL, write_set


def _generate(reg: Path, out: Path) -> None:
    from lfd.augment.generate import generate

    generate(reg, out, SMALL, seed=0)


def _nothing_written(out: Path) -> None:
    assert not out.exists()
    assert not [p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.partial")]


def _edit(reg: Path, **changes) -> Path:
    doc = yaml.safe_load(reg.read_text())
    doc.update(changes.pop("top", {}))
    for name, fields in changes.items():
        next(o for o in doc["objects"] if o["name"] == name).update(fields)
    reg.write_text(yaml.safe_dump(doc))
    return reg


@pytest.fixture
def pair(tmp_path, shots) -> Path:
    return write_set(tmp_path / "in", shots, ["pen", "screwdriver"])


def test_object_image_of_another_size(pair, tmp_path):
    img = cv2.imread(str(pair.parent / "pen.png"))
    cv2.imwrite(str(pair.parent / "pen.png"), cv2.resize(img, (320, 240)))
    with pytest.raises(LfdUserError, match=r"object 'pen': its image pen.png is 320x240 but the background is 640x480"):
        _generate(pair, tmp_path / "out")
    _nothing_written(tmp_path / "out")


def test_object_identical_to_the_background_is_an_empty_mask(pair, tmp_path):
    (pair.parent / "pen.png").write_bytes((pair.parent / "background.png").read_bytes())
    with pytest.raises(LfdUserError, match=r"object 'pen': empty mask"):
        _generate(pair, tmp_path / "out")
    _nothing_written(tmp_path / "out")


def test_workspace_region_without_room_for_an_object(pair, tmp_path):
    # at scale 0.8 the 301 x 42 px screwdriver needs >= 194 px even when turned to the diagonal
    _edit(pair, top={"workspace": [100, 100, 250, 250]})
    with pytest.raises(LfdUserError, match=r"object 'screwdriver': no room: .* 150x150 px workspace region"):
        _generate(pair, tmp_path / "out")
    _nothing_written(tmp_path / "out")


def test_grasp_outside_the_object(pair, tmp_path):
    _edit(pair, screwdriver={"tips": [[40.0, 40.0], [60.0, 40.0]]})
    with pytest.raises(LfdUserError, match=r"object 'screwdriver': the grasp centre \(50.0, 40.0\) px is .* px "
                                           r"outside the object's mask"):
        _generate(pair, tmp_path / "out")
    _nothing_written(tmp_path / "out")


def test_grasp_just_off_a_thin_object_is_moved_onto_it(pair, tmp_path):
    """Within grasp_tolerance_px a centre is snapped to the nearest mask pixel (a hand photo's
    fingertips sit on a pen's edge), and the shift is recorded."""
    from lfd.augment.registration import load_registration, prepare_objects

    doc = yaml.safe_load(pair.read_text())
    tips = np.array(next(o for o in doc["objects"] if o["name"] == "pen")["tips"])
    off = (tips + [0.0, -9.0]).tolist()            # the pen is 14 px wide: 9 px up leaves it by ~2 px
    _edit(pair, pen={"tips": off})
    obj = prepare_objects(load_registration(pair), SMALL.subtract).objects[0]
    assert 0 < obj.info["grasp_snapped_px"] <= 3.0
    centre = obj.tips.mean(0) + obj.origin
    assert obj.mask[int(centre[1]), int(centre[0])]


@pytest.mark.parametrize("change,message", [
    ({"top": {"colour": 1}}, r"unknown key 'colour'"),
    ({"pen": {"name": "screwdriver"}}, r"names \['screwdriver'\] appear twice"),
    ({"pen": {"grasp": [1, 2, 3, 4]}}, r"object 'pen': give exactly one of grasp, tips, hand_photo"),
    ({"pen": {"image": "nope.png"}}, r"nope.png: image of object 'pen' not found"),
    ({"top": {"workspace": [0, 0, 900, 100]}}, r"workspace \[0, 0, 900, 100\] does not lie inside"),
])
def test_registration_mistakes(pair, tmp_path, change, message):
    _edit(pair, **change)
    with pytest.raises(LfdUserError, match=message):
        _generate(pair, tmp_path / "out")
    _nothing_written(tmp_path / "out")


def test_cli_prints_one_line_and_exits_2(pair, tmp_path):
    (pair.parent / "pen.png").write_bytes((pair.parent / "background.png").read_bytes())
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "lfd.cli.main", "augment", "generate", "--objects", str(pair),
                        "--n", "5", "--out", str(out), "--workers", "1"], capture_output=True, text=True)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "object 'pen': empty mask" in lines[0], r.stderr
    _nothing_written(out)


def test_existing_output_is_not_overwritten(pair, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    with pytest.raises(LfdUserError, match="exists and is not empty"):
        _generate(pair, out)
    assert (out / "keep.txt").read_text() == "mine"
