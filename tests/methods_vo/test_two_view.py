"""The engine's start (methods/vo/two_view.py) on generated two-view problems with known
answers: a hand-held start at low parallax, where a wrong essential matrix fits every
exact correspondence within a loose inlier threshold."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romeo_harness.methods.vo.two_view import (
    TwoViewConfig,
    _decompose,
    _essential_of,
    _polish,
    _signed_sampson,
    _skew,
    _undecided,
    initialise_two_view,
)

# The grid of a 240x320 TUM-like camera at 1/8 resolution.
GRID_H, GRID_W = 30, 40
INTRINSICS = (258.65 / 8, 258.25 / 8, (159.05 + 0.5) / 8 - 0.5, (127.4 + 0.5) / 8 - 0.5)


def _problem(rotation_deg: float, translation_m: float, seed: int):
    """An indoor scene (1-3 m) seen from two poses; returns (uv_i, uv_j, inv depth i, R, t)."""
    rng = np.random.default_rng(seed)
    fx, fy, cx, cy = INTRINSICS
    v, u = np.mgrid[0:GRID_H, 0:GRID_W].astype(np.float64)
    uv_i = np.stack([u.ravel(), v.ravel()], 1)
    depth = 1.0 + 2.0 * rng.random(GRID_H * GRID_W)
    rays = np.stack([(uv_i[:, 0] - cx) / fx, (uv_i[:, 1] - cy) / fy, np.ones(len(uv_i))], 1)
    axis = rng.normal(size=3)
    R = Rotation.from_rotvec(np.radians(rotation_deg) * axis / np.linalg.norm(axis)).as_matrix()
    direction = rng.normal(size=3)
    t = translation_m * direction / np.linalg.norm(direction)
    in_j = (rays * depth[:, None]) @ R.T + t
    uv_j = np.stack([fx * in_j[:, 0] / in_j[:, 2] + cx, fy * in_j[:, 1] / in_j[:, 2] + cy], 1)
    return uv_i, uv_j, 1.0 / depth, R, t


def _errors_deg(init, R, t) -> tuple[float, float]:
    return _pose_errors_deg(init.cam_j_from_cam_i, R, t)


def _pose_errors_deg(pose, R, t) -> tuple[float, float]:
    """(rotation error, translation direction error) of ``pose`` (4x4 cam_j_from_cam_i)."""
    got_R, got_t = pose[:3, :3], pose[:3, 3]
    rot = np.degrees(np.linalg.norm(Rotation.from_matrix(got_R @ R.T).as_rotvec()))
    cos = got_t @ t / (np.linalg.norm(got_t) * np.linalg.norm(t))
    return rot, float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))


@pytest.mark.parametrize("seed", range(8))
def test_low_parallax_hand_held_start_is_exact_with_exact_correspondences(seed):
    """5 cm of translation and 6 degrees of rotation at 1-3 m: 0.3-0.8 grid pixels of
    parallax under 3 of rotation. Plain RANSAC at 0.5 px kept a wrong model on 5 of these
    8 (1-2 degrees of rotation error, the direction 13-48 degrees off), as it did on the
    synthetic TUM desk (8 degrees, the translation reversed)."""
    uv_i, uv_j, inv_depth, R, t = _problem(6.0, 0.05, seed)
    init = initialise_two_view(uv_i, uv_j, np.ones(len(uv_i)), INTRINSICS, np.ones(len(uv_i)),
                               TwoViewConfig(min_parallax_px=0.3))
    assert init is not None
    rot_err, dir_err = _errors_deg(init, R, t)
    assert rot_err < 1e-2 and dir_err < 0.1, (rot_err, dir_err)
    # The triangulated inverse depths are the truth up to the one scale the constant 1 sets
    # (within 5 %: at 0.3 px of parallax a hundredth of a degree of direction matters).
    got = init.inv_depth
    ok = np.isfinite(got)
    assert ok.mean() > 0.95
    ratio = got[ok] / inv_depth[ok]
    assert np.abs(ratio / np.median(ratio) - 1).max() < 0.05


def _worst_errors_with_outliers(rotation_deg: float, translation_m: float, noise_px: float,
                                seed0: int) -> tuple[float, float]:
    """Worst (rotation, direction) error in degrees over 6 problems with one match in ten
    replaced by a random pixel and ``noise_px`` of noise on the rest."""
    errors = []
    for seed in range(6):
        uv_i, uv_j, _, R, t = _problem(rotation_deg, translation_m, seed)
        rng = np.random.default_rng(seed0 + seed)
        uv_j = uv_j + rng.normal(scale=noise_px, size=uv_j.shape)
        wrong = rng.random(len(uv_j)) < 0.1
        uv_j[wrong] = rng.random((int(wrong.sum()), 2)) * [GRID_W, GRID_H]
        init = initialise_two_view(uv_i, uv_j, np.ones(len(uv_i)), INTRINSICS, np.ones(len(uv_i)),
                                   TwoViewConfig(min_parallax_px=0.3))
        assert init is not None
        errors.append(_errors_deg(init, R, t))
    return tuple(np.max(errors, axis=0))


def test_noise_and_outliers_keep_the_start_in_the_basin():
    """0.05 grid px of noise (a good classical flow) and one match in ten replaced by a
    random pixel, 10 cm at 1-3 m: every start within 1 degree of rotation and 15 of
    direction, which the BA then refines (plain RANSAC: up to 3 and 140)."""
    rot_err, dir_err = _worst_errors_with_outliers(6.0, 0.1, 0.05, 100)
    assert rot_err < 1.0 and dir_err < 15.0, (rot_err, dir_err)


def test_pure_rotation_waits_for_baseline():
    """No translation: the direction is undefined, so the engine must wait (None)."""
    uv_i, uv_j, _, _, _ = _problem(6.0, 0.0, seed=3)
    assert initialise_two_view(uv_i, uv_j, np.ones(len(uv_i)), INTRINSICS, np.ones(len(uv_i))) is None


def test_exact_matches_with_gross_outliers_give_the_exact_start():
    """One match in ten at a random pixel, the rest exact: MAGSAC++ alone preferred a model
    82 degrees off on the synthetic campus (here: up to 6.6 degrees of direction error with
    OpenCV 5.1); the least-median-of-squares fit is exact and wins on its lower median error."""
    rot_err, dir_err = _worst_errors_with_outliers(3.0, 0.1, 0.0, 200)
    assert rot_err < 1e-2 and dir_err < 0.1, (rot_err, dir_err)


def _pose(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = R, t
    return pose


def test_a_wrong_candidate_from_an_earlier_measurement_loses_to_the_fit():
    """The engine offers the pose an earlier measurement of the edge gave as a candidate.
    A wrong one (the valley of the bas-relief ambiguity: 4 degrees of rotation, the
    direction 60 degrees off, as a MAGSAC++ draw once gave on the synthetic TUM office)
    must lose on its median Sampson error, even after its own polish."""
    for seed in range(4):
        uv_i, uv_j, _, R, t = _problem(6.0, 0.1, seed)
        rng = np.random.default_rng(400 + seed)
        uv_j = uv_j + rng.normal(scale=0.0625, size=uv_j.shape)  # 0.5 px at full resolution
        tilt = Rotation.from_rotvec(np.radians(60.0) * np.cross(t, [0.0, 0.0, 1.0]) /
                                    np.linalg.norm(np.cross(t, [0.0, 0.0, 1.0]))).as_matrix()
        wrong = _pose(Rotation.from_rotvec(np.radians([4.0, 0.0, 0.0])).as_matrix() @ R, tilt @ t)
        init = initialise_two_view(uv_i, uv_j, np.ones(len(uv_i)), INTRINSICS, np.ones(len(uv_i)),
                                   TwoViewConfig(min_parallax_px=0.3), previous=wrong)
        rot_err, dir_err = _errors_deg(init, R, t)
        assert rot_err < 0.2 and dir_err < 2.0, (seed, rot_err, dir_err)


def test_the_polish_moves_a_minimal_sample_model_to_the_fit_of_all_matches():
    """0.5 px of noise at full resolution (0.0625 grid px): the earlier measurement's model,
    1 degree of rotation and 10 of direction off, is polished to the fit of every match
    (what the BA then starts from)."""
    fx, fy, cx, cy = INTRINSICS
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
    uv_i, uv_j, _, R, t = _problem(6.0, 0.1, seed=5)
    uv_j = uv_j + np.random.default_rng(5).normal(scale=0.0625, size=uv_j.shape)
    off_R = Rotation.from_rotvec(np.radians([0.0, 1.0, 0.0])).as_matrix() @ R
    off_t = Rotation.from_rotvec(np.radians([10.0, 0.0, 0.0])).as_matrix() @ t
    config = TwoViewConfig()
    _, R_got, t_got = _polish(_decompose(_skew(off_t / np.linalg.norm(off_t)) @ off_R, uv_i, uv_j, K, config),
                              uv_i, uv_j, K, config)
    rot_err, dir_err = _pose_errors_deg(_pose(R_got, t_got), R, t)
    assert rot_err < 0.1 and dir_err < 1.0, (rot_err, dir_err)


def _noisy_problem_with_outliers(seed: int):
    uv_i, uv_j, _, R, t = _problem(6.0, 0.1, seed)
    rng = np.random.default_rng(seed)
    uv_j = uv_j + rng.normal(scale=0.0625, size=uv_j.shape)
    wrong = rng.random(len(uv_j)) < 0.1
    uv_j[wrong] = rng.random((int(wrong.sum()), 2)) * [GRID_W, GRID_H]
    return uv_i, uv_j, R, t


def test_the_polish_gives_the_same_bits_from_a_start_differing_in_its_last_digits():
    """The candidates come from OpenCV's solvers, which run on OpenBLAS and so differ in
    their last digits between BLAS kernels; the polish must not carry that on (the flow
    step turned 3e-8 of difference into an 80 % change of RTE on the bench suite)."""
    fx, fy, cx, cy = INTRINSICS
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
    uv_i, uv_j, R, t = _noisy_problem_with_outliers(seed=7)
    config = TwoViewConfig()
    start_R = Rotation.from_rotvec(np.radians([0.0, 0.5, 0.0])).as_matrix() @ R
    start_t = Rotation.from_rotvec(np.radians([5.0, 0.0, 0.0])).as_matrix() @ t
    nudged_R = Rotation.from_rotvec(Rotation.from_matrix(start_R).as_rotvec() + 3e-15).as_matrix()
    nudged_t = start_t * (1 + 1e-14)
    results = [_polish(_decompose(_skew(tt / np.linalg.norm(tt)) @ RR, uv_i, uv_j, K, config), uv_i, uv_j, K, config)
               for RR, tt in ((start_R, start_t), (nudged_R, nudged_t))]
    assert not np.array_equal(start_R, nudged_R)
    assert results[0][0] == results[1][0]
    assert np.array_equal(results[0][1], results[1][1]) and np.array_equal(results[0][2], results[1][2])


def test_a_stack_of_models_gets_each_models_own_sampson_bits():
    """The polish's Jacobian evaluates ten perturbed models as one stack; a stacked model
    must get the bits it gets alone (else the stack would move the start), and those must
    be the textbook Sampson distance (x2' F x1 over the norm of both epipolar lines' normals)."""
    fx, fy, cx, cy = INTRINSICS
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
    uv_i, uv_j, _, _ = _noisy_problem_with_outliers(seed=11)
    rng = np.random.default_rng(5)
    R = Rotation.from_rotvec(rng.normal(scale=0.05, size=(10, 3))).as_matrix()
    t = rng.normal(size=(10, 3))
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    stacked = _signed_sampson(_essential_of(R, t), uv_i, uv_j, K)
    assert stacked.shape == (10, len(uv_i))
    K_inv = np.linalg.inv(K)
    x1 = np.column_stack([uv_i, np.ones(len(uv_i))])
    x2 = np.column_stack([uv_j, np.ones(len(uv_j))])
    for m in range(10):
        alone = _signed_sampson(_essential_of(R[m], t[m]), uv_i, uv_j, K)
        assert np.array_equal(stacked[m], alone)
        F = K_inv.T @ (_skew(t[m]) @ R[m]) @ K_inv
        line_j, line_i = x1 @ F.T, x2 @ F
        textbook = np.sum(x2 * line_j, 1) / np.hypot(np.hypot(line_j[:, 0], line_j[:, 1]),
                                                     np.hypot(line_i[:, 0], line_i[:, 1]))
        np.testing.assert_allclose(alone, textbook, rtol=1e-9, atol=1e-12)


_KERNEL_PROBE = """
import sys, numpy as np
from romeo_harness.methods.vo.two_view import TwoViewConfig, initialise_two_view
uv_i, uv_j = np.load({problem!r})
init = initialise_two_view(uv_i, uv_j, np.ones(len(uv_i)), {intrinsics!r}, np.ones(len(uv_i)),
                           TwoViewConfig(min_parallax_px=0.3))
