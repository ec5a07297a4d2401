"""ETH3D SLAM layout: <seq>/{rgb/, depth/, rgb.txt, depth.txt, associated.txt, groundtruth.txt,
calibration.txt}.

Depth is registered to the rgb camera and shares its stamps (as in ETH3D); ground truth
is TUM format at the image stamps; ``calibration.txt`` is one line ``fx fy cx cy``.
"""

from __future__ import annotations

from pathlib import Path

from romeo_harness.core.formats import write_tum
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.datasets.synthetic.layouts.base import Video, us_stamps_s, write_text
from romeo_harness.datasets.synthetic.layouts.tum_rgbd import TumRgbdWriter

ETH3D_START_NS = 1_000_000_000_000  # ETH3D stamps are seconds since the rig started


class Eth3dWriter(TumRgbdWriter):
    key = "eth3d"
    depth_delay_ns = 0
    index_headers = {"rgb": ["# timestamp filename"], "depth": ["# timestamp filename"]}
    start_ns = ETH3D_START_NS
    jitter_s = 0.0005

    @property
    def folder_name(self) -> str:
        return self.name

    @property
    def unit_dir(self) -> Path:
        return self.root / self.name

    def write_groundtruth(self, video: Video) -> None:
        stamps = video.stamps_ns
        trajectory = Trajectory(us_stamps_s(stamps), video.world_from_cam(stamps))
        write_tum(self.unit_dir / "groundtruth.txt", trajectory)

    def finish(self, videos: list[Video]) -> None:
        super().finish(videos)
        pairs = [f"{rgb} {depth}" for rgb, depth in zip(self._rows["rgb"], self._rows["depth"])]
        write_text(self.unit_dir / "associated.txt", "\n".join(pairs) + "\n")
