"""ETH3D SLAM benchmark (Schöps et al., CVPR 2019): indoor, global-shutter RGB-D rig.

Layout per sequence (``<scene>_<N>/``): the TUM RGB-D layout (``rgb.txt``, ``depth.txt``,
``groundtruth.txt``, ``rgb/``, ``depth/`` with uint16 metres x 5000) plus
``calibration.txt``: one line ``fx fy cx cy`` (no trailing newline in some copies).
Images (739x458) are already undistorted, so no remap is done.

Pitfall: the ground truth does not cover every image (tracking gaps, and the test
sequences have none); frames keep their own timestamps and the evaluator associates. A
bare scene name (``cables``) resolves to the single ``cables_*`` folder present, or to
``recordings[cables]``: the paper evaluates one training sequence per scene and does not
say which.
"""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar

from romeo_harness.core.camera import Camera
from romeo_harness.core.errors import DatasetError
from romeo_harness.datasets.tum_rgbd import TumLayoutAdapter, read_calibration_txt


class Eth3dSlam(TumLayoutAdapter):
    """ETH3D SLAM sequences by folder name (``cables_1``) or scene name."""

    name = "eth3d"
    display_name = "ETH3D"
    environment = "indoor"
    default_size: ClassVar[tuple[int, int]] = (739, 458)

    def sequence_dir(self, name: str) -> Path:
        recordings = self.conf.recordings or {}
        if name in recordings and recordings[name] is None and not (self.root / name).is_dir():
            candidates = sorted(p.name for p in self.root.glob(f"{name}_*")) if self.root.is_dir() \
                else []
            if len(candidates) != 1:
                raise DatasetError(
                    f"ETH3D scene {name!r}: set recordings.{name}=<folder> "
                    f"(candidates: {', '.join(candidates) or 'none'})"
                )
        return super().sequence_dir(name)

    def _native_camera(self, seq_dir: Path, first_image: Path | None) -> Camera:
        conf = self.conf
        width, height = self._size(first_image)
        params = conf.intrinsics or read_calibration_txt(seq_dir / "calibration.txt")
        return Camera.from_params(width, height, *params)