sys.stdout.write(init.cam_j_from_cam_i.tobytes().hex() + np.nan_to_num(init.inv_depth).tobytes().hex())
"""


def test_the_start_is_the_same_to_the_bit_on_two_openblas_kernels(tmp_path):
    """numpy, scipy and OpenCV choose an OpenBLAS kernel by CPU, or by OPENBLAS_CORETYPE
    (some machines of this kind set it); the start must not depend on which. (The
    problem is made here once: made in each process, its ``@`` differs too.)"""
    import os
    import subprocess
    import sys

    uv_i, uv_j, _, _ = _noisy_problem_with_outliers(seed=3)
    np.save(tmp_path / "problem.npy", np.stack([uv_i, uv_j]))
    code = _KERNEL_PROBE.format(problem=str(tmp_path / "problem.npy"), intrinsics=INTRINSICS)
    outputs = []
    for kernel in (None, "Sandybridge"):
        env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_CORETYPE"}
        if kernel:
            env["OPENBLAS_CORETYPE"] = kernel
        outputs.append(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                      text=True, check=True).stdout)
    assert outputs[0] and outputs[0] == outputs[1]


def test_a_direction_the_matches_do_not_decide_means_waiting():
    """Two candidates 90 degrees apart in direction: on pure rotation (with noise) they fit
    the matches equally, so the start must wait; with 10 cm of baseline the wrong one fits
    clearly worse, so the best one may start (the campus's scale collapse began with a
    candidate 90 degrees off whose median distance was 1.2 % lower than the right one's)."""
    fx, fy, cx, cy = INTRINSICS
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
    config = TwoViewConfig()
    for translation, undecided in ((0.0, True), (0.1, False)):
        uv_i, uv_j, _, R, t = _problem(6.0, translation, seed=2)
        uv_j = uv_j + np.random.default_rng(2).normal(scale=0.0625, size=uv_j.shape)
        direction = t / np.linalg.norm(t) if translation else np.array([0.0, 0.0, 1.0])
        sideways = np.cross(direction, [0.0, 1.0, 0.0])
        sideways /= np.linalg.norm(sideways)
        assert _undecided((R, direction), (R, sideways), uv_i, uv_j, K, config) is undecided, translation


def test_an_unknown_polish_kernel_is_a_clear_error():
    uv_i, uv_j, _, _, _ = _problem(6.0, 0.1, seed=1)
    with pytest.raises(ValueError, match="refine_loss.*'huber'"):
        initialise_two_view(uv_i, uv_j, np.ones(len(uv_i)), INTRINSICS, np.ones(len(uv_i)),
                            TwoViewConfig(min_parallax_px=0.3, refine_loss="huber"))
