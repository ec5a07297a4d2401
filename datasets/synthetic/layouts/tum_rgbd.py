"""TUM RGB-D layout: rgbd_dataset_freiburg1_<name>/{rgb/, depth/, rgb.txt, depth.txt,
groundtruth.txt}.

Synthetic additions, because TUM intrinsics are not part of its download: a
``calibration.txt`` (``fx fy cx cy``, ETH3D style, no distortion) that adapters must prefer
over the freiburg1 defaults, and a folder name ``rgbd_dataset_freiburg1_synth_*`` that
marks the sequence as synthetic. Depth is rendered at the rgb pose; its stamp is the rgb
stamp + 36 us, like the real sensor pair, so adapters must associate, not assume equality.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from romeo_harness.core.formats import write_tum
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.datasets.synthetic.layouts.base import (
    LayoutWriter,
    Video,
    depth_png,
    fmt,
    jittered_stamps_ns,
    prepend_lines,
    us_stamp_text,
    us_stamps_s,
    write_png,
    write_text,
)

TUM_START_NS = 1_305_031_229_528_748_000  # fr1/rpy's first rgb stamp: a plausible epoch
DEPTH_DELAY_NS = 36_000
GT_RATE_HZ = 100.0  # the motion-capture rate
GT_MARGIN_S = 0.5  # ground truth starts before the first image and ends after the last


class TumRgbdWriter(LayoutWriter):
    key = "tum_rgbd"
    writes_depth = True
    depth_delay_ns = DEPTH_DELAY_NS
    index_headers = {
        "rgb": ["# color images", "# file: '{bag}'", "# timestamp filename"],
        "depth": ["# depth maps", "# file: '{bag}'", "# timestamp filename"],
    }
    start_ns = TUM_START_NS
    jitter_s = 0.002

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._rows: dict[str, list[str]] = {"rgb": [], "depth": []}

    @property
    def folder_name(self) -> str:
        return f"rgbd_dataset_freiburg1_{self.name}"

    @property
    def unit_dir(self) -> Path:
        return self.root / self.folder_name

    def image_stamps_ns(self, video, n_frames, fps, rng) -> np.ndarray:
        start = self.start_ns + int(rng.integers(0, 1000)) * 1_000_000  # distinct per sequence
        return jittered_stamps_ns(start, n_frames, fps, self.jitter_s, 1000, rng)

    def write_frame(self, video, index, stamp_ns, image, depth_m, exposure_ms) -> None:
        rgb_name = f"rgb/{us_stamp_text(stamp_ns)}.png"
        write_png(self.unit_dir / rgb_name, image)
        self._rows["rgb"].append(f"{us_stamp_text(stamp_ns)} {rgb_name}")
        depth_stamp = stamp_ns + self.depth_delay_ns
        depth_name = f"depth/{us_stamp_text(depth_stamp)}.png"
        write_png(self.unit_dir / depth_name, depth_png(depth_m))
        self._rows["depth"].append(f"{us_stamp_text(depth_stamp)} {depth_name}")

    def gt_stamps_ns(self, image_stamps_ns: np.ndarray) -> np.ndarray:
        """Image stamps plus a 100 Hz grid (whole us) that keeps 1 ms away from them."""
        period_ns = int(1e9 / GT_RATE_HZ)
        margin_ns = int(GT_MARGIN_S * 1e9)
        grid = np.arange(image_stamps_ns[0] - margin_ns, image_stamps_ns[-1] + margin_ns, period_ns)
        grid = grid // 1000 * 1000
        nearest = np.abs(grid[:, None] - image_stamps_ns[None, :]).min(axis=1)
        return np.union1d(image_stamps_ns, grid[nearest > 1_000_000])

    def write_groundtruth(self, video: Video) -> None:
        stamps = self.gt_stamps_ns(video.stamps_ns)
        path = self.unit_dir / "groundtruth.txt"
        write_tum(path, Trajectory(us_stamps_s(stamps), video.world_from_cam(stamps)))
        prepend_lines(path, ["# ground truth trajectory", f"# file: '{self.folder_name}.bag'"])

    def write_calibration(self) -> None:
        cam = self.camera
        line = " ".join(fmt(v) for v in (cam.fx, cam.fy, cam.cx, cam.cy))
        write_text(self.unit_dir / "calibration.txt", line + "\n")

    def finish(self, videos: list[Video]) -> None:
        (video,) = videos
        bag = f"{self.folder_name}.bag"
        for kind, rows in self._rows.items():
            header = [line.format(bag=bag) for line in self.index_headers[kind]]
            write_text(self.unit_dir / f"{kind}.txt", "\n".join(header + rows) + "\n")
        self.write_groundtruth(video)
        self.write_calibration()
