"""The dense DROID-style VO engine as a library: what method plugins build on.

DROID-VO (``methods/droid_vo.py``) and RoMeO-VO (``methods/romeo_vo.py``) import what they
need from here, never from each other. The engine's math (state, residuals, Jacobians,
Schur complement, gauge, damping) is described in ``methods/vo/README.md``.

- :class:`VOEngine`, :class:`EngineConfig`: the streaming front end (window, flow, BA).
- :class:`FlowConfig`, :func:`make_flow`: the flow model a config names, on a device.
- :func:`engine_estimate`, :func:`with_keyframe_archive`: a finished run's Estimate.
- :class:`GlobalBAConfig`, :func:`global_bundle_adjust`: the SLAM back end.
- :class:`DepthSource`, :class:`WindowAccess`, :class:`DepthPrior`: the depth-prior hooks,
  which read a :class:`WindowView` (read-only) and change depths only through
  ``VOEngine.set_keyframe_depth``.
- :func:`remember_for_oracle`: the ORACLE flow's ground-truth bookkeeping.
- :func:`check_device`: the ``--device`` string, checked once.
"""

from romeo_harness.methods.vo.ba import BAConfig, DepthPrior
from romeo_harness.methods.vo.depth_source import ConstantDepth, DepthSource, WindowAccess
from romeo_harness.methods.vo.device import check_device
from romeo_harness.methods.vo.engine import EngineConfig, VOEngine
from romeo_harness.methods.vo.estimate import engine_estimate, with_keyframe_archive
from romeo_harness.methods.vo.flow import DisFlowConfig, FlowModel, FlowPrediction, OracleFlowConfig
from romeo_harness.methods.vo.flow_factory import FlowConfig, flow_diagnostics, make_flow
from romeo_harness.methods.vo.global_ba import GlobalBAConfig, global_bundle_adjust
from romeo_harness.methods.vo.learned_flow import LearnedFlowConfig
from romeo_harness.methods.vo.oracle_truth import remember_for_oracle
from romeo_harness.methods.vo.window import EdgeView, KeyframeView, WindowView

__all__ = [
    "BAConfig",
    "ConstantDepth",
    "DepthPrior",
    "DepthSource",
    "DisFlowConfig",
    "EdgeView",
    "EngineConfig",
    "FlowConfig",
    "FlowModel",
    "FlowPrediction",
    "GlobalBAConfig",
    "KeyframeView",
    "LearnedFlowConfig",
    "OracleFlowConfig",
    "VOEngine",
    "WindowAccess",
    "WindowView",
    "check_device",
    "engine_estimate",
    "flow_diagnostics",
    "global_bundle_adjust",
    "make_flow",
    "remember_for_oracle",
    "with_keyframe_archive",
]
