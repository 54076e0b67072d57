"""Per-object grasp regressor (§3.3): crop -> (X, Y, M, A), k of them combined by CVR-ZS.

    >>> import torch
    >>> from lfd.models.grasp_regressor import GraspConfig, GraspCVRZS
    >>> from lfd.models.cvrzs import CVRZSConfig
    >>> model = GraspCVRZS(GraspConfig(backbone="resnet_tiny", input_size=64), CVRZSConfig(k=3))
    >>> crops = torch.randint(0, 256, (2, 3, 96, 96), dtype=torch.uint8)   # (B, 3, H, W) RGB crops
    >>> out = model.predict(crops)                  # untrained here; see `lfd train cvrzs`
    >>> out.grasp.shape, out.spread_px.shape, out.spread_deg.shape
    (torch.Size([2, 4]), torch.Size([2, 3]), torch.Size([2]))
    >>> bool(out.confident(max_px=1e9, max_deg=90.0).all())
    True

Network (§3.3): a backbone trunk (ResNet-34 in the paper; any name in `BACKBONES`), then ReLU,
global average pooling, BatchNorm over the C features and one dense layer C -> D (512 -> 4 for
ResNet-34 with the paper's four outputs).  Images are scaled to [0, 1], resized (bilinear,
antialiased) to `input_size` squared and normalised with the ImageNet mean and std.

Targets (`TargetCodec`), for a W x H crop with the grasp in crop pixels and radians:
- X / W, Y / H and M / max(W, H): in [0, 1] for a grasp inside the crop.
- `angle_encoding: doubled` (default, D = 5): ((1 + cos 2A) / 2, (1 + sin 2A) / 2).  Doubling
  the angle makes A and A + pi the same target: a parallel gripper does not tell the thumb from
  the index finger, and the encoding has no jump where the angle wraps.
- `angle_encoding: scaled` (D = 4, the paper's four outputs): (A mod pi) / pi, which jumps from 1
  to 0 at A = 0.
Every output lies in [0, 1], so the L1 (mean absolute difference over the D outputs) is on
normalised outputs like the paper's; decoded angles are returned in [-pi/2, pi/2).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import torch
from torch import nn

from lfd.config import from_dict
from lfd.errors import LfdUserError
from lfd.models.backbones import BACKBONES, build_backbone
from lfd.models.cvrzs import CVRZS, Combined, CVRZSConfig, load_member, save_member

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)
ANGLE_ENCODINGS = {"doubled": 5, "scaled": 4}   # name -> D, the number of outputs
MODEL_KIND = "lfd.grasp_cvrzs"


@dataclass(frozen=True)
class GraspConfig:
    backbone: str = "resnet34"                # §3.3; see lfd.models.backbones.BACKBONES
    input_size: int = 128                     # crops are resized to input_size x input_size
    angle_encoding: str = "doubled"           # doubled (D = 5) or scaled (D = 4, the paper's)
    pretrained_weights: str | None = None     # a local state dict of the full torchvision network

    def __post_init__(self) -> None:
        if self.backbone not in BACKBONES:
            raise ValueError(f"backbone='{self.backbone}': choose one of {', '.join(BACKBONES.names())}")
        if not 16 <= self.input_size <= 1024:
            raise ValueError(f"input_size={self.input_size}: must be 16..1024 pixels")
        if self.angle_encoding not in ANGLE_ENCODINGS:
            raise ValueError(f"angle_encoding='{self.angle_encoding}': choose one of {', '.join(ANGLE_ENCODINGS)}")


# ---- targets ------------------------------------------------------------------------------------

def wrap_half(a: torch.Tensor, period: float = math.pi) -> torch.Tensor:
    """Radians -> [-period/2, period/2): by default the gripper angle, which repeats every pi."""
    return torch.remainder(a + period / 2, period) - period / 2


@dataclass(frozen=True)
class TargetCodec:
    width: int          # crop width W, pixels
    height: int         # crop height H, pixels
    angle: str = "doubled"

    @property
    def dim(self) -> int:
        return ANGLE_ENCODINGS[self.angle]

    def encode(self, grasp: torch.Tensor) -> torch.Tensor:
        """(N, 4) X, Y, M (crop px), A (rad) -> (N, D) in [0, 1]."""
        x, y, m, a = grasp.double().unbind(-1)
        xym = [x / self.width, y / self.height, m / max(self.width, self.height)]
        if self.angle == "doubled":
            ang = [(1 + torch.cos(2 * a)) / 2, (1 + torch.sin(2 * a)) / 2]
        else:
            ang = [torch.remainder(a, math.pi) / math.pi]
        return torch.stack(xym + ang, -1).float()

    def decode(self, enc: torch.Tensor) -> torch.Tensor:
        """(..., D) -> (..., 4) X, Y, M (crop px), A (rad, in [-pi/2, pi/2))."""
        e = enc.double()
        x, y = e[..., 0] * self.width, e[..., 1] * self.height
        m = e[..., 2] * max(self.width, self.height)
        if self.angle == "doubled":
            a = 0.5 * torch.atan2(2 * e[..., 4] - 1, 2 * e[..., 3] - 1)   # circular mean if enc is a mean
        else:
            a = e[..., 3] * math.pi
        return torch.stack([x, y, m, wrap_half(a)], -1)


def grasp_errors(pred: torch.Tensor, true: torch.Tensor) -> dict[str, float]:
    """Mean errors of (N, 4) decoded grasps: centre distance and |dM| in crop px, angle mod 180 deg."""
    pred, true = pred.double(), true.double()
    centre = torch.hypot(pred[:, 0] - true[:, 0], pred[:, 1] - true[:, 1])
    dm = (pred[:, 2] - true[:, 2]).abs()
    da = wrap_half(pred[:, 3] - true[:, 3]).abs() * 180 / math.pi
    return {"centre_px": float(centre.mean()), "m_px": float(dm.mean()), "angle_deg": float(da.mean())}


# ---- network --------------------------------------------------------------------------------------

def preprocess(crops: torch.Tensor, size: int) -> torch.Tensor:
    """(B, 3, H, W) uint8 or float in [0, 1] -> (B, 3, size, size) float32, ImageNet-normalised."""
    x = crops.float() / 255.0 if crops.dtype == torch.uint8 else crops.float()
    if x.shape[-2:] != (size, size):
        x = nn.functional.interpolate(x, size=(size, size), mode="bilinear", antialias=True, align_corners=False)
    mean = torch.tensor(IMAGENET_MEAN, device=x.device).view(1, 3, 1, 1)
    std = torch.tensor(IMAGENET_STD, device=x.device).view(1, 3, 1, 1)
    return (x - mean) / std


def normalise(crops: torch.Tensor) -> torch.Tensor:
    """(B, 3, S, S) uint8 already at the input size -> float32, ImageNet-normalised (training batches)."""
    mean = torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1) * 255.0
    std = torch.tensor(IMAGENET_STD).view(1, 3, 1, 1) * 255.0
    return (crops.float() - mean) / std


class GlobalAvgPool(nn.Module):
    """(B, C, h, w) -> (B, C).  A plain mean: vmap has no fast rule for adaptive pooling of the
    non-contiguous maps that ConvNeXt's trunk returns."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x.mean(dim=(-2, -1))


