"""Benchmark and evaluation harness for monocular visual odometry."""

__version__ = "0.1.0"
