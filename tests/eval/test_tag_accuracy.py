"""The tag-accuracy page's measurement of one view, and its summary's counting."""

from __future__ import annotations

from lfd.eval.tag_accuracy import summary, view_errors


def test_one_view_is_measured_free_and_upright():
    row = view_errors(1.5, 0.2, 0.0, 416)
    assert row["free"]["cm"] < 2 and row["upright"]["cm"] < 2 and row["upright"]["deg"] < 3
    lines = summary([row, {**row, "upright": None}])
    upright = [line for line in lines if line[:3] == [416, "upright", 1.5]][0]
    assert upright[3] == "1/2"
