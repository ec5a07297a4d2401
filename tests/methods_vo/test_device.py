"""``--device`` reaches every model the VO methods build: the learned flow, the mono depth
prior and the MVS prior; a device torch cannot use here is refused up front, clearly.

This machine has no GPU, so CUDA is faked where a test needs a CUDA device to pass the
check (``torch.cuda`` monkeypatched) and the models are replaced by recorders; the
``meta`` device (shapes only) shows real models and tensors land on the device given.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

import romeo_harness.methods.priors.dpt as dpt
import romeo_harness.methods.priors.plane_sweep as plane_sweep
import romeo_harness.methods.vo.flow_factory as flow_factory
from romeo_harness.core.camera import Camera
from romeo_harness.core.sequence import Frame
from romeo_harness.methods.base import MethodError, MethodUnavailable, SequenceInfo
from romeo_harness.methods.droid_vo import DroidVO
from romeo_harness.methods.priors import MVSConfig
from romeo_harness.methods.priors.mvs import check_views
from romeo_harness.methods.romeo_vo import RomeoVO
from romeo_harness.methods.vo import FlowConfig, check_device, make_flow

CAMERA = Camera.from_params(64, 48, 50.0, 50.0, 31.5, 23.5)
INFO = SequenceInfo("memory", "tiny", 3, environment="indoor")
FAKE_GPU = "cuda:7"


def _learned() -> dict:
    return {"flow": FlowConfig(model="learned")}


def _frame(index: int = 0) -> Frame:
    image = np.random.default_rng(index).integers(0, 255, (48, 64, 3), dtype=np.uint8)
    return Frame(index, 0.1 * index, image, CAMERA)


@pytest.fixture
def fake_cuda(monkeypatch: pytest.MonkeyPatch) -> None:
    """torch believes it has 8 GPUs (no kernel may run: models are recorders)."""
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "device_count", lambda: 8)


@pytest.fixture
def recorded(monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    """The device each model was built with, by model kind."""
    seen: dict[str, str] = {}

    class Flow:
        name, is_oracle = "recorded-flow", False

        def __init__(self, config, device="cpu"):
            seen["flow"] = device

    class Mono:
        name, is_oracle = "recorded-mono", False

        def __init__(self, config, environment, device="cpu"):
            seen["mono"] = device

        def predict(self, image, frame_index, gt_depth_m=None):
            return np.full(image.shape[:2], 2.0, np.float32)

    class MVS:
        name, is_oracle = "recorded-mvs", False

        def __init__(self, config, environment="unknown", device="cpu"):
            seen["mvs"] = device

    monkeypatch.setattr(flow_factory, "LearnedFlow", Flow)
    monkeypatch.setattr(dpt, "DptHybrid", Mono)
    monkeypatch.setattr(plane_sweep, "PlaneSweepMVS", MVS)
    return seen


def test_cpu_passes_and_is_kept() -> None:
    assert check_device("cpu") == "cpu"
    assert DroidVO(DroidVO.Config(), device="cpu").device == "cpu"
    assert RomeoVO(RomeoVO.Config(), device="cpu").device == "cpu"


@pytest.mark.parametrize("method", [DroidVO, RomeoVO])
@pytest.mark.parametrize("device", ["gpu0", "cuda:x", "meta"])
def test_a_device_torch_cannot_run_the_methods_on_is_refused_naming_it(method, device) -> None:
    with pytest.raises(MethodError, match=f"device '{device}'.*(cpu|cuda)"):
        method(method.Config(), device=device)


def test_cuda_without_a_gpu_is_unavailable_not_a_crash(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    with pytest.raises(MethodUnavailable, match="CUDA is not available"):
        DroidVO(DroidVO.Config(), device="cuda")


def test_a_gpu_index_past_the_last_is_unavailable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "device_count", lambda: 1)
    with pytest.raises(MethodUnavailable, match="1 CUDA device"):
        RomeoVO(RomeoVO.Config(), device="cuda:3")


def test_droid_vo_builds_its_learned_flow_on_the_method_device(fake_cuda, recorded) -> None:
    method = DroidVO(DroidVO.Config(**_learned()), device=FAKE_GPU)
    method.start(CAMERA, INFO)
    assert recorded == {"flow": FAKE_GPU}


def test_romeo_vo_builds_flow_mono_and_mvs_on_the_method_device(fake_cuda, recorded) -> None:
    conf = RomeoVO.Config(**_learned(), oracle_fallback=False)  # dpt_hybrid, plane_sweep
    method = RomeoVO(conf, device=FAKE_GPU)
    method.start(CAMERA, INFO)
    method.track(_frame())  # RoMeO builds its models at the first frame
    assert recorded == {"flow": FAKE_GPU, "mono": FAKE_GPU, "mvs": FAKE_GPU}


def test_the_learned_flow_network_moves_to_the_device() -> None:
    flow = make_flow(FlowConfig(model="learned"), CAMERA, INFO, {}, {}, 8, device="meta")
    assert flow.device.type == "meta"
    assert {p.device.type for p in flow.net.parameters()} == {"meta"}


def test_the_plane_sweep_cost_volume_is_computed_on_the_device() -> None:
    rng = np.random.default_rng(0)
    src_pose = np.eye(4)
    src_pose[0, 3] = -0.1
    views = check_views("test", rng.random((48, 64)), [rng.random((48, 64))], np.eye(4),
                        [src_pose], (50.0, 50.0, 31.5, 23.5), (0.1, 1.0), (6, 8))
    sweep = plane_sweep.PlaneSweepMVS(MVSConfig(), device="meta")
    cost, coverage, hypotheses = sweep.cost_volume(views)  # a CPU tensor in the mix would raise
    assert {cost.device.type, coverage.device.type, hypotheses.device.type} == {"meta"}
    assert cost.shape == (MVSConfig().n_hypotheses, 48, 64)
