"""Dataset adapters, one file each, registered by key (loaded lazily)."""

from harness.registry import Registry

DATASETS = Registry(
    "dataset",
    {
        "kitti": "datasets.kitti:KittiOdometry",
        "four_seasons": "datasets.four_seasons:FourSeasons",
        "cambridge": "datasets.cambridge:CambridgeLandmarks",
        "euroc": "datasets.euroc:EurocMav",
        "eth3d": "datasets.eth3d:Eth3dSlam",
        "tum_rgbd": "datasets.tum_rgbd:TumRgbd",
    },
)
