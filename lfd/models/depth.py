"""A monocular depth network for the mobile robot's head camera (seed 002's second simulation:
depth at the blocks from the RGB image alone), trained from scratch on simulated head-camera views.

    from lfd.models.depth import load_depth_model
    model = load_depth_model("lfd/assets/mobile/depth")
    depth = model.predict(rgb, K, base_from_camera)      # (H, W) float32 metres, like the RGB-D camera's

The network is a small U-Net (`DepthNet`).  Besides the image it reads the floor's depth as the
calibrated camera would see it (`floor_prior`: each pixel's ray met with the floor plane, from K and
the camera's mount on the base; the robot knows both, it never reads the simulator's state) and
predicts the log depth as a residual on it: the floor is then nearly given, and what the network
learns is where things stand up from it (blocks, walls) and how far they are, from where they meet
the floor.  Input and output are at half the camera's resolution (`scale`); `predict` resizes back.

Training (`train_depth`) is a plain L1 loss on log depth, pixels that stand up from the floor
weighted more, on random crops (the network is fully convolutional) with horizontal flips.
lfd.eval.depth_accuracy scores held-out views the way the controller reads depth.
Units: metres; images RGB uint8.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

FAR = 8.0                      # m: the sky and beyond are "far"; nothing in the 4 x 3 m testbed is farther
NEAR = 0.05


@dataclass(frozen=True)
class DepthConfig:
    width: int = 16            # channels of the first level; doubled per level up to 8 x width
    levels: int = 4            # down-samplings
    scale: float = 0.5         # network input / camera image side
    steps: int = 3000
    batch: int = 8
    crop: int = 128            # train on random square crops of the network's input this side (0: whole views)
    lr: float = 2e-3
    object_weight: float = 4.0  # extra weight of pixels off the floor (blocks, walls)
    seed: int = 0
    threads: int | None = None
    cpu_budget_min: float | None = None

    def __post_init__(self) -> None:
        if self.width < 4 or not 1 <= self.levels <= 6 or not 0.1 <= self.scale <= 1.0:
            raise ValueError(f"width {self.width} >= 4, levels {self.levels} in 1-6, scale {self.scale} in 0.1-1")
        if self.steps < 1 or self.batch < 1 or not self.lr > 0 or self.crop < 0:
            raise ValueError(f"steps {self.steps}, batch {self.batch} >= 1, lr {self.lr} > 0 and crop {self.crop} >= 0")


def floor_prior(K: np.ndarray, base_from_camera: np.ndarray, h: int, w: int, far: float = FAR) -> np.ndarray:
    """(h, w) float32: the depth (z along the optical axis) at which each pixel's ray meets the floor
    (base frame z = 0), `far` where it points at or above the horizon or meets the floor beyond it."""
    from lfd.geometry.camera import pixel_rays

    rx, ry = pixel_rays(K, w, h)
    rays = np.stack([rx, ry, np.ones_like(rx)], -1).astype(float)                            # z = 1
    down = -(rays @ np.asarray(base_from_camera, float)[:3, :3].T)[..., 2]                     # metres fallen per unit z
    height = float(base_from_camera[2, 3])
    with np.errstate(divide="ignore"):
        z = np.where(down > 1e-6, height / np.maximum(down, 1e-9), far)
    return np.clip(z, NEAR, far).astype(np.float32)


def scaled_K(K: np.ndarray, s: float) -> np.ndarray:
    """K of the image resized by s (pixel centres kept: c' = (c + 0.5) s - 0.5)."""
    K2 = np.asarray(K, float).copy()
    K2[0, 0] *= s
    K2[1, 1] *= s
    K2[0, 2] = (K2[0, 2] + 0.5) * s - 0.5
    K2[1, 2] = (K2[1, 2] + 0.5) * s - 0.5
    return K2


def _net(cfg: DepthConfig):
    import torch
    from torch import nn

    def block(cin: int, cout: int) -> nn.Sequential:
        return nn.Sequential(nn.Conv2d(cin, cout, 3, padding=1), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
                             nn.Conv2d(cout, cout, 3, padding=1), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))

    class DepthNet(nn.Module):
        """U-Net: (B, 5, H, W) = RGB in [0, 1], log floor prior, above-horizon mask -> (B, 1, H, W) log depth."""

        def __init__(self) -> None:
            super().__init__()
            ch = [min(cfg.width * 2 ** i, cfg.width * 8) for i in range(cfg.levels + 1)]
            self.down = nn.ModuleList([block(5, ch[0])] + [block(ch[i], ch[i + 1]) for i in range(cfg.levels)])
            self.up = nn.ModuleList([block(ch[i + 1] + ch[i], ch[i]) for i in range(cfg.levels)])
            self.head = nn.Conv2d(ch[0], 1, 1)
            nn.init.zeros_(self.head.weight)
            nn.init.zeros_(self.head.bias)

        def forward(self, x):
            log_prior = x[:, 3:4]
            skips = []
            for i, d in enumerate(self.down):
                x = d(x if i == 0 else nn.functional.max_pool2d(x, 2))
                skips.append(x)
            for i in reversed(range(cfg.levels)):
                skip = skips[i]
                x = nn.functional.interpolate(x, size=skip.shape[-2:], mode="bilinear", align_corners=False)
                x = self.up[i](torch.cat([x, skip], 1))
            return (log_prior + self.head(x)).clamp(math.log(NEAR), math.log(FAR))

    return DepthNet()


