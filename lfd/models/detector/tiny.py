"""`tiny`: lfd's own YOLO-style detector, sized to train from scratch on two CPU cores.

    >>> import torch
    >>> from lfd.models.detector.tiny import TinyYOLO, decode
    >>> net = TinyYOLO(nc=5).eval()
    >>> out = net(torch.zeros(1, 3, 416, 416))           # (B, 1 + nc + 4, 416/8, 416/8)
    >>> tuple(out.shape)
    (1, 10, 52, 52)
    >>> boxes, scores, cls = decode(out, conf=0.5)[0]   # per image, in network-input pixels

Why it exists: the libreyolo families (YOLOX-n, YOLOv9-t, ...) train at about 1-2 s per 416 px image
on our shared 2-core CPUs, too slow to converge from scratch in 30 minutes; this network uses plain
3x3 convolutions (fast on CPU, unlike depthwise ones) and one output stride.

Design, after YOLOX (Ge et al. 2021) reduced to one scale:
- backbone of conv-BN-SiLU stages down to stride 32, a top-down path (FPN) back to stride 8;
- per stride-8 cell: an objectness logit, nc class logits and 4 distances (left, top, right, bottom)
  to the box sides, `exp(.) * stride` px, decoded from the cell centre;
- assignment (YOLOX "center sampling"): a cell is positive for a box when its centre lies inside the
  box and within 2.5 strides of the box centre; the cell holding the box centre always is; a cell
  claimed by two boxes takes the smaller;
- loss: BCE objectness on every cell and BCE classes on positives, plus 5 x (1 - GIoU) on positives,
  all divided by the number of positives;
- inference: score = sigmoid(obj) * sigmoid(cls), per-class NMS.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import torch
from torch import nn

from .base import BACKENDS, WEIGHTS_FILE, write_meta
from .config import DetectorConfig
from .data import DataCard, label_path_for, letterbox, read_image, read_labels

STRIDE = 8
CENTER_RADIUS = 2.5
BOX_WEIGHT = 5.0
WIDTHS = {"tiny-n": (16, 24, 48, 64, 96), "tiny-s": (16, 32, 64, 96, 128)}
DEFAULT_MODEL = "tiny-s"


class ConvBN(nn.Sequential):
    def __init__(self, c_in: int, c_out: int, k: int = 3, s: int = 1) -> None:
        super().__init__(nn.Conv2d(c_in, c_out, k, s, k // 2, bias=False), nn.BatchNorm2d(c_out), nn.SiLU())


class Block(nn.Module):
    """Residual bottleneck: 1x1 to half width, 3x3 back."""

    def __init__(self, c: int) -> None:
        super().__init__()
        self.body = nn.Sequential(ConvBN(c, c // 2, 1), ConvBN(c // 2, c, 3))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x + self.body(x)


class TinyYOLO(nn.Module):
    def __init__(self, nc: int, widths: tuple[int, ...] = WIDTHS[DEFAULT_MODEL]) -> None:
        super().__init__()
        w0, w1, w2, w3, w4 = widths
        self.nc = nc
        self.s1 = ConvBN(3, w0, 3, 2)                                              # /2
        self.s2 = nn.Sequential(ConvBN(w0, w1, 3, 2), Block(w1))                   # /4
        self.s3 = nn.Sequential(ConvBN(w1, w2, 3, 2), Block(w2), Block(w2))        # /8
        self.s4 = nn.Sequential(ConvBN(w2, w3, 3, 2), Block(w3), Block(w3))        # /16
        self.s5 = nn.Sequential(ConvBN(w3, w4, 3, 2), Block(w4), Block(w4))        # /32
        self.lat5, self.fuse4 = ConvBN(w4, w3, 1), nn.Sequential(ConvBN(2 * w3, w3, 1), Block(w3))
        self.lat4, self.fuse3 = ConvBN(w3, w2, 1), nn.Sequential(ConvBN(2 * w2, w2, 1), Block(w2))
        self.stem = ConvBN(w2, w2, 3)
        self.out = nn.Conv2d(w2, 1 + nc + 4, 1)
        with torch.no_grad():   # priors: 1% objectness, 10% class, boxes 2 strides to each side
            self.out.bias[0] = -math.log(99.0)
            self.out.bias[1:1 + nc] = -math.log(9.0)
            self.out.bias[1 + nc:] = math.log(2.0)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        up = nn.functional.interpolate
        c3 = self.s3(self.s2(self.s1(x)))
        c4 = self.s4(c3)
        c5 = self.s5(c4)
        p4 = self.fuse4(torch.cat([c4, up(self.lat5(c5), scale_factor=2.0)], 1))
        p3 = self.fuse3(torch.cat([c3, up(self.lat4(p4), scale_factor=2.0)], 1))
        return self.out(self.stem(p3))                                             # (B, 1+nc+4, H/8, W/8)


def cell_centres(h: int, w: int, device=None) -> torch.Tensor:
    """(h * w, 2) x, y pixel centres of the stride-8 cells, row-major."""
    ys, xs = torch.meshgrid(torch.arange(h, device=device), torch.arange(w, device=device), indexing="ij")
    return (torch.stack([xs, ys], -1).reshape(-1, 2).float() + 0.5) * STRIDE


def split_output(out: torch.Tensor, nc: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(B, C, H, W) -> objectness (B, HW), class logits (B, HW, nc), boxes xyxy px (B, HW, 4)."""
    b, _, h, w = out.shape
    flat = out.permute(0, 2, 3, 1).reshape(b, h * w, -1)
    ltrb = torch.exp(flat[..., 1 + nc:].clamp(max=8.0)) * STRIDE
    c = cell_centres(h, w, out.device)[None]
    boxes = torch.cat([c - ltrb[..., :2], c + ltrb[..., 2:]], -1)
    return flat[..., 0], flat[..., 1:1 + nc], boxes


