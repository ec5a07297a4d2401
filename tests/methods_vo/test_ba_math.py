"""Reprojection Jacobians by finite differences, Schur solve vs dense, BA convergence."""

import math

import pytest
import torch

from romeo_harness.methods.vo.ba import BAConfig, bundle_adjust
from romeo_harness.methods.vo.lie import se3_exp, se3_inverse, se3_log, so3_exp, so3_log
from romeo_harness.methods.vo.projective import reproject

pytestmark = pytest.mark.usefixtures("float64_by_default")


def _random_poses(gen, n, scale=0.3):
    xi = torch.randn(n, 6, generator=gen) * scale
    return se3_exp(xi)


def test_exp_log_round_trip():
    gen = torch.Generator().manual_seed(0)
    xi = torch.randn(50, 6, generator=gen)
    xi[:, 3:] *= 0.8  # keep angles below pi, where log is the inverse of exp
    xi[:5, 3:] *= 1e-7  # near-zero rotations take the Taylor branch
    torch.testing.assert_close(se3_log(se3_exp(xi)), xi, atol=1e-9, rtol=1e-9)
    w = 0.8 * torch.randn(20, 3, generator=gen)
    torch.testing.assert_close(so3_log(so3_exp(w)), w, atol=1e-9, rtol=1e-9)
    T = se3_exp(xi)
    torch.testing.assert_close(se3_inverse(T) @ T, torch.eye(4).expand(50, 4, 4), atol=1e-12, rtol=0)


def _problem(gen, n=3, h=6, w=8):
    poses = _random_poses(gen, n, 0.1)
    rho = 0.2 + torch.rand(n, h, w, generator=gen)
    K = torch.tensor([10.0, 11.0, w / 2, h / 2])
    ii = torch.tensor([0, 1, 0, 2])
    jj = torch.tensor([1, 0, 2, 1])
    return poses, rho, K, ii, jj


@pytest.mark.parametrize("which", ["i", "j", "rho"])
def test_jacobians_match_finite_differences(which):
    gen = torch.Generator().manual_seed(1)
    poses, rho, K, ii, jj = _problem(gen)
    rep = reproject(poses, rho, K, ii, jj, jacobians=True)
    eps = 1e-6
    e, pixel = 2, 13  # edge 0 -> 2, some pixel
    i, j = int(ii[e]), int(jj[e])
    if which == "rho":
        bumped = rho.clone()
        bumped.view(rho.shape[0], -1)[i, pixel] += eps
        numeric = (reproject(poses, bumped, K, ii, jj).coords[e, pixel] - rep.coords[e, pixel]) / eps
        torch.testing.assert_close(numeric, rep.jac_rho[e, pixel], atol=1e-5, rtol=1e-5)
        return
    k, analytic = (i, rep.jac_i) if which == "i" else (j, rep.jac_j)
    for d in range(6):
        xi = torch.zeros(poses.shape[0], 6)
        xi[k, d] = eps
        bumped = se3_exp(xi) @ poses
        numeric = (reproject(bumped, rho, K, ii, jj).coords[e, pixel] - rep.coords[e, pixel]) / eps
        torch.testing.assert_close(numeric, analytic[e, pixel, :, d], atol=1e-5, rtol=1e-5)


def _scene(gen, n=4, h=12, w=16):
    """True poses/depths of a camera moving sideways past a fronto-parallel textured wall."""
    K = torch.tensor([12.0, 12.0, (w - 1) / 2, (h - 1) / 2])
    xi = torch.zeros(n, 6)
    xi[:, 0] = -0.15 * torch.arange(n)  # cam_from_world translation: camera moves +x
    xi[:, 2] = 0.05 * torch.arange(n)
    xi[:, 4] = 0.02 * torch.arange(n)
    poses = se3_exp(xi)
    depth = 2.0 + 0.5 * torch.rand(n, h, w, generator=gen)
    return poses, 1.0 / depth, K


def _all_edges(n):
    pairs = [(a, b) for a in range(n) for b in range(n) if a != b]
    return torch.tensor([a for a, _ in pairs]), torch.tensor([b for _, b in pairs])


def test_ba_converges_to_truth_from_perturbed_start_with_exact_flow():
    gen = torch.Generator().manual_seed(2)
    poses, rho, K = _scene(gen)
    ii, jj = _all_edges(4)
    target = reproject(poses, rho, K, ii, jj).coords
    weight = torch.ones_like(target)
    fixed = torch.tensor([True, True, False, False])  # two poses fix gauge and scale
    start = se3_exp(torch.randn(4, 6, generator=gen) * 0.01) @ poses
    start[:2] = poses[:2]
    rho0 = rho * (1 + 0.05 * torch.randn(rho.shape, generator=gen))
    result = bundle_adjust(start, rho0, K, ii, jj, target, weight, fixed, iterations=15)
    torch.testing.assert_close(result.cam_from_world, poses, atol=1e-6, rtol=0)
    torch.testing.assert_close(result.inv_depth, rho, atol=1e-5, rtol=0)


