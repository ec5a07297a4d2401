"""The DROID-SLAM network in plain PyTorch: encoders, correlation pyramid, update operator.

Written for this project from the published architecture (Teed & Deng, "DROID-SLAM",
NeurIPS 2021), so that the published checkpoint (``droid.pth``) loads with
``strict=True``: every parameter name and shape follows the public code, listed in
``droid_checkpoint_manifest.txt`` beside this file. No custom CUDA kernels: the
correlation lookup uses ``grid_sample``, so the model runs on CPU and CUDA alike.

- ``fnet`` (instance norm, 128 channels) gives matching features, ``cnet`` (no norm, 256
  channels) the GRU's initial hidden state (tanh of the first 128) and its context input
  (relu of the last 128), both at 1/8 resolution.
- :class:`CorrPyramid`: all-pairs correlation of two feature maps, average-pooled into 4
  levels, sampled bilinearly in a 7 x 7 window around given coordinates (196 features).
- :class:`UpdateModule`: correlation and motion encoders, a ConvGRU with a global
  context gate, and two heads: the residual flow ``delta`` and its confidence ``weight``
  (sigmoid). ``agg`` pools the hidden states of edges sharing a source frame into the
  damping ``eta`` and the convex-upsampling mask of DROID's BA layer.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import torch
import torch.nn.functional as F
from torch import nn

from romeo_harness.core.errors import HarnessError

logger = logging.getLogger(__name__)

MANIFEST_PATH = Path(__file__).with_name("droid_checkpoint_manifest.txt")
DATAPARALLEL_PREFIX = "module."
GRID_FACTOR = 8  # the encoders downsample by 8
CORR_LEVELS = 4
CORR_RADIUS = 3
CORR_PLANES = CORR_LEVELS * (2 * CORR_RADIUS + 1) ** 2  # 196
HEAD_CHANNELS = 3  # published heads have 3 outputs; the operator uses the first 2
# DROID normalises RGB with the ImageNet statistics after scaling to [0, 1].
IMAGE_MEAN = (0.485, 0.456, 0.406)
IMAGE_STD = (0.229, 0.224, 0.225)
# Gradients through the heads larger than this are zeroed in training (DROID's clipping).
HEAD_GRAD_LIMIT = 0.01
# Motion features (flow and residual, 1/8-resolution pixels) are clamped to this range.
MOTION_LIMIT = 64.0


class CheckpointError(HarnessError):
    """A weights file is missing, unreadable or does not match the published layout."""


class WeightsNotFound(CheckpointError):
    """The weights file does not exist; the message says where to put it."""


# --------------------------------------------------------------------------- building blocks


class _ZeroLargeGradient(torch.autograd.Function):
    """Identity forward; backward zeroes gradient entries above the limit or NaN."""

    @staticmethod
    def forward(ctx, x: torch.Tensor) -> torch.Tensor:  # noqa: D102
        return x.view_as(x)

    @staticmethod
    def backward(ctx, grad: torch.Tensor) -> torch.Tensor:  # noqa: D102
        bad = (grad.abs() > HEAD_GRAD_LIMIT) | torch.isnan(grad)
        return torch.where(bad, torch.zeros_like(grad), grad)


class GradientClip(nn.Module):
    """Parameter-free layer that keeps the heads' gradients small (stabilises training)."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return _ZeroLargeGradient.apply(x)


def _norm(kind: str, channels: int) -> nn.Module:
    if kind == "instance":
        return nn.InstanceNorm2d(channels)  # affine=False: no parameters, no buffers
    if kind == "none":
        return nn.Identity()
    raise ValueError(f"norm must be 'instance' or 'none', got {kind!r}")


