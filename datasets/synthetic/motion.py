"""Smooth, seeded camera motions in continuous time: handheld, drone, car, walker.

Every motion is a band-limited sum of sinusoids (analytic derivatives, no integration
drift), so a pose exists at any time: frame stamps, motion-blur sub-frames and a 200 Hz
ground truth all come from the same function. Amplitudes are *peak* bounds, which makes
speed limits and wall clearances guarantees rather than hopes; planners still verify the
clearance against the scene and redraw if a path comes too close.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from romeo_harness.datasets.synthetic.scene import Scene, Street

logger = logging.getLogger(__name__)

GRAVITY_M_S2 = 9.81
UP = np.array([0.0, 0.0, 1.0])


class MotionError(ValueError):
    """No path satisfying the clearance could be drawn for this scene."""


@dataclass(frozen=True)
class Sinusoids:
    """``x(t) = sum_k a_k sin(2 pi f_k t + phi_k)`` per dimension; |x| <= peak by construction.

    Attributes:
        amp: (K, D) amplitudes; freq_hz: (K, 1); phase: (K, D).
    """

    amp: np.ndarray
    freq_hz: np.ndarray
    phase: np.ndarray

    @staticmethod
    def draw(rng: np.random.Generator, peak, freq_hz: tuple[float, float],
             terms: int = 3) -> "Sinusoids":
        """Random terms whose amplitudes sum to ``peak`` (per dimension)."""
        peak = np.atleast_1d(np.asarray(peak, float))
        weights = rng.uniform(0.3, 1.0, size=(terms, peak.size))
        amp = weights / weights.sum(axis=0) * peak
        freq = rng.uniform(*freq_hz, size=(terms, 1))
        phase = rng.uniform(0.0, 2 * np.pi, size=(terms, peak.size))
        return Sinusoids(amp, freq, phase)

    def _arg(self, t_s: np.ndarray) -> np.ndarray:
        t = np.asarray(t_s, float)[:, None, None]
        return 2 * np.pi * self.freq_hz[None] * t + self.phase[None]

    def value(self, t_s: np.ndarray) -> np.ndarray:
        """(N, D) values."""
        return (self.amp * np.sin(self._arg(t_s))).sum(axis=1)

    def rate(self, t_s: np.ndarray) -> np.ndarray:
        """(N, D) first time derivative."""
        w = 2 * np.pi * self.freq_hz
        return (self.amp * w * np.cos(self._arg(t_s))).sum(axis=1)

    def accel(self, t_s: np.ndarray) -> np.ndarray:
        """(N, D) second time derivative."""
        w = 2 * np.pi * self.freq_hz
        return -(self.amp * w**2 * np.sin(self._arg(t_s))).sum(axis=1)

    def integral(self, t_s: np.ndarray) -> np.ndarray:
        """(N, D) integral from 0 to t."""
        w = 2 * np.pi * self.freq_hz
        return (self.amp / w * (np.cos(self.phase)[None] - np.cos(self._arg(t_s)))).sum(axis=1)


def look_rotation(forward: np.ndarray, up: np.ndarray) -> np.ndarray:
    """(N, 3, 3) world_from_cam rotations looking along ``forward``, ``up`` above (OpenCV axes)."""
    f = forward / np.linalg.norm(forward, axis=-1, keepdims=True)
    right = np.cross(f, up)
    right /= np.linalg.norm(right, axis=-1, keepdims=True)
    down = np.cross(f, right)
    return np.stack([right, down, f], axis=-1)


def _poses(rotation: np.ndarray, position_m: np.ndarray,
           cam_rotvec: np.ndarray | None = None) -> np.ndarray:
    """(N, 4, 4) poses; ``cam_rotvec`` (N, 3): extra rotation in the camera frame (jitter, roll)."""
    if cam_rotvec is not None:
        rotation = rotation @ Rotation.from_rotvec(cam_rotvec).as_matrix()
    out = np.zeros((position_m.shape[0], 4, 4))
    out[:, :3, :3] = rotation
    out[:, :3, 3] = position_m
    out[:, 3, 3] = 1.0
    return out


def _direction(yaw_rad: np.ndarray, pitch_down_rad: np.ndarray) -> np.ndarray:
    """(N, 3) unit vectors at the given world yaw, tilted down by pitch."""
    cos_p = np.cos(pitch_down_rad)
    return np.stack([np.cos(yaw_rad) * cos_p, np.sin(yaw_rad) * cos_p, -np.sin(pitch_down_rad)], 1)


class Motion:
    """A camera path: ``world_from_cam(t_s)`` for any times (seconds from the first frame)."""

    def world_from_cam(self, t_s: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def positions_m(self, t_s: np.ndarray) -> np.ndarray:
        return self.world_from_cam(t_s)[:, :3, 3]


@dataclass(frozen=True)
class Handheld(Motion):
    """A person holding a camera: slow wandering position, panning gaze, roll and tremor."""

    centre_m: np.ndarray
    wander: Sinusoids  # (3,) position offset
    gaze_angle0: float
    gaze_drift_rad_s: float
    gaze_sway: Sinusoids  # (2,) [azimuth, target height]
    gaze_radius_m: float
    gaze_height_m: float
    roll: Sinusoids  # (1,)
    tremor: Sinusoids  # (3,) camera-frame rotation vector

    def world_from_cam(self, t_s: np.ndarray) -> np.ndarray:
        t_s = np.asarray(t_s, float)
        position = self.centre_m + self.wander.value(t_s)
        sway = self.gaze_sway.value(t_s)
        azimuth = self.gaze_angle0 + self.gaze_drift_rad_s * t_s + sway[:, 0]
        target = np.stack([self.centre_m[0] + self.gaze_radius_m * np.cos(azimuth),
                           self.centre_m[1] + self.gaze_radius_m * np.sin(azimuth),
                           self.gaze_height_m + sway[:, 1]], axis=1)
        rotvec = self.tremor.value(t_s)
        rotvec[:, 2] += self.roll.value(t_s)[:, 0]
        return _poses(look_rotation(target - position, UP), position, rotvec)


@dataclass(frozen=True)
class Drone(Motion):
    """A multicopter: 3D flight, yaw at will, body tilted along thrust = accel + g (EuRoC-like)."""

    centre_m: np.ndarray
    flight: Sinusoids  # (3,)
    yaw0: float
    yaw_drift_rad_s: float
    yaw_sway: Sinusoids  # (1,)
    camera_pitch_down_rad: float
    vibration: Sinusoids  # (3,)

    def world_from_cam(self, t_s: np.ndarray) -> np.ndarray:
        t_s = np.asarray(t_s, float)
        position = self.centre_m + self.flight.value(t_s)
        thrust = self.flight.accel(t_s) + GRAVITY_M_S2 * UP
        body_up = thrust / np.linalg.norm(thrust, axis=1, keepdims=True)
        yaw = self.yaw0 + self.yaw_drift_rad_s * t_s + self.yaw_sway.value(t_s)[:, 0]
        heading = _direction(yaw, np.full_like(yaw, self.camera_pitch_down_rad))
        return _poses(look_rotation(heading, body_up), position, self.vibration.value(t_s))


@dataclass(frozen=True)
class RoadUser(Motion):
    """Travel along a street: car (no roll, lane keeping) or pedestrian (looks at facades).

    Arc length s(t) = s0 + v0 t + integral of the speed variation; lateral offset and view
    direction relative to the road heading are smooth signals of time.
    """

    street: Street
    s0_m: float
    speed_m_s: float
    speed_sway: Sinusoids  # (1,) m/s
    lateral0_m: float
    lateral_sway: Sinusoids  # (1,) m
    height_m: float
    height_sway: Sinusoids  # (1,) m
    look_yaw_rad: float  # view direction relative to the direction of travel
    look_sway: Sinusoids  # (3,) [yaw, pitch, roll] rad
    pitch_down_rad: float

    def arc_length_m(self, t_s: np.ndarray) -> np.ndarray:
        return self.s0_m + self.speed_m_s * t_s + self.speed_sway.integral(t_s)[:, 0]

    def world_from_cam(self, t_s: np.ndarray) -> np.ndarray:
        t_s = np.asarray(t_s, float)
        s = self.arc_length_m(t_s)
        speed = self.speed_m_s + self.speed_sway.value(t_s)[:, 0]
        lateral = self.lateral0_m + self.lateral_sway.value(t_s)[:, 0]
        road_yaw = self.street.heading_rad(s)
        normal = np.stack([-np.sin(road_yaw), np.cos(road_yaw)], 1)
        xy = self.street.point_m(s) + lateral[:, None] * normal
        z = self.height_m + self.height_sway.value(t_s)[:, 0]
        # Direction of travel: road heading plus the drift angle of the lane change.
        travel_yaw = road_yaw + np.arctan2(self.lateral_sway.rate(t_s)[:, 0], speed)
        sway = self.look_sway.value(t_s)
        yaw = travel_yaw + self.look_yaw_rad + sway[:, 0]
        pitch = self.pitch_down_rad + sway[:, 1]
        forward = _direction(yaw, pitch)
        rotvec = np.zeros((t_s.size, 3))
        rotvec[:, 2] = sway[:, 2]
        return _poses(look_rotation(forward, UP), np.column_stack([xy, z]), rotvec)


# --------------------------------------------------------------------------- planners


def _check_clearance(motion: Motion, scene: Scene, duration_s: float, margin_m: float) -> float:
    """Smallest clearance (m) along the path, sampled at 50 Hz with 1 s extra at both ends."""
    t = np.arange(-1.0, duration_s + 1.0, 0.02)
    return float(scene.free_space.clearance_m(motion.positions_m(t)).min()) - margin_m


def _plan(draw, scene: Scene, duration_s: float, margin_m: float, tries: int = 200) -> Motion:
    """Draw paths until one keeps ``margin_m`` from all geometry; amplitudes shrink on failures."""
    shrink = 1.0
    for attempt in range(tries):
        motion = draw(shrink)
        if _check_clearance(motion, scene, duration_s, margin_m) >= 0.0:
            return motion
        if attempt % 10 == 9:
            shrink *= 0.85
    raise MotionError(f"no path with {margin_m} m clearance after {tries} draws")


def plan_handheld(rng: np.random.Generator, scene: Scene, duration_s: float,
                  margin_m: float = 0.4, speed_scale: float = 1.0) -> Handheld:
    """TUM/ETH3D-like: ~0.2-0.5 m/s, panning ~10-40 deg/s, hand tremor ~1 deg at 1-2.5 Hz."""
    room = scene.free_space.room
    if room is None:
        raise MotionError("handheld motion needs an indoor scene")

    def draw(shrink: float) -> Handheld:
        centre = np.array([*rng.uniform(-0.5, 0.5, 2), rng.uniform(1.2, 1.6)])
        return Handheld(
            centre_m=centre,
            wander=Sinusoids.draw(rng, np.array([0.6, 0.6, 0.15]) * shrink * speed_scale,
                                  (0.03, 0.2)),
            gaze_angle0=float(rng.uniform(0, 2 * np.pi)),
            gaze_drift_rad_s=float(rng.uniform(-0.25, 0.25) * speed_scale),
            gaze_sway=Sinusoids.draw(rng, [0.6 * speed_scale, 0.3], (0.03, 0.15)),
            gaze_radius_m=float(min(room.half_m[:2]) * 0.9),
            gaze_height_m=float(rng.uniform(0.7, 1.2)),
            roll=Sinusoids.draw(rng, [0.08], (0.05, 0.3)),
            tremor=Sinusoids.draw(rng, [0.012, 0.012, 0.006], (0.8, 2.5)),
        )

    return _plan(draw, scene, duration_s, margin_m)


def plan_drone(rng: np.random.Generator, scene: Scene, duration_s: float,
               margin_m: float = 0.6, speed_scale: float = 1.0) -> Drone:
    """EuRoC-like: 0.3-1 m/s 3D flight over most of the room, yaw rates up to ~30 deg/s."""
    room = scene.free_space.room
    if room is None:
        raise MotionError("drone motion needs an indoor scene")
    reach = room.half_m - margin_m

    def draw(shrink: float) -> Drone:
        return Drone(
            centre_m=np.array([0.0, 0.0, float(rng.uniform(1.2, 1.6))]),
            flight=Sinusoids.draw(rng, np.array([reach[0], reach[1], 0.5]) * 0.8 * shrink,
                                  (0.03 * speed_scale, 0.1 * speed_scale)),
            yaw0=float(rng.uniform(0, 2 * np.pi)),
            yaw_drift_rad_s=float(rng.uniform(-0.15, 0.15)),
            yaw_sway=Sinusoids.draw(rng, [0.8], (0.02, 0.1)),
            camera_pitch_down_rad=float(rng.uniform(0.0, 0.15)),
            vibration=Sinusoids.draw(rng, [0.003, 0.003, 0.002], (2.0, 6.0)),
        )

    return _plan(draw, scene, duration_s, margin_m)


def plan_car(rng: np.random.Generator, scene: Scene, duration_s: float,
             speed_m_s: tuple[float, float] = (9.0, 11.0)) -> RoadUser:
    """KITTI/4Seasons-like: 8-12 m/s in the right lane, camera 1.65 m high, no roll."""
    if scene.street is None:
        raise MotionError("car motion needs a street scene")

    def draw(shrink: float) -> RoadUser:
        return RoadUser(
            street=scene.street, s0_m=0.0, speed_m_s=float(rng.uniform(*speed_m_s)),
            speed_sway=Sinusoids.draw(rng, [1.0], (0.02, 0.1)),
            lateral0_m=-1.8, lateral_sway=Sinusoids.draw(rng, [0.35 * shrink], (0.01, 0.05)),
            height_m=1.65, height_sway=Sinusoids.draw(rng, [0.01], (1.0, 2.0)),
            look_yaw_rad=0.0, look_sway=Sinusoids.draw(rng, [0.004, 0.004, 0.0], (0.5, 1.5)),
            pitch_down_rad=float(rng.uniform(0.0, 0.03)),
        )

    return _plan(draw, scene, duration_s, margin_m=1.5)


def plan_walker(rng: np.random.Generator, scene: Scene, duration_s: float,
                s0_m: float = 0.0, side: float = 1.0) -> RoadUser:
    """Cambridge-like: walking 1.1-1.4 m/s, phone at 1.6 m turned 17-46 deg towards a facade."""
    street = scene.street
    if street is None:
        raise MotionError("walker motion needs a street scene")
    room_m = street.half_width_m - 3.0

    def draw(shrink: float) -> RoadUser:
        return RoadUser(
            street=street, s0_m=s0_m, speed_m_s=float(rng.uniform(1.1, 1.4)),
            speed_sway=Sinusoids.draw(rng, [0.15], (0.05, 0.2)),
            lateral0_m=float(rng.uniform(-0.4, 0.4) * room_m),
            lateral_sway=Sinusoids.draw(rng, [0.5 * room_m * shrink], (0.01, 0.05)),
            height_m=1.6, height_sway=Sinusoids.draw(rng, [0.02], (0.1, 0.5)),
            look_yaw_rad=float(side * rng.uniform(0.3, 0.8)),
            look_sway=Sinusoids.draw(rng, [0.25, 0.06, 0.04], (0.01, 0.06)),
            pitch_down_rad=-float(rng.uniform(0.05, 0.2)),  # phones look slightly up at buildings
        )

    return _plan(draw, scene, duration_s, margin_m=1.5)
