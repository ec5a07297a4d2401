"""A contact sheet of a generated suite: a few frames of every sequence on one PNG.

Frames are read back through the run layer's dataset registry (not from the generator),
so the sheet shows what a method receives; it is there to be looked at: do the frames
look like rooms and streets, is anything black, blown out, torn or upside down. A row is
a sequence of a folder under the suite root named after a registered dataset.

    python -m harness synth --variant bench --out outputs/synthetic_bench \
        --contact-sheet reports/synthetic/contact_sheet_bench.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

from romeo_harness.run.plugins import DATASETS

FRAMES = 4
TILE_WH = (320, 240)  # every frame is fitted into a tile this size (aspect kept)
HEADER_PX = 24  # label bar above each row
GAP_PX = 8
BACKGROUND = (32, 32, 32)


def sheet_rows(root: Path | str) -> list[tuple[str, str]]:
    """(dataset key, sequence name) of every sequence under a suite root, in registry order."""
    root = Path(root)
    return [(key, name) for key in DATASETS.names() if (root / key).is_dir()
            for name in DATASETS.get(key)(root / key).sequence_names()]


def sheet_size(n_rows: int, frames: int = FRAMES, tile_wh: tuple[int, int] = TILE_WH):
    """(height, width) of a sheet with ``n_rows`` sequences."""
    width = frames * (tile_wh[0] + GAP_PX) + GAP_PX
    return n_rows * (HEADER_PX + tile_wh[1] + GAP_PX) + GAP_PX, width


def _fit(image: np.ndarray, tile_wh: tuple[int, int]) -> np.ndarray:
    """The frame scaled into the tile, centred; enlarged with nearest so pixels stay honest."""
    tile = np.full((tile_wh[1], tile_wh[0], 3), BACKGROUND, np.uint8)
    h, w = image.shape[:2]
    s = min(tile_wh[0] / w, tile_wh[1] / h)
    nw, nh = max(1, round(w * s)), max(1, round(h * s))
    interpolation = cv2.INTER_AREA if s < 1 else cv2.INTER_NEAREST
    scaled = cv2.resize(image, (nw, nh), interpolation=interpolation)
    y, x = (tile_wh[1] - nh) // 2, (tile_wh[0] - nw) // 2
    tile[y:y + nh, x:x + nw] = scaled
    return tile


def contact_sheet(root: Path | str, frames: int = FRAMES,
                  tile_wh: tuple[int, int] = TILE_WH) -> np.ndarray:
    """(H, W, 3) RGB uint8: one labelled row of ``frames`` evenly spaced frames per sequence."""
    root = Path(root)
    rows = sheet_rows(root)
    if not rows:
        raise FileNotFoundError(f"{root}: no folder named after a registered dataset "
                                f"({', '.join(DATASETS.names())})")
    sheet = np.full((*sheet_size(len(rows), frames, tile_wh), 3), BACKGROUND, np.uint8)
    y = GAP_PX
    for key, name in rows:
        seq = DATASETS.get(key)(root / key).load(name)
        picks = np.linspace(0, len(seq) - 1, frames).round().astype(int)
        label = f"{key} / {name}   {seq.camera.width}x{seq.camera.height}, " \
                f"frames {', '.join(map(str, picks))} of {len(seq)}"
        cv2.putText(sheet, label, (GAP_PX, y + HEADER_PX - 7), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                    (235, 235, 235), 1, cv2.LINE_AA)
        y += HEADER_PX
        for j, i in enumerate(picks):
            x = GAP_PX + j * (tile_wh[0] + GAP_PX)
            sheet[y:y + tile_wh[1], x:x + tile_wh[0]] = _fit(seq.load_frame(int(i)).image, tile_wh)
        y += tile_wh[1] + GAP_PX
    return sheet


def write_contact_sheet(root: Path | str, out: Path | str, **options) -> Path:
    """Write :func:`contact_sheet` of ``root`` as a PNG at ``out``; returns ``out``."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    image = contact_sheet(root, **options)[..., ::-1]
    if not cv2.imwrite(str(out), image, [cv2.IMWRITE_PNG_COMPRESSION, 9]):
        raise OSError(f"could not write {out}")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Contact sheet of an existing synthetic suite.")
    parser.add_argument("--root", required=True, type=Path, help="suite root (synth --out)")
    parser.add_argument("--out", required=True, type=Path, help="PNG to write")
    parser.add_argument("--frames", type=int, default=FRAMES, help="frames per sequence")
    args = parser.parse_args(argv)
    print(write_contact_sheet(args.root, args.out, frames=args.frames))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