def test_schur_step_equals_dense_gauss_newton_step():
    """One BA iteration equals solving the full (poses + depths) normal equations densely."""
    gen = torch.Generator().manual_seed(3)
    poses, rho, K = _scene(gen, n=3, h=4, w=5)
    ii, jj = _all_edges(3)
    target = reproject(poses, rho, K, ii, jj).coords + 0.3 * torch.randn(ii.shape[0], 20, 2, generator=gen)
    weight = 0.5 + 0.5 * torch.rand(target.shape, generator=gen)
    fixed = torch.tensor([True, True, False])  # two fixed poses: scale is determined too
    # Plain Gauss-Newton: no damping and no Levenberg-Marquardt step refusal.
    cfg = BAConfig(kernel_px=1e9, pose_damping=0.0, pose_damping_rel=0.0, depth_damping=1e-9,
                   lm_initial=0.0, lm_retries=0, min_inv_depth=-1e9, max_inv_depth=1e9)
    result = bundle_adjust(poses, rho, K, ii, jj, target, weight, fixed, iterations=1, config=cfg)

    rep = reproject(poses, rho, K, ii, jj, jacobians=True)
    n, p = 3, 20
    J = torch.zeros(ii.shape[0], p, 2, 6 * n + n * p)
    for e in range(ii.shape[0]):
        i, j = int(ii[e]), int(jj[e])
        J[e, :, :, 6 * i:6 * i + 6] += rep.jac_i[e]
        J[e, :, :, 6 * j:6 * j + 6] += rep.jac_j[e]
        J[e, torch.arange(p), :, 6 * n + i * p + torch.arange(p)] = rep.jac_rho[e]
    J = J.reshape(-1, 6 * n + n * p)
    W = weight.reshape(-1)
    r = (target - rep.coords).reshape(-1)
    nf = 6 * (n - 2)  # free pose unknowns
    keep = torch.cat([torch.arange(12, 6 * n), torch.arange(6 * n, 6 * n + n * p)])
    Jk = J[:, keep]
    H = Jk.T @ (W[:, None] * Jk) + 1e-9 * torch.diag(torch.cat([torch.zeros(nf), torch.ones(n * p)]))
    delta = torch.linalg.solve(H, Jk.T @ (W * r))
    expected_poses = se3_exp(torch.cat([torch.zeros(12), delta[:nf]]).reshape(n, 6)) @ poses
    expected_rho = rho.reshape(-1) + delta[nf:]
    torch.testing.assert_close(result.cam_from_world, expected_poses, atol=1e-8, rtol=0)
    torch.testing.assert_close(result.inv_depth.reshape(-1), expected_rho, atol=1e-8, rtol=0)


def test_pose_only_ba_recovers_a_new_frame():
    gen = torch.Generator().manual_seed(4)
    poses, rho, K = _scene(gen, n=2)
    ii, jj = torch.tensor([0]), torch.tensor([1])
    target = reproject(poses, rho, K, ii, jj).coords
    start = poses.clone()
    start[1] = torch.eye(4)  # a new frame starts at the identity relative pose
    result = bundle_adjust(start, rho, K, ii, jj, target, torch.ones_like(target),
                           torch.tensor([True, False]), iterations=10, update_depth=False)
    torch.testing.assert_close(result.cam_from_world[1], poses[1], atol=1e-7, rtol=0)
    torch.testing.assert_close(result.inv_depth, rho)


def test_depth_prior_fixes_scale():
    """With one fixed pose, scale is free; a true-depth prior pins it."""
    gen = torch.Generator().manual_seed(5)
    poses, rho, K = _scene(gen, n=3)
    ii, jj = _all_edges(3)
    target = reproject(poses, rho, K, ii, jj).coords
    fixed = torch.tensor([True, False, False])
    start = poses.clone()
    start[1:, :3, 3] *= 0.5  # wrong scale: half the translation ...
    rho0 = rho * 2.0  # ... and twice the inverse depth: the same flow
    from romeo_harness.methods.vo.ba import DepthPrior

    prior = DepthPrior(depth=1.0 / rho, weight=torch.full_like(rho, 1.0))
    result = bundle_adjust(start, rho0, K, ii, jj, target, torch.ones_like(target), fixed,
                           iterations=20, depth_prior=prior)
    torch.testing.assert_close(result.inv_depth, rho, atol=1e-4, rtol=0)
    assert math.isclose(float(result.cam_from_world[2, 0, 3]), float(poses[2, 0, 3]), rel_tol=1e-3)
