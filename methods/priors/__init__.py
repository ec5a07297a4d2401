"""Depth priors for RoMeO: monocular metric depth and multi-view stereo, by name.

- :mod:`methods.priors.mono`: ``MonoDepthModel``, ``MonoDepthConfig``, ``make_mono_depth``
  (oracle, dpt_hybrid, depth_anything_v2, metric3d, none).
- :mod:`methods.priors.mvs`: ``MVSModel``, ``MVSConfig``, ``make_mvs``
  (plane_sweep, oracle, magnet, none).
- :mod:`methods.priors.noise`: the ORACLE's noise model and its named profiles.

Importing this package imports no model code (no torch, no transformers): each model's
module loads when a factory builds it.
"""

from romeo_harness.methods.priors.mono import MonoDepthConfig, MonoDepthModel, make_mono_depth
from romeo_harness.methods.priors.mvs import MVSConfig, MVSModel, OracleMVSNoise, make_mvs
from romeo_harness.methods.priors.noise import NOISE_PROFILES, NoiseConfig, noise_profile

__all__ = [
    "NOISE_PROFILES",
    "MVSConfig",
    "MVSModel",
    "MonoDepthConfig",
    "MonoDepthModel",
    "NoiseConfig",
    "OracleMVSNoise",
    "make_mono_depth",
    "make_mvs",
    "noise_profile",
]
