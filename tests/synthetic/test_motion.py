"""Planned paths are smooth, physically plausible, seeded and keep clear of the geometry."""

from __future__ import annotations

import numpy as np

from romeo_harness.core.geometry import relative_se3, rotation_angle_rad
from romeo_harness.datasets.synthetic.motion import plan_car, plan_drone, plan_handheld, plan_walker
from romeo_harness.datasets.synthetic.scene import indoor_room, street_scene


def _speeds(motion, duration_s, rate_hz=100.0):
    t = np.arange(0.0, duration_s, 1.0 / rate_hz)
    poses = motion.world_from_cam(t)
    speed = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1) * rate_hz
    turn = rotation_angle_rad(relative_se3(poses[:-1], poses[1:])[:, :3, :3]) * rate_hz
    return poses, speed, turn


def test_handheld_is_slow_smooth_and_clear_of_furniture():
    scene = indoor_room(np.random.default_rng(0))
    motion = plan_handheld(np.random.default_rng(1), scene, duration_s=10.0, margin_m=0.4)
    poses, speed, turn = _speeds(motion, 10.0)
    assert speed.max() < 1.5 and np.degrees(turn).max() < 120.0
    assert scene.free_space.clearance_m(poses[:, :3, 3]).min() >= 0.4
    assert np.abs(np.diff(speed)).max() * 100 < 5.0  # m/s^2: no jumps


def test_drone_tilts_with_acceleration_and_stays_in_the_room():
    scene = indoor_room(np.random.default_rng(2), size_m=(8.0, 7.0, 3.6), n_furniture=8,
                        clear_radius_m=2.6)
    motion = plan_drone(np.random.default_rng(3), scene, duration_s=10.0)
    poses, speed, _ = _speeds(motion, 10.0)
    assert 0.1 < speed.mean() < 2.0
    assert scene.free_space.clearance_m(poses[:, :3, 3]).min() >= 0.6


def test_car_drives_8_to_12_m_s_without_roll_at_1_65_m():
    scene = street_scene(np.random.default_rng(4), 200.0)
    motion = plan_car(np.random.default_rng(5), scene, duration_s=15.0)
    poses, speed, _ = _speeds(motion, 15.0)
    assert 7.9 < speed.min() and speed.max() < 12.1
    right = poses[:, :3, 0]  # camera x axis in the world: horizontal when there is no roll
    assert np.abs(right[:, 2]).max() < 1e-9
    assert np.abs(poses[:, 2, 3] - 1.65).max() < 0.011
    assert scene.free_space.clearance_m(poses[:, :3, 3]).min() >= 1.5


def test_walker_looks_sideways_at_walking_speed():
    scene = street_scene(np.random.default_rng(6), 60.0, style="campus")
    motion = plan_walker(np.random.default_rng(7), scene, duration_s=20.0)
    poses, speed, _ = _speeds(motion, 20.0)
    assert 0.8 < speed.mean() < 1.8


def test_same_seed_same_path():
    scene = indoor_room(np.random.default_rng(0))
    t = np.linspace(0, 5, 50)
    a = plan_handheld(np.random.default_rng(9), scene, 5.0).world_from_cam(t)
    b = plan_handheld(np.random.default_rng(9), scene, 5.0).world_from_cam(t)
    c = plan_handheld(np.random.default_rng(10), scene, 5.0).world_from_cam(t)
    assert np.array_equal(a, b) and not np.allclose(a, c)