class GraspRegressor(nn.Module):
    """One member: backbone trunk, then ReLU, average pool, BatchNorm, dense C -> D (§3.3)."""

    def __init__(self, backbone: str, n_out: int, pretrained_weights: str | None = None) -> None:
        super().__init__()
        self.trunk, channels = build_backbone(backbone, pretrained_weights)
        self.head = nn.Sequential(nn.ReLU(), GlobalAvgPool(), nn.BatchNorm1d(channels), nn.Linear(channels, n_out))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.trunk(x))          # (B, 3, S, S) -> (B, C, h, w) -> (B, D)


# ---- the per-object ensemble --------------------------------------------------------------------

@dataclass(frozen=True)
class GraspPrediction:
    grasp: torch.Tensor        # (B, 4) X, Y, M in crop pixels, A in radians in [-pi/2, pi/2)
    encoded: Combined          # value, spread (B, D) in normalised units; selected (B, k)
    spread_px: torch.Tensor    # (B, 3) std of X, Y, M over the selected models, crop pixels
    spread_deg: torch.Tensor   # (B,) RMS angle of the selected models about the output, degrees

    def confident(self, max_px: float, max_deg: float) -> torch.Tensor:
        """(B,) bool: the selected models agree within max_px (X, Y, M) and max_deg (A)."""
        return (self.spread_px.amax(1) <= max_px) & (self.spread_deg <= max_deg)


