"""Image backbones by name: a trunk that maps (B, 3, H, W) images to (B, C, h, w) feature maps.

    >>> import torch
    >>> from lfd.models.backbones import BACKBONES, build_backbone
    >>> trunk, channels = build_backbone("resnet34")      # random init: no weights are downloaded
    >>> trunk(torch.zeros(2, 3, 128, 128)).shape, channels
    (torch.Size([2, 512, 4, 4]), 512)
    >>> "resnet_tiny" in BACKBONES                       # the CPU-friendly default of train/cvrzs_small.yaml
    True

The paper (§3.3) uses ResNet-34 and names ResNeXt, EfficientNet, RegNet and ConvNeXt as
alternatives; all come from torchvision with random initialisation.  `pretrained_weights` loads a
local state dict (`.safetensors`, `.pth`, `.pt`) of the *whole* torchvision model (the file
torchvision itself would download), so that no network access is ever needed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import torch
from torch import nn

from lfd.errors import LfdUserError
from lfd.registry import Registry


@dataclass(frozen=True)
class BackboneSpec:
    build: Callable[[], nn.Module]            # the full network (classifier included), random init
    trunk: Callable[[nn.Module], nn.Module]   # full network -> feature trunk (no pooling, no classifier)
    channels: int                             # C of the trunk's (B, C, h, w) output


BACKBONES: Registry[BackboneSpec] = Registry("backbone")


def _resnet_trunk(m: nn.Module) -> nn.Module:
    return nn.Sequential(m.conv1, m.bn1, m.relu, m.maxpool, m.layer1, m.layer2, m.layer3, m.layer4)


def _features_trunk(m: nn.Module) -> nn.Module:
    return m.features


def _regnet_trunk(m: nn.Module) -> nn.Module:
    return nn.Sequential(m.stem, m.trunk_output)


def _torchvision(name: str) -> Callable[[], nn.Module]:
    def build() -> nn.Module:
        import torchvision

        return torchvision.models.get_model(name, weights=None)

    return build


for _name, _trunk, _c in (
    ("resnet18", _resnet_trunk, 512),
    ("resnet34", _resnet_trunk, 512),             # the paper's backbone
    ("resnet50", _resnet_trunk, 2048),
    ("resnext50_32x4d", _resnet_trunk, 2048),
    ("efficientnet_b0", _features_trunk, 1280),
    ("mobilenet_v3_small", _features_trunk, 576),
    ("regnet_y_400mf", _regnet_trunk, 440),
    ("convnext_tiny", _features_trunk, 768),
):
    BACKBONES.register(_name)(BackboneSpec(_torchvision(_name), _trunk, _c))


class TinyResNet(nn.Module):
    """A four-stage ResNet with one BasicBlock per stage and widths 16-128 (0.3 M parameters,
    1/18 of ResNet-34's multiply-adds at the same input size: 16 M at 64x64), so that k = 5 members train on
    2 CPU cores; its stride is 16, so 64x64 inputs give 4x4 feature maps."""

    def __init__(self, widths: tuple[int, ...] = (16, 32, 64, 128)) -> None:
        super().__init__()
        from torchvision.models.resnet import BasicBlock

        stem = nn.Sequential(nn.Conv2d(3, widths[0], 3, 2, 1, bias=False), nn.BatchNorm2d(widths[0]),
                             nn.ReLU(inplace=True))
        blocks, cin = [], widths[0]
        for i, w in enumerate(widths):
            stride = 1 if i == 0 else 2
            down = None
            if stride != 1 or cin != w:
                down = nn.Sequential(nn.Conv2d(cin, w, 1, stride, bias=False), nn.BatchNorm2d(w))
            blocks.append(BasicBlock(cin, w, stride, down))
            cin = w
        self.features = nn.Sequential(stem, *blocks)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.features(x)


BACKBONES.register("resnet_tiny")(BackboneSpec(TinyResNet, _features_trunk, 128))


def _read_state_dict(path: Path) -> dict[str, torch.Tensor]:
    if not path.is_file():
        raise LfdUserError(f"{path}: pretrained weights not found; pass an existing .safetensors or .pth file")
    try:
        if path.suffix == ".safetensors":
            from safetensors.torch import load_file

            return load_file(str(path))
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # a corrupt or foreign file: say which one, not a stack trace
        raise LfdUserError(f"{path}: cannot read weights ({type(exc).__name__}: {exc}); "
                           "pass a state dict saved with torch.save or safetensors") from None
    if isinstance(state, dict) and "state_dict" in state:
        state = state["state_dict"]
    if not isinstance(state, dict):
        raise LfdUserError(f"{path}: holds a {type(state).__name__}, not a state dict; save model.state_dict()")
    return state


def load_pretrained(model: nn.Module, path: str | Path, name: str) -> None:
    """Load a local state dict of the full `name` network into `model`; every trunk key must match."""
    path = Path(path)
    result = model.load_state_dict(_read_state_dict(path), strict=False)
    if result.missing_keys:
        raise LfdUserError(f"{path}: not {name} weights ({len(result.missing_keys)} keys missing, e.g. "
                           f"'{result.missing_keys[0]}'); pass the state dict of a torchvision {name}")


def build_backbone(name: str, pretrained_weights: str | Path | None = None) -> tuple[nn.Module, int]:
    """(trunk, C): the trunk of backbone `name`, randomly initialised or loaded from a local file."""
    spec = BACKBONES.get(name)
    model = spec.build()
    if pretrained_weights is not None:
        load_pretrained(model, pretrained_weights, name)
    return spec.trunk(model), spec.channels