def assign(targets: torch.Tensor, centres: torch.Tensor, w_cells: int) -> tuple[torch.Tensor, torch.Tensor]:
    """One image: targets (M, 5) [cls, x1, y1, x2, y2] px -> index of the box per cell (HW,), -1 = none."""
    hw = len(centres)
    if len(targets) == 0:
        return torch.full((hw,), -1, dtype=torch.long), torch.zeros(0)
    box = targets[:, 1:]
    gc = (box[:, :2] + box[:, 2:]) / 2                                           # (M, 2)
    x, y = centres[:, :1], centres[:, 1:]                                        # (HW, 1)
    inside = (x > box[:, 0]) & (x < box[:, 2]) & (y > box[:, 1]) & (y < box[:, 3])   # (HW, M)
    near = ((centres[:, None, :] - gc[None]).abs() < CENTER_RADIUS * STRIDE).all(-1)
    cand = inside & near
    h_cells = hw // w_cells
    col = (gc[:, 0] / STRIDE).long().clamp(0, w_cells - 1)
    row = (gc[:, 1] / STRIDE).long().clamp(0, h_cells - 1)
    cand[row * w_cells + col, torch.arange(len(box))] = True
    area = ((box[:, 2] - box[:, 0]) * (box[:, 3] - box[:, 1]))[None].expand(hw, -1)
    cost = torch.where(cand, area, torch.full_like(area, float("inf")))
    best, idx = cost.min(1)
    return torch.where(torch.isfinite(best), idx, torch.full_like(idx, -1)), area[0]