class ResidualBlock(nn.Module):
    """Two 3x3 convolutions with a skip; a strided block projects the skip with a 1x1 conv."""

    def __init__(self, in_planes: int, planes: int, norm: str, stride: int = 1) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(in_planes, planes, 3, padding=1, stride=stride)
        self.conv2 = nn.Conv2d(planes, planes, 3, padding=1)
        self.norm1 = _norm(norm, planes)
        self.norm2 = _norm(norm, planes)
        self.downsample = None
        if stride != 1:
            self.downsample = nn.Sequential(
                nn.Conv2d(in_planes, planes, 1, stride=stride), _norm(norm, planes)
            )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = F.relu(self.norm1(self.conv1(x)))
        y = F.relu(self.norm2(self.conv2(y)))
        skip = x if self.downsample is None else self.downsample(x)
        return F.relu(skip + y)


class BasicEncoder(nn.Module):
    """7x7 stride-2 stem, three stages of two residual blocks (32, 64, 128 channels; the
    last two stride 2), then a 1x1 projection: (B, 3, H, W) -> (B, out, H/8, W/8)."""

    def __init__(self, output_dim: int, norm: str) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(3, 32, 7, stride=2, padding=3)
        self.norm1 = _norm(norm, 32)
        stages = []
        in_planes = 32
        for planes, stride in ((32, 1), (64, 2), (128, 2)):
            stages.append(nn.Sequential(ResidualBlock(in_planes, planes, norm, stride),
                                        ResidualBlock(planes, planes, norm, 1)))
            in_planes = planes
        self.layer1, self.layer2, self.layer3 = stages
        self.conv2 = nn.Conv2d(128, output_dim, 1)
        for module in self.modules():
            if isinstance(module, nn.Conv2d):
                nn.init.kaiming_normal_(module.weight, mode="fan_out", nonlinearity="relu")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = F.relu(self.norm1(self.conv1(x)))
        return self.conv2(self.layer3(self.layer2(self.layer1(x))))


class ConvGRU(nn.Module):
    """Convolutional GRU whose gates also see a globally pooled, gated hidden state."""

    def __init__(self, hidden: int = 128, inputs: int = 320) -> None:
        super().__init__()
        self.convz = nn.Conv2d(hidden + inputs, hidden, 3, padding=1)
        self.convr = nn.Conv2d(hidden + inputs, hidden, 3, padding=1)
        self.convq = nn.Conv2d(hidden + inputs, hidden, 3, padding=1)
        self.w = nn.Conv2d(hidden, hidden, 1)
        self.convz_glo = nn.Conv2d(hidden, hidden, 1)
        self.convr_glo = nn.Conv2d(hidden, hidden, 1)
        self.convq_glo = nn.Conv2d(hidden, hidden, 1)

    def forward(self, h: torch.Tensor, *inputs: torch.Tensor) -> torch.Tensor:
        x = torch.cat(inputs, dim=1)
        hx = torch.cat([h, x], dim=1)
        glo = (torch.sigmoid(self.w(h)) * h).mean(dim=(2, 3), keepdim=True)  # (B, C, 1, 1)
        z = torch.sigmoid(self.convz(hx) + self.convz_glo(glo))
        r = torch.sigmoid(self.convr(hx) + self.convr_glo(glo))
        q = torch.tanh(self.convq(torch.cat([r * h, x], dim=1)) + self.convq_glo(glo))
        return (1 - z) * h + z * q


