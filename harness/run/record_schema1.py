"""Migrating schema 1 records: the facts they did not store, derived as the tables did.

A schema 1 record (no ``schema_version`` in ``run.json``) kept no declaration of what its
method used, and the tables of that time worked it out from the record's files. This is
that derivation, kept only to read such records, so a table regenerated from them is the
table they gave then:

- ``gt_poses``: the record's method class declares ``uses_ground_truth`` (a plugin that
  no longer imports counts as not declaring it);
- ``gt_depth_prior`` / ``gt_mvs``: the ``mono_prior`` / ``mvs_prior`` line of
  ``logs/priors.txt`` says ORACLE;
- ``gt_flow``: ``diagnostics.npz`` holds ``oracle_flow``;
- ``depth_prior``: the config's ``conf.mono.model``, an ORACLE as above, fallen back when
  priors.txt has a ``fallback:`` line; ``sensor``: every schema 1 method was monocular.

New records store what the method declares instead; nothing else reads these files.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from romeo_harness.core.errors import HarnessError
from romeo_harness.methods.base import DepthPrior, MethodFacts
from romeo_harness.run.plugins import method_class
from romeo_harness.run.record_files import LOGS_DIR, StoreError

PRIOR_ORACLES = {"mono_prior": "gt_depth_prior", "mvs_prior": "gt_mvs"}


def schema1_facts(record_dir: Path, marker: Mapping[str, Any]) -> MethodFacts:
    """The facts of a schema 1 record, from its config, priors log and diagnostics."""
    config = marker.get("config") or {}
    priors_path = record_dir / LOGS_DIR / "priors.txt"
    lines = priors_path.read_text(encoding="utf-8").splitlines() if priors_path.is_file() else []
    oracle_lines = {line.split(":")[0] for line in lines if "ORACLE" in line}
    gt_poses = _class_uses_ground_truth(str(config.get("method", "")))
    oracle = [PRIOR_ORACLES[name] for name in PRIOR_ORACLES if name in oracle_lines]
    if gt_poses:
        oracle.append("gt_poses")
    if _has_oracle_flow(record_dir / "diagnostics.npz"):
        oracle.append("gt_flow")
    mono = _mono_model(config)
    depth_prior = None if mono is None else DepthPrior(
        mono, oracle="mono_prior" in oracle_lines,
        fell_back=any(line.startswith("fallback:") for line in lines))
    return MethodFacts(uses_ground_truth_poses=gt_poses, oracle=tuple(oracle), sensor="mono",
                       depth_prior=depth_prior)


def _class_uses_ground_truth(method: str) -> bool:
    try:
        cls = method_class(method)
    except HarnessError:
        return False
    return bool(getattr(cls, "uses_ground_truth", False))


def _has_oracle_flow(path: Path) -> bool:
    if not path.is_file():
        return False
    try:
        with np.load(path) as data:
            return "oracle_flow" in data.files
    except (ValueError, OSError) as exc:
        raise StoreError(f"{path}: not a readable .npz archive ({exc})") from None


def _mono_model(config: Mapping[str, Any]) -> str | None:
    conf = config.get("conf") or {}
    mono = conf.get("mono") if isinstance(conf, Mapping) else None
    model = mono.get("model") if isinstance(mono, Mapping) else None
    return None if model is None else str(model)
