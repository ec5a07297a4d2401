"""Pure, vectorised SE(3)/Sim(3) helpers in numpy (float64).

Conventions: a pose ``b_from_a`` is a (4, 4) matrix mapping points in frame a to frame b;
batches are (N, 4, 4). Quaternion order is always in the name (``quat_xyzw``,
``quat_wxyz``). scipy's ``Rotation`` does the conversions, imported only when one is
called, except quaternion -> matrix: every TUM and EuRoC read needs it, so it is scipy's
own formula in numpy (bit-identical: tests/harness/test_io.py), which keeps the
half-second scipy.spatial import out of ``evaluate``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Sim3:
    """A similarity transform ``x -> scale * rotation @ x + translation``.

    Kept as a (rotation, translation, scale) triple so that a scaled alignment never
    produces a 'pose' matrix with a scaled rotation block.
    """

    rotation: np.ndarray  # (3, 3) orthonormal, det +1
    translation: np.ndarray  # (3,)
    scale: float = 1.0

    @staticmethod
    def identity() -> "Sim3":
        return Sim3(np.eye(3), np.zeros(3), 1.0)

    @staticmethod
    def from_se3(b_from_a: np.ndarray) -> "Sim3":
        return Sim3(b_from_a[:3, :3].copy(), b_from_a[:3, 3].copy(), 1.0)

    def matrix(self) -> np.ndarray:
        """(4, 4) matrix with ``scale * rotation`` in the upper-left block."""
        out = np.eye(4)
        out[:3, :3] = self.scale * self.rotation
        out[:3, 3] = self.translation
        return out

    def inverse(self) -> "Sim3":
        rot_inv = self.rotation.T
        return Sim3(rot_inv, -(rot_inv @ self.translation) / self.scale, 1.0 / self.scale)

    def compose(self, other: "Sim3") -> "Sim3":
        """``self @ other``: apply ``other`` first."""
        return Sim3(
            self.rotation @ other.rotation,
            self.scale * (self.rotation @ other.translation) + self.translation,
            self.scale * other.scale,
        )

    def apply_to_points(self, points: np.ndarray) -> np.ndarray:
        """Transform (N, 3) points."""
        return self.scale * points @ self.rotation.T + self.translation

    def apply_to_poses(self, world_from_cam: np.ndarray) -> np.ndarray:
        """Re-express (N, 4, 4) SE(3) poses in the new world: R' = R R_i, t' = s R t_i + t."""
        out = world_from_cam.copy()
        out[:, :3, :3] = self.rotation @ world_from_cam[:, :3, :3]
        out[:, :3, 3] = self.apply_to_points(world_from_cam[:, :3, 3])
        return out


def se3_from_rt(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """Stack (N, 3, 3) rotations and (N, 3) translations into (N, 4, 4) poses.

    >>> se3_from_rt(np.eye(3)[None], np.array([[1.0, 2.0, 3.0]]))[0, :3, 3]
    array([1., 2., 3.])
    """
    n = rotation.shape[0]
    out = np.zeros((n, 4, 4))
    out[:, :3, :3] = rotation
    out[:, :3, 3] = translation
    out[:, 3, 3] = 1.0
    return out


def invert_se3(b_from_a: np.ndarray) -> np.ndarray:
    """Invert (..., 4, 4) rigid transforms in closed form (R^T, -R^T t)."""
    rot_t = np.swapaxes(b_from_a[..., :3, :3], -1, -2)
    out = np.zeros_like(b_from_a)
    out[..., :3, :3] = rot_t
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rot_t, b_from_a[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def relative_se3(world_from_a: np.ndarray, world_from_b: np.ndarray) -> np.ndarray:
    """``a_from_b = inv(world_from_a) @ world_from_b`` for batches (N, 4, 4)."""
    return invert_se3(world_from_a) @ world_from_b


def rotation_angle_rad(rotation: np.ndarray) -> np.ndarray:
    """Geodesic angle of (..., 3, 3) rotations, accurate near 0 and pi.

    Uses atan2(|axis part|, trace part) rather than arccos((tr - 1) / 2), which loses
    about half the significant digits for the small angles of frame-to-frame errors.

    >>> from scipy.spatial.transform import Rotation
    >>> rot = Rotation.from_euler("z", 30, degrees=True).as_matrix()
    >>> round(float(np.degrees(rotation_angle_rad(rot))), 12)
    30.0
    """
    trace = np.trace(rotation, axis1=-2, axis2=-1)
    skew = np.stack(
        [
            rotation[..., 2, 1] - rotation[..., 1, 2],
            rotation[..., 0, 2] - rotation[..., 2, 0],
            rotation[..., 1, 0] - rotation[..., 0, 1],
        ],
        axis=-1,
    )
    return np.arctan2(0.5 * np.linalg.norm(skew, axis=-1), 0.5 * (trace - 1.0))


def matrix_from_quat_xyzw(quat_xyzw: np.ndarray) -> np.ndarray:
    """(N, 4) quaternions (x, y, z, w; normalised here) to (N, 3, 3) rotations.

    The operations of scipy's ``Rotation.from_quat(q).as_matrix()`` in the same order,
    so the result is the same to the last bit.
    """
    q = np.asarray(quat_xyzw, dtype=np.float64)
    norm = np.sqrt(q[:, 0] * q[:, 0] + q[:, 1] * q[:, 1] + q[:, 2] * q[:, 2] + q[:, 3] * q[:, 3])
    if np.any(norm == 0):
        raise ValueError("found a quaternion of zero norm")
    x, y, z, w = (q / norm[:, None]).T
    x2, y2, z2, w2 = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    out = np.empty((q.shape[0], 3, 3))
    out[:, 0] = np.stack([x2 - y2 - z2 + w2, 2 * (xy - zw), 2 * (xz + yw)], axis=-1)
    out[:, 1] = np.stack([2 * (xy + zw), -x2 + y2 - z2 + w2, 2 * (yz - xw)], axis=-1)
    out[:, 2] = np.stack([2 * (xz - yw), 2 * (yz + xw), -x2 - y2 + z2 + w2], axis=-1)
    return out


def quat_xyzw_from_matrix(rotation: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations to (N, 4) unit quaternions (x, y, z, w), w >= 0."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(rotation).as_quat(canonical=True)


def wxyz_to_xyzw(quat_wxyz: np.ndarray) -> np.ndarray:
    return np.roll(quat_wxyz, -1, axis=-1)


def orthonormality_error(rotation: np.ndarray) -> np.ndarray:
    """max |R^T R - I| per (..., 3, 3) matrix."""
    gram = np.swapaxes(rotation, -1, -2) @ rotation
    return np.abs(gram - np.eye(3)).max(axis=(-2, -1))
