"""The torch device a method's models run on (``--device``), checked once when it is built.

The runner hands every method one device string; the learned models (flow network, mono
depth, MVS) are built on it and create their tensors there. Checking it up front turns a
typo or a missing GPU into one clear message instead of an error deep inside a model.
"""

from __future__ import annotations

import torch

from romeo_harness.methods.base import MethodError, MethodUnavailable


def check_device(device: str) -> str:
    """``device`` if torch can use it here.

    Raises:
        MethodError: not a torch device string (expected ``cpu``, ``cuda`` or ``cuda:N``).
        MethodUnavailable: a CUDA device on a machine without CUDA, or past its last GPU.
    """
    try:
        parsed = torch.device(device)
    except (RuntimeError, TypeError, ValueError) as exc:
        raise MethodError(f"device {device!r} is not a torch device (expected cpu, cuda or "
                          f"cuda:N): {exc}") from None
    if parsed.type == "cuda":
        if not torch.cuda.is_available():
            raise MethodUnavailable(f"device {device!r}: CUDA is not available on this machine "
                                    "(use --device cpu)")
        count = torch.cuda.device_count()
        if parsed.index is not None and parsed.index >= count:
            raise MethodUnavailable(f"device {device!r}: this machine has {count} CUDA "
                                    f"device(s), cuda:0 to cuda:{count - 1}")
    elif parsed.type != "cpu":
        raise MethodError(f"device {device!r}: the VO methods run on cpu or cuda, "
                          f"not {parsed.type}")
    return device
