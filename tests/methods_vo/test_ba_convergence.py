"""Rung 1 of the correctness ladder: bundle adjustment alone, with exact correspondences.

Each problem is a window of keyframes with random inverse-depth maps and a known camera
path; the targets are the exact reprojections under the true poses and depths. Started
from perturbed free poses and inverse depths, ``bundle_adjust`` must return to the truth:
every pose to 1e-6 and every inverse depth with parallax to 1e-5 relative. Anything less
with perfect data is a solver bug (residual, update, Schur step, gauge, clamp), not noise.
A Jacobian that is off but still gives a descent direction converges to the same zero of
the residual, so it passes here: test_ba_math.py checks the Jacobians themselves.

Gauge: the first two poses are held at their true values. A monocular window is defined
only up to a rigid motion and a scale; one held pose removes the rigid motion, a second one
at a real distance from it also fixes the scale (their distance), which is what the engine
does after warm-up (DROID holds the oldest poses of the window). So the truth is the unique
solution here, not one representative of a family, and can be compared entry by entry.
"""

import math

import pytest
import torch

from romeo_harness.methods.vo.ba import BAConfig, bundle_adjust
from romeo_harness.methods.vo.lie import se3_exp, se3_inverse, so3_exp
from romeo_harness.methods.vo.projective import reproject
from romeo_harness.methods.vo.window import window_pairs

GRID_H, GRID_W = 24, 32
FOCAL_PX = 30.0
N_KEYFRAMES = 6
EDGE_RADIUS = 2  # the engine's default: every pair at most two apart, both directions
# Enough for every case with a margin: forward and sideways windows meet all tolerances
# after 6-9 iterations; the rotation windows' residual needs up to ~35 (see the test).
ITERATIONS = 50
POSE_TOL = 1e-6  # max abs entry of the 4x4 difference
DEPTH_RTOL = 1e-5  # relative inverse-depth error on pixels with parallax
PARALLAX_PX = 0.5  # a pixel has parallax if its true point and its point at infinity
#                    land this far apart in some target keyframe of its outgoing edges
RESIDUAL_TOL = 1e-6


pytestmark = pytest.mark.usefixtures("float64_by_default")


@pytest.fixture(autouse=True)
def one_thread():
    """These problems are a few thousand pixels: torch's thread pool only adds overhead,
    and on a busy two-core machine its OpenMP spinning made a BA iteration ~20x slower
    (measured). Restored afterwards."""
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(previous)


def _intrinsics():
    return torch.tensor([FOCAL_PX, FOCAL_PX, (GRID_W - 1) / 2, (GRID_H - 1) / 2])


def _camera_path(kind: str, gen: torch.Generator) -> torch.Tensor:
    """(N, 4, 4) cam_from_world of a camera path of the given kind.

    ``forward``: 0.25 units per keyframe along the optical axis (+z); ``sideways``: 0.25
    along x. Both get a small random wobble (about a degree, a few centimetres) so the
    path is not degenerate in an unrealistic way. ``rotation``: keyframes 0-3 move sideways,
    then 4 and 5 turn by about 4 degrees each around keyframe 3 with a baseline of 1e-3
    units (1e-3 to 1e-4 of the scene depth): a near-pure rotation. The two held poses
    (0, 1) still have a real baseline, so the scale stays fixed, and keyframe 5's
    outgoing edges (to 3 and 4) have almost no parallax: its depths are unobservable
    and are left out of the depth check, while its pose is determined by the depths of
    3 and 4 seen from it.
    """
    n = N_KEYFRAMES
    centres = torch.zeros(n, 3)
    rotvecs = torch.zeros(n, 3)
    step = 0.25
    if kind == "forward":
        centres[:, 2] = step * torch.arange(n)
    elif kind == "sideways":
        centres[:, 0] = step * torch.arange(n)
    elif kind == "rotation":
        centres[:4, 0] = step * torch.arange(4)
        centres[4:] = centres[3]
    else:
        raise ValueError(kind)
    centres[1:] += 0.03 * torch.randn(n - 1, 3, generator=gen)
    rotvecs[1:] += math.radians(1.0) * torch.randn(n - 1, 3, generator=gen)
    if kind == "rotation":
        turn = math.radians(4.0) * torch.tensor([0.3, 1.0, 0.1])  # mostly about y
        tiny = 1e-3 * torch.nn.functional.normalize(torch.randn(2, 3, generator=gen), dim=-1)
        centres[4:] = centres[3] + tiny
        rotvecs[4] = rotvecs[3] + turn
        rotvecs[5] = rotvecs[3] + 2 * turn
    world_from_cam = torch.eye(4).repeat(n, 1, 1)
    world_from_cam[:, :3, :3] = so3_exp(rotvecs)
    world_from_cam[:, :3, 3] = centres
    return se3_inverse(world_from_cam)


