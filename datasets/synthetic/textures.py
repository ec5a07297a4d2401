"""Real photographs as tiling, mip-mapped textures, so optical flow sees natural image statistics.

The photographs ship inside the scikit-image wheel (no download). Each is cropped square,
resized to ``TEXTURE_SIZE`` and contrast-normalised; a mip pyramid (2x2 box filter) keeps
distant or grazing surfaces from aliasing into flicker, which would break brightness
constancy between frames. Tiling is mirrored, so there is no seam at tile borders.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np

TEXTURE_SIZE = 256  # texels per tile side (power of two: exact mip halving)

# Photographs that load from the wheel without network access (skimage 0.26).
PHOTOS: tuple[str, ...] = (
    "astronaut", "coffee", "chelsea", "rocket", "cat", "brick", "grass", "gravel", "camera",
    "text", "coins", "moon", "page", "hubble_deep_field", "immunohistochemistry", "motorcycle",
)


@dataclass(frozen=True)
class Texture:
    """A square photograph and its mip levels.

    Attributes:
        name: scikit-image photograph name.
        levels: level l is (S >> l, S >> l, 3) float32 in [0, 1]; level 0 is full size.
    """

    name: str
    levels: tuple[np.ndarray, ...]

    @property
    def size(self) -> int:
        return int(self.levels[0].shape[0])


def _photo(name: str) -> np.ndarray:
    """(H, W, 3) uint8 RGB photograph from the scikit-image wheel."""
    import skimage.data  # deferred: importing skimage.data takes ~0.3 s

    if name == "motorcycle":
        image = skimage.data.stereo_motorcycle()[0]  # left view of a Middlebury stereo pair
    else:
        image = getattr(skimage.data, name)()
    image = np.asarray(image)
    if image.ndim == 2:
        image = np.repeat(image[..., None], 3, axis=2)
    return image[..., :3].astype(np.uint8)


@lru_cache(maxsize=None)
def load_texture(name: str, size: int = TEXTURE_SIZE) -> Texture:
    """Load, square-crop, resize and contrast-normalise a photograph; build its mip pyramid.

    Cached: textures are immutable (arrays are read-only) and shared by all scenes.
    """
    if name not in PHOTOS:
        raise ValueError(f"unknown photograph {name!r}; choose from {PHOTOS}")
    image = _photo(name)
    h, w = image.shape[:2]
    side = min(h, w)
    top, left = (h - side) // 2, (w - side) // 2
    square = image[top : top + side, left : left + side]
    base = cv2.resize(square, (size, size), interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0
    # Stretch the 2nd..98th percentile to [0.1, 0.9]: dark photos (moon, hubble) would
    # otherwise be near-textureless after the sensor noise is added.
    lo, hi = np.percentile(base, [2.0, 98.0])
    base = np.clip(0.1 + 0.8 * (base - lo) / max(hi - lo, 1e-3), 0.0, 1.0).astype(np.float32)
    levels = [base]
    while levels[-1].shape[0] > 1:
        prev = levels[-1]
        quads = prev[0::2, 0::2] + prev[1::2, 0::2] + prev[0::2, 1::2] + prev[1::2, 1::2]
        levels.append(0.25 * quads)
    for level in levels:
        level.setflags(write=False)
    return Texture(name, tuple(levels))


def _mirror(coord: np.ndarray, period: float) -> np.ndarray:
    """Continuous mirrored repeat of coordinates into [0, period]."""
    m = np.mod(coord, 2 * period)
    return np.where(m < period, m, 2 * period - m)


@dataclass(frozen=True)
class Atlas:
    """Textures stacked vertically per mip level, so one lookup serves every texture.

    Attributes:
        size: texels per tile side at level 0.
        levels: level l is (T * (size >> l), size >> l, 3) float32.
    """

    size: int
    levels: tuple[np.ndarray, ...]


@lru_cache(maxsize=32)
def build_atlas(names: tuple[str, ...], size: int = TEXTURE_SIZE) -> Atlas:
    textures = [load_texture(name, size) for name in names]
    levels = tuple(np.ascontiguousarray(np.concatenate([t.levels[k] for t in textures], axis=0))
                   for k in range(len(textures[0].levels)))
    for level in levels:
        level.setflags(write=False)
    return Atlas(size, levels)


def _remap_level(
    atlas: Atlas, level: int, index: np.ndarray, s: np.ndarray, t: np.ndarray
) -> np.ndarray:
    """Bilinear lookup at one level; ``s``, ``t`` are already mirrored into [0, 1]."""
    n = atlas.size >> level
    # Texel centres sit at i + 0.5. Next to a mirror axis the two bilinear neighbours are
    # the same texel, so clamping to [0, n - 1] is exact and never bleeds into the
    # neighbouring texture of the atlas.
    x = np.clip(s * n - 0.5, 0.0, n - 1.0)
    y = np.clip(t * n - 0.5, 0.0, n - 1.0) + index * n
    count = x.shape[0]
    width = 1024  # cv2.remap wants maps narrower than 32767
    rows = -(-count // width)
    map_x = np.zeros(rows * width, np.float32)
    map_y = np.zeros(rows * width, np.float32)
    map_x[:count], map_y[:count] = x, y
    out = cv2.remap(atlas.levels[level], map_x.reshape(rows, width), map_y.reshape(rows, width),
                    interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return out.reshape(-1, 3)[:count]


def sample_atlas(
    atlas: Atlas, index: np.ndarray, s: np.ndarray, t: np.ndarray, lod: np.ndarray
) -> np.ndarray:
    """Trilinear (mip-mapped bilinear) lookup with mirrored tiling.

    Args:
        atlas: textures of the scene.
        index: (N,) texture index into the atlas.
        s, t: (N,) float64 tile coordinates (1.0 = one full tile).
        lod: (N,) level of detail: log2 of texels per pixel footprint (0 = full resolution).

    Returns:
        (N, 3) float32 colours in [0, 1].
    """
    n_levels = len(atlas.levels)
    lod = np.clip(lod, 0.0, n_levels - 1.0)
    base = np.minimum(np.floor(lod).astype(np.int64), n_levels - 2)
    frac = (lod - base).astype(np.float32)[:, None]
    # Mirroring commutes with scaling, so mirror once in tile units for all levels.
    s = _mirror(s, 1)
    t = _mirror(t, 1)
    out = np.empty((s.shape[0], 3), np.float32)
    for level in np.unique(base):
        idx = np.flatnonzero(base == level)
        fine = _remap_level(atlas, int(level), index[idx], s[idx], t[idx])
        coarse = _remap_level(atlas, int(level) + 1, index[idx], s[idx], t[idx])
        out[idx] = fine + (coarse - fine) * frac[idx]
    return out