class GraphAgg(nn.Module):
    """Mean of the hidden states over edges with the same source frame -> damping, upmask."""

    def __init__(self) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(128, 128, 3, padding=1)
        self.conv2 = nn.Conv2d(128, 128, 3, padding=1)
        self.eta = nn.Sequential(nn.Conv2d(128, 1, 3, padding=1), GradientClip(), nn.Softplus())
        self.upmask = nn.Sequential(nn.Conv2d(128, GRID_FACTOR * GRID_FACTOR * 9, 1))

    def forward(self, net: torch.Tensor, ii: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Args: net (E, 128, h, w) hidden states, ii (E,) source frame of each edge.

        Returns:
            eta (F, h, w) per-pixel damping and upmask (F, 576, h, w), one per distinct
            source frame in ascending order of its index.
        """
        frames, inverse = torch.unique(ii, return_inverse=True)
        x = F.relu(self.conv1(net))
        pooled = torch.zeros((frames.numel(),) + x.shape[1:], dtype=x.dtype, device=x.device)
        pooled.index_add_(0, inverse, x)
        counts = torch.bincount(inverse, minlength=frames.numel()).to(x.dtype)
        x = F.relu(self.conv2(pooled / counts[:, None, None, None]))
        return 0.01 * self.eta(x)[:, 0], self.upmask(x)


def convex_upsample(field: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Upsample an (F, C, h, w) field by 8 as convex combinations of 3x3 neighbours.

    ``mask`` (F, 576, h, w) holds 9 logits for each of the 8 x 8 sub-pixels; a softmax
    over the 9 makes every output a convex combination, so a constant field stays
    constant. Returns (F, C, 8h, 8w).
    """
    n, c, h, w = field.shape
    f = GRID_FACTOR
    weights = torch.softmax(mask.view(n, 1, 9, f, f, h, w), dim=2)
    patches = F.unfold(field, 3, padding=1).view(n, c, 9, 1, 1, h, w)
    up = (weights * patches).sum(dim=2)  # (n, c, f, f, h, w)
    return up.permute(0, 1, 4, 2, 5, 3).reshape(n, c, f * h, f * w)


def _head() -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(128, 128, 3, padding=1), nn.ReLU(inplace=True),
                         nn.Conv2d(128, HEAD_CHANNELS, 3, padding=1), GradientClip())


@dataclass(frozen=True)
class UpdateOutput:
    net: torch.Tensor  # (E, 128, h, w) new hidden state
    delta: torch.Tensor  # (E, h, w, 2) residual flow in 1/8-resolution pixels (x, y)
    weight: torch.Tensor  # (E, h, w, 2) confidence in [0, 1] of each coordinate


class UpdateModule(nn.Module):
    """One step of DROID's update operator on E edges at 1/8 resolution."""

    def __init__(self) -> None:
        super().__init__()
        self.corr_encoder = nn.Sequential(
            nn.Conv2d(CORR_PLANES, 128, 1), nn.ReLU(inplace=True),
            nn.Conv2d(128, 128, 3, padding=1), nn.ReLU(inplace=True),
        )
        self.flow_encoder = nn.Sequential(
            nn.Conv2d(4, 128, 7, padding=3), nn.ReLU(inplace=True),
            nn.Conv2d(128, 64, 3, padding=1), nn.ReLU(inplace=True),
        )
        self.weight = _head()
        self.weight.append(nn.Sigmoid())
        self.delta = _head()
        self.gru = ConvGRU(128, 128 + 128 + 64)
        self.agg = GraphAgg()

    def forward(self, net: torch.Tensor, inp: torch.Tensor, corr: torch.Tensor,
                motion: torch.Tensor) -> UpdateOutput:
        """Args:
            net, inp: (E, 128, h, w) hidden state and context of each edge's source frame.
            corr: (E, 196, h, w) correlation features at the current coordinates.
            motion: (E, 4, h, w) flow (coords - grid) and residual (target - coords), x/y.
        """
        net = self.gru(net, inp, self.corr_encoder(corr), self.flow_encoder(motion))
        delta = self.delta(net)[:, :2].permute(0, 2, 3, 1)
        weight = self.weight(net)[:, :2].permute(0, 2, 3, 1)
        return UpdateOutput(net, delta, weight)


# --------------------------------------------------------------------------- correlation


