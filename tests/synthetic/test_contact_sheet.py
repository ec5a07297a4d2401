"""The contact sheet of the tiny suite: a PNG of the expected size with a picture in every tile."""

from __future__ import annotations

import numpy as np
from PIL import Image

from romeo_harness.report.contact_sheet import (
    FRAMES,
    GAP_PX,
    HEADER_PX,
    TILE_WH,
    sheet_rows,
    sheet_size,
    write_contact_sheet,
)


def test_contact_sheet_of_the_tiny_suite(tiny_suite, tmp_path):
    rows = sheet_rows(tiny_suite)
    # Registry order (rows are read through the registry); Cambridge's scene has two videos.
    assert [key for key, _ in rows] == ["cambridge", "cambridge", "eth3d", "euroc",
                                        "four_seasons", "kitti", "tum_rgbd"]
    out = write_contact_sheet(tiny_suite, tmp_path / "sheet.png")
    with Image.open(out) as png:
        assert png.format == "PNG" and png.mode == "RGB"
        sheet = np.asarray(png)
    assert sheet.shape == (*sheet_size(len(rows)), 3)
    tile_w, tile_h = TILE_WH
    for r in range(len(rows)):
        y = GAP_PX + r * (HEADER_PX + tile_h + GAP_PX) + HEADER_PX
        label = sheet[y - HEADER_PX:y]
        assert label.max() > 200  # the text
        for j in range(FRAMES):
            x = GAP_PX + j * (tile_w + GAP_PX)
            tile = sheet[y:y + tile_h, x:x + tile_w].astype(float)
            assert tile.std() > 10, f"row {rows[r]} frame {j} is blank"