def detection_loss(out: torch.Tensor, targets: list[torch.Tensor], nc: int) -> tuple[torch.Tensor, dict]:
    """The module docstring's loss; `targets` is one (M, 5) tensor per image."""
    from torchvision.ops import generalized_box_iou_loss

    obj, cls_logit, boxes = split_output(out, nc)
    centres = cell_centres(out.shape[2], out.shape[3], out.device)
    obj_t = torch.zeros_like(obj)
    cls_losses, box_losses = [], []
    for b, t in enumerate(targets):
        idx, _ = assign(t, centres, out.shape[3])
        pos = idx >= 0
        if not pos.any():
            continue
        obj_t[b, pos] = 1.0
        cls_t = nn.functional.one_hot(t[idx[pos], 0].long(), nc).float()
        cls_losses.append(nn.functional.binary_cross_entropy_with_logits(cls_logit[b, pos], cls_t, reduction="sum"))
        box_losses.append(generalized_box_iou_loss(boxes[b, pos], t[idx[pos], 1:], reduction="sum"))
    n_pos = max(float(obj_t.sum()), 1.0)
    l_obj = nn.functional.binary_cross_entropy_with_logits(obj, obj_t, reduction="sum") / n_pos
    l_cls = torch.stack(cls_losses).sum() / n_pos if cls_losses else obj.sum() * 0
    l_box = torch.stack(box_losses).sum() / n_pos if box_losses else obj.sum() * 0
    total = l_obj + l_cls + BOX_WEIGHT * l_box
    return total, {"obj": l_obj.item(), "cls": l_cls.item(), "box": l_box.item()}


@torch.no_grad()
def decode(out: torch.Tensor, conf: float = 0.001, iou: float = 0.5, max_det: int = 100,
           pre_nms: int = 1000) -> list[tuple[torch.Tensor, torch.Tensor, torch.Tensor]]:
    """Raw output -> per image (boxes (N, 4) xyxy input px, scores (N,), classes (N,))."""
    from torchvision.ops import batched_nms

    nc = out.shape[1] - 5
    obj, cls_logit, boxes = split_output(out, nc)
    scores = torch.sigmoid(obj)[..., None] * torch.sigmoid(cls_logit)               # (B, HW, nc)
    results = []
    for b in range(out.shape[0]):
        s = scores[b].flatten()
        keep = torch.nonzero(s > conf).flatten()
        keep = keep[torch.argsort(s[keep], descending=True)[:pre_nms]]
        cell, c = keep // nc, keep % nc
        kb, ks = boxes[b, cell], s[keep]
        k = batched_nms(kb, ks, c, iou)[:max_det]
        results.append((kb[k], ks[k], c[k]))
    return results


class YoloImages(torch.utils.data.Dataset):
    """Letterboxed images (3, S, S) float in [0, 1] and targets (M, 5) [cls, x1, y1, x2, y2] input px.

    Training augmentation (seeded by (seed, epoch, index), so a run repeats): a left-right flip and a
    brightness/contrast jitter; the synthetic sets already vary pose, scale and lighting.
    """

    def __init__(self, images: list[Path], nc: int, input_wh: tuple[int, int], augment: bool, seed: int = 0) -> None:
        self.images, self.nc, self.input_wh, self.augment, self.seed = images, nc, input_wh, augment, seed
        self.epoch = 0

    def __len__(self) -> int:
        return len(self.images)

    def __getitem__(self, i: int) -> tuple[torch.Tensor, torch.Tensor]:
        raw = read_image(self.images[i])
        img, scale, (px, py) = letterbox(raw, self.input_wh)
        lab = read_labels(label_path_for(self.images[i]), self.nc)
        boxes = lab.xyxy(raw.shape[1], raw.shape[0]) * scale + np.array([px, py, px, py])
        if self.augment:
            rng = np.random.default_rng((self.seed, self.epoch, i))
            if rng.random() < 0.5:
                img = img[:, ::-1]
                w = self.input_wh[0]
                boxes = np.stack([w - boxes[:, 2], boxes[:, 1], w - boxes[:, 0], boxes[:, 3]], 1)
            gain, bias = rng.uniform(0.8, 1.2), rng.uniform(-20, 20)
            img = np.clip(img.astype(np.float32) * gain + bias, 0, 255)
        x = torch.from_numpy(np.ascontiguousarray(img[..., ::-1])).permute(2, 0, 1).float() / 255.0   # BGR -> RGB
        t = torch.from_numpy(np.concatenate([lab.cls[:, None], boxes], 1)).float().reshape(-1, 5)
        return x, t