def _edges():
    pairs = window_pairs(N_KEYFRAMES, EDGE_RADIUS)
    return torch.tensor([a for a, _ in pairs]), torch.tensor([b for _, b in pairs])


def _problem(kind: str, seed: int):
    """True poses and inverse depths, the exact targets and their weights, the start."""
    gen = torch.Generator().manual_seed(seed)
    poses = _camera_path(kind, gen)
    # Depths 1-10 units: inverse depths uniform in [0.1, 1], well inside the BA clamp.
    rho = 0.1 + 0.9 * torch.rand(N_KEYFRAMES, GRID_H, GRID_W, generator=gen)
    K = _intrinsics()
    ii, jj = _edges()
    rep = reproject(poses, rho, K, ii, jj)
    u, v = rep.coords.unbind(-1)
    inside = (u > -0.5) & (u < GRID_W - 0.5) & (v > -0.5) & (v < GRID_H - 0.5)
    # Like a flow model, only correspondences that land in the image and in front of j count.
    weight = (rep.valid & inside)[..., None].expand_as(rep.coords).to(rho.dtype)
    fixed = torch.zeros(N_KEYFRAMES, dtype=torch.bool)
    fixed[:2] = True
    tangent = torch.empty(N_KEYFRAMES, 6).uniform_(-0.04, 0.04, generator=gen)
    start_poses = se3_exp(tangent) @ poses
    start_poses[fixed] = poses[fixed]
    start_rho = rho * torch.empty(rho.shape).uniform_(0.75, 1.3, generator=gen)
    return dict(poses=poses, rho=rho, K=K, ii=ii, jj=jj, target=rep.coords, weight=weight,
                fixed=fixed, start_poses=start_poses, start_rho=start_rho)


def _parallax_px(pr) -> torch.Tensor:
    """(N, H, W) per pixel: the largest distance, over the pixel's weighted outgoing edges,
    between where its true point and its point at infinity (rho = 0) land. This is what
    makes an inverse depth observable; below a fraction of a pixel it is not, in practice."""
    at_infinity = reproject(pr["poses"], torch.zeros_like(pr["rho"]), pr["K"], pr["ii"], pr["jj"])
    shift = torch.linalg.norm(pr["target"] - at_infinity.coords, dim=-1)  # (E, P)
    shift = torch.where(pr["weight"][..., 0] > 0, shift, torch.zeros_like(shift))
    per_pixel = torch.stack([shift[pr["ii"] == k].amax(0) for k in range(N_KEYFRAMES)])
    return per_pixel.reshape(N_KEYFRAMES, GRID_H, GRID_W)


def _errors(pr, poses, rho):
    """Max pose error (4x4 entries) over all poses and max relative inverse-depth error
    over pixels with parallax."""
    pose_err = float((poses - pr["poses"]).abs().max())
    observable = _parallax_px(pr) > PARALLAX_PX
    rel = ((rho - pr["rho"]).abs() / pr["rho"])[observable]
    return pose_err, float(rel.max())


CASES = [(kind, seed) for kind in ("forward", "sideways", "rotation") for seed in (0, 1, 2)]


