"""Cambridge Landmarks layout: <Scene>/{dataset_train.txt, dataset_test.txt, seqN/frameXXXXX.png,
reconstruction.nvm}.

Rows are ``seqN/frameXXXXX.png X Y Z W P Q R``: XYZ the camera centre, WPQR the
world-to-camera rotation as a (w, x, y, z) quaternion, so ``world_from_cam = [R^T | c]``.
Whole videos go to one split, as in the real scenes. Intrinsics are not in those files;
``reconstruction.nvm`` (NVM_V3) gives per image ``seqN/frameXXXXX.jpg f qw qx qy qz cx cy cz 0 0``
with the principal point at the image centre ((W - 1) / 2, (H - 1) / 2 in pixel-centre
coordinates). Frames carry no stamps: videos are nominally at the suite's fps.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from romeo_harness.core.geometry import quat_xyzw_from_matrix
from romeo_harness.datasets.synthetic.layouts.base import (
    LayoutWriter,
    Video,
    write_frame_with_sidecar_depth,
    write_text,
)

HEADER = ["Visual Landmark Dataset V1", "ImageFile, Camera Position [X Y Z W P Q R]", ""]


def _frame_name(video: str, index: int) -> str:
    return f"{video}/frame{index + 1:05d}.png"


class CambridgeWriter(LayoutWriter):
    key = "cambridge"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.splits: dict[str, str] = dict(self.options.get("videos", {"seq1": "train"}))
        bad = {v: s for v, s in self.splits.items()
               if s not in ("train", "test") or not v.startswith("seq")}
        if bad:
            raise ValueError(f"cambridge videos must map 'seqN' to 'train' or 'test', got {bad}")
        cam = self.camera
        centre = np.array([(cam.width - 1) / 2, (cam.height - 1) / 2])
        if abs(cam.fx - cam.fy) > 1e-9 or np.abs(np.array([cam.cx, cam.cy]) - centre).max() > 1e-9:
            raise ValueError("NVM holds one focal and a centred principal point: "
                             "need fx == fy and c at the image centre")

    def allowed_options(self) -> tuple[str, ...]:
        return ("videos",)

    @property
    def unit_dir(self) -> Path:
        return self.root / self.name

    def video_names(self) -> list[str]:
        return list(self.splits)

    def image_stamps_ns(self, video, n_frames, fps, rng) -> np.ndarray:
        return np.round(np.arange(n_frames) * 1e9 / fps).astype(np.int64)

    def write_frame(self, video, index, stamp_ns, image, depth_m, exposure_ms) -> None:
        write_frame_with_sidecar_depth(self.unit_dir / _frame_name(video, index), image, depth_m)

    def finish(self, videos: list[Video]) -> None:
        rows = {"train": [], "test": []}
        nvm = []
        for video in videos:
            world_from_cam = video.world_from_cam(video.stamps_ns)
            centre = world_from_cam[:, :3, 3]
            cam_from_world = np.swapaxes(world_from_cam[:, :3, :3], 1, 2)
            q = quat_xyzw_from_matrix(cam_from_world)
            for i, (c, qi) in enumerate(zip(centre, q)):
                pose = " ".join(f"{v:.12f}" for v in (*c, qi[3], qi[0], qi[1], qi[2]))
                rows[self.splits[video.name]].append(f"{_frame_name(video.name, i)} {pose}")
                wxyz_c = " ".join(f"{v:.12f}" for v in (qi[3], qi[0], qi[1], qi[2], *c))
                nvm.append(f"{_frame_name(video.name, i)[:-4]}.jpg {self.camera.fx!r} {wxyz_c} 0 0")
        for split, lines in rows.items():
            write_text(self.unit_dir / f"dataset_{split}.txt", "\n".join(HEADER + lines) + "\n")
        # Camera block, then 0 points, then 0 further models.
        nvm_text = f"NVM_V3\n\n{len(nvm)}\n" + "\n".join(nvm) + "\n\n0\n\n0\n"
        write_text(self.unit_dir / "reconstruction.nvm", nvm_text)