def _inputs(rgb_small: np.ndarray, prior: np.ndarray) -> np.ndarray:
    """(5, h, w) float32 network input of one resized image and its floor prior."""
    x = np.empty((5, *prior.shape), np.float32)
    x[:3] = rgb_small.transpose(2, 0, 1) / 255.0
    x[3] = np.log(prior)
    x[4] = prior >= FAR
    return x


def _resize(img: np.ndarray, hw: tuple[int, int], area: bool) -> np.ndarray:
    import cv2

    return cv2.resize(img, (hw[1], hw[0]), interpolation=cv2.INTER_AREA if area else cv2.INTER_LINEAR)


class MonoDepth:
    """A trained DepthNet: `predict(rgb, K, base_from_camera)` -> (H, W) float32 depth in metres,
    0 where it sees nothing nearer than FAR (the sky above the walls), as an RGB-D camera gives no return."""

    def __init__(self, net, cfg: DepthConfig, meta: dict | None = None) -> None:
        self.net, self.cfg, self.meta = net.eval(), cfg, meta or {}
        self._prior: dict = {}

    def prior(self, K: np.ndarray, base_from_camera: np.ndarray, hw: tuple[int, int]) -> np.ndarray:
        key = (hw, np.asarray(K, float).tobytes(), np.asarray(base_from_camera, float).tobytes())
        if key not in self._prior:
            h, w = hw
            s = round(h * self.cfg.scale) / h
            self._prior = {key: floor_prior(scaled_K(K, s), base_from_camera, round(h * s), round(w * s))}
        return self._prior[key]

    def predict(self, rgb: np.ndarray, K: np.ndarray, base_from_camera: np.ndarray) -> np.ndarray:
        import torch

        h, w = rgb.shape[:2]
        prior = self.prior(K, base_from_camera, (h, w))
        x = torch.from_numpy(_inputs(_resize(rgb, prior.shape, area=True), prior))[None]
        with torch.no_grad():
            log_d = self.net(x)[0, 0].numpy()
        d = _resize(np.exp(log_d).astype(np.float32), (h, w), area=False)
        return np.where(d < FAR * 0.98, d, 0.0).astype(np.float32)


def save_depth_model(model: MonoDepth, out: Path) -> None:
    from safetensors.torch import save_file

    out.mkdir(parents=True, exist_ok=True)
    save_file({k: v.contiguous() for k, v in model.net.state_dict().items()}, str(out / "weights.safetensors"))
    (out / "config.json").write_text(json.dumps({"kind": "lfd mono depth", "config": asdict(model.cfg), **model.meta},
                                                indent=1) + "\n")


def load_depth_model(path: str | Path) -> MonoDepth:
    """A folder written by `lfd train depth` (config.json + weights.safetensors)."""
    from safetensors.torch import load_file

    from lfd.errors import LfdUserError

    path = Path(path)
    meta_path = path / "config.json"
    try:
        meta = json.loads(meta_path.read_text())
        assert meta.get("kind") == "lfd mono depth"
    except (OSError, ValueError, AssertionError):
        raise LfdUserError(f"{path}: not a depth model folder (config.json of `lfd train depth`); "
                           "train one with `lfd train depth`") from None
    cfg = DepthConfig(**meta.pop("config"))
    net = _net(cfg)
    net.load_state_dict(load_file(str(path / "weights.safetensors")))
    return MonoDepth(net, cfg, meta)


