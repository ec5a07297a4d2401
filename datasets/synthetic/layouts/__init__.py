"""Writers of the six native dataset layouts, keyed like the dataset adapters."""

from __future__ import annotations

from romeo_harness.datasets.synthetic.layouts.base import LayoutWriter, Video
from romeo_harness.datasets.synthetic.layouts.cambridge import CambridgeWriter
from romeo_harness.datasets.synthetic.layouts.eth3d import Eth3dWriter
from romeo_harness.datasets.synthetic.layouts.euroc import EurocWriter
from romeo_harness.datasets.synthetic.layouts.four_seasons import FourSeasonsWriter
from romeo_harness.datasets.synthetic.layouts.kitti import KittiWriter
from romeo_harness.datasets.synthetic.layouts.tum_rgbd import TumRgbdWriter

WRITERS: dict[str, type[LayoutWriter]] = {
    w.key: w
    for w in (KittiWriter, FourSeasonsWriter, CambridgeWriter, EurocWriter, Eth3dWriter,
              TumRgbdWriter)
}

__all__ = ["WRITERS", "LayoutWriter", "Video"]
