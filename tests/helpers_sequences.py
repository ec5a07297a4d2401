"""Tiny test sequences: in memory and on disk (TUM layout), with test-only adapters.

``MemoryDataset`` and ``TinyTum`` are loaded by target string
(``"tests.helpers_sequences:MemoryDataset"``), so they also work in the runner's
spawned worker processes and in ``python -m harness`` subprocesses started from the
repository root, without entering the project's dataset registry.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from romeo_harness.core.camera import Camera
from romeo_harness.core.errors import DatasetNotFound
from romeo_harness.core.formats import read_tum, write_tum
from romeo_harness.core.geometry import se3_from_rt
from romeo_harness.core.sequence import Frame, Sequence
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.datasets.base import DatasetAdapter

HEIGHT, WIDTH = 48, 64
RATE_HZ = 10.0
T0_S = 1000.0
MEMORY = "tests.helpers_sequences:MemoryDataset"
TINY_TUM = "tests.helpers_sequences:TinyTum"


def tiny_camera() -> Camera:
    return Camera.from_params(WIDTH, HEIGHT, 50.0, 50.0, (WIDTH - 1) / 2, (HEIGHT - 1) / 2)


def smooth_gt(n: int, seed: int = 0) -> Trajectory:
    """A smooth arc with a gentle vertical wave and yaw following it (non-degenerate)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / RATE_HZ
    phase = rng.uniform(0, 2 * np.pi)
    positions = np.column_stack(
        [2.0 * np.sin(0.3 * t + phase), 0.1 * np.sin(1.1 * t), 2.0 * np.cos(0.3 * t + phase)]
    )
    rot = Rotation.from_euler("y", (0.3 * t + phase)[:, None]).as_matrix()
    return Trajectory(T0_S + t, se3_from_rt(rot, positions))


def random_image(seed: int, index: int) -> np.ndarray:
    return np.random.default_rng([seed, index]).integers(0, 256, (HEIGHT, WIDTH, 3), dtype=np.uint8)


def make_sequence(n: int = 20, seed: int = 0, name: str = "tiny", dataset: str = "memory") -> Sequence:
    """In memory: random-texture 48x64 images, a known smooth GT, timestamps at 10 Hz."""
    gt = smooth_gt(n, seed)
    camera = tiny_camera()

    def load_frame(i: int) -> Frame:
        return Frame(i, float(gt.timestamps_s[i]), random_image(seed, i), camera)

    return Sequence(dataset=dataset, name=name, camera=camera, timestamps_s=gt.timestamps_s.copy(),
                    gt=gt, environment="indoor", load_frame=load_frame)


class MemoryDataset(DatasetAdapter):
    """Sequences named ``<anything>`` generated in memory; ``root`` is ignored.

    Options: n_frames (20), seed (0; sequence names hash into it too).
    """

    name = "memory"

    def sequence_names(self) -> list[str]:
        return ["tiny"]

    def load(self, name: str) -> Sequence:
        n = int(self.options.get("n_frames", 20))
        seed = int(self.options.get("seed", 0)) + sum(map(ord, name))
        return make_sequence(n, seed, name)


def write_tum_layout(root: Path, name: str = "seq0", n: int = 20, seed: int = 0) -> Path:
    """Write <root>/<name>/{rgb/*.png, rgb.txt, groundtruth.txt, calibration.txt}."""
    import cv2

    folder = Path(root) / name
    (folder / "rgb").mkdir(parents=True, exist_ok=True)
    gt = smooth_gt(n, seed)
    lines = ["# timestamp filename"]
    for i, t in enumerate(gt.timestamps_s):
        rel = f"rgb/{t:.6f}.png"
        cv2.imwrite(str(folder / rel), random_image(seed, i)[..., ::-1])
        lines.append(f"{t:.6f} {rel}")
    (folder / "rgb.txt").write_text("\n".join(lines) + "\n")
    write_tum(folder / "groundtruth.txt", gt)
    cam = tiny_camera()
    (folder / "calibration.txt").write_text(f"{cam.fx} {cam.fy} {cam.cx} {cam.cy}\n")
    return folder


class TinyTum(DatasetAdapter):
    """Minimal reader of the layout :func:`write_tum_layout` writes (tests only)."""

    name = "tiny_tum"

    def sequence_names(self) -> list[str]:
        return sorted(p.name for p in self.root.iterdir() if (p / "rgb.txt").is_file())

    def load(self, name: str) -> Sequence:
        import cv2

        folder = self.root / name
        if not (folder / "rgb.txt").is_file():
            raise DatasetNotFound(f"{folder}: no rgb.txt")
        lines = (folder / "rgb.txt").read_text().splitlines()
        rows = [ln.split() for ln in lines if ln and ln[0] != "#"]
        stamps = np.array([float(r[0]) for r in rows])
        paths = tuple(folder / r[1] for r in rows)
        fx, fy, cx, cy = map(float, (folder / "calibration.txt").read_text().split())
        image = cv2.imread(str(paths[0]))
        camera = Camera.from_params(image.shape[1], image.shape[0], fx, fy, cx, cy)

        def load_frame(i: int) -> Frame:
            return Frame(i, float(stamps[i]), cv2.imread(str(paths[i]))[..., ::-1].copy(), camera)

        return Sequence(dataset=self.name, name=name, camera=camera, timestamps_s=stamps,
                        gt=read_tum(folder / "groundtruth.txt"), environment="indoor",
                        load_frame=load_frame, frame_paths=paths)


def job_for(record_dir: Path, method: str, conf: dict | None = None, *, tag: str | None = None,
            dataset: str = MEMORY, root: Path | str = "/nonexistent", sequence: str = "tiny",
            trial: int = 0, options: dict | None = None, **fields: object):
    """A runner Job for one (method, sequence), with the config resolved and hashed."""
    from romeo_harness.run.job import single_job

    return single_job(method, conf or {}, dataset, root, sequence, record_dir, trial=trial,
                      options=options, tag=tag, **fields)
