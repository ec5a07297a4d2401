"""Exact ray casting of a quad scene on the CPU: radiance, z-depth and surface id per pixel.

Each quad is rasterised only inside the pixel bounding box of its (near-plane clipped)
projection; inside it every pixel ray is intersected with the quad's plane in closed
form, so depth is exact to float64 rounding (no mesh, no depth-buffer quantisation).
Rays are ``d = K^-1 [u, v, 1]`` in the camera frame (OpenCV: x right, y down, z forward),
so the ray parameter at the hit *is* the z-depth. Pixel centres are at integer (u, v).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.datasets.synthetic.scene import Scene
from romeo_harness.datasets.synthetic.textures import build_atlas, sample_atlas

NEAR_M = 0.05  # nothing closer than this is drawn (the planner keeps >= 0.3 m clearance)
EDGE_EPS = 1e-9  # closes cracks between faces that share an edge


@dataclass(frozen=True)
class RenderOutput:
    """One noise-free view.

    Attributes:
        radiance: (H, W, 3) float32 linear colour in [0, 1] before exposure and noise.
        depth_m: (H, W) float64 z-depth in metres; 0 where the ray hits nothing (sky).
        surface: (H, W) int32 quad index; -1 for sky.
    """

    radiance: np.ndarray
    depth_m: np.ndarray
    surface: np.ndarray


def _clip_near(corners: np.ndarray, near: float) -> np.ndarray:
    """Clip a convex polygon (K, 3) in camera coordinates to z >= near (Sutherland-Hodgman)."""
    out = []
    for k in range(len(corners)):
        a, b = corners[k], corners[(k + 1) % len(corners)]
        a_in, b_in = a[2] >= near, b[2] >= near
        if a_in:
            out.append(a)
        if a_in != b_in:
            out.append(a + (near - a[2]) / (b[2] - a[2]) * (b - a))
    return np.array(out)


def _pixel_bbox(corners_cam: np.ndarray, camera: Camera) -> tuple[int, int, int, int] | None:
    """Inclusive pixel rows/cols (r0, r1, c0, c1) that can see the quad, or None."""
    z = corners_cam[:, 2]
    if np.all(z < NEAR_M):
        return None
    poly = corners_cam if np.all(z >= NEAR_M) else _clip_near(corners_cam, NEAR_M)
    u = camera.fx * poly[:, 0] / poly[:, 2] + camera.cx
    v = camera.fy * poly[:, 1] / poly[:, 2] + camera.cy
    c0, c1 = max(int(np.floor(u.min())) - 1, 0), min(int(np.ceil(u.max())) + 1, camera.width - 1)
    r0, r1 = max(int(np.floor(v.min())) - 1, 0), min(int(np.ceil(v.max())) + 1, camera.height - 1)
    if c0 > c1 or r0 > r1:
        return None
    return r0, r1, c0, c1


def cast(scene: Scene, world_from_cam: np.ndarray, camera: Camera) -> tuple[np.ndarray, ...]:
    """Nearest hit per pixel: (depth_m, surface, a, b), all (H, W); depth inf where none."""
    rot, centre = world_from_cam[:3, :3], world_from_cam[:3, 3]
    # Quads into the camera frame: x_cam = R^T (x_world - c), i.e. row-vector @ R.
    origin = (scene.origins_m - centre) @ rot
    edge_u = scene.edges_u_m @ rot
    edge_v = scene.edges_v_m @ rot
    normal = scene.normals @ rot
    offset = np.einsum("ij,ij->i", normal, origin)  # n . o: plane is n . x = offset
    front = offset < 0.0  # camera (origin) on the front side: one-sided faces
    h, w = camera.height, camera.width
    depth = np.full((h, w), np.inf)
    surface = np.full((h, w), -1, np.int32)
    coord_a = np.zeros((h, w))
    coord_b = np.zeros((h, w))
    xs_all = (np.arange(w) - camera.cx) / camera.fx
    ys_all = (np.arange(h) - camera.cy) / camera.fy
    for q in np.flatnonzero(front):
        o, u, v, n = origin[q], edge_u[q], edge_v[q], normal[q]
        bbox = _pixel_bbox(np.array([o, o + u, o + u + v, o + v]), camera)
        if bbox is None:
            continue
        r0, r1, c0, c1 = bbox
        xs, ys = xs_all[c0 : c1 + 1][None, :], ys_all[r0 : r1 + 1][:, None]
        denom = n[0] * xs + n[1] * ys + n[2]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = offset[q] / denom
        uu, vv = u @ u, v @ v
        a = (t * (u[0] * xs + u[1] * ys + u[2]) - o @ u) / uu
        b = (t * (v[0] * xs + v[1] * ys + v[2]) - o @ v) / vv
        view = depth[r0 : r1 + 1, c0 : c1 + 1]
        hit = ((t > NEAR_M) & (t < view) & (a >= -EDGE_EPS) & (a <= 1 + EDGE_EPS)
               & (b >= -EDGE_EPS) & (b <= 1 + EDGE_EPS))
        if not hit.any():
            continue
        view[hit] = t[hit]
        surface[r0 : r1 + 1, c0 : c1 + 1][hit] = q
        coord_a[r0 : r1 + 1, c0 : c1 + 1][hit] = a[hit]
        coord_b[r0 : r1 + 1, c0 : c1 + 1][hit] = b[hit]
    return depth, surface, coord_a, coord_b


def _rays(camera: Camera, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """(N, 3) camera-frame rays K^-1 [u, v, 1] of the given pixels."""
    x, y = (cols - camera.cx) / camera.fx, (rows - camera.cy) / camera.fy
    return np.stack([x, y, np.ones_like(x)], axis=1)


def _shade(scene: Scene, camera: Camera, world_from_cam: np.ndarray, depth: np.ndarray,
           surface: np.ndarray, coord_a: np.ndarray, coord_b: np.ndarray) -> np.ndarray:
    """Texture colour times face albedo where hit; sky gradient elsewhere."""
    h, w = depth.shape
    radiance = np.zeros((h * w, 3), np.float32)
    flat_surface = surface.ravel()
    hit = np.flatnonzero(flat_surface >= 0)
    rows, cols = np.divmod(hit, w)
    rays = _rays(camera, rows, cols)
    q = flat_surface[hit]
    len_u = np.linalg.norm(scene.edges_u_m, axis=1)
    len_v = np.linalg.norm(scene.edges_v_m, axis=1)
    s = coord_a.ravel()[hit] * len_u[q] / scene.tile_m[q] + scene.uv_offset[q, 0]
    t = coord_b.ravel()[hit] * len_v[q] / scene.tile_m[q] + scene.uv_offset[q, 1]
    # Mip level from the pixel footprint on the surface: range / f across the ray,
    # stretched by 1/cos(incidence) along it; the geometric mean of the two keeps
    # grazing ground sharp enough without aliasing.
    ray_len = np.linalg.norm(rays, axis=1)
    normal_cam = scene.normals[q] @ world_from_cam[:3, :3]
    cos_inc = np.clip(np.abs(np.einsum("ij,ij->i", normal_cam, rays)) / ray_len, 0.02, 1.0)
    footprint_m = depth.ravel()[hit] * ray_len / (0.5 * (camera.fx + camera.fy) * np.sqrt(cos_inc))
    atlas = build_atlas(tuple(texture.name for texture in scene.textures))
    lod = np.log2(np.maximum(footprint_m * atlas.size / scene.tile_m[q], 1e-6))
    colour = sample_atlas(atlas, scene.texture_index[q], s, t, lod)
    radiance[hit] = colour * scene.albedo[q]
    if scene.sky is not None:
        miss = np.flatnonzero(flat_surface < 0)
        if miss.size:
            rows, cols = np.divmod(miss, w)
            rays = _rays(camera, rows, cols) @ world_from_cam[:3, :3].T
            elevation = np.clip(rays[:, 2] / np.linalg.norm(rays, axis=1), 0.0, 1.0)[:, None]
            mix = np.sqrt(elevation).astype(np.float32)
            sky = scene.sky
            radiance[miss] = (1 - mix) * sky.horizon_rgb + mix * sky.zenith_rgb
    return radiance.reshape(h, w, 3)


def render(scene: Scene, world_from_cam: np.ndarray, camera: Camera) -> RenderOutput:
    """Render one pinhole view (``camera.dist`` must be None: the renderer is distortion-free).

    Args:
        scene: the scene.
        world_from_cam: (4, 4) camera pose, OpenCV camera axes.
        camera: intrinsics and image size.
    """
    if camera.dist is not None and np.any(camera.dist != 0):
        raise ValueError("the synthetic renderer is pinhole only; give a camera without distortion")
    depth, surface, coord_a, coord_b = cast(scene, world_from_cam, camera)
    radiance = _shade(scene, camera, world_from_cam, depth, surface, coord_a, coord_b)
    depth = np.where(np.isfinite(depth), depth, 0.0)
    return RenderOutput(radiance=radiance, depth_m=depth, surface=surface)


def render_depth(scene: Scene, world_from_cam: np.ndarray, camera: Camera) -> np.ndarray:
    """(H, W) float64 exact z-depth in metres, 0 = no surface (sky). Cheaper than ``render``."""
    depth = cast(scene, world_from_cam, camera)[0]
    return np.where(np.isfinite(depth), depth, 0.0)
