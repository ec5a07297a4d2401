"""The streaming DROID-style VO front end: keyframe window, flow steps, dense BA.

Per frame: the new frame starts at the pose a constant-velocity model predicts, the flow
model measures the edge from the newest keyframe, and a motion filter decides whether it
becomes a keyframe (enough parallax, or enough flow, induced by its fitted pose). Non-keyframes get a
pose-only BA against the keyframe, each match weighted by how well the keyframe knows its
depth, and once the next keyframe exists, another against both (``fill_max_frames``);
they are stored relative to their keyframe, so they follow its later refinements. A new
keyframe joins a sliding window with edges to its
temporal neighbours, and ``flow_rounds`` rounds of [induced flow -> flow model ->
``ba_iterations`` Gauss-Newton iterations on poses and inverse depths] follow.

Memory is bounded by the window: images and depths of keyframes that leave it are
dropped; only their poses (16 floats each) and the per-frame relative poses remain.

Hooks for depth priors (RoMeO) are the ``DepthSource`` protocol (:mod:`.depth_source`):
how a new keyframe's inverse depth is initialised, which depth targets the BA is
regularised towards, and a call after every BA iteration and after every keyframe's
optimisation, where a source may decide a gate or replace a keyframe's depth (MVS) and
drop unreliable pixels. The hooks read the window through :attr:`VOEngine.window`, a
read-only :class:`WindowView`, and change depths only with :meth:`VOEngine.set_keyframe_depth`.
The BA runs one Gauss-Newton iteration per call so those hooks see the intermediate state
(the iterations are stateless, so this equals one call with several iterations).

The engine's own tensors (poses, inverse depths, BA) stay on the CPU in float64; the
models it calls (flow, depth priors) run on the method's device.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import NamedTuple

import cv2
import numpy as np
import torch

from romeo_harness.core.camera import Camera
from romeo_harness.core.geometry import invert_se3
from romeo_harness.methods.vo.ba import BAConfig, bundle_adjust
from romeo_harness.methods.vo.depth_source import ConstantDepth, DepthSource
from romeo_harness.methods.vo.flow import FlowModel, to_grey
from romeo_harness.methods.vo.lie import se3_inverse
from romeo_harness.methods.vo.projective import pixel_grid, reproject
from romeo_harness.methods.vo.two_view import TwoViewConfig, initialise_two_view
from romeo_harness.methods.vo.window import EdgeView, KeyframeView, WindowView, window_pairs

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class EngineConfig:
    """Defaults follow DROID-SLAM's front end where it has one (frames at 240x320-class)."""

    grid_factor: int = 8  # inverse depth lives at 1/8 of the working resolution
    window: int = 12  # keyframes kept in the optimisation window
    # Edges between keyframes at most this far apart in the window. DROID-SLAM's front end
    # adds proximity edges beyond its temporal neighbours; here 3 against 2 gave each
    # depth more views and the synthetic TUM desk (1 px ORACLE noise, one match in ten
    # at a random pixel) 0.35 % RTE against 0.57 %, its scale drift 2.2 % against 7.4 %.
    edge_radius: int = 3
    warmup_keyframes: int = 6  # the initial graph is optimised once this many exist
    warmup_iterations: int = 8  # BA iterations on the initial graph (4 flow rounds of 2)
    optimise_during_warmup: bool = True  # BA from the 2nd keyframe on instead of at warm-up
    flow_rounds: int = 6  # per new keyframe: flow steps ...
    ba_iterations: int = 2  # ... each followed by this many Gauss-Newton iterations
    pose_only_iterations: int = 4  # non-keyframes
    # A non-keyframe's correspondences are weighted by how well the keyframe knows their
    # depth (the BA's information on it against the flow the pose moves it by)
    weigh_by_depth_information: bool = True
    cut_window_residuals: bool = True  # the window BA also cuts far residuals (BAConfig.residual_cutoff)
    # A non-keyframe is fitted again, once the keyframe after it exists, against both
    # keyframes around it (DROID-SLAM's trajectory filler does it at the end of a run);
    # at most this many recent non-keyframe images are held for it (0: off).
    fill_max_frames: int = 64
    # Motion filter, mean flows at working resolution the fitted pose induces: a keyframe
    # once its translation alone moves the pixels this far (parallax) ...
    keyframe_min_parallax_px: float = 8.0
    # A frame whose edge to the last keyframe has under this fraction of confident cells
    # becomes a keyframe (0: off): a matcher's coverage shrinks as the views part, long
    # before the mean flow of the cells it still matches reaches the thresholds.
    keyframe_below_coverage: float = 0.0
    keyframe_min_flow_px: float = 19.2  # ... or its whole motion this far (2.4 grid px)
    motion_model: str = "constant_velocity"  # a new frame's starting pose: or "identity"
    init_inv_depth: float = 1.0  # constant initial inverse depth (DROID-VO: no prior)
    min_confidence: float = 0.5  # a correspondence counts as confident above this (unless its flow model says)
    min_confident_fraction: float = 0.05  # fewer confident pixels on the newest edges: lost
    max_residual_px: float = 8.0  # weighted RMS residual on the grid above this: lost
    refresh_old_edges: bool = False  # re-run the flow model on edges of older keyframes
    # later rounds reuse the newest edges' targets once the mean residual flow, or the mean
    # change of the targets since their last measurement, is below this
    flow_converged_px: float = 0.3
    # ... and once they are, a keyframe's rounds end when one lowers the BA's robust cost
    # by less than this fraction (later rounds would repeat the same BA to no effect)
    ba_converged_rel: float = 1e-3
    keep_keyframes: bool = False  # SLAM: archive keyframes leaving the window (memory grows)
    # The motion filter's and flow_converged_px's pixels are for working images up to this
    # wide (DROID's 240x320 class) and grow with wider ones, so that the same motion makes
    # the same keyframes at any resolution (KITTI at 512x320 made a keyframe of nearly
    # every frame at 8 px). 0: fixed pixels at every size.
    pixel_thresholds_width: int = 320
    two_view_init: bool = True  # the second keyframe's pose from the essential matrix
    # Once the start has a baseline, the frames it waited through that the motion filter
    # would have made keyframes join the initial graph (at most warmup_keyframes - 2)
    promote_waited_frames: bool = True
    two_view: TwoViewConfig = field(default_factory=TwoViewConfig)
    ba: BAConfig = field(default_factory=BAConfig)

    def __post_init__(self) -> None:
        if self.motion_model not in ("constant_velocity", "identity"):  # the config loader names the file
            raise ValueError(f"motion_model must be constant_velocity or identity, got {self.motion_model!r}")