@pytest.mark.parametrize("kind, seed", CASES)
def test_ba_recovers_truth_from_perturbed_start(kind, seed):
    """Exact targets: the truth is a zero-residual fixed point, and from a start a few
    degrees / centimetres off with up to 30 % inverse-depth error the solver must reach it,
    on forward, sideways and near-pure-rotation windows alike.

    The damping does not move the fixed point (the gradient is zero there) but makes the
    convergence linear: the relative pose damping (1e-3 of the diagonal) is comparable to
    the weakest pose direction (the scale along the path, or the translation / rotation
    ambiguity of sideways motion), and in the rotation window the depth damping (1e-4)
    dominates C for the pixels seen only across the tiny baseline, which slows their
    depths and, through their small residuals, the poses and the residual."""
    pr = _problem(kind, seed)
    assert reproject(pr["poses"], pr["rho"], pr["K"], pr["ii"], pr["jj"]).valid.all()
    start_pose_err, start_depth_err = _errors(pr, pr["start_poses"], pr["start_rho"])
    assert start_pose_err > 1e-2 and start_depth_err > 0.2  # the start is really off
    observable = _parallax_px(pr) > PARALLAX_PX
    # Most pixels have parallax; in the rotation window keyframe 5 has none.
    assert observable[:4].float().mean() > 0.8
    if kind == "rotation":
        assert not observable[5].any()

    result = bundle_adjust(pr["start_poses"], pr["start_rho"], pr["K"], pr["ii"], pr["jj"],
                           pr["target"], pr["weight"], pr["fixed"], iterations=ITERATIONS,
                           config=BAConfig())

    pose_err, depth_err = _errors(pr, result.cam_from_world, result.inv_depth)
    assert torch.equal(result.cam_from_world[pr["fixed"]], pr["poses"][pr["fixed"]])
    assert pose_err < POSE_TOL, f"pose error {pose_err:.2e}"
    assert depth_err < DEPTH_RTOL, f"relative inverse-depth error {depth_err:.2e}"
    assert result.residual_px < RESIDUAL_TOL, f"residual {result.residual_px:.2e} px"
    # At the truth every supplied correspondence is in front of its camera and used.
    assert result.n_valid == int((pr["weight"] > 0).sum())


OUTLIER_FRACTION = 0.1


def _with_outliers(pr, seed: int):
    """The problem with one target in ten replaced by a uniformly random grid pixel, as a
    flow model's gross mismatches (and the noisy ORACLE rung) are."""
    gen = torch.Generator().manual_seed(1000 + seed)
    target = pr["target"].clone()
    wrong = torch.rand(target.shape[:2], generator=gen) < OUTLIER_FRACTION
    random_px = torch.rand(int(wrong.sum()), 2, generator=gen) * torch.tensor([GRID_W - 1, GRID_H - 1])
    target[wrong] = random_px.to(target.dtype)
    return {**pr, "target": target}, wrong


@pytest.mark.parametrize("kind", ["forward", "sideways"])
def test_cauchy_kernel_rejects_gross_outliers_where_huber_is_pulled(kind):
    """Ten per cent gross outliers (everything else exact): the default redescending kernel
    (Cauchy, 0.25 grid px) lets them fade as 1/r^2 and lands within 3e-3 of the true poses
    (measured: 1.2e-3 forward, 1.7e-4 sideways; an outlier keeps a weight of about
    (0.25 / r)^2, so not exactly 0); the Huber kernel (2 px, the former default) bounds each
    outlier's pull but keeps it: measured 0.17 and 7e-3, 40-140x further off."""
    pr, wrong = _with_outliers(_problem(kind, 0), 0)

    def solve(config):
        result = bundle_adjust(pr["start_poses"], pr["start_rho"], pr["K"], pr["ii"], pr["jj"],
                               pr["target"], pr["weight"], pr["fixed"], iterations=ITERATIONS, config=config)
        return float((result.cam_from_world - pr["poses"]).abs().max())

    cauchy = solve(BAConfig())
    huber = solve(BAConfig(kernel="huber", kernel_px=2.0))
    assert cauchy < 3e-3, f"Cauchy pose error {cauchy:.2e}"
    assert huber > 10 * cauchy, f"Huber {huber:.2e} vs Cauchy {cauchy:.2e}"


def test_unknown_kernel_is_refused():
    pr = _problem("forward", 0)
    with pytest.raises(ValueError, match="kernel must be one of"):
        bundle_adjust(pr["start_poses"], pr["start_rho"], pr["K"], pr["ii"], pr["jj"], pr["target"],
                      pr["weight"], pr["fixed"], iterations=1, config=BAConfig(kernel="tukey"))