class CorrPyramid:
    """All-pairs correlation of E feature-map pairs and its 4-level average-pool pyramid.

    ``lookup(coords)`` samples each level bilinearly at ``coords / 2**level + offset``
    for the 7 x 7 integer offsets (zero outside the map), ordered x-offset-major as in
    the published kernel; the levels are concatenated: (E, 196, h, w).
    """

    def __init__(self, fmap_i: torch.Tensor, fmap_j: torch.Tensor,
                 levels: int = CORR_LEVELS, radius: int = CORR_RADIUS) -> None:
        """Args: fmap_i, fmap_j: (E, C, h, w) features of each edge's two frames."""
        e, c, h, w = fmap_i.shape
        self.levels, self.radius, self.shape = levels, radius, (e, h, w)
        # DROID scales each map by 1/4 before the dot product (1/16 overall).
        corr = torch.einsum("ecp,ecq->epq", fmap_i.reshape(e, c, h * w) / 4.0,
                            fmap_j.reshape(e, c, h * w) / 4.0)
        volume = corr.reshape(e * h * w, 1, h, w)
        self.pyramid = [volume]
        for _ in range(levels - 1):
            # Floor sizes as the published model (30 x 40 -> 15 x 20 -> 7 x 10 -> 3 x 5);
            # only a map already 1 pixel thin keeps a 1-pixel level (DROID would fail).
            thin = min(volume.shape[-2:]) < 2
            volume = F.avg_pool2d(volume, 2, stride=2, ceil_mode=thin)
            self.pyramid.append(volume)
        span = torch.arange(-radius, radius + 1, dtype=fmap_i.dtype, device=fmap_i.device)
        ox, oy = torch.meshgrid(span, span, indexing="ij")  # first index: x offset
        self._offsets = torch.stack([ox, oy], dim=-1)  # (2r+1, 2r+1, 2)

    def lookup(self, coords: torch.Tensor) -> torch.Tensor:
        """Args: coords (E, h, w, 2) pixel coordinates (x, y) in frame j at 1/8 resolution."""
        e, h, w = self.shape
        k = 2 * self.radius + 1
        points = coords.reshape(e * h * w, 1, 1, 2).to(self._offsets.dtype)
        out = []
        for level, volume in enumerate(self.pyramid):
            size = torch.tensor([volume.shape[-1], volume.shape[-2]], dtype=points.dtype,
                                device=points.device)
            sample = points / 2**level + self._offsets  # (P, k, k, 2)
            # align_corners=False: pixel x sits at normalised (2x + 1) / size - 1.
            grid = (2 * sample + 1) / size - 1
            values = F.grid_sample(volume, grid, mode="bilinear", padding_mode="zeros",
                                   align_corners=False)  # (P, 1, k, k)
            out.append(values.reshape(e, h, w, k * k))
        return torch.cat(out, dim=-1).permute(0, 3, 1, 2)


# --------------------------------------------------------------------------- the network


@dataclass(frozen=True)
class FrameFeatures:
    """Encoder outputs of frames at 1/8 resolution."""

    fmap: torch.Tensor  # (N, 128, h, w) matching features
    net: torch.Tensor  # (N, 128, h, w) initial hidden state, tanh
    inp: torch.Tensor  # (N, 128, h, w) context, relu


class DroidNet(nn.Module):
    """Feature and context encoders plus the update operator (names as in droid.pth)."""

    def __init__(self) -> None:
        super().__init__()
        self.fnet = BasicEncoder(output_dim=128, norm="instance")
        self.cnet = BasicEncoder(output_dim=256, norm="none")
        self.update = UpdateModule()

    @staticmethod
    def normalise(images: torch.Tensor) -> torch.Tensor:
        """(N, 3, H, W) RGB in [0, 1] -> ImageNet-normalised input of the encoders."""
        mean = torch.tensor(IMAGE_MEAN, dtype=images.dtype, device=images.device)
        std = torch.tensor(IMAGE_STD, dtype=images.dtype, device=images.device)
        return (images - mean[:, None, None]) / std[:, None, None]

    def encode(self, images: torch.Tensor) -> FrameFeatures:
        """(N, 3, H, W) RGB in [0, 1], H and W multiples of 8 -> features at 1/8."""
        x = self.normalise(images)
        context = self.cnet(x)
        net, inp = context.split([128, 128], dim=1)
        return FrameFeatures(self.fnet(x), torch.tanh(net), torch.relu(inp))


def grey_to_rgb(grey: torch.Tensor) -> torch.Tensor:
    """(N, H, W) grey in [0, 1] -> (N, 3, H, W): the grey value in all three channels."""
    return grey[:, None].expand(-1, 3, -1, -1)


