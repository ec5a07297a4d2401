"""The frame loop's clock on CUDA: it waits for the method's device before and after every
timed call (CUDA kernels run asynchronously), and never touches CUDA for a CPU method.
torch.cuda is monkeypatched: this machine has no GPU."""

from __future__ import annotations

import pytest
import torch

from romeo_harness.methods.base import SequenceInfo
from romeo_harness.methods.constant_velocity import ConstantVelocity
from romeo_harness.run.frame_loop import FrameTimer, run_method


class _Logged(ConstantVelocity):
    """Constant velocity that writes each hook call into a shared event list."""

    events: list[str] = []

    def start(self, camera, info):
        self.events.append("start")
        super().start(camera, info)

    def track(self, frame):
        self.events.append("track")
        super().track(frame)

    def finish(self):
        self.events.append("finish")
        return super().finish()


@pytest.fixture
def events(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    log: list[str] = []
    monkeypatch.setattr(_Logged, "events", log)
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "synchronize", lambda device=None: log.append(f"sync {device}"))
    monkeypatch.setattr(torch.cuda, "reset_peak_memory_stats", lambda device=None: None)
    monkeypatch.setattr(torch.cuda, "max_memory_allocated", lambda device=None: 3 * 2**20)
    return log


def _run(device: str, seq) -> FrameTimer:
    method = _Logged(ConstantVelocity.Config(), device=device)
    info = SequenceInfo(seq.dataset, seq.name, len(seq))
    timer = FrameTimer()
    estimate = run_method(method, seq, info, timer)
    assert estimate.status.state == "ok", estimate.status.message
    return timer


def test_every_timed_call_is_bracketed_by_a_sync_of_the_method_device(events, tiny_sequence):
    timer = _run("cuda:1", tiny_sequence)
    sync = "sync cuda:1"
    expected = [sync, "start", sync]
    expected += [sync, "track", sync] * len(tiny_sequence)
    expected += [sync, "finish", sync]
    assert events == expected
    assert len(timer.frame_s) == len(tiny_sequence) and timer.cuda_peak_mb == 3.0


def test_a_cpu_method_never_synchronises(events, tiny_sequence):
    timer = _run("cpu", tiny_sequence)
    assert not [e for e in events if e.startswith("sync")]
    assert events.count("track") == len(tiny_sequence) and timer.cuda_peak_mb is None