@dataclass
class _Keyframe:
    frame_index: int
    grey: np.ndarray  # (H, W) float32 working-resolution image
    cam_from_world: torch.Tensor  # (4, 4)
    inv_depth: torch.Tensor  # (h, w)
    keep: torch.Tensor | None = None  # (h, w) bool: pixels used by flow and BA (None: all)
    # (h, w) the last window BA's information on each inverse depth (None: not known)
    information: torch.Tensor | None = None


@dataclass
class _Edge:
    target: torch.Tensor  # (P, 2) grid coordinates in j
    weight: torch.Tensor  # (P, 2)


class _HeldFrame(NamedTuple):
    """A non-keyframe kept to be fitted again (:meth:`VOEngine._refit_held_frames`)."""

    position: int  # in frame_refs
    frame_index: int
    grey: np.ndarray
    edge: _Edge | None  # its edge from its keyframe, to reuse (None: measure again)


class TrackingLost(Exception):
    """Raised inside the engine when BA diverges or correspondences run out."""


class VOEngine:
    """Streaming engine; feed frames in order with :meth:`track`, then :meth:`trajectory`."""

    def __init__(self, camera: Camera, flow: FlowModel, config: EngineConfig = EngineConfig(),
                 depth: DepthSource | None = None) -> None:
        self.config = config
        self.flow = flow
        self.depth = depth or ConstantDepth(config.init_inv_depth)
        f = config.grid_factor
        self.height, self.width = (camera.height // f) * f, (camera.width // f) * f
        self.grid_shape = (self.height // f, self.width // f)
        self.working_camera = camera.cropped(0, 0, self.width, self.height)
        grid_cam = self.working_camera.resized(*self.grid_shape[::-1])
        self._grid_intrinsics = (grid_cam.fx, grid_cam.fy, grid_cam.cx, grid_cam.cy)
        self.intrinsics = torch.tensor(self._grid_intrinsics, dtype=torch.float64)
        reference = config.pixel_thresholds_width
        self.threshold_scale = max(1.0, self.width / reference) if reference else 1.0
        self._window: list[_Keyframe] = []
        self._edges: dict[tuple[int, int], _Edge] = {}  # keyed by keyframe frame indices
        self.keyframe_poses: dict[int, np.ndarray] = {}  # frame index -> cam_from_world
        self._archive: list[_Keyframe] = []  # keyframes that left the window (keep_keyframes)
        self.frame_refs: list[tuple[int, np.ndarray]] = []  # per frame: (keyframe, cam_from_kf)
        # Non-keyframes whose images are kept to fit them again against the keyframes around
        # them (:meth:`_refit_held_frames`): during the warm-up every one (they were tracked
        # against constant depth), after it those since the newest keyframe, at most
        # ``fill_max_frames`` of them.
        self._held_frames: list[_HeldFrame] = []
        self.lost_at: int | None = None
        self.lost_reason = ""
        self.residual_flow_px: list[list[float]] = []  # per keyframe, per flow round
        self._n_keyframes = 0
        self.iterations_on_newest = 0  # BA iterations run since the newest keyframe arrived
        self._last_pose = torch.eye(4, dtype=torch.float64)

    @property
    def n_keyframes(self) -> int:
        """Keyframes created so far (also those that left the window)."""
        return self._n_keyframes

    # ------------------------------------------------------------------ views and edits

    @property
    def window(self) -> WindowView:
        """The optimisation window now, read-only (a snapshot: ask again after tracking)."""
        h, w = self.grid_shape
        edges = {key: EdgeView(e.target.reshape(h, w, 2).numpy(), e.weight[:, 0].reshape(h, w).numpy())
                 for key, e in self._edges.items()}
        return WindowView(tuple(_view(kf) for kf in self._window), self.grid_shape,
                          self._grid_intrinsics, self.working_camera, self.config.edge_radius,
                          self._n_keyframes, edges)

    def keyframes(self) -> tuple[KeyframeView, ...]:
        """Every keyframe still held, oldest first: the archive (``keep_keyframes``) and the
        window, read-only."""
        return tuple(_view(kf) for kf in sorted(self._archive + self._window,
                                                 key=lambda kf: kf.frame_index))

    def set_keyframe_depth(self, frame_index: int, depth_m: np.ndarray,
                           keep: np.ndarray | None = None) -> None:
        """Replace window keyframe ``frame_index``'s depth: (h, w) metres on the grid, finite
        and > 0; ``keep`` (h, w) bool marks the pixels flow and BA still use (None: leave
        the current mask). Later BA iterations start from this depth."""
        kf = self._find(self._window, frame_index, "in the window")
        depth = np.asarray(depth_m, dtype=np.float64)
        if depth.shape != self.grid_shape or not (np.isfinite(depth) & (depth > 0)).all():
            raise ValueError(f"keyframe {frame_index}: depth must be finite, > 0 and of the grid "
                             f"shape {self.grid_shape}, got shape {depth.shape}")
        if keep is not None and np.shape(keep) != self.grid_shape:
            raise ValueError(f"keyframe {frame_index}: keep must be a {self.grid_shape} mask, "
                             f"got shape {np.shape(keep)}")
        kf.inv_depth = torch.as_tensor(1.0 / depth, dtype=torch.float64)
        kf.information = None  # the BA's information was on the depth this replaces
        if keep is not None:
            kf.keep = torch.tensor(np.asarray(keep, dtype=bool))  # a copy: the engine owns it

    def set_keyframe_estimates(self, frame_indices: list[int], cam_from_world: torch.Tensor,
                               inv_depth: torch.Tensor) -> None:
        """Replace the poses (N, 4, 4) and inverse depths (N, h, w) of held keyframes (the
        global BA's result); non-keyframes follow through their relative poses."""
        held = self._archive + self._window
        for k, frame_index in enumerate(frame_indices):
            kf = self._find(held, frame_index, "held")
            kf.cam_from_world = cam_from_world[k]
            kf.inv_depth = inv_depth[k]
        for kf in self._archive:
            self.keyframe_poses[kf.frame_index] = kf.cam_from_world.numpy()

    @staticmethod
    def _find(keyframes: list[_Keyframe], frame_index: int, where: str) -> _Keyframe:
        for kf in keyframes:
            if kf.frame_index == frame_index:
                return kf
        raise ValueError(f"frame {frame_index} is not a keyframe {where} "
                         f"(those are {[kf.frame_index for kf in keyframes]})")

    # ------------------------------------------------------------------ frames

    def track(self, frame_index: int, image: np.ndarray) -> None:
        grey = to_grey(image)[: self.height, : self.width]
        if self.lost_at is not None:
            self.frame_refs.append((-1, np.eye(4)))
            return
        n_before = len(self.frame_refs)
        try:
            self._track(frame_index, grey)
        except TrackingLost as exc:
            logger.info("tracking lost at frame %d: %s", frame_index, exc)
            self.lost_at = frame_index
            self.lost_reason = str(exc)
            del self.frame_refs[n_before:]  # the frame may have been added as a keyframe
            self.frame_refs.append((-1, np.eye(4)))

    def _track(self, frame_index: int, grey: np.ndarray) -> None:
        if not self._window:
            self._add_keyframe(frame_index, grey, torch.eye(4, dtype=torch.float64))
            return
        kf = self._window[-1]
        pose, (mean_flow, parallax, coverage), edge = self._track_against(kf, frame_index, grey)
        scale = self.threshold_scale
        is_keyframe = (parallax >= self.config.keyframe_min_parallax_px * scale
                       or mean_flow >= self.config.keyframe_min_flow_px * scale
                       or coverage < self.config.keyframe_below_coverage)
        initial = None
        if self._n_keyframes == 1 and self.config.two_view_init:
            # The second keyframe waits for parallax, not for the motion filter: while it
            # waits, frames are tracked against constant depth, which a classical flow
            # survives only for so long (at 2.4 grid px DIS lost kitti/90 before the start).
            is_keyframe = False
            if mean_flow >= self.config.two_view.min_parallax_px * self.config.grid_factor:
                initial = self._two_view(kf, frame_index, grey, pose)
                is_keyframe = initial is not None  # not enough baseline yet: a later frame
        if not is_keyframe:
            self._hold(frame_index, grey, edge)
            self._store_relative(frame_index, kf, pose)
            return
        if initial is not None:
            pose, first_inv_depth = initial
            kf.inv_depth = first_inv_depth
        self._add_keyframe(frame_index, grey, pose)
        self._optimise_new_keyframe()
        if initial is not None and self.config.promote_waited_frames:
            self._promote_waited_frames()

    def _track_against(self, kf: _Keyframe, frame_index: int, grey: np.ndarray,
                       start: torch.Tensor | None = None, after: _Keyframe | None = None,
                       measured: _Edge | None = None) -> tuple[torch.Tensor, tuple[float, float, float], _Edge]:
        """Pose-only BA of a new frame against keyframe ``kf`` (and the keyframe ``after``
        it, where that exists); returns the pose, the mean flow and parallax it induces on
        ``kf`` (:meth:`_induced_mean_flow`), the fraction of confident correspondences on
        the edge from ``kf``, and that edge (``measured``: that edge as already measured,
        not measured again)."""
        if start is None:
            start = self._predicted_pose()
        keyframes = [kf] if after is None else [kf, after]
        n = len(keyframes)
        poses = torch.stack([k.cam_from_world for k in keyframes] + [start])
        rho = torch.stack([k.inv_depth for k in keyframes] + [kf.inv_depth])  # the frame's: unused
        targets, weights = [], []
        for e, k in enumerate(keyframes):
            if e == 0 and measured is not None:
                edge = measured
            else:
                edge = self.measure_edge(grey_i=k.grey, grey_j=grey, poses=poses, rho=rho, ii=torch.tensor([e]),
                                         jj=torch.tensor([n]), edge_frames=(k.frame_index, frame_index))
            trackable = edge.weight * self._trackable_pixels(k)
            if e == 0:
                first = edge
                coverage = self._check_confident(edge.weight, "frame-to-keyframe edge")
                usable = trackable[:, 0]  # the motion filter's
            targets.append(edge.target)
            weights.append(trackable * self._depth_certainty(k, poses, rho, e, n))
        fixed = torch.tensor([True] * n + [False])
        result = bundle_adjust(poses, rho, self.intrinsics, torch.arange(n), torch.full((n,), n),
                               torch.stack(targets), torch.stack(weights), fixed,
                               self.config.pose_only_iterations, self.config.ba, update_depth=False)
        pose = result.cam_from_world[n]
        self._check_finite(pose, result.residual_px)
        self._last_pose = pose
        return pose, (*self._induced_mean_flow(kf, pose, usable), coverage), first

    def _depth_certainty(self, kf: _Keyframe, poses: torch.Tensor, rho: torch.Tensor, e: int, n: int) -> torch.Tensor:
        """(P, 1) in (0, 1]: 1 / (1 + |d proj / d rho|^2 / information) on the edge from keyframe
        ``kf`` (``e`` in ``poses``) to the frame (``n``), at the pose it starts from.

        The frame's residual on a pixel has the flow's own noise plus the keyframe's depth
        error carried by the parallax: a depth the BA knows to variance 1/information (in
        flow units) moves the pixel by |d proj / d rho|^2 / information more, so this is
        the ratio of the flow's variance to the sum. A fixed depth error is shared by every
        frame tracked against the keyframe: unweighted, it bent the frames between the
        first two keyframes of the synthetic TUM office (1 px noise) up to 29 mm away from
        keyframes 1.7 mm off; with the true depths there they were 1-5 mm off."""
        if not self.config.weigh_by_depth_information or kf.information is None:
            return torch.ones(self.grid_shape[0] * self.grid_shape[1], 1, dtype=torch.float64)
        rep = reproject(poses, rho, self.intrinsics, torch.tensor([e]), torch.tensor([n]), jacobians=True)
        moved = (rep.jac_rho[0] ** 2).sum(-1)
        return (1.0 / (1.0 + moved / kf.information.reshape(-1).clamp_min(1e-12)))[:, None]

    def _trackable_pixels(self, kf: _Keyframe) -> torch.Tensor:
        """(P, 1) float: 1 where ``kf``'s depth may place a new frame. Once the keyframe has
        edges in the window, only pixels some edge leaving it constrains count: the others
        keep their initial depth (a median fill, a propagated guess), and with exact flow
        those alone put 11 mm of error into frames tracked against the first keyframe of
        the synthetic TUM office, whose depths the next keyframes see only in part. Also
        0 where the depth source dropped a pixel (``keep``)."""
        usable = torch.ones(self.grid_shape[0] * self.grid_shape[1], dtype=torch.bool)
        outgoing = [e.weight[:, 0] > 0 for (i, _), e in self._edges.items() if i == kf.frame_index]
        if outgoing:
            usable = torch.stack(outgoing).any(0)
        if kf.keep is not None:
            usable &= kf.keep.reshape(-1)
        return usable.reshape(-1, 1).double()

    def _induced_mean_flow(self, kf: _Keyframe, pose: torch.Tensor, weight: torch.Tensor) -> tuple[float, float]:
        """Mean flow and mean parallax (working-resolution px) that the fitted ``pose``
        induces on ``kf``'s pixels: the motion filter's measures. The raw targets would
        count their outliers (one wrong match in ten, 15 px off, alone crosses an 8 px
        threshold); the robustly fitted pose does not. The parallax is the part of the
        flow the translation makes (the flow minus that of the same pixels at infinity):
        depth is measured by it, and keyframes spaced by a hand-held camera's rotation
        leave baselines so short that 1 px of flow noise biased every window's scale
        towards its newest keyframe (the synthetic TUM desk shrank 2.5 % per frame)."""
        poses = torch.stack([kf.cam_from_world, pose])
        ii, jj = torch.tensor([0]), torch.tensor([1])
        rep = reproject(poses, kf.inv_depth[None], self.intrinsics, ii, jj)
        at_infinity = reproject(poses, torch.zeros_like(kf.inv_depth)[None], self.intrinsics, ii, jj)
        grid = pixel_grid(*self.grid_shape).reshape(-1, 2)
        moved = torch.linalg.norm(rep.coords[0] - grid, dim=-1)
        parallax = torch.linalg.norm(rep.coords[0] - at_infinity.coords[0], dim=-1)
        w = weight * rep.valid[0] * at_infinity.valid[0]
        total = w.sum().clamp_min(1e-9)
        f = self.config.grid_factor
        return float((moved * w).sum() / total) * f, float((parallax * w).sum() / total) * f

    def _keyframe_poses_now(self) -> dict[int, np.ndarray]:
        """cam_from_world of every keyframe, those in the window as they stand now."""
        poses = dict(self.keyframe_poses)
        for kf in self._window:
            poses[kf.frame_index] = kf.cam_from_world.numpy()
        return poses

    def _predicted_pose(self) -> torch.Tensor:
        """The new frame's starting pose: the last frame's, moved once more by the last
        frame-to-frame motion (``constant_velocity``, both from the current estimates, so
        a keyframe's refinement carries over), or not moved (``identity``). A classical
        flow refines the motion this pose induces; started from no motion it must find
        the whole displacement itself, which fails at driving speeds."""
        last = self._last_pose.clone()
        if self.config.motion_model == "identity" or len(self.frame_refs) < 2:
            return last
        (kf_before, before), (kf_latest, latest) = self.frame_refs[-2:]
        if kf_before < 0 or kf_latest < 0:
            return last
        kf_poses = self._keyframe_poses_now()
        before = torch.as_tensor(before) @ torch.as_tensor(kf_poses[kf_before])
        latest = torch.as_tensor(latest) @ torch.as_tensor(kf_poses[kf_latest])
        return latest @ se3_inverse(before) @ latest

    def _store_relative(self, frame_index: int, kf: _Keyframe, cam_from_world: torch.Tensor) -> None:
        cam_from_kf = cam_from_world @ se3_inverse(kf.cam_from_world)
        self.frame_refs.append((kf.frame_index, cam_from_kf.numpy()))

    # ------------------------------------------------------------------ keyframes

    def _add_keyframe(self, frame_index: int, grey: np.ndarray, cam_from_world: torch.Tensor) -> None:
        kf = self._new_keyframe(frame_index, grey, cam_from_world, self._window[-1] if self._window else None)
        self._window.append(kf)
        self._n_keyframes += 1
        self.frame_refs.append((frame_index, np.eye(4)))
        self._last_pose = cam_from_world
        if len(self._window) > self.config.window:
            old = self._window.pop(0)
            self.keyframe_poses[old.frame_index] = old.cam_from_world.numpy()
            if self.config.keep_keyframes:
                self._archive.append(old)
            self._edges = {k: e for k, e in self._edges.items() if old.frame_index not in k}

    def _new_keyframe(self, frame_index: int, grey: np.ndarray, cam_from_world: torch.Tensor,
                      depth_from: _Keyframe | None) -> _Keyframe:
        """A keyframe at ``cam_from_world``, its inverse depths from the depth source, which is
        offered ``depth_from``'s depths carried into the new view (None: nothing to carry)."""
        previous = None if depth_from is None else self._propagated_inv_depth(depth_from, cam_from_world)
        rho0 = self.depth.initial_inv_depth(frame_index, grey, self.grid_shape, previous)
        return _Keyframe(frame_index, grey, cam_from_world, torch.as_tensor(rho0, dtype=torch.float64))

    def _propagated_inv_depth(self, kf: _Keyframe, cam_from_world: torch.Tensor) -> np.ndarray:
        """Keyframe ``kf``'s depths carried into a new keyframe at ``cam_from_world``: each
        grid pixel's point projected to the nearest grid pixel of the new view, the nearest
        point winning; (h, w) inverse depth, NaN where nothing lands."""
        poses = torch.stack([kf.cam_from_world, cam_from_world])
        rho = torch.stack([kf.inv_depth, kf.inv_depth])
        rep = reproject(poses, rho, self.intrinsics, torch.tensor([0]), torch.tensor([1]))
        h, w = self.grid_shape
        coords = rep.coords[0].numpy()
        # z' = rho_i Z_j, so the point's inverse depth in the new view is rho_i / z'.
        valid = rep.valid[0].numpy()
        inv_new = kf.inv_depth.reshape(-1).numpy() / np.where(valid, rep.z[0].numpy(), 1.0)
        u = np.rint(coords[:, 0]).astype(np.int64)
        v = np.rint(coords[:, 1]).astype(np.int64)
        keep = valid & (u >= 0) & (u < w) & (v >= 0) & (v < h)
        if kf.keep is not None:
            keep &= kf.keep.reshape(-1).numpy()
        out = np.full(h * w, -np.inf)
        np.maximum.at(out, v[keep] * w + u[keep], inv_new[keep])  # nearest point wins
        out[~np.isfinite(out)] = np.nan
        return out.reshape(h, w)

    def window_edges(self) -> list[tuple[int, int]]:
        """Index pairs (a, b) into the window, both directions, |a - b| <= edge_radius."""
        return list(window_pairs(len(self._window), self.config.edge_radius))

    def _optimise_new_keyframe(self) -> None:
        n_kf = self._n_keyframes
        warm = self.config.warmup_keyframes
        if n_kf < (2 if self.config.optimise_during_warmup else warm):
            return  # the initial graph is optimised once it has enough keyframes
        rounds = self.config.flow_rounds
        if n_kf == warm:
            rounds = max(rounds, self.config.warmup_iterations // self.config.ba_iterations)
        history: list[float] = []
        measure = True
        self.iterations_on_newest = 0
        for round_index in range(rounds):
            residual, change, decrease, depth_changed = self._flow_and_ba(
                refresh_all=(n_kf == warm and round_index == 0), measure=measure)
            history.append(residual)
            if (not measure and not depth_changed and decrease < self.config.ba_converged_rel
                    and self.iterations_on_newest >= getattr(self.depth, "last_hook_iteration", 1e9)):
                break  # frozen targets and a converged BA: the remaining rounds change nothing
            # A classical flow's answer stops changing once the induced flow is right, or
            # once it no longer depends on where it starts (real images: DIS's answer is
            # never exactly rigid, so the residual alone stays above the threshold).
            converged = min(residual, change) <= self.config.flow_converged_px * self.threshold_scale
            measure = depth_changed or (measure and not converged)
        self.residual_flow_px.append(history)
        newest = self._window[-1]
        self._last_pose = newest.cam_from_world
        if n_kf in (2, warm) or (n_kf > warm and self.config.fill_max_frames):
            # After the first BA the frames tracked against constant depth are fitted again,
            # so the next frame's constant-velocity start is not a velocity between a frame
            # at the old scale and a keyframe at the new one (which lost track on KITTI);
            # after the initial graph once more, against its depths; later, each new
            # keyframe's predecessors against it and the keyframe before them.
            self._refit_held_frames(forget=n_kf >= warm)
        self.depth.after_keyframe(self)

    def _two_view(self, first: _Keyframe, frame_index: int, grey: np.ndarray,
                  pose: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor] | None:
        """The second keyframe's pose from the essential matrix of its edge from the first,
        and the first keyframe's triangulated inverse depths (:mod:`.two_view`); None while
        the baseline is too short to tell the translation's direction (then the engine
        waits for a later frame instead of starting BA where it has wrong minima).

        The edge is measured again from each answer (``remeasure_rounds``): a classical
        flow refines the flow the start induces, and the first start (the frame tracked
        against constant depth) can be far off. On the synthetic TUM office with DIS the
        first answer was 2.6 degrees off in rotation and 54 in direction, while the same
        flow started from a better pose gives 0.07 and 1. Every round must pass the
        baseline test: a wrong rotation inflates the parallax it leaves (1.0 grid px
        where the refined answer shows 0.5), so only the last answer's judgement counts."""
        answer = (pose, first.inv_depth)
        for _ in range(1 + self.config.two_view.remeasure_rounds):
            answer = self._two_view_once(first, frame_index, grey, *answer)
            if answer is None:
                return None
        return answer

    def _two_view_once(self, first: _Keyframe, frame_index: int, grey: np.ndarray,
                       pose: torch.Tensor, rho_first: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor] | None:
        poses = torch.stack([first.cam_from_world, pose])
        rho = torch.stack([rho_first, rho_first])
        edge = self.measure_edge(first.grey, grey, poses, rho, torch.tensor([0]), torch.tensor([1]),
                                 (first.frame_index, frame_index))
        weight = edge.weight[:, 0].numpy()
        if first.keep is not None:
            weight = weight * first.keep.reshape(-1).numpy()
        grid = pixel_grid(*self.grid_shape).reshape(-1, 2).numpy()
        previous = (pose @ se3_inverse(first.cam_from_world)).numpy()  # a candidate model
        init = initialise_two_view(grid, edge.target.numpy(), weight, self._grid_intrinsics,
                                   first.inv_depth.reshape(-1).numpy(), self.config.two_view, previous)
        if init is None:
            logger.debug("two-view initialisation degenerate at frame %d; waiting", frame_index)
            return None
        triangulated = init.inv_depth
        fill = float(np.median(triangulated[np.isfinite(triangulated)]))
        rho0 = np.where(np.isfinite(triangulated), triangulated, fill).reshape(self.grid_shape)
        lo, hi = self.config.ba.min_inv_depth, self.config.ba.max_inv_depth
        second_pose = torch.as_tensor(init.cam_j_from_cam_i) @ first.cam_from_world
        return second_pose, torch.as_tensor(np.clip(rho0, lo, hi), dtype=torch.float64)

    def _promote_waited_frames(self) -> None:
        """After the start: frames held while it waited become keyframes between the two
        it chose, as many as the motion filter would have made from the mean flow the
        start induces (at most ``warmup_keyframes - 2``, evenly spaced), and the graph is
        optimised again. The start's two views alone see a scene the camera may have
        turned away from: on TUM fr1/rpy (a hand turning the camera) it waited 18 frames,
        and the frames between were fitted against two keyframes whose common view was
        a tenth of the image."""
        first, second = self._window
        scale = self.threshold_scale
        mean_flow, _ = self._induced_mean_flow(first, second.cam_from_world,
                                               torch.ones(self.grid_shape[0] * self.grid_shape[1], dtype=torch.float64))
        waited = [held for held in self._held_frames if self.frame_refs[held.position][0] == first.frame_index]
        count = min(int(mean_flow // (self.config.keyframe_min_flow_px * scale)),
                    self.config.warmup_keyframes - 2, len(waited))
        if count <= 0:
            return
        picks = [waited[round((k + 1) * (len(waited) + 1) / (count + 1)) - 1] for k in range(count)]
        at_position = {}
        for held in picks:
            _, cam_from_first = self.frame_refs[held.position]
            pose = torch.as_tensor(cam_from_first) @ first.cam_from_world
            at_position[held.position] = self._new_keyframe(held.frame_index, held.grey, pose, first)
        self._window = [first, *at_position.values(), second]
        self._n_keyframes += count
        self._edges = {}  # measured again from the new neighbours
        self._held_frames = [held for held in self._held_frames if held.position not in at_position]
        # Each frame hangs from the nearest keyframe before it.
        anchor = first
        for position, (kf_index, cam_from_kf) in enumerate(self.frame_refs):
            if position in at_position:
                anchor = at_position[position]
                self.frame_refs[position] = (anchor.frame_index, np.eye(4))
            elif kf_index == first.frame_index and anchor is not first:
                pose = torch.as_tensor(cam_from_kf) @ first.cam_from_world
                self.frame_refs[position] = (anchor.frame_index, (pose @ se3_inverse(anchor.cam_from_world)).numpy())
        self._optimise_new_keyframe()

    def _hold(self, frame_index: int, grey: np.ndarray, edge: _Edge) -> None:
        """Keep a non-keyframe's image to fit it again later (:attr:`_held_frames`), and,
        after the warm-up, its edge from its keyframe, which the fit reuses (its keyframe's
        depth has not been replaced since; during the warm-up it was tracked against
        constant depth, and a classical flow refines what that start induced)."""
        warming_up = self._n_keyframes < self.config.warmup_keyframes
        if not (warming_up or self.config.fill_max_frames):
            return
        self._held_frames.append(_HeldFrame(len(self.frame_refs), frame_index, grey, None if warming_up else edge))
        if not warming_up and len(self._held_frames) > self.config.fill_max_frames:
            # The oldest goes: it is the nearest to its own keyframe, where that one edge
            # constrains it best.
            self._held_frames.pop(0)

    def _refit_held_frames(self, forget: bool) -> None:
        """Pose-only BA again for the held non-keyframes, against their keyframe and, with
        ``fill_max_frames``, the keyframe after them, as both stand now; ``forget``: drop
        their images afterwards.

        One edge leaves a frame's pose weakly fixed: under 1 px of flow noise, rotation
        and sideways translation trade (the bas-relief ambiguity), and on the synthetic
        TUM office the frames between keyframes were 11 mm off where the keyframes were
        1.8 mm; the edge from the next keyframe, on the other side of the frame, constrains
        that same trade the other way."""
        place = {kf.frame_index: k for k, kf in enumerate(self._window)}
        previous: tuple[int, torch.Tensor] | None = None  # (keyframe, pose) of the last frame
        for position, frame_index, grey, edge in self._held_frames:
            kf_index, _ = self.frame_refs[position]
            k = place.get(kf_index)
            if k is None:
                continue
            kf = self._window[k]
            after = self._window[k + 1] if self.config.fill_max_frames and k + 1 < len(self._window) else None
            # Start as live tracking does, from the previous frame (or the keyframe): the
            # stored relative pose has the scale from before the warm-up BA, which moves it.
            start = previous[1] if previous is not None and previous[0] == kf_index else kf.cam_from_world
            pose, _, _ = self._track_against(kf, frame_index, grey, start=start.clone(), after=after, measured=edge)
            previous = (kf_index, pose)
            self.frame_refs[position] = (kf_index, (pose @ se3_inverse(kf.cam_from_world)).numpy())
        if forget:
            self._held_frames = []
        self._last_pose = self._window[-1].cam_from_world

    def _flow_and_ba(self, refresh_all: bool, measure: bool = True) -> tuple[float, float, float, bool]:
        """One round: (re)measure edges with the current induced flow, then BA.

        With ``measure`` False the edges keep their targets and only the BA runs. Returns
        the confidence-weighted mean residual flow |target - induced| (working-resolution
        pixels) on the newest keyframe's edges before this round's BA (the paper's Fig. 3),
        the largest mean change of those edges' targets since their previous measurement
        (inf where an edge is new or was not measured again), the BA's relative decrease
        of its robust cost over the round, and whether the depth source changed depths
        during the round.
        """
        pairs = self.window_edges()
        poses = torch.stack([kf.cam_from_world for kf in self._window])
        rho = torch.stack([kf.inv_depth for kf in self._window])
        newest = len(self._window) - 1
        residuals, changes = [], []
        for a, b in pairs:
            key = (self._window[a].frame_index, self._window[b].frame_index)
            fresh = refresh_all or self.config.refresh_old_edges or newest in (a, b)
            previous = self._edges.get(key)
            if previous is None or (measure and fresh):
                ii, jj = torch.tensor([a]), torch.tensor([b])
                self._edges[key] = self.measure_edge(self._window[a].grey, self._window[b].grey, poses, rho, ii, jj, key)
            if newest in (a, b):
                edge = self._edges[key]
                residuals.append(self._residual_flow(poses, rho, a, b, edge))
                changes.append(float("inf") if previous is None or edge is previous
                               else _mean_shift(previous, edge))
        newest_weights = [self._edges[(self._window[a].frame_index, self._window[b].frame_index)].weight
                          for a, b in pairs if newest in (a, b)]
        self._check_confident(torch.cat(newest_weights), "newest keyframe's edges")
        residual_flow = float(np.mean(residuals)) * self.config.grid_factor
        ii = torch.tensor([a for a, _ in pairs])
        jj = torch.tensor([b for _, b in pairs])
        keys = [(self._window[a].frame_index, self._window[b].frame_index) for a, b in pairs]
        target = torch.stack([self._edges[k].target for k in keys])
        # Gauge: the first pose fixes SE(3) during the initial graph; after it the two
        # oldest keyframes in the window are held, which also fixes the scale (a single
        # fixed pose leaves scale free in every later window, and it drifts).
        fixed = torch.zeros(len(self._window), dtype=torch.bool)
        fixed[: 1 if self._n_keyframes <= self.config.warmup_keyframes else 2] = True
        # Far residuals are cut on every edge but those leaving the newest keyframe, whose
        # depths start where propagation put them and must be free to move.
        cut_edges = (ii != newest) if self.config.cut_window_residuals else torch.zeros(len(pairs), dtype=torch.bool)
        depth_changed = False
        first_cost_share = 1.0  # the product of (1 - decrease) over the round's iterations
        for _ in range(self.config.ba_iterations):
            weight = torch.stack([self._edges[k].weight for k in keys]) * self._keep_mask()[ii]
            poses = torch.stack([kf.cam_from_world for kf in self._window])
            rho = torch.stack([kf.inv_depth for kf in self._window])
            confidence = self._keyframe_confidence(ii, weight)
            prior = self.depth.prior([kf.frame_index for kf in self._window], confidence)
            result = bundle_adjust(poses, rho, self.intrinsics, ii, jj, target, weight, fixed,
                                   1, self.config.ba, depth_prior=prior, cut_edges=cut_edges)
            self._check_finite(result.cam_from_world, result.residual_px)
            first_cost_share *= 1.0 - result.cost_decrease
            for k, kf in enumerate(self._window):
                kf.cam_from_world = result.cam_from_world[k]
                kf.inv_depth = result.inv_depth[k]
                kf.information = result.inv_depth_information[k]
            self.iterations_on_newest += 1
            depth_changed |= bool(self.depth.after_iteration(self, self.iterations_on_newest))
        return residual_flow, max(changes) * self.config.grid_factor, 1.0 - first_cost_share, depth_changed

    def _keep_mask(self) -> torch.Tensor:
        """(N, P, 1) float: 0 where a keyframe's pixel was dropped (RoMeO: low MVS confidence)."""
        p = self.grid_shape[0] * self.grid_shape[1]
        masks = [torch.ones(p, dtype=torch.float64) if kf.keep is None else kf.keep.reshape(-1).double()
                 for kf in self._window]
        return torch.stack(masks)[..., None]

    def _keyframe_confidence(self, ii: torch.Tensor, weight: torch.Tensor) -> torch.Tensor:
        """(N, h, w): each keyframe's mean flow confidence over its outgoing edges."""
        n, p = len(self._window), weight.shape[1]
        total = torch.zeros(n, p, dtype=torch.float64).index_add_(0, ii, weight[..., 0])
        count = torch.zeros(n, dtype=torch.float64).index_add_(0, ii, torch.ones(len(ii), dtype=torch.float64))
        return (total / count.clamp_min(1)[:, None]).reshape(n, *self.grid_shape)

    def _residual_flow(self, poses, rho, a: int, b: int, edge: _Edge) -> float:
        induced = reproject(poses, rho, self.intrinsics, torch.tensor([a]), torch.tensor([b])).coords[0]
        w = edge.weight[:, 0]
        return float((torch.linalg.norm(edge.target - induced, dim=-1) * w).sum() / w.sum().clamp_min(1e-9))

    # ------------------------------------------------------------------ measurement

    def measure_edge(self, grey_i, grey_j, poses, rho, ii, jj, edge_frames) -> _Edge:
        """Induced flow at full resolution -> flow model -> targets on the grid."""
        f = self.config.grid_factor
        induced_full, _ = self.induced_flow_full(poses, rho, ii, jj)
        target, conf = self.flow.predict_grid(grey_i, grey_j, induced_full, edge_frames, f)
        target_t = torch.as_tensor(target, dtype=torch.float64).reshape(-1, 2)
        conf_t = torch.as_tensor(conf, dtype=torch.float64).reshape(-1, 1).expand(-1, 2).contiguous()
        return _Edge(target_t, conf_t)

    def induced_flow_full(self, poses, rho, ii, jj) -> tuple[np.ndarray, np.ndarray]:
        """Edge ii[0] -> jj[0] projected with the current poses and inverse depths, upsampled
        from the grid to the working resolution: (H, W, 2) coordinates in j and the (H, W)
        mask of pixels in front of camera j."""
        f = self.config.grid_factor
        rep = reproject(poses, rho, self.intrinsics, ii, jj)
        induced = rep.coords[0].reshape(*self.grid_shape, 2)
        induced_full = cv2.resize(((induced + 0.5) * f - 0.5).numpy().astype(np.float32),
                                  (self.width, self.height), interpolation=cv2.INTER_LINEAR)
        in_front = cv2.resize(rep.valid[0].reshape(self.grid_shape).numpy().astype(np.uint8),
                              (self.width, self.height), interpolation=cv2.INTER_NEAREST).astype(bool)
        return induced_full, in_front

    def _check_confident(self, weight: torch.Tensor, what: str) -> float:
        """The fraction of confident correspondences; lost below min_confident_fraction."""
        threshold = self.flow.confident_above
        threshold = self.config.min_confidence if threshold is None else threshold
        fraction = float((weight[..., 0] > threshold).double().mean())
        if fraction < self.config.min_confident_fraction:
            raise TrackingLost(f"only {fraction:.1%} confident correspondences on the {what}")
        return fraction

    def _check_finite(self, poses: torch.Tensor, residual_px: float) -> None:
        if not torch.isfinite(poses).all() or float(poses[..., :3, 3].abs().max()) > 1e6:
            raise TrackingLost("bundle adjustment produced non-finite or runaway poses")
        if not np.isfinite(residual_px) or residual_px > self.config.max_residual_px:
            raise TrackingLost(f"bundle adjustment diverged (residual {residual_px:.2f} px on the grid)")

    def finish(self) -> None:
        """End of the stream. The held frames are fitted again against their keyframes as
        they stand: a sequence that ends before the initial graph is complete leaves
        frames tracked against depths (and a scale) that the later keyframes of the
        warm-up moved (80 frames of the synthetic TUM desk at 120x160 drifted 13 mm with
        exact flow), and the frames after the newest keyframe were tracked against its
        depth before its last BA."""
        if self._held_frames and self._n_keyframes >= 2 and self.lost_at is None:
            self._refit_held_frames(forget=True)

    # ------------------------------------------------------------------ output

    def trajectory(self) -> tuple[np.ndarray, np.ndarray]:
        """(N, 4, 4) world_from_cam for every frame tracked, and the (N,) valid mask."""
        final = self._keyframe_poses_now()
        poses, valid = [], []
        last = np.eye(4)
        for kf_index, cam_from_kf in self.frame_refs:
            if kf_index < 0:
                poses.append(last)
                valid.append(False)
                continue
            last = invert_se3(cam_from_kf @ final[kf_index])
            poses.append(last)
            valid.append(True)
        return np.stack(poses), np.asarray(valid, bool)

    def keyframe_depths(self) -> dict[int, np.ndarray]:
        """Depth maps (metres at the method's scale) of the keyframes still in the window
        (and of all earlier ones when they are archived, ``keep_keyframes``)."""
        return {kf.frame_index: (1.0 / kf.inv_depth).numpy().astype(np.float32)
                for kf in self._archive + self._window}


def _mean_shift(old: _Edge, new: _Edge) -> float:
    """Mean |new target - old target| (grid pixels) over pixels confident in both."""
    w = torch.minimum(old.weight[:, 0], new.weight[:, 0])
    shift = torch.linalg.norm(new.target - old.target, dim=-1)
    return float((shift * w).sum() / w.sum().clamp_min(1e-9))


def _view(kf: _Keyframe) -> KeyframeView:
    return KeyframeView(kf.frame_index, kf.grey, kf.cam_from_world.numpy(), kf.inv_depth.numpy(),
                        None if kf.keep is None else kf.keep.numpy())
