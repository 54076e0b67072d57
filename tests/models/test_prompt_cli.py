"""`lfd train prompt` and `lfd predict --image IMG "pick up the pen"`: prompt -> class -> that detection."""

from __future__ import annotations

import json

import pytest

from lfd.cli.main import main
from tests.models.test_detector_data import NAMES, write_yolo_set


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    root = tmp_path_factory.mktemp("predict")
    data = write_yolo_set(root / "set", n_train=6, n_val=2)
    assert main(["train", "detector", "--data", str(data), "--backend", "tiny", "--model", "tiny-n", "--epochs", "1",
                 "--imgsz", "64", "--batch", "3", "--out", str(root / "det"), "--no-progress"]) == 0
    recipe = root / "prompt.yaml"
    recipe.write_text("templates_per_object: 40\ntemplates_per_distractor: 1\nepochs: 40\nthreshold: 0.5\n")
    assert main(["train", "prompt", "--config", str(recipe), "--objects-from", str(data), "--out", str(root / "prompt"),
                 "--results", str(root / "results" / "prompt_small"), "--no-progress"]) == 0
    return data, root


def test_train_prompt_writes_folder_and_results(models):
    _, root = models
    meta = json.loads((root / "prompt" / "config.json").read_text())
    assert meta["config"]["objects"] == list(NAMES) and "accuracy" in meta["metrics"]
    md = (root / "results" / "prompt_small.md").read_text()
    assert "Regenerate with:\n\n    lfd train prompt" in md
    assert json.loads((root / "results" / "prompt_small.json").read_text())["n_known"] == 3 * 25


def test_predict_with_prompt_names_the_object(models, tmp_path, capsys):
    data, root = models
    image = sorted((data.parent / "images" / "val").iterdir())[0]
    out = tmp_path / "p.png"
    rc = main(["predict", "--image", str(image), "--detector", str(root / "det"), "--prompt-model",
               str(root / "prompt"), "--conf", "0", "--out", str(out), "--json", "please pick up the green disc"])
    result = json.loads(capsys.readouterr().out)
    assert result["object"] == "green_disc" and rc == (0 if result["found"] else 1)
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_empty_prompt_and_missing_prompt_model(models, capsys):
    data, root = models
    image = str(next((data.parent / "images" / "val").iterdir()))
    assert main(["predict", "--image", image, "--detector", str(root / "det"), "--prompt-model", str(root / "prompt"), "  "]) == 2
    assert "prompt (command line): empty prompt" in capsys.readouterr().err
    assert main(["predict", "--image", image, "--detector", str(root / "det"), "take the pen"]) == 2
    assert "needs --prompt-model" in capsys.readouterr().err


def test_unknown_recipe_key_is_rejected(tmp_path, capsys):
    recipe = tmp_path / "p.yaml"
    recipe.write_text("objects: [pen, spoon]\nthreshhold: 0.5\n")
    assert main(["train", "prompt", "--config", str(recipe)]) == 2
    assert "did you mean 'threshold'" in capsys.readouterr().err


def test_loading_the_encoder_draws_no_bar(capfd):
    from lfd.models.text_encoders import TEXT_ENCODERS

    TEXT_ENCODERS.get("minilm")()
    assert "Loading weights" not in capfd.readouterr().err
