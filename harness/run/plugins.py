"""The plugin registries of the run layer: methods and datasets by key, loaded lazily.

A method is found, in this order, as: a built-in key of ``METHODS``; a ``"module:Class"``
or ``"path/to/file.py:Class"`` target; or an entry point of an installed package in the
group ``romeo_harness.methods``. Listing never imports a plugin's module.
"""

from __future__ import annotations

from importlib.metadata import entry_points

from romeo_harness.core.registry import Registry

DATASETS = Registry(
    "dataset",
    {
        "kitti": "romeo_harness.datasets.kitti:KittiOdometry",
        "four_seasons": "romeo_harness.datasets.four_seasons:FourSeasons",
        "cambridge": "romeo_harness.datasets.cambridge:CambridgeLandmarks",
        "euroc": "romeo_harness.datasets.euroc:EurocMav",
        "eth3d": "romeo_harness.datasets.eth3d:Eth3dSlam",
        "tum_rgbd": "romeo_harness.datasets.tum_rgbd:TumRgbd",
    },
)

METHOD_ENTRY_POINTS = "romeo_harness.methods"

METHODS = Registry(
    "method",
    {
        "constant_velocity": "romeo_harness.methods.constant_velocity:ConstantVelocity",
        "droid_vo": "romeo_harness.methods.droid_vo:DroidVO",
        "romeo_vo": "romeo_harness.methods.romeo_vo:RomeoVO",
        "external": "romeo_harness.methods.external:External",
        "gt_noisy": "romeo_harness.methods.gt_noisy:GtNoisy",
        "precomputed": "romeo_harness.methods.precomputed:Precomputed",
    },
)


def _entry_points() -> dict[str, object]:
    return {ep.name: ep for ep in entry_points(group=METHOD_ENTRY_POINTS)}


def method_names() -> list[str]:
    """Built-in keys plus the names installed packages register as entry points."""
    return sorted(set(METHODS.names()) | set(_entry_points()))


def method_class(name: str) -> type:
    """The VOMethod subclass for a key, target string or entry-point name.

    Raises:
        RegistryError: unknown name (with suggestions); ConfigError: bad target.
    """
    from romeo_harness.core.config import import_target
    from romeo_harness.methods.base import MethodError, VOMethod

    if ":" in name:
        cls = import_target(name)
    elif name in METHODS.names():
        cls = METHODS.get(name)
    elif name in (eps := _entry_points()):
        cls = eps[name].load()
    else:
        cls = METHODS.get(name)  # raises with close matches
    if not (isinstance(cls, type) and issubclass(cls, VOMethod)):
        raise MethodError(f"method {name!r} resolves to {cls!r}, which is not a VOMethod subclass")
    if not hasattr(cls, "Config"):
        raise MethodError(f"method {name!r} ({cls.__qualname__}) has no Config dataclass")
    return cls
