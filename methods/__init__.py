"""Method plugins, one file each, registered by key (loaded lazily)."""

from harness.registry import Registry

METHODS = Registry("method", {})
