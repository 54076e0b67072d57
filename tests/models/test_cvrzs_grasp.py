"""The grasp regressors: target coding, backbones, the crop loader, model folders, resume and the CLI."""

from __future__ import annotations

import csv
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from lfd.cli.main import main
from lfd.errors import LfdUserError
from lfd.models.backbones import BACKBONES, build_backbone
from lfd.models.cvrzs import CVRZSConfig, combine_cvrzs
from lfd.models.grasp_data import list_objects, load_crops
from lfd.models.grasp_regressor import (
    GraspConfig, GraspCVRZS, GraspRegressor, TargetCodec, grasp_errors, preprocess, wrap_half,
)
from lfd.models.grasp_train import CvrzsJob, evaluate_model, load_split, train_object, with_overrides

# ---- a synthetic grasp-crop set in the `lfd augment` layout -----------------------------------------
# Each object is a flat shape (polygons in its own frame, 128 px crop scale) with its two grasp tips; a
# seeded similarity (rotation, 0.8-1.0 scale, flip, shift) places it on a noisy background and moves
# the tips with it, so the labels are exact.  Written as lfd/augment/generate.py writes sets.

# object -> (polygons in the object frame, px; thumb tip, index tip)
SHAPES = {
    "pen": ([[(-45, -5), (45, -5), (45, 5), (-45, 5)]], ((15, -7), (15, 7))),
    "nut": ([[(20 * math.cos(a), 20 * math.sin(a)) for a in np.arange(6) * math.pi / 3]], ((0, -17.3), (0, 17.3))),
    "spoon": ([[(-48 + 18 * math.cos(a), 12 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 24)],
               [(-30, -4), (45, -4), (45, 4), (-30, 4)]], ((25, -6), (25, 6))),
}
COLOURS = {"pen": (30, 60, 200), "nut": (160, 160, 170), "spoon": (200, 200, 210)}
COLUMNS = ("file", "image", "X", "Y", "M", "A", "crop_x0", "crop_y0", "crop_side")


def _similarity(rng: np.random.Generator, size: int) -> np.ndarray:
    """2x3 map object frame (128 px scale) -> crop px."""
    a, s = rng.uniform(-math.pi, math.pi), rng.uniform(0.8, 1.0) * size / 128
    flip = -1.0 if rng.random() < 0.5 else 1.0
    lin = s * np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]) @ np.diag([1.0, flip])
    return np.hstack([lin, (size / 2 + rng.uniform(-0.08, 0.08, 2) * size)[:, None]])


def draw_crop(name: str, rng: np.random.Generator, size: int) -> tuple[np.ndarray, np.ndarray]:
    """(size, size, 3) uint8 RGB crop and its (4,) grasp X, Y, M (crop px), A (rad)."""
    import cv2

    img = rng.normal(110, 18, (size, size, 3)).clip(0, 255).astype(np.uint8)
    T = _similarity(rng, size)
    polys, tips = SHAPES[name]
    for poly in polys:
        pts = np.asarray(poly, float) @ T[:, :2].T + T[:, 2]
        colour = tuple(int(c) for c in np.clip(np.array(COLOURS[name]) + rng.normal(0, 12, 3), 0, 255))
        cv2.fillPoly(img, [np.round(pts * 16).astype(np.int32)], colour, cv2.LINE_AA, shift=4)
    thumb, index = np.asarray(tips, float) @ T[:, :2].T + T[:, 2]
    d = index - thumb
    grasp = np.array([*(thumb + index) / 2, math.hypot(*d), math.atan2(d[1], d[0])])
    return img, grasp


