"""Noise-augmented training: mono prior rule, data readers, loss descent, exact resume, CLI."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
from scipy.spatial.transform import Rotation

from romeo_harness.cli.nat import parse_sequence_spec, register
from romeo_harness.core.errors import DatasetError
from romeo_harness.datasets.tum_rgbd import TumRgbd
from romeo_harness.methods.vo.learned_flow import LearnedFlow, LearnedFlowConfig
from romeo_harness.methods.vo.nat import (
    MonoNoiseConfig,
    NatConfig,
    NatError,
    NatTrainer,
    SimulatedMonoDepth,
    align_where_inaccurate,
    train,
)
from romeo_harness.methods.vo.nat_data import (
    ClipConfig,
    ClipSampler,
    TartanAirSequence,
    find_tartanair_sequences,
    load_harness_sequences,
)

# Small and quick: 3-frame clips at 64x80 (an 8x10 grid), 2 update steps per clip.
QUICK = NatConfig(lr=1e-5, gru_steps=2, clip=ClipConfig(length=3, max_gap=8, size=(64, 80)))


def _tartanair_rows() -> np.ndarray:
    """NED poses: start; 1 m forward (north); yaw 90 deg right; 1 m east; 1 m down."""
    yaw = Rotation.from_euler("z", 90, degrees=True).as_quat()  # about NED down: turn right
    still = [0.0, 0.0, 0.0, 1.0]
    return np.array([[0, 0, 0, *still], [1, 0, 0, *still], [0, 0, 0, *yaw],
                     [0, 1, 0, *still], [0, 0, 1, *still]], dtype=np.float64)


def _write_tartanair(root: Path, rows: np.ndarray, size=(80, 60)) -> Path:
    seq = root / "abandonedfactory" / "Easy" / "P000"
    (seq / "image_left").mkdir(parents=True)
    (seq / "depth_left").mkdir()
    rng = np.random.default_rng(0)
    noise = rng.integers(0, 256, (size[1], size[0] + 40, 3)).astype(np.uint8)
    texture = cv2.GaussianBlur(noise, (3, 3), 0)
    for k in range(len(rows)):
        image = texture[:, 2 * k: 2 * k + size[0]]
        cv2.imwrite(str(seq / "image_left" / f"{k:06d}_left.png"), image)
        depth = np.full((size[1], size[0]), 4.0 + 0.1 * k, np.float32)
        depth[0, 0] = np.inf  # TartanAir sky can be huge or non-finite
        np.save(seq / "depth_left" / f"{k:06d}_left_depth.npy", depth)
    np.savetxt(seq / "pose_left.txt", rows, fmt="%.9f")
    return seq


def test_tartanair_ned_poses_become_camera_frame_motion(tmp_path):
    seq = TartanAirSequence(_write_tartanair(tmp_path, _tartanair_rows()))
    poses = seq.world_from_cam
    np.testing.assert_allclose(poses[0], np.eye(4), atol=1e-12)
    np.testing.assert_allclose(poses[1, :3, 3], [0, 0, 1], atol=1e-9)  # forward = camera +z
    np.testing.assert_allclose(poses[3, :3, 3], [1, 0, 0], atol=1e-9)  # east = right = +x
    np.testing.assert_allclose(poses[4, :3, 3], [0, 1, 0], atol=1e-9)  # down = +y
    # Turning right by 90 deg: the camera's forward axis now points along the old right
    # axis, a rotation of +90 deg about the (downward) camera y axis.
    np.testing.assert_allclose(poses[2, :3, :3] @ [0, 0, 1], [1, 0, 0], atol=1e-9)
    about_y = Rotation.from_euler("y", 90, degrees=True).as_matrix()
    np.testing.assert_allclose(poses[2, :3, :3], about_y, atol=1e-9)
    # 80x60 images: TartanAir's fx = fy = 320, cx = 320, cy = 240 at 640x480, scaled.
    cam = seq.camera
    assert (cam.width, cam.height) == (80, 60)
    np.testing.assert_allclose([cam.fx, cam.fy, cam.cx, cam.cy], [40, 40, 39.5625, 29.5625])
    grey, depth, pose = seq.frame(1)
    assert grey.shape == (60, 80) and grey.dtype == np.float32
    assert 0 <= grey.min() <= grey.max() <= 1
    assert depth[0, 0] == 0.0 and depth[5, 5] == pytest.approx(4.1)
    assert [s.path for s in find_tartanair_sequences(tmp_path)] == [seq.path]


def test_tartanair_with_a_frame_missing_is_an_error(tmp_path):
    seq = _write_tartanair(tmp_path, _tartanair_rows())
    (seq / "depth_left" / "000003_left_depth.npy").unlink()
    with pytest.raises(DatasetError, match="5 images, 4 depth files and 5 poses"):
        TartanAirSequence(seq)


def test_clip_sampler_resizes_and_normalises(tmp_path):
    seq = TartanAirSequence(_write_tartanair(tmp_path, _tartanair_rows()))
    sampler = ClipSampler([seq], ClipConfig(length=2, max_gap=1, size=(48, 64)))
    clip = sampler.clip(seq, [0, 1])
    assert clip.images.shape == (2, 48, 64) and clip.depths.shape == (2, 48, 64)
    assert (clip.camera.width, clip.camera.height) == (64, 48)
    np.testing.assert_allclose(np.median(clip.depths[0][clip.depths[0] > 0]), 1.0)
    np.testing.assert_allclose(clip.world_from_cam[1, :3, 3], [0, 0, 1 / 4.0], atol=1e-6)


def test_mono_alignment_only_when_error_exceeds_20_percent():
    rng = np.random.default_rng(0)
    truth = rng.uniform(1.0, 5.0, (32, 40))
    truth[:4] = 0.0  # invalid rows do not count
    near = truth * np.exp(rng.normal(0, 0.05, truth.shape)) + (truth == 0)
    out, was = align_where_inaccurate(near, truth)
    assert not was and out is near  # 5 % noise is kept as it is
    far = 0.5 * near + 0.3
    out, was = align_where_inaccurate(far, truth)
    valid = truth > 0
    assert was and np.mean(np.abs(out[valid] - truth[valid]) / truth[valid]) < 0.1


def test_simulated_mono_depth_is_noisy_and_positive(tiny_suite):
    seqs = load_harness_sequences(TumRgbd(tiny_suite["tum_rgbd"]))
    clip = ClipSampler(seqs, QUICK.clip).sample(np.random.default_rng(0))
    mono = SimulatedMonoDepth(MonoNoiseConfig(scale_range=(1.0, 1.0), shift_range=0.0))
    depth = mono(clip, 0, np.random.default_rng(1))
    valid = clip.depths[0] > 0
    rel = np.abs(depth[valid] - clip.depths[0][valid]) / clip.depths[0][valid]
    assert (depth > 0).all() and 0.02 < rel.mean() < 0.2


def test_nat_steps_lower_the_loss_on_a_fixed_batch(tiny_suite):
    torch.manual_seed(0)
    seqs = load_harness_sequences(TumRgbd(tiny_suite["tum_rgbd"]))
    trainer = NatTrainer(QUICK, ClipSampler(seqs, QUICK.clip))
    batch = trainer.prepare()
    assert batch.inv_depth0.shape == (3, 8, 10)
    losses = [trainer.train_step(batch)["loss"] for _ in range(5)]
    assert np.isfinite(losses).all()
    assert losses[-1] < 0.97 * losses[0], losses
    assert trainer.step == 5


def test_resume_gives_the_same_next_loss(tiny_suite, tmp_path):
    seqs = load_harness_sequences(TumRgbd(tiny_suite["tum_rgbd"]))
    sampler = ClipSampler(seqs, QUICK.clip)
    straight = NatTrainer(QUICK, sampler)
    for _ in range(2):
        straight.train_step()
    checkpoint = straight.save(tmp_path / "checkpoint.pt")
    expected = [straight.train_step() for _ in range(2)]
    resumed = NatTrainer(QUICK, sampler)
    resumed.resume(checkpoint)
    assert resumed.step == 2
    got = [resumed.train_step() for _ in range(2)]
    for a, b in zip(expected, got):
        assert b["step"] == a["step"]
        assert b["loss"] == pytest.approx(a["loss"], rel=1e-6, abs=1e-9)
    other = NatTrainer(NatConfig(lr=2e-5, gru_steps=2, clip=QUICK.clip), sampler)
    with pytest.raises(NatError, match="another training config"):
        other.resume(checkpoint)


def test_pretrain_stage_starts_from_constant_depth(tiny_suite):
    seqs = load_harness_sequences(TumRgbd(tiny_suite["tum_rgbd"]))
    conf = NatConfig(stage="pretrain", init_inv_depth=0.8, gru_steps=1, clip=QUICK.clip)
    trainer = NatTrainer(conf, ClipSampler(seqs, conf.clip))
    batch = trainer.prepare()
    assert (batch.inv_depth0 == 0.8).all() and batch.aligned_fraction == 0.0
    assert np.isfinite(trainer.train_step(batch)["loss"])


def _cli(argv: list[str]) -> int:
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


def test_cli_trains_resumes_and_writes_loadable_weights(tiny_suite, tmp_path, capsys):
    _write_tartanair(tmp_path / "tartanair", _tartanair_rows())
    out = tmp_path / "run"
    synthetic = f"tum_rgbd={tiny_suite['tum_rgbd']}:rgbd_dataset_freiburg1_synth_office"
    base = ["nat-train", "--out", str(out), "--tartanair", str(tmp_path / "tartanair"),
            "--sequences", synthetic, "--set", "gru_steps=1", "--set", "clip.size=[48,64]",
            "--set", "checkpoint_every=1"]
    assert _cli(base + ["--set", "steps=2"]) == 0
    printed = capsys.readouterr().out
    assert "2 sequences" in printed and "checkpoint:" in printed
    with pytest.raises(NatError, match="exists; pass resume"):
        _cli(base + ["--set", "steps=3"])
    assert _cli(base + ["--set", "steps=3", "--resume"]) == 0
    log = [json.loads(line) for line in (out / "train_log.jsonl").read_text().splitlines()]
    assert [m["step"] for m in log] == [1, 2, 3]
    flow = LearnedFlow(LearnedFlowConfig(weights=str(out / "checkpoint.pt")))
    assert flow.trained


def test_sequence_spec_parsing():
    expected = ("tum_rgbd", Path("/data/tum"), ["a", "b"])
    assert parse_sequence_spec("tum_rgbd=/data/tum:a,b") == expected
    assert parse_sequence_spec("eth3d=/data/eth3d") == ("eth3d", Path("/data/eth3d"), [])


def test_training_without_data_or_into_a_used_folder_is_refused(tmp_path):
    with pytest.raises(NatError, match="no training data"):
        _cli(["nat-train", "--out", str(tmp_path / "run")])
    seq = TartanAirSequence(_write_tartanair(tmp_path / "ta", _tartanair_rows()))
    conf = NatConfig(steps=0, clip=ClipConfig(length=2, size=(48, 64)))
    path = train(conf, ClipSampler([seq], conf.clip), tmp_path / "run")
    assert path.is_file()
    with pytest.raises(NatError):
        train(conf, ClipSampler([seq], conf.clip), tmp_path / "run")