# --- data and training ---------------------------------------------------------------------
def load_views(roots, split: str) -> tuple[list[tuple[Path, str]], np.ndarray, np.ndarray]:
    """The (folder, stem) of each view, RGB (N, S, S, 3) uint8 and true depth (N, S, S) float32 m
    (FAR where the renderer sees nothing that near) of a split of one or more folders written by
    `lfd sim arena-views --depth`."""
    import cv2

    roots = [Path(roots)] if isinstance(roots, (str, Path)) else [Path(r) for r in roots]
    views = [(r, p.stem) for r in roots for p in sorted((r / "depth" / split).glob("*.png"))]
    if not views:
        return [], np.zeros((0, 1, 1, 3), np.uint8), np.zeros((0, 1, 1), np.float32)
    rgb = np.stack([cv2.imread(str(r / "images" / split / f"{s}.png"))[:, :, ::-1] for r, s in views])
    depth = np.stack([cv2.imread(str(r / "depth" / split / f"{s}.png"), cv2.IMREAD_UNCHANGED) for r, s in views])
    depth = depth.astype(np.float32) / 1000.0
    return views, rgb, np.minimum(np.where(depth > 0, depth, FAR), FAR).astype(np.float32)


def train_depth(roots, cfg: DepthConfig, K: np.ndarray, base_from_camera: np.ndarray,
                progress: bool = True) -> tuple[MonoDepth, dict]:
    """Train on the folders' train splits; returns the model and its training record (loss history, CPU time)."""
    import torch
    from tqdm import tqdm

    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    _, rgb, depth = load_views(roots, "train")
    if len(rgb) == 0:
        raise ValueError(f"{roots}: no training views in depth/train (write them with `lfd sim arena-views --depth`)")
    size = rgb.shape[1]
    hw = (round(size * cfg.scale), round(rgb.shape[2] * cfg.scale))
    prior = floor_prior(scaled_K(K, hw[0] / size), base_from_camera, *hw)
    X = np.stack([_inputs(_resize(im, hw, area=True), prior) for im in rgb])
    Y = np.log(np.clip(np.stack([_resize(d, hw, area=False) for d in depth]), NEAR, FAR))[:, None]
    W = 1.0 + cfg.object_weight * (np.abs(Y[:, 0] - np.log(prior)) > 0.02)[:, None]
    X, Y, W = torch.from_numpy(X), torch.from_numpy(Y.astype(np.float32)), torch.from_numpy(W.astype(np.float32))
    net = _net(cfg)
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=cfg.lr, total_steps=cfg.steps, pct_start=0.1)
    history, cpu0, t0 = [], time.process_time(), time.perf_counter()
    net.train()
    bar = tqdm(range(cfg.steps), desc="depth", unit="step", disable=not progress)
    for step in bar:
        idx = torch.from_numpy(rng.choice(len(X), cfg.batch, replace=len(X) < cfg.batch))
        x, y, wt = X[idx], Y[idx], W[idx]
        if 0 < cfg.crop < min(hw):                  # fully convolutional, and the prior channel says where a pixel is
            r, c = int(rng.integers(hw[0] - cfg.crop + 1)), int(rng.integers(hw[1] - cfg.crop + 1))
            x, y, wt = (t[..., r:r + cfg.crop, c:c + cfg.crop] for t in (x, y, wt))
        if rng.random() < 0.5:                      # the camera is centred: a mirrored view is a view
            x, y, wt = x.flip(-1), y.flip(-1), wt.flip(-1)
        loss = (wt * (net(x) - y).abs()).sum() / wt.sum()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        sched.step()
        over = bool(cfg.cpu_budget_min) and (time.process_time() - cpu0) / 60 > cfg.cpu_budget_min
        if step % 50 == 0 or step == cfg.steps - 1 or over:
            history.append([step, round(loss.item(), 5)])
            bar.set_postfix(loss=f"{loss.item():.4f}")
        if over:
            break
    record = {"steps_run": history[-1][0] + 1, "train_views": len(X), "input_hw": list(hw),
              "cpu_min": round((time.process_time() - cpu0) / 60, 2),
              "wall_min": round((time.perf_counter() - t0) / 60, 2), "threads": torch.get_num_threads(),
              "history": history}
    return MonoDepth(net, cfg), record


__all__ = ["DepthConfig", "MonoDepth", "floor_prior", "load_depth_model", "load_views", "save_depth_model",
           "scaled_K", "train_depth"]
