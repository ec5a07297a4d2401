"""Gross outliers in the BA (methods/vo/ba.py): the residual cut of ``BAConfig.residual_cutoff``.

A Cauchy kernel lets a wrong match fade but never stop pulling (its influence falls only
as 1/r), and matches at random pixels pull together, towards the image centre. A frame's
pose has a nearly flat direction (a small rotation traded for a sideways translation), so
that pull moves it visibly even when every other match is exact.
"""

import pytest
import torch

from romeo_harness.methods.vo.ba import BAConfig, bundle_adjust
from romeo_harness.methods.vo.lie import se3_exp
from romeo_harness.methods.vo.projective import reproject

GRID_H, GRID_W = 30, 40
INTRINSICS = torch.tensor([32.0, 32.0, (GRID_W - 1) / 2, (GRID_H - 1) / 2], dtype=torch.float64)

pytestmark = pytest.mark.usefixtures("float64_by_default")


def _frame_problem(seed: int):
    """A keyframe at the origin (inverse depths of an indoor scene, 1-3 m) and a frame 5 cm
    to the side, 2 degrees turned; exact targets with one in ten replaced by a random
    pixel. Returns (poses true, inverse depths, targets)."""
    gen = torch.Generator().manual_seed(seed)
    rho = 1.0 / (1.0 + 2.0 * torch.rand(GRID_H, GRID_W, generator=gen, dtype=torch.float64))
    motion = torch.tensor([0.05, 0.0, 0.01, 0.0, 0.035, 0.0], dtype=torch.float64)
    poses = torch.stack([torch.eye(4, dtype=torch.float64), se3_exp(motion[None])[0]])
    rhos = torch.stack([rho, rho])
    target = reproject(poses, rhos, INTRINSICS, torch.tensor([0]), torch.tensor([1])).coords.clone()
    wrong = torch.rand(target.shape[1], generator=gen) < 0.1
    random_px = torch.rand(int(wrong.sum()), 2, generator=gen, dtype=torch.float64)
    target[0, wrong] = random_px * torch.tensor([GRID_W - 1.0, GRID_H - 1.0], dtype=torch.float64)
    return poses, rhos, target


def _pose_error(config: BAConfig, seed: int) -> float:
    """Largest entry of the fitted frame pose's difference from the truth, started 1 cm
    and 0.3 degrees off."""
    poses, rhos, target = _frame_problem(seed)
    start = poses.clone()
    start[1] = se3_exp(torch.tensor([[0.01, -0.005, 0.0, 0.005, 0.0, 0.002]], dtype=torch.float64))[0] @ poses[1]
    weight = torch.ones_like(target)
    result = bundle_adjust(start, rhos, INTRINSICS, torch.tensor([0]), torch.tensor([1]), target, weight,
                           torch.tensor([True, False]), 30, config, update_depth=False)
    return float((result.cam_from_world[1] - poses[1]).abs().max())


@pytest.mark.parametrize("seed", range(4))
def test_the_cut_makes_a_pose_fit_exact_among_gross_outliers(seed):
    """Cut: the exact matches alone decide (measured 1e-16). Cauchy alone: the outliers'
    common pull leaves the pose off (measured 3.0e-5 to 3.8e-5 over these seeds, 30 um at
    1-3 m), which is what the cut is for."""
    assert _pose_error(BAConfig(), seed) < 1e-10
    assert _pose_error(BAConfig(residual_cutoff=0.0), seed) > 1e-5


def test_the_cut_spares_residuals_far_from_the_answer():
    """Far from the answer the median residual is large and nothing is cut: a start 10 cm
    and 6 degrees off still converges (a cut at the kernel width alone would drop every
    match there and leave the pose where it started)."""
    poses, rhos, target = _frame_problem(0)
    start = poses.clone()
    start[1] = se3_exp(torch.tensor([[0.1, 0.0, 0.0, 0.0, 0.1, 0.0]], dtype=torch.float64))[0] @ poses[1]
    result = bundle_adjust(start, rhos, INTRINSICS, torch.tensor([0]), torch.tensor([1]), target,
                           torch.ones_like(target), torch.tensor([True, False]), 40, BAConfig(), update_depth=False)
    assert float((result.cam_from_world[1] - poses[1]).abs().max()) < 1e-8
