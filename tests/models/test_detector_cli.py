"""`lfd train detector`, `lfd eval detector` and `lfd predict` (no prompt) through the CLI entry point."""

from __future__ import annotations

import json

import pytest

from lfd.cli.main import main
from tests.models.test_detector_data import write_yolo_set


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A coco8-style set and a one-epoch tiny model trained on it by the CLI."""
    root = tmp_path_factory.mktemp("cli")
    data = write_yolo_set(root / "coco8", n_train=6, n_val=3)
    rc = main(["train", "detector", "--data", str(data), "--backend", "tiny", "--model", "tiny-n", "--epochs", "1",
               "--imgsz", "64", "--batch", "3", "--out", str(root / "model"), "--no-progress"])
    assert rc == 0
    return data, root / "model"


def test_train_writes_a_model_folder_with_timing(trained):
    _, model = trained
    meta = json.loads((model / "config.json").read_text())
    assert meta["config"]["epochs"] == 1 and meta["timing"]["cpu_seconds"] > 0
    assert (model / "weights.safetensors").stat().st_size > 10_000


def test_eval_writes_metrics_plots_and_the_command(trained, tmp_path):
    data, model = trained
    out = tmp_path / "results"
    assert main(["eval", "detector", "--model", str(model), "--split", "val", "--conf", "0.3", "--out", str(out),
                 "--no-progress"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert {"mAP50", "mAP50-95", "precision", "recall", "false_absence_rate", "false_presence_rate"} <= set(m)
    assert m["conf_threshold"] == 0.3 and m["counts"]["images"] == 3 and m["data"] == str(data)
    for png in ("confusion_matrix", "pr_curve", "f1_curve"):
        assert (out / f"{png}.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "predictions.jpg").read_bytes()[:2] == b"\xff\xd8"
    md = (out / "metrics.md").read_text()
    assert "Regenerate with:\n\n    lfd eval detector --model" in md and "| mAP50 |" in md


def test_predict_without_prompt_draws_detections(trained, tmp_path, capsys):
    data, model = trained
    image = sorted((data.parent / "images" / "val").iterdir())[0]
    out = tmp_path / "drawn.png"
    assert main(["predict", "--image", str(image), "--detector", str(model), "--conf", "0", "--out", str(out)]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG" and "detections" in capsys.readouterr().out


@pytest.mark.parametrize("edit, needle", [
    (lambda d: d.write_text(d.read_text().replace("images/val", "images/gone")), "data.yaml:3: 'images/gone'"),
    (lambda d: (d.parent / "labels/train/000000.txt").write_text("9 0.5 0.5 0.1 0.1\n"), "000000.txt:1: class id 9"),
    (lambda d: (d.parent / "labels/train/000001.txt").write_text("0 0.5 0.5 0.1 1.1\n"), "000001.txt:1: box"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, edit, needle):
    data = write_yolo_set(tmp_path / "set", n_train=2, n_val=1)
    edit(data)
    rc = main(["train", "detector", "--data", str(data), "--backend", "tiny", "--epochs", "1", "--out",
               str(tmp_path / "m"), "--no-progress"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and needle in err and len(err.splitlines()) == 1


def test_flags_are_validated(tmp_path, capsys):
    data = write_yolo_set(tmp_path / "set", n_train=2, n_val=1)
    assert main(["train", "detector", "--data", str(data), "--imgsz", "100"]) == 2
    assert "multiple of 32" in capsys.readouterr().err
    assert main(["train", "detector", "--backend", "tiny"]) == 2
    assert "pass --data" in capsys.readouterr().err
