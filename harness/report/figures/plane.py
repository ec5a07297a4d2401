"""The plane a trajectory is drawn in from above: gravity where known, else PCA.

Ground-truth frames differ per benchmark (EuRoC z-up, KITTI camera 0 with y down, TUM
and the SfM/SLAM frames arbitrary), so a fixed "xz" or "xy" view shows some of them
edge-on. With a known up vector the view looks down it; without one the plane is the
one the ground-truth positions spread in most (their first two principal axes), seen
from the side the cameras' up direction (OpenCV: -y of each camera) points to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romeo_harness.core.trajectory import Trajectory

# World up vectors of the datasets whose ground-truth frame is gravity-aligned by
# definition: EuRoC's Vicon/Leica world is z-up; KITTI's poses are camera 0 of the
# first frame (x right, y down, z forward) on a level car. Other ground truths (TUM
# motion capture, ETH3D, Cambridge SfM, 4Seasons SLAM frame) make no such promise.
WORLD_UP: dict[str, tuple[float, float, float]] = {
    "euroc": (0.0, 0.0, 1.0),
    "kitti": (0.0, -1.0, 0.0),
}

_AXES = "xyz"


def world_up(dataset: str) -> np.ndarray | None:
    """The documented up vector of a dataset's ground-truth world, or None.

    >>> world_up("kitti").tolist(), world_up("tum_rgbd")
    ([0.0, -1.0, 0.0], None)
    """
    up = WORLD_UP.get(dataset)
    return None if up is None else np.asarray(up, np.float64)


@dataclass(frozen=True)
class TopDownPlane:
    """An orthonormal 2D view basis: ``project(p) = (p - origin) @ basis.T``.

    ``basis`` rows a, b satisfy a x b = ``normal``, the viewing direction's opposite, so
    the drawing is never mirrored. ``labels`` name the axes in metres.
    """

    basis: np.ndarray  # (2, 3)
    normal: np.ndarray  # (3,) "up" of the view
    origin: np.ndarray  # (3,)
    labels: tuple[str, str]
    source: str  # "gravity" or "pca"

    def project(self, points_m: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> (N, 2) plane coordinates in metres."""
        return (np.asarray(points_m, np.float64) - self.origin) @ self.basis.T


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def camera_up(traj: Trajectory) -> np.ndarray:
    """Mean world direction of the cameras' up axis (-y in OpenCV), unnormalised."""
    return -traj.rotations[:, :, 1].sum(axis=0)


def top_down_plane(gt: Trajectory, up: np.ndarray | None = None) -> TopDownPlane:
    """The view of ``gt`` from above (``up`` given) or onto its dominant plane.

    Args:
        gt: the ground truth (its positions choose the plane, its camera axes the side).
        up: (3,) world up vector, when the dataset defines one.

    >>> t = np.arange(5.0)
    >>> gt = Trajectory.from_positions(t, np.column_stack([t, 0.5 * t**2, 0 * t]))
    >>> top_down_plane(gt, up=np.array([0.0, -1.0, 0.0])).labels
    ('x [m]', 'z [m]')
    """
    positions = gt.positions_m
    if up is not None:
        normal = _unit(np.asarray(up, np.float64))
        axis = int(np.argmax(np.abs(normal)))
        if np.isclose(abs(normal[axis]), 1.0):
            # Up along a world axis: keep the other two world axes, right-handed about up.
            a_axis, b_axis = (axis + 1) % 3, (axis + 2) % 3
            if normal[axis] < 0:
                a_axis, b_axis = b_axis, a_axis
            # x-first reading order when it keeps the handedness (KITTI: x right, z up).
            basis = np.eye(3)[[a_axis, b_axis]]
            labels = (f"{_AXES[a_axis]} [m]", f"{_AXES[b_axis]} [m]")
            if b_axis == 0:
                basis, labels = np.stack([basis[1], -basis[0]]), (labels[1], f"-{labels[0]}")
            return TopDownPlane(basis, normal, np.zeros(3), labels, "gravity")
        centred = positions - positions.mean(axis=0)
        flat = centred - np.outer(centred @ normal, normal)
        a = _principal_axis(flat, fallback=np.cross(normal, np.eye(3)[np.argmin(np.abs(normal))]))
        b = np.cross(normal, a)
        return TopDownPlane(np.stack([a, b]), normal, positions.mean(axis=0),
                            ("horizontal axis 1 [m]", "horizontal axis 2 [m]"), "gravity")
    centred = positions - positions.mean(axis=0)
    if positions.shape[0] >= 3 and np.ptp(positions, axis=0).max() > 0:
        _, _, vt = np.linalg.svd(centred, full_matrices=True)
        a, normal = vt[0], np.cross(vt[0], vt[1])
    else:
        a, normal = np.eye(3)[0], np.eye(3)[2]
    if normal @ camera_up(gt) < 0:
        normal = -normal
    a = a if a[np.argmax(np.abs(a))] > 0 else -a
    b = np.cross(normal, a)
    return TopDownPlane(np.stack([a, b]), normal, positions.mean(axis=0),
                        ("principal axis 1 [m]", "principal axis 2 [m]"), "pca")


def _principal_axis(points: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    if points.shape[0] < 2 or np.abs(points).max() == 0:
        return _unit(fallback)
    _, _, vt = np.linalg.svd(points, full_matrices=False)
    a = vt[0]
    return a if a[np.argmax(np.abs(a))] > 0 else -a
