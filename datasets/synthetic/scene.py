"""Analytic scenes: textured quads (room walls, furniture, facades, ground) plus free space.

World frame: right-handed, z up, metres. Every surface is a one-sided parallelogram
``origin + a * edge_u + b * edge_v`` (a, b in [0, 1]) whose front side faces
``edge_u x edge_v``; boxes are six (or five) such faces. Scenes also carry what the
motion planner needs to keep the camera out of the geometry (``FreeSpace``, ``Street``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from romeo_harness.datasets.synthetic.textures import Texture, load_texture

WALL_PHOTOS = ("astronaut", "coffee", "rocket", "cat", "chelsea", "motorcycle", "hubble_deep_field",
               "immunohistochemistry", "coins", "text", "page")
FLOOR_PHOTOS = ("gravel", "grass", "brick")
CEILING_PHOTOS = ("moon", "camera", "page")
FACADE_PHOTOS = ("brick", "astronaut", "coffee", "rocket", "cat", "chelsea", "motorcycle",
                 "hubble_deep_field", "immunohistochemistry", "camera", "text", "coins")


@dataclass(frozen=True)
class Box:
    """An oriented box.

    Attributes:
        centre_m: (3,) centre in the world.
        rotation: (3, 3) world_from_box rotation; box axes are its columns.
        half_m: (3,) half extents along the box axes.
    """

    centre_m: np.ndarray
    rotation: np.ndarray
    half_m: np.ndarray

    def signed_distance_m(self, points_m: np.ndarray) -> np.ndarray:
        """(N,) distance of (N, 3) points to the box surface; negative inside."""
        local = np.abs((points_m - self.centre_m) @ self.rotation) - self.half_m
        outside = np.linalg.norm(np.maximum(local, 0.0), axis=1)
        inside = np.minimum(local.max(axis=1), 0.0)
        return outside + inside


def yaw_rotation(yaw_rad: float) -> np.ndarray:
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Sky:
    """Smooth gradient by elevation; sky pixels get depth 0 (= invalid, at infinity)."""

    horizon_rgb: np.ndarray
    zenith_rgb: np.ndarray


@dataclass(frozen=True)
class FreeSpace:
    """Where the camera may be: inside ``room`` (if set) and outside every obstacle."""

    room: Box | None
    obstacles: tuple[Box, ...]

    def clearance_m(self, points_m: np.ndarray) -> np.ndarray:
        """(N,) distance from each point to the nearest wall or obstacle (negative = inside one)."""
        out = np.full(points_m.shape[0], np.inf)
        if self.room is not None:
            out = np.minimum(out, -self.room.signed_distance_m(points_m))
        for box in self.obstacles:
            out = np.minimum(out, box.signed_distance_m(points_m))
        return out


@dataclass(frozen=True)
class Street:
    """Road centreline as smooth functions of arc length s (metres)."""

    s_min_m: float
    s_max_m: float
    half_width_m: float
    _x: CubicSpline = field(repr=False)
    _y: CubicSpline = field(repr=False)
    _heading: CubicSpline = field(repr=False)

    def point_m(self, s_m: np.ndarray) -> np.ndarray:
        """(N, 2) centreline positions."""
        return np.stack([self._x(s_m), self._y(s_m)], axis=-1)

    def heading_rad(self, s_m: np.ndarray) -> np.ndarray:
        return self._heading(s_m)

    def curvature(self, s_m: np.ndarray) -> np.ndarray:
        return self._heading(s_m, 1)


@dataclass(frozen=True)
class Scene:
    """Render data (one row per quad) and planning data.

    Attributes:
        origins_m, edges_u_m, edges_v_m: (M, 3) parallelogram corner and edges, world frame.
        normals: (M, 3) unit front-side normals (edge_u x edge_v, normalised).
        texture_index: (M,) index into ``textures``.
        tile_m: (M,) metres per texture tile along both edges.
        uv_offset: (M, 2) tile-coordinate offset, so faces sharing a photo differ.
        albedo: (M, 3) float32 colour tint times constant per-face shading.
    """

    origins_m: np.ndarray
    edges_u_m: np.ndarray
    edges_v_m: np.ndarray
    normals: np.ndarray
    texture_index: np.ndarray
    tile_m: np.ndarray
    uv_offset: np.ndarray
    albedo: np.ndarray
    textures: tuple[Texture, ...]
    sky: Sky | None
    free_space: FreeSpace
    street: Street | None = None

    def __len__(self) -> int:
        return int(self.origins_m.shape[0])


class SceneBuilder:
    """Accumulates quads; faces get constant Lambert shading from one distant light."""

    def __init__(self, light_dir: np.ndarray, ambient: float = 0.55, diffuse: float = 0.45) -> None:
        self._rows: list[tuple] = []
        self._texture_names: list[str] = []
        self._light = np.asarray(light_dir, float) / np.linalg.norm(light_dir)
        self._ambient, self._diffuse = ambient, diffuse
        self.obstacles: list[Box] = []

    def _texture(self, name: str) -> int:
        if name not in self._texture_names:
            self._texture_names.append(name)
        return self._texture_names.index(name)

    def add_quad(self, origin, edge_u, edge_v, photo: str, tile_m: float, tint, uv_offset) -> None:
        """One parallelogram; its front side faces edge_u x edge_v."""
        as_array = [np.asarray(x, float) for x in (origin, edge_u, edge_v, uv_offset, tint)]
        origin, edge_u, edge_v, uv_offset, tint = as_array
        row = (origin, edge_u, edge_v, self._texture(photo), float(tile_m), uv_offset, tint)
        self._rows.append(row)

    def add_box(
        self,
        box: Box,
        photo: str,
        tile_m: float,
        tint,
        rng: np.random.Generator,
        inward: bool = False,
        skip: tuple[str, ...] = (),
        photos: dict[str, str] | None = None,
    ) -> None:
        """Add a box's faces ('+x', '-x', ..., '-z'), front sides out (or in, for a room).

        Outward boxes become obstacles for the motion planner.
        """
        for axis in range(3):
            i, j = (axis + 1) % 3, (axis + 2) % 3
            for sign in (1.0, -1.0):
                face = ("+" if sign > 0 else "-") + "xyz"[axis]
                if face in skip:
                    continue
                centre = box.centre_m + sign * box.half_m[axis] * box.rotation[:, axis]
                u = 2.0 * box.half_m[i] * box.rotation[:, i]
                v = 2.0 * box.half_m[j] * box.rotation[:, j]
                if (sign < 0) != inward:  # u x v points along +axis: swap to face the other way
                    u, v = v, u
                face_photo = (photos or {}).get(face, photo)
                self.add_quad(centre - 0.5 * u - 0.5 * v, u, v, face_photo, tile_m, tint,
                              rng.uniform(0.0, 2.0, size=2))
        if not inward:
            self.obstacles.append(box)

    def build(self, sky: Sky | None, room: Box | None, street: Street | None = None) -> Scene:
        origins, us, vs, tex, tile, offs, tints = (np.array(col) for col in zip(*self._rows))
        normals = np.cross(us, vs)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        shade = self._ambient + self._diffuse * np.clip(normals @ self._light, 0.0, None)
        arrays = {
            "origins_m": origins,
            "edges_u_m": us,
            "edges_v_m": vs,
            "normals": normals,
            "texture_index": tex.astype(np.int64),
            "tile_m": tile,
            "uv_offset": offs,
            "albedo": (tints * shade[:, None]).astype(np.float32),
        }
        for value in arrays.values():
            value.setflags(write=False)
        textures = tuple(load_texture(name) for name in self._texture_names)
        free_space = FreeSpace(room, tuple(self.obstacles))
        return Scene(**arrays, textures=textures, sky=sky, free_space=free_space, street=street)


def _pastel(rng: np.random.Generator, lo: float = 0.6) -> np.ndarray:
    return rng.uniform(lo, 1.0, size=3)


# --------------------------------------------------------------------------- indoor

# Half extents (x, y, z) ranges in metres of each furniture kind.
FURNITURE_HALF_M = {
    "cabinet": ((0.3, 0.8), (0.2, 0.3), (0.5, 1.0)),
    "table": ((0.5, 0.8), (0.3, 0.45), (0.36, 0.4)),
}


def _furniture_half_m(rng: np.random.Generator, kind: str) -> np.ndarray:
    if kind == "crate":
        return np.full(3, rng.uniform(0.15, 0.3))
    return np.array([rng.uniform(*bounds) for bounds in FURNITURE_HALF_M[kind]])


def indoor_room(rng: np.random.Generator, size_m=(6.0, 5.0, 2.8), n_furniture: int = 6,
                clear_radius_m: float = 1.4) -> Scene:
    """A closed room (floor at z = 0, centred on the z axis) with boxes as tables and cabinets.

    No furniture enters the disc of ``clear_radius_m`` around the centre, so the motion
    planner always has room to move there.
    """
    size = np.asarray(size_m, float)
    b = SceneBuilder(light_dir=np.array([0.3, -0.2, 1.0]), ambient=0.6, diffuse=0.4)
    room = Box(np.array([0.0, 0.0, size[2] / 2]), np.eye(3), size / 2)
    walls = rng.choice(WALL_PHOTOS, size=4, replace=False)
    photos = {"+x": walls[0], "-x": walls[1], "+y": walls[2], "-y": walls[3],
              "-z": str(rng.choice(FLOOR_PHOTOS)), "+z": str(rng.choice(CEILING_PHOTOS))}
    b.add_box(room, photo=walls[0], tile_m=rng.uniform(1.2, 2.0), tint=_pastel(rng, 0.75),
              rng=rng, inward=True, photos=photos)
    placed: list[tuple[np.ndarray, float]] = []  # (centre xy, footprint radius)
    for _ in range(n_furniture):
        for _attempt in range(60):
            kind = str(rng.choice(["cabinet", "table", "crate"], p=[0.35, 0.4, 0.25]))
            half = _furniture_half_m(rng, kind)
            yaw = rng.uniform(-0.4, 0.4) + rng.integers(0, 4) * np.pi / 2
            radius = float(np.hypot(half[0], half[1]))
            limit = size[:2] / 2 - radius - 0.02
            xy = rng.uniform(-limit, limit)
            if kind == "cabinet":  # push against a wall
                axis = int(rng.integers(0, 2))
                xy[axis] = np.sign(xy[axis] or 1.0) * limit[axis]
            if np.linalg.norm(xy) - radius < clear_radius_m:
                continue
            if any(np.linalg.norm(xy - other) < radius + r + 0.1 for other, r in placed):
                continue
            placed.append((xy, radius))
            box = Box(np.array([xy[0], xy[1], half[2]]), yaw_rotation(yaw), half)
            b.add_box(box, photo=str(rng.choice(WALL_PHOTOS)), tile_m=rng.uniform(0.5, 1.0),
                      tint=_pastel(rng, 0.5), rng=rng, skip=("-z",))
            break
    return b.build(sky=None, room=room)


# --------------------------------------------------------------------------- outdoor


@dataclass(frozen=True)
class StreetStyle:
    """How a street looks: road width, building setbacks and heights, roadside clutter."""

    half_width_m: float = 6.0
    setback_m: tuple[float, float] = (0.5, 5.0)
    height_m: tuple[float, float] = (8.0, 26.0)
    depth_m: tuple[float, float] = (8.0, 15.0)
    frontage_m: tuple[float, float] = (8.0, 22.0)
    gap_probability: float = 0.25
    max_curvature: float = 1.0 / 150.0
    parked_cars: bool = True


STREET_STYLES = {
    "city": StreetStyle(),
    "suburb": StreetStyle(half_width_m=6.5, setback_m=(3.0, 12.0), height_m=(4.0, 9.0),
                          gap_probability=0.45, max_curvature=1.0 / 250.0),
    "campus": StreetStyle(half_width_m=7.0, setback_m=(0.3, 3.0), height_m=(10.0, 24.0),
                          frontage_m=(12.0, 30.0), gap_probability=0.1,
                          max_curvature=1.0 / 200.0, parked_cars=False),
}


def _centreline(rng: np.random.Generator, s_min: float, s_max: float, max_curvature: float,
                half_width_m: float) -> Street:
    """Heading is the integral of a smooth random curvature, zero at s = 0; spline-smooth."""
    s = np.arange(s_min, s_max + 2.0, 2.0)
    wavelengths = rng.uniform(120.0, 400.0, size=3)
    phases = rng.uniform(0, 2 * np.pi, size=3)
    weights = rng.uniform(0.3, 1.0, size=3)
    weights *= max_curvature / weights.sum()  # |curvature| <= max_curvature
    waves = np.sin(2 * np.pi * s[None] / wavelengths[:, None] + phases[:, None])
    kappa = (weights[:, None] * waves).sum(axis=0)
    heading = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(s))])
    heading -= np.interp(0.0, s, heading)
    step = np.diff(s)
    mid_heading = 0.5 * (heading[1:] + heading[:-1])
    x = np.concatenate([[0.0], np.cumsum(np.cos(mid_heading) * step)])
    y = np.concatenate([[0.0], np.cumsum(np.sin(mid_heading) * step)])
    x -= np.interp(0.0, s, x)
    y -= np.interp(0.0, s, y)
    return Street(float(s[0]), float(s[-1]), half_width_m, CubicSpline(s, x), CubicSpline(s, y),
                  CubicSpline(s, heading))


def _roadside_box(street: Street, s_mid: float, lateral_m: float, half: np.ndarray) -> Box:
    """A box standing on the ground, aligned with the road at arc length s_mid."""
    xy = street.point_m(np.array([s_mid]))[0]
    yaw = float(street.heading_rad(np.array([s_mid]))[0])
    normal = np.array([-np.sin(yaw), np.cos(yaw)])
    centre = np.array([*(xy + lateral_m * normal), half[2]])
    return Box(centre, yaw_rotation(yaw), half)


def _add_buildings(b: SceneBuilder, rng, street: Street, st: StreetStyle, side: float) -> None:
    s = street.s_min_m
    while s < street.s_max_m:
        frontage = rng.uniform(*st.frontage_m)
        half = np.array([frontage / 2, rng.uniform(*st.depth_m) / 2, rng.uniform(*st.height_m) / 2])
        lateral = side * (st.half_width_m + rng.uniform(*st.setback_m) + half[1])
        box = _roadside_box(street, s + frontage / 2, lateral, half)
        b.add_box(box, photo=str(rng.choice(FACADE_PHOTOS)), tile_m=rng.uniform(3.0, 6.0),
                  tint=_pastel(rng), rng=rng, skip=("-z",))
        gap = rng.uniform(3.0, 12.0) if rng.random() < st.gap_probability else rng.uniform(0, 1.5)
        s += frontage + gap


def _add_kerbside(b: SceneBuilder, rng, street: Street, st: StreetStyle, side: float) -> None:
    """Poles near the kerb (thin, close: strong parallax) and parked cars."""
    s = street.s_min_m + rng.uniform(0, 20)
    while s < street.s_max_m:
        half = np.array([0.12, 0.12, rng.uniform(2.0, 3.0)])
        pole = _roadside_box(street, s, side * (st.half_width_m - 0.4), half)
        b.add_box(pole, photo="camera", tile_m=1.0, tint=[0.6, 0.6, 0.62], rng=rng, skip=("-z",))
        s += rng.uniform(18.0, 40.0)
    if not st.parked_cars:
        return
    for slot in np.arange(street.s_min_m, street.s_max_m, 8.0):
        if rng.random() < 0.35:
            half = np.array([2.1, 0.9, 0.72])
            lateral = side * (st.half_width_m - 1.3)
            car = _roadside_box(street, slot + rng.uniform(0, 2), lateral, half)
            b.add_box(car, photo=str(rng.choice(["coins", "gravel", "camera"])), tile_m=1.2,
                      tint=_pastel(rng, 0.2), rng=rng, skip=("-z",))


def _add_centre_dashes(b: SceneBuilder, street: Street) -> None:
    for s in np.arange(street.s_min_m, street.s_max_m, 9.0):
        xy = street.point_m(np.array([s]))[0]
        yaw = float(street.heading_rad(np.array([s]))[0])
        along = 3.0 * np.array([np.cos(yaw), np.sin(yaw), 0.0])
        across = 0.15 * np.array([-np.sin(yaw), np.cos(yaw), 0.0])
        b.add_quad(np.array([*xy, 0.003]) - 0.5 * across, along, across, photo="page",
                   tile_m=1.0, tint=[0.95, 0.95, 0.9], uv_offset=[0.0, 0.0])


def street_scene(rng: np.random.Generator, length_m: float, style: str = "city") -> Scene:
    """A curved street from s = -60 m to ``length_m`` + 200 m: ground, facades, poles, cars.

    The sky is a gradient at infinity (depth 0 = invalid in depth maps). The camera path
    belongs inside |lateral| < half_width - 2 m, where nothing is placed.
    """
    st = STREET_STYLES[style]
    street = _centreline(rng, -60.0, length_m + 200.0, st.max_curvature, st.half_width_m)
    light = np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.8, 1.6)])
    b = SceneBuilder(light_dir=light)
    centre = np.array([*street.point_m(np.array([length_m / 2]))[0], 0.0])
    ground = 3000.0
    b.add_quad(centre + np.array([-ground, -ground, 0.0]), [2 * ground, 0, 0], [0, 2 * ground, 0],
               photo="gravel", tile_m=2.5, tint=[0.55, 0.55, 0.57], uv_offset=[0.0, 0.0])
    for side in (-1.0, 1.0):
        _add_buildings(b, rng, street, st, side)
        _add_kerbside(b, rng, street, st, side)
    _add_centre_dashes(b, street)
    sky = Sky(horizon_rgb=np.array([0.82, 0.85, 0.9]) * rng.uniform(0.9, 1.05),
              zenith_rgb=np.array([0.35, 0.52, 0.82]) * rng.uniform(0.85, 1.1))
    return b.build(sky=sky, room=None, street=street)