class GraspCVRZS(nn.Module):
    """k `GraspRegressor`s of one object class in a `CVRZS`, with target coding and model folders."""

    def __init__(self, model: GraspConfig | None = None, train: CVRZSConfig | None = None,
                 crop_size: tuple[int, int] = (128, 128)) -> None:
        super().__init__()
        self.model_cfg = model or GraspConfig()
        self.crop_size = tuple(crop_size)                 # (W, H) of the training crops
        self.codec = TargetCodec(*self.crop_size, self.model_cfg.angle_encoding)
        m = self.model_cfg
        self.ensemble = CVRZS(lambda i: GraspRegressor(m.backbone, self.codec.dim, m.pretrained_weights), train)

    def predict(self, crops: torch.Tensor, combiner: str = "cvrzs", angle_period: float = math.pi) -> GraspPrediction:
        """(B, 3, H, W) crops (any H, W; outputs are in their pixels) -> grasps with their spread.

        `angle_period` (radians): the turn that leaves the grasp unchanged, pi for a parallel gripper
        (the default); pi / 3 for a hexagonal nut, whose members may agree only modulo 60 degrees.
        The output angle (their circular mean) and its spread are then taken modulo it."""
        codec = TargetCodec(crops.shape[-1], crops.shape[-2], self.codec.angle)
        preds = self.ensemble.forward_all(preprocess(crops, self.model_cfg.input_size))   # (k, B, D)
        comb = self.ensemble.combine(preds, combiner)
        grasp, spread_px, spread_deg = _decoded_spread(codec, preds, comb, angle_period)
        return GraspPrediction(grasp, comb, spread_px, spread_deg)

    def config_dict(self) -> dict:
        return {"kind": MODEL_KIND, "model": asdict(self.model_cfg), "train": asdict(self.ensemble.cfg),
                "crop_size": list(self.crop_size)}

    def save(self, folder: Path, states: list) -> None:
        """A model folder: config.json + member_i.safetensors + member_i.json."""
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "config.json").write_text(json.dumps(self.config_dict(), indent=1))
        for i, (m, st) in enumerate(zip(self.ensemble.members, states)):
            save_member(folder, i, m, st)

    @classmethod
    def load(cls, folder: str | Path) -> GraspCVRZS:
        """The ensemble saved in model folder `folder` (every member must be there), in eval mode."""
        folder = Path(folder)
        model = cls.from_config(read_config(folder), str(folder / "config.json"))
        for i, m in enumerate(model.ensemble.members):
            if load_member(folder, i, m) is None:
                raise LfdUserError(f"{folder}: member {i} is missing (member_{i}.safetensors); "
                                   "finish training with `lfd train cvrzs ... --resume`")
        return model.eval()

    @classmethod
    def from_config(cls, cfg: dict, where: str = "config") -> GraspCVRZS:
        if cfg.get("kind") != MODEL_KIND:
            raise LfdUserError(f"{where}: not a CVR-ZS grasp model (kind={cfg.get('kind')!r}); "
                               "pass a folder written by `lfd train cvrzs`")
        model = from_dict(GraspConfig, cfg["model"], where=f"{where}.model")
        train = from_dict(CVRZSConfig, cfg["train"], where=f"{where}.train")
        return cls(model, train, tuple(cfg["crop_size"]))


def read_config(folder: Path) -> dict:
    path = folder / "config.json"
    if not path.is_file():
        raise LfdUserError(f"{path}: no model config here; pass a model folder written by `lfd train cvrzs`")
    return json.loads(path.read_text())


def _decoded_spread(codec: TargetCodec, preds: torch.Tensor, comb: Combined,
                    angle_period: float = math.pi) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """The decoded output (B, 4) and the spread of the selected members about it in crop pixels
    (X, Y, M) and degrees (A).  For an `angle_period` below pi the output angle is the selected
    members' circular mean modulo that period (the combiner averages modulo pi) and the spread is
    measured modulo it."""
    if not 0 < angle_period <= math.pi:
        raise ValueError(f"angle_period {angle_period} must be in (0, pi]")
    g = codec.decode(preds)                                   # (k, B, 4)
    centre = codec.decode(comb.value)                         # (B, 4)
    w = comb.selected.T.unsqueeze(-1).double()                # (k, B, 1)
    n = w.sum(0)                                              # (B, 1)
    if angle_period < math.pi:
        m = 2 * math.pi / angle_period
        mean = torch.atan2((w[..., 0] * torch.sin(m * g[..., 3])).sum(0), (w[..., 0] * torch.cos(m * g[..., 3])).sum(0)) / m
        centre = torch.cat([centre[:, :3], wrap_half(mean)[:, None]], dim=1)
    xym = ((w * (g[..., :3] - centre[:, :3]) ** 2).sum(0) / n).sqrt()                 # (B, 3)
    da = wrap_half(g[..., 3] - centre[:, 3], angle_period)                           # (k, B)
    deg = ((w[..., 0] * da ** 2).sum(0) / n[:, 0]).sqrt() * 180 / math.pi            # (B,)
    return centre.float(), xym.float(), deg.float()