def collate(batch):
    return torch.stack([b[0] for b in batch]), [b[1] for b in batch]


class EMA:
    """Exponential moving average of the weights (YOLOX/YOLOv5); decay ramps up over the first steps."""

    def __init__(self, model: nn.Module, decay: float = 0.995, ramp: float = 200.0) -> None:
        import copy

        self.model = copy.deepcopy(model).eval()
        self.decay, self.ramp, self.updates = decay, ramp, 0
        for p in self.model.parameters():
            p.requires_grad_(False)

    @torch.no_grad()
    def update(self, model: nn.Module) -> None:
        self.updates += 1
        d = self.decay * (1 - math.exp(-self.updates / self.ramp))
        for e, m in zip(self.model.state_dict().values(), model.state_dict().values()):
            if e.dtype.is_floating_point:
                e.mul_(d).add_(m.detach(), alpha=1 - d)
            else:
                e.copy_(m)


def lr_at(progress: float, peak: float, warmup: float = 0.03, floor: float = 0.05) -> float:
    """Linear warm-up over the first 3 % of training, then cosine down to 5 % of the peak."""
    if progress < warmup:
        return peak * (0.1 + 0.9 * progress / warmup)
    x = min(1.0, (progress - warmup) / (1 - warmup))
    return peak * (floor + (1 - floor) * 0.5 * (1 + math.cos(math.pi * x)))


def _train_images(cfg: DetectorConfig, card: DataCard) -> list[Path]:
    images = card.split("train").images
    if cfg.max_train_images and len(images) > cfg.max_train_images:
        pick = np.random.default_rng(cfg.seed).choice(len(images), cfg.max_train_images, replace=False)
        images = [images[i] for i in sorted(pick)]
    return images


class _Budget:
    """Elapsed process CPU time and wall time as a fraction of their budgets (minutes; 0 = none)."""

    def __init__(self, cpu_min: float, wall_min: float) -> None:
        self.cpu_s, self.wall_s = cpu_min * 60.0, wall_min * 60.0
        self.cpu0, self.wall0 = time.process_time(), time.monotonic()

    def cpu(self) -> float:
        return time.process_time() - self.cpu0

    def wall(self) -> float:
        return time.monotonic() - self.wall0

    def fraction(self) -> float:
        return max(self.cpu() / self.cpu_s if self.cpu_s else 0.0, self.wall() / self.wall_s if self.wall_s else 0.0)


def input_size(cfg: DetectorConfig, images: list[Path]) -> tuple[int, int]:
    """(width, height) of the network input: square, or for `rect` the first image's aspect, to 32 px."""
    if not cfg.rect:
        return cfg.imgsz, cfg.imgsz
    h, w = read_image(images[0]).shape[:2]
    if h >= w:
        return cfg.imgsz, cfg.imgsz
    return cfg.imgsz, int(math.ceil(cfg.imgsz * h / w / 32) * 32)