def build_random(seed: int = 0) -> DroidNet:
    """A float32 DroidNet with seeded random weights (untrained).

    Leaves the global RNG alone, and is float32 whatever the default dtype is.
    """
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return DroidNet().float()


# --------------------------------------------------------------------------- checkpoints


def read_manifest(path: Path = MANIFEST_PATH) -> dict[str, tuple[int, ...]]:
    """The published parameter names (without ``module.``) and shapes, in file order."""
    manifest: dict[str, tuple[int, ...]] = {}
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        name, _, shape = line.partition(" ")
        try:
            manifest[name] = tuple(int(v) for v in shape.split(","))
        except ValueError:
            raise CheckpointError(
                f"{path}:{number}: expected 'name d0,d1,...', got {line!r}"
            ) from None
    return manifest


def _head_keys() -> tuple[str, ...]:
    return tuple(f"update.{head}.2.{p}" for head in ("weight", "delta") for p in ("weight", "bias"))


def normalise_state_dict(state: dict[str, torch.Tensor], source: str
                         ) -> dict[str, torch.Tensor]:
    """Strip DataParallel's ``module.`` prefix and check names and shapes against the
    published manifest.

    Heads saved with 2 output channels (the public architecture's own shape, after its
    loader's slice) are zero-padded to the published 3; the third is never used.

    Raises:
        CheckpointError: a missing, unexpected or mis-shaped key, named with both shapes.
    """
    manifest = read_manifest()
    out: dict[str, torch.Tensor] = {}
    for key, value in state.items():
        name = key[len(DATAPARALLEL_PREFIX):] if key.startswith(DATAPARALLEL_PREFIX) else key
        if not isinstance(value, torch.Tensor):
            raise CheckpointError(
                f"{source}: entry {key!r} is a {type(value).__name__}, not a tensor"
            )
        out[name] = value
    for name in _head_keys():
        value = out.get(name)
        if value is not None and value.shape[0] == 2 and manifest[name][0] == HEAD_CHANNELS:
            pad = torch.zeros((1,) + tuple(value.shape[1:]), dtype=value.dtype)
            out[name] = torch.cat([value, pad], dim=0)
    missing = [n for n in manifest if n not in out]
    unexpected = [n for n in out if n not in manifest]
    if missing or unexpected:
        parts = [f"{what} key(s) {_first_few(keys)}"
                 for what, keys in (("missing", missing), ("unexpected", unexpected)) if keys]
        raise CheckpointError(f"{source}: not a DROID-SLAM checkpoint: {'; '.join(parts)}")
    for name, shape in manifest.items():
        if tuple(out[name].shape) != shape:
            raise CheckpointError(
                f"{source}: key {name!r} has shape {tuple(out[name].shape)}, the published "
                f"DROID-SLAM layout has {shape}"
            )
    return out


def _first_few(keys: list[str], n: int = 5) -> str:
    return ", ".join(keys[:n]) + (f" and {len(keys) - n} more" if len(keys) > n else "")


def load_weights(model: DroidNet, path: Path | str) -> None:
    """Load droid.pth (or a NAT checkpoint, whose ``model`` entry is used) with strict=True.

    Raises:
        WeightsNotFound: the file does not exist (the message says where to put it).
        CheckpointError: unreadable, or names/shapes differ from the published layout.
    """
    path = Path(path)
    if not path.is_file():
        raise WeightsNotFound(
            f"DROID-SLAM weights not found at {path}: put the published checkpoint droid.pth "
            f"there (or a NAT checkpoint from 'python -m harness nat-train'), or point the "
            f"config's 'weights' at it; nothing is downloaded"
        )
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for corrupt or foreign files
        raise CheckpointError(f"{path}: cannot be read as a PyTorch checkpoint ({exc})") from None
    if isinstance(state, dict) and isinstance(state.get("model"), dict):
        state = state["model"]
    if not isinstance(state, dict):
        raise CheckpointError(f"{path}: expected a state dict, got {type(state).__name__}")
    model.load_state_dict(normalise_state_dict(state, str(path)), strict=True)
    logger.info("loaded DROID-SLAM weights from %s", path)

