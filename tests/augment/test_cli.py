"""`lfd augment` end to end through the dispatcher: render-defaults -> check -> generate -> preview,
and a recipe."""

from __future__ import annotations

import json

import cv2
import pytest

from lfd.cli.main import main
from tests.conftest import REPO


@pytest.fixture(scope="module")
def blocks(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "blocks5"
    assert main(["augment", "render-defaults", "--group", "blocks5", "--out", str(out)]) == 0
    return out


def test_help_explains_the_subcommands(capsys):
    assert main(["augment", "--help"]) == 0
    text = capsys.readouterr().out
    for word in ("render-defaults", "check", "generate", "preview", "recipe", "SSIM", "--workers"):
        assert word in text


def test_render_defaults_writes_a_registration_with_true_grasps(blocks):
    import yaml

    doc = yaml.safe_load((blocks / "objects.yaml").read_text())
    assert [o["name"] for o in doc["objects"]] == ["red_cube", "red_cylinder", "red_sphere", "green_cube",
                                                   "green_cylinder"]
    assert all((blocks / o["image"]).is_file() and len(o["tips"]) == 2 for o in doc["objects"])


def test_check_reports_iou_per_object(blocks, capsys):
    assert main(["augment", "check", "--objects", str(blocks / "objects.yaml"), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 5 and all(r["iou"] >= 0.9 for r in rows), rows


def test_generate_then_preview(blocks, tmp_path, capsys):
    out = tmp_path / "set"
    assert main(["augment", "generate", "--objects", str(blocks / "objects.yaml"), "--n", "10", "--seed", "2",
                 "--out", str(out), "--workers", "1", "--config", str(REPO / "configs" / "augment_debug.yaml")]) == 0
    assert "train: 10 images" in capsys.readouterr().out
    assert len(list((out / "images" / "train").glob("*.png"))) == 10        # the debug config writes PNG
    assert len(list((out / "images" / "test").glob("*.png"))) == 1          # --n / 10
    sheet = tmp_path / "sheet.png"
    assert main(["augment", "preview", str(out), "--out", str(sheet), "--n", "6", "--columns", "3"]) == 0
    assert cv2.imread(str(sheet)).shape == (2 * 360, 3 * 480, 3)


def test_recipe_files_regenerate_with_fewer_images(tmp_path, capsys):
    for recipe in ("oneshot_objects.yaml", "blocks_objects.yaml"):
        out = tmp_path / recipe
        assert main(["augment", "recipe", str(REPO / "datasets" / recipe), "--n", "6", "--n-test", "2",
                     "--out", str(out), "--workers", "1"]) == 0
        m = json.loads((out / "manifest.json").read_text())
        assert m["counts"]["train"]["images"] == 6 and m["seed"] == 0