def fit(model: TinyYOLO, cfg: DetectorConfig, images: list[Path], input_wh: tuple[int, int],
        progress: bool = True) -> dict:
    """Train in place.  Progress is the largest of the step, CPU-time and wall-time fractions, so a
    budget also anneals the learning rate to its floor (a budget-stopped run is not cut at a high rate)."""
    from tqdm import tqdm

    device = torch.device(cfg.device)   # --device: the batches go where the weights are; saved from the CPU
    model.to(device)
    data = YoloImages(images, model.nc, input_wh, augment=True, seed=cfg.seed)
    gen = torch.Generator().manual_seed(cfg.seed)
    loader = torch.utils.data.DataLoader(data, cfg.batch, shuffle=True, collate_fn=collate, generator=gen, drop_last=len(data) > cfg.batch)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=5e-4)
    ema, total, step = EMA(model), cfg.epochs * len(loader), 0
    clock = _Budget(cfg.cpu_budget_min, cfg.time_budget_min)
    history = []
    for epoch in range(cfg.epochs):
        data.epoch = epoch
        model.train()
        bar = tqdm(loader, desc=f"epoch {epoch + 1}/{cfg.epochs}", disable=not progress, leave=False)
        for x, targets in bar:
            frac = max(step / total, clock.fraction())
            if frac >= 1.0:
                break
            for g in opt.param_groups:
                g["lr"] = lr_at(frac, cfg.lr)
            if device.type != "cpu":
                x, targets = x.to(device, non_blocking=True), [t.to(device) for t in targets]
            loss, parts = detection_loss(model(x), targets, model.nc)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
            opt.step()
            ema.update(model)
            step += 1
            bar.set_postfix(loss=f"{loss.item():.3f}", **{k: f"{v:.3f}" for k, v in parts.items()})
        history.append({"epoch": epoch + 1, "steps": step, "loss": loss.item(), **parts})
        if clock.fraction() >= 1.0:
            break
    model.load_state_dict(ema.model.state_dict())
    model.cpu()
    return {"steps": step, "epochs_run": len(history), "train_seconds": clock.wall(),
            "train_cpu_seconds": clock.cpu(), "input_wh": list(input_wh),
            "train_images": len(images), "history": history}


class TinyDetector:
    """A trained TinyYOLO with its letterbox pre- and post-processing."""

    def __init__(self, net: TinyYOLO, names: list[str], input_wh: tuple[int, int]) -> None:
        self.net, self.names, self.input_wh = net.eval(), names, tuple(input_wh)

    @torch.no_grad()
    def predict(self, images: list[np.ndarray], conf: float = 0.001, iou: float = 0.5, batch: int = 8):
        results = []
        for i in range(0, len(images), batch):
            boxed = [letterbox(im, self.input_wh) for im in images[i:i + batch]]
            x = torch.stack([torch.from_numpy(np.ascontiguousarray(b[0][..., ::-1])).permute(2, 0, 1) for b in boxed]).float() / 255.0
            for (bx, sc, cl), (_, scale, (px, py)), im in zip(decode(self.net(x), conf, iou), boxed, images[i:i + batch]):
                xy = (bx.numpy().astype(np.float64) - [px, py, px, py]) / scale
                xy = np.clip(xy, 0, [im.shape[1], im.shape[0], im.shape[1], im.shape[0]])
                results.append((xy, sc.numpy().astype(np.float64), cl.numpy().astype(np.int64)))
        return results


@BACKENDS.register("tiny")
class TinyBackend:
    """lfd's own network (this module), weights in safetensors."""

    models = tuple(WIDTHS)

    @classmethod
    def train(cls, cfg: DetectorConfig, card: DataCard, out_dir: Path, progress: bool = True) -> TinyDetector:
        from safetensors.torch import save_file

        from lfd.errors import LfdUserError

        name = cfg.model or DEFAULT_MODEL
        if name not in WIDTHS:
            raise LfdUserError(f"model '{name}' is not a tiny model; choose one of: {', '.join(WIDTHS)}")
        torch.manual_seed(cfg.seed)
        if cfg.threads:
            torch.set_num_threads(cfg.threads)
        net = TinyYOLO(card.nc, WIDTHS[name])
        images = _train_images(cfg, card)
        wh = input_size(cfg, images)
        stats = fit(net, cfg, images, wh, progress)
        out_dir.mkdir(parents=True, exist_ok=True)
        save_file({k: v.contiguous() for k, v in net.state_dict().items()}, str(out_dir / WEIGHTS_FILE))
        write_meta(out_dir, cfg, card.names, model_name=name, widths=list(WIDTHS[name]), input_wh=list(wh), train=stats)
        return TinyDetector(net, card.names, wh)

    @classmethod
    def load(cls, model_dir: Path, meta: dict) -> TinyDetector:
        from safetensors.torch import load_file

        net = TinyYOLO(len(meta["names"]), tuple(meta["widths"]))
        net.load_state_dict(load_file(str(model_dir / WEIGHTS_FILE)))
        return TinyDetector(net, list(meta["names"]), tuple(meta["input_wh"]))
