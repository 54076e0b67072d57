"""Labelled head-camera views of the mobile testbed: boxes from the blocks' own pixels, a YOLO set."""

from __future__ import annotations

import numpy as np

from lfd.cli.main import main
from lfd.sim.arena_views import arena_view


def test_a_view_is_seeded_and_its_boxes_hold_the_blocks_colour():
    rgb, boxes = arena_view(0)
    again, boxes2 = arena_view(0)
    assert np.array_equal(rgb, again) and boxes == boxes2 and boxes
    for cls, (x0, y0, x1, y1) in boxes:
        assert 0 <= x0 < x1 <= rgb.shape[1] and 0 <= y0 < y1 <= rgb.shape[0]
        patch = rgb[y0:y1, x0:x1].reshape(-1, 3).astype(int)
        red, green = patch[:, 0] - patch[:, 1], patch[:, 1] - patch[:, 0]
        assert (red.max() if cls.startswith("red") else green.max()) > 60, cls     # the block's paint is inside


def test_the_cli_writes_a_detection_set_the_detector_reads(tmp_path):
    from lfd.models.detector.data import load_data_yaml

    out = tmp_path / "views"
    assert main(["sim", "arena-views", "--images", "3", "--seed", "0", "--out", str(out), "--no-progress"]) == 0
    card = load_data_yaml(out / "data.yaml")
    assert len(card.names) == 5 and len(card.split("train").images) == 2 and len(card.split("test").images) == 1
    lines = sum(len(p.read_text().splitlines()) for p in (out / "labels").rglob("*.txt"))
    assert lines == sum(len(arena_view(s)[1]) for s in range(3))
