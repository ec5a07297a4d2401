"""Dataset adapters, one file each, registered by key (loaded lazily)."""

from harness.registry import Registry

DATASETS = Registry("dataset", {})
