"""Synthetic sequences with exact depth and poses, written in the six benchmarks' native layouts.

``generate_suite(variant, out_root, seed)`` writes the pseudo-benchmarks of
configs/synthetic/suite.yaml; ``datasets.synthetic.oracle`` gives exact depth and flow for
any pose pair of a unit's scene.
"""

from romeo_harness.datasets.synthetic.suite import generate_suite

__all__ = ["generate_suite"]