def write_grasp_set(root: Path, objects=("pen", "nut", "spoon"), n_train: int = 40, n_test: int = 12,
                    size: int = 64, seed: int = 0) -> Path:
    """An `lfd augment`-style set with n_train / n_test crops per object."""
    import cv2

    rng = np.random.default_rng(seed)
    for split, n in (("train", n_train), ("test", n_test)):
        for name in objects:
            folder = root / "crops" / split / name
            folder.mkdir(parents=True)
            rows = []
            for i in range(n):
                img, g = draw_crop(name, rng, size)
                cv2.imwrite(str(folder / f"{i:06d}.png"), cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
                rows.append([f"{i:06d}.png", f"{i:06d}", *(f"{v:.4f}" for v in g[:3]), f"{g[3]:.6f}", "0", "0", str(size)])
            with open(folder / "labels.csv", "w", newline="") as f:
                csv.writer(f).writerows([COLUMNS, *rows])
    (root / "manifest.json").write_text(json.dumps({"format": "lfd.augment", "version": 1, "classes": list(objects)}))
    return root


pytestmark = pytest.mark.usefixtures("one_torch_thread")   # tests/models/conftest.py


@pytest.fixture(scope="module")
def grasp_set(tmp_path_factory) -> Path:
    return write_grasp_set(tmp_path_factory.mktemp("grasp_set") / "set")


TINY = with_overrides(CvrzsJob(), model={"input_size": 32},
                      train={"k": 3, "epochs": 2, "patience": 1, "lr_stages": (0.006, 0.001), "batch_size": 16})
FAST = ["--k", "3", "--epochs", "2", "--patience", "1", "--input-size", "32", "--batch-size", "16", "--threads", "1"]


# ---- targets -----------------------------------------------------------------------------------

@pytest.mark.parametrize("angle", ["doubled", "scaled"])
def test_codec_round_trip_and_range(angle):
    g = torch.Generator().manual_seed(0)
    grasp = torch.stack([torch.rand(200, generator=g) * 128, torch.rand(200, generator=g) * 96,
                         torch.rand(200, generator=g) * 60, (torch.rand(200, generator=g) * 2 - 1) * math.pi], 1)
    codec = TargetCodec(128, 96, angle)
    enc = codec.encode(grasp)
    assert enc.shape == (200, codec.dim) and enc.min() >= 0 and enc.max() <= 1
    back = codec.decode(enc)
    torch.testing.assert_close(back[:, :3], grasp[:, :3].double(), atol=1e-4, rtol=0)
    assert wrap_half(back[:, 3] - grasp[:, 3].double()).abs().max() < 1e-5          # A mod pi
    flipped = grasp + torch.tensor([0, 0, 0, math.pi], dtype=grasp.dtype)           # thumb <-> index
    torch.testing.assert_close(codec.encode(flipped), enc, atol=1e-6, rtol=0)


def test_doubled_angle_averages_across_the_wrap():
    codec = TargetCodec(128, 128, "doubled")
    a = torch.tensor([[64, 64, 20, math.radians(89)], [64, 64, 20, math.radians(-89)]])   # 2 deg apart mod 180
    mean = codec.decode(codec.encode(a).mean(0, keepdim=True))
    assert abs(abs(math.degrees(float(mean[0, 3]))) - 90) < 1e-3


def test_grasp_errors_units():
    true = torch.tensor([[10.0, 10.0, 20.0, math.radians(179)]], dtype=torch.float64)
    pred = torch.tensor([[13.0, 14.0, 18.0, math.radians(-179)]], dtype=torch.float64)
    e = grasp_errors(pred, true)
    assert e["centre_px"] == pytest.approx(5.0) and e["m_px"] == pytest.approx(2.0)
    assert e["angle_deg"] == pytest.approx(2.0, abs=1e-6)


# ---- backbones -----------------------------------------------------------------------------------

@pytest.mark.parametrize("name", BACKBONES.names())
def test_backbone_contract(name):
    """Every registered backbone: the declared channels, and one vmap'd pass equals k separate calls."""
    torch.manual_seed(0)
    trunk, c = build_backbone(name)
    assert trunk.eval()(torch.zeros(1, 3, 64, 64)).shape[1] == c == BACKBONES.get(name).channels
    model = GraspCVRZS(GraspConfig(backbone=name, input_size=64), CVRZSConfig(k=2)).eval()
    for i, m in enumerate(model.ensemble.members):          # members must use their own BN statistics
        for mod in m.modules():
            if isinstance(mod, torch.nn.BatchNorm2d):
                mod.running_mean.normal_(0, 0.1 * (i + 1))
    model.ensemble.refresh()
    x = torch.randn(2, 3, 64, 64)
    torch.testing.assert_close(model.ensemble.forward_all(x), model.ensemble.forward_sequential(x),
                               rtol=1e-4, atol=1e-4)


@pytest.mark.parametrize("suffix", [".safetensors", ".pth"])
def test_pretrained_weights_from_a_local_file(tmp_path, suffix):
    spec = BACKBONES.get("resnet_tiny")
    torch.manual_seed(1)
    source = spec.build()
    path = tmp_path / f"w{suffix}"
    if suffix == ".safetensors":
        from safetensors.torch import save_file

        save_file(source.state_dict(), str(path))
    else:
        torch.save(source.state_dict(), path)
    trunk, _ = build_backbone("resnet_tiny", path)
    for a, b in zip(trunk.state_dict().values(), spec.trunk(source).state_dict().values()):
        assert torch.equal(a, b)
    with pytest.raises(LfdUserError, match="not resnet_tiny weights"):
        build_backbone("resnet_tiny", _save(tmp_path / "lin.pth", torch.nn.Linear(2, 2).state_dict()))
    with pytest.raises(LfdUserError, match="not found"):
        build_backbone("resnet_tiny", tmp_path / "absent.pth")


def _save(path: Path, state: dict) -> Path:
    torch.save(state, path)
    return path


def test_head_is_relu_pool_norm_dense():
    m = GraspRegressor("resnet34", 4)
    kinds = [type(x).__name__ for x in m.head]
    assert kinds == ["ReLU", "GlobalAvgPool", "BatchNorm1d", "Linear"]
    assert (m.head[-1].in_features, m.head[-1].out_features) == (512, 4)         # §4: 512 -> 4


# ---- crops ---------------------------------------------------------------------------------------

def test_load_crops(grasp_set):
    assert list_objects(grasp_set) == ["pen", "nut", "spoon"]
    crops = load_crops(grasp_set, "pen", "train", size=32)
    assert crops.images.shape == (40, 3, 32, 32) and crops.images.dtype == torch.uint8
    assert crops.crop_size == (64, 64) and crops.grasps.shape == (40, 4)
    first = (grasp_set / "crops/train/pen/labels.csv").read_text().splitlines()[1].split(",")
    assert crops.grasps[0].tolist() == pytest.approx([float(v) for v in first[2:6]])


def _copy(grasp_set: Path, tmp_path: Path) -> Path:
    return Path(shutil.copytree(grasp_set, tmp_path / "set"))


def test_bad_crop_folders(grasp_set, tmp_path):
    with pytest.raises(LfdUserError, match="no crops/ folder"):
        list_objects(tmp_path)
    root = _copy(grasp_set, tmp_path)
    (root / "crops/train/nut/labels.csv").unlink()
    with pytest.raises(LfdUserError, match="no grasp labels"):
        load_crops(root, "nut", "train", 32)
    labels = root / "crops/train/pen/labels.csv"
    lines = labels.read_text().splitlines()
    cells = lines[3].split(",")
    cells[4] = "nan"                                                  # M of the third crop
    labels.write_text("\n".join(lines[:3] + [",".join(cells)] + lines[4:]) + "\n")
    with pytest.raises(LfdUserError, match=r"line 4 \(000002.png\): M is NaN"):
        load_crops(root, "pen", "train", 32)
    with pytest.raises(LfdUserError, match="no crops of object 'cup'"):
        load_crops(root, "cup", "train", 32)
    (root / "crops/train/spoon/000005.png").unlink()
    with pytest.raises(LfdUserError, match="000005.png: crop listed in labels.csv is missing"):
        load_crops(root, "spoon", "train", 32)


# ---- model folders, resume, uncertainty ------------------------------------------------------------

@pytest.fixture(scope="module")
def trained_pen(grasp_set, tmp_path_factory):
    folder = tmp_path_factory.mktemp("pen") / "pen"
    before = torch.get_num_threads()
    torch.set_num_threads(1)                     # module scope runs before the autouse one_torch_thread
    metrics = train_object(grasp_set, "pen", TINY, folder)
    torch.set_num_threads(before)
    return folder, metrics


def test_model_folder_round_trip(trained_pen, grasp_set):
    folder, metrics = trained_pen
    assert {p.name for p in folder.iterdir()} >= {"config.json", "metrics.json", "member_0.safetensors",
                                                   "member_2.json"}
    model = GraspCVRZS.load(folder)
    _, test, _ = load_split(grasp_set, "pen", TINY)
    again = evaluate_model(model, test)
    for key in ("mean", "kmeans", "cvrzs"):
        assert again["l1"][key] == pytest.approx(metrics["l1"][key], rel=1e-6)
    assert again["l1"]["single"]["members"] == pytest.approx(metrics["l1"]["single"]["members"], rel=1e-6)


def test_resume_after_an_interrupt_gives_the_same_weights(trained_pen, grasp_set, tmp_path):
    folder, _ = trained_pen
    seen = []

    def interrupt(member: int, row: dict) -> None:
        seen.append((member, row["stage"]))
        if (member, row["stage"]) == (1, 1):                  # in member 1's second stage
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train_object(grasp_set, "pen", TINY, tmp_path / "pen", on_epoch=interrupt)
    assert json.loads((tmp_path / "pen/member_1.json").read_text())["stages_done"] == 1
    with pytest.raises(LfdUserError, match="pass --resume"):
        train_object(grasp_set, "pen", TINY, tmp_path / "pen")
    other = with_overrides(TINY, train={"seed": 5})
    with pytest.raises(LfdUserError, match="train.seed: 0 then, 5 now"):
        train_object(grasp_set, "pen", other, tmp_path / "pen", resume=True)
    train_object(grasp_set, "pen", TINY, tmp_path / "pen", resume=True)
    for i in range(3):
        a = (folder / f"member_{i}.safetensors").read_bytes()
        assert a == (tmp_path / f"pen/member_{i}.safetensors").read_bytes()


def test_prediction_carries_the_spread_of_the_selected_models(trained_pen, grasp_set):
    folder, _ = trained_pen
    model = GraspCVRZS.load(folder)
    crops = load_crops(grasp_set, "pen", "test", size=64).images[:6]        # on-disk size: 64 px
    out = model.predict(crops)
    assert out.grasp.shape == (6, 4) and out.encoded.selected.sum(1).tolist() == [2] * 6
    preds = model.ensemble.forward_all(preprocess(crops, 32))                # (k, B, D)
    assert torch.equal(out.encoded.selected, combine_cvrzs(preds).selected)
    members = TargetCodec(64, 64).decode(preds)                              # (k, B, 4)
    for j in range(6):
        chosen = members[out.encoded.selected[j], j, :3]
        torch.testing.assert_close(out.spread_px[j].double(), chosen.std(0, correction=0), atol=1e-3, rtol=1e-4)
    assert torch.equal(out.confident(float(out.spread_px.amax()), 90.0), out.spread_deg <= 90.0)
    assert not out.confident(-1.0, 90.0).any()


def test_angle_spread_is_measured_modulo_the_grasp_period():
    """Members at 0 and 60 degrees disagree by 30 degrees about their mean for a parallel gripper
    (period 180) but agree for a hexagonal nut (period 60), whose output angle is then 0 mod 60."""
    import math

    from lfd.models.cvrzs import Combined
    from lfd.models.grasp_regressor import _decoded_spread

    codec = TargetCodec(64, 64)
    g = torch.tensor([[32.0, 32.0, 20.0, 0.0], [32.0, 32.0, 20.0, math.pi / 3]], dtype=torch.float64)
    preds = codec.encode(g).reshape(2, 1, -1)                                 # (k=2, B=1, D)
    centre = preds.mean(0)                                                    # what mean-of-k gives
    comb = Combined(centre, torch.zeros_like(centre), torch.ones(1, 2, dtype=torch.bool))
    out180, _, deg180 = _decoded_spread(codec, preds, comb)
    out60, _, deg60 = _decoded_spread(codec, preds, comb, angle_period=math.pi / 3)
    assert abs(math.degrees(float(out180[0, 3])) - 30.0) < 1e-3 and abs(float(deg180[0]) - 30.0) < 1e-3
    assert abs(math.remainder(math.degrees(float(out60[0, 3])), 60.0)) < 1e-3 and float(deg60[0]) < 1e-3
    with pytest.raises(ValueError):
        _decoded_spread(codec, preds, comb, angle_period=4.0)


# ---- the CLI -----------------------------------------------------------------------------------

def test_cli_trains_and_writes_tables(grasp_set, tmp_path, capsys):
    rc = main(["train", "cvrzs", "--data", str(grasp_set), "--object", "pen", "--object", "nut", *FAST,
               "--out", str(tmp_path / "out"), "--results", str(tmp_path / "res")])
    assert rc == 0
    md = (tmp_path / "res.md").read_text()
    assert f"lfd train cvrzs --data {grasp_set} --object pen --object nut" in md.split("## Table 1")[0]
    for row in ("single regressor", "mean of k", "K-Means", "CVR-ZS (s = 2)", "| pen |", "| nut |"):
        assert row in md
    doc = json.loads((tmp_path / "res.json").read_text())
    assert set(doc["table1"]) >= {"single", "mean", "kmeans", "cvrzs"}
    pooled = sum(doc["objects"][o]["l1"]["cvrzs"] * doc["objects"][o]["n_test"] for o in ("pen", "nut")) / 24
    assert doc["table1"]["cvrzs"] == pytest.approx(pooled)
    assert len(list((tmp_path / "out/nut/curves").glob("member_*.png"))) == 3


@pytest.mark.parametrize("extra,needle", [
    (["--k", "1"], "k=1: CVR-ZS needs at least 2 folds"),
    (["--k", "8", "--max-crops", "5"], "k=8 folds but only 5 training samples"),
    (["--object", "cup"], "--object cup: not in"),
    (["--angle-encoding", "scaled", "--input-size", "8"], "argument --input-size: 8: must be >= 32"),
])
def test_cli_bad_input(grasp_set, tmp_path, capsys, extra, needle):
    objects = [] if "--object" in extra else ["--object", "pen"]
    rc = main(["train", "cvrzs", "--data", str(grasp_set), *objects, *FAST, *extra, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2 and needle in err and len(err.strip().splitlines()) == 1


def test_cli_data_without_grasp_labels(tmp_path, capsys):
    (tmp_path / "images").mkdir()
    assert main(["train", "cvrzs", "--data", str(tmp_path), "--all-objects"]) == 2
    assert "no crops/ folder, so no grasp crops or labels" in capsys.readouterr().err


def test_help_stays_light():
    code = ("import sys; from lfd.cli.main import build_parser; build_parser().parse_args(['train', 'cvrzs', "
            "'--data', 'x', '--object', 'y']); print(sorted(m for m in ('torch', 'numpy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


# ---- recipes -------------------------------------------------------------------------------------

RECIPES = Path(__file__).resolve().parents[2] / "train"


def test_recipes():
    from lfd.config import load_yaml

    assert load_yaml(CvrzsJob, RECIPES / "cvrzs_small.yaml") == CvrzsJob()      # the CLI's defaults
    paper = load_yaml(CvrzsJob, RECIPES / "cvrzs_paper.yaml")                    # §3.3 and §4
    assert (paper.model.backbone, paper.train.k, paper.train.n_selected) == ("resnet34", 5, 3)
    assert (paper.train.lr_stages, paper.train.epochs, paper.train.patience) == ((0.006, 0.001, 0.0001), 100, 20)


def test_recipe_with_unknown_key(tmp_path):
    from lfd.config import load_yaml

    bad = tmp_path / "r.yaml"
    bad.write_text("train:\n  patiense: 3\n")
    with pytest.raises(LfdUserError, match="unknown key 'patiense'.*did you mean 'patience'"):
        load_yaml(CvrzsJob, bad)
