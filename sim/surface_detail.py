"""Procedural surface detail: what a fruit's skin, a wooden cube or a wicker basket looks
like, as a texture image plus the UV coordinates that wrap it round the body's mesh.

Pure numpy (no pybullet): :mod:`unimanip.sim.textures` turns the result into pybullet
shapes. Everything is deterministic: the random draws come from a generator seeded with
the object's name, never from global state.

Texture space
-------------
A texture is an (H, W, 3) uint8 image in *texture space*: column j is the azimuth
``az = 2 pi (j + 0.5) / W`` about the body's texture axis and row i the distance from
the *pole* -- the stem end, where a calyx or a stem sits -- as

* ``spherical`` projection (round fruit): the angle from the pole axis seen from the
  centre, ``theta = pi (i + 0.5) / H`` (row 0 is the pole, the last row the opposite
  pole);
* ``cylindrical`` projection (elongated fruit): the fraction of the length from the pole
  end, ``s = (i + 0.5) / H``, measured along the (possibly bent) centreline;
* ``box`` projection (cubes, baskets): each flat face takes the two coordinates across
  it, ``period_m`` metres per texture repeat (the image tiles seamlessly).

pybullet wants ``(u, 1 - v)`` (its v runs up the image: measured, v = 1 samples PNG row
0), which :class:`TexturedMesh` already holds.

Where the pole is (the resting pose of :mod:`unimanip.sim.shapes`: z up, long axis x):
a tomato's, apple's and orange's stem faces up (+z), towards a camera looking down; a
strawberry lies on its side with the tip towards -x (``tip_ratio`` < 1 makes -x the thin
end), so its calyx is at +x; a carrot's crown is its wide end (+x); an eggplant's stem
end is its thin end (-x, as the object table says); a pepper's and a mango's stem is at
the wide shoulders (+x). The axis of an elongated body is found from its mesh (the two
extreme vertices along x, the resting tilt included), and its centreline from a
quadratic fit, which follows the banana's bend.

Colours
-------
The spec's ``rgba`` may be colour-jittered (scene variation), so detail that is the same
tissue in another shade (mottling, speckles, ridges, grain, weave) is derived from the
base colour, while detail that is another tissue (a calyx's green, a stem's brown, a
strawberry's yellow achenes) has its own colour. Every generator keeps the base colour
dominant: detail covers well under a quarter of the surface, and shade-only variation
scales RGB (chromaticity unchanged, so colour-edge segmentation does not cut it).
Colours of real produce below are rough sRGB readings of ordinary photographs, chosen
by eye (tuned: on the wrist-camera renders of ``tests/sim/test_textures.py``).
"""

from __future__ import annotations

import logging
import math
import zlib
from dataclasses import dataclass
from typing import Callable, Literal

import numpy as np

from unimanip.sim.shapes import TriangleMesh

log = logging.getLogger(__name__)

Projection = Literal["spherical", "cylindrical", "box"]

TEXEL_M = 0.0005
"""Target texel size on the surface, metres: finer than the wrist camera's pixel
footprint (0.73 mm at 0.45 m for the D435 at 640x480), so every detail (the smallest,
a strawberry seed, is 1.4 mm across) spans several texels; finer costs generation time
(texels x noise waves) for nothing the camera resolves."""
MIN_TEXTURE_PX = 64
MAX_TEXTURE_PX = 512
"""Texture sides are clipped to this range, pixels (512 x 512 x 3 is 0.75 MB)."""

# Colours of real tissue (sRGB in [0, 1]; rough readings of photographs, by eye).
CALYX_GREEN = (0.24, 0.46, 0.12)
"""A fresh tomato's / strawberry's sepals."""
DARK_CALYX_GREEN = (0.20, 0.36, 0.12)
"""An eggplant's calyx (darker, slightly grey)."""
STEM_GREEN = (0.30, 0.48, 0.16)
"""A pepper's stalk, a carrot's cut leaf stems."""
STEM_BROWN = (0.36, 0.24, 0.12)
"""An apple's stalk, an orange's stem scar, a banana's tip."""
ACHENE_YELLOW = (0.92, 0.80, 0.36)
"""A ripe strawberry's seeds."""
BLOOM_WHITE = (0.80, 0.80, 0.86)
"""The waxy bloom on a grape (a bluish white haze)."""


# --------------------------------------------------------------------------- values


@dataclass(frozen=True)
class SurfaceFrame:
    """How a texture wraps a body (see the module docstring), body frame, metres.

    ``axis`` points from the centre to the pole (spherical) or along the centreline from
    the far end to the pole end (cylindrical); ``ref`` is the azimuth-0 direction,
    perpendicular to it; azimuth turns right-handed about ``axis``.
    """

    projection: Projection
    centre_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    ref: tuple[float, float, float] = (1.0, 0.0, 0.0)
    half_length_m: float = 0.0
    """Cylindrical: half the length along ``axis`` (the pole end at +half)."""
    bend: tuple[tuple[float, float, float], tuple[float, float, float]] = ((0.0,) * 3, (0.0,) * 3)
    """Cylindrical: centreline offset (ref, binormal) as ``c0 + c1 t + c2 t^2`` of the
    axial coordinate t, metres (the banana's bend)."""
    radius_m: float = 0.0
    """Mean radius of the body about the centre / centreline, metres."""
    period_m: float = 0.04
    """Box: metres per texture repeat."""


@dataclass(frozen=True, eq=False)
class TexturedMesh:
    """A visual mesh with per-corner UVs (unindexed: 3 vertices per triangle) and its
    texture. ``uvs`` are pybullet's (u, v), v pointing up the image."""

    vertices: np.ndarray
    """(N, 3) body frame, metres."""
    indices: np.ndarray
    """(N / 3, 3) triangle corners."""
    normals: np.ndarray
    """(N, 3) unit vertex normals (the source mesh's, so shading is unchanged)."""
    uvs: np.ndarray
    """(N, 2) texture coordinates; u may leave [0, 1] (the renderer wraps)."""
    image: np.ndarray
    """(H, W, 3) uint8 texture, row 0 at the pole."""
    kind: str
    """Which generator made it (``"tomato"``, ``"wood"``, ...)."""

    def __post_init__(self) -> None:
        for arr in (self.vertices, self.indices, self.normals, self.uvs, self.image):
            arr.setflags(write=False)


@dataclass(frozen=True)
class TexelGrid:
    """Per-texel surface quantities a generator paints from, all (H, W[, 3])."""

    pole: np.ndarray
    """Spherical: angle from the pole, radians; cylindrical: length fraction from the
    pole end in [0, 1]; box: the first face coordinate as a fraction of the repeat."""
    az: np.ndarray
    """Azimuth about the axis, radians in [0, 2 pi) (box: second coordinate x 2 pi)."""
    points_m: np.ndarray
    """(H, W, 3) the texel's point on a proxy surface (sphere / tube of the body's
    radius), metres: 3-D noise evaluated here is seamless across the wrap."""
    frame: SurfaceFrame
    length_m: float
    """Cylindrical: centreline length; spherical: pi x radius (pole to pole)."""


# --------------------------------------------------------------------------- frames


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _perp(axis: np.ndarray, hint=(0.0, 1.0, 0.0)) -> np.ndarray:
    """The unit vector nearest ``hint`` perpendicular to ``axis``."""
    h = np.asarray(hint, dtype=float)
    r = h - axis * (h @ axis)
    if np.linalg.norm(r) < 1e-6:
        r = np.eye(3)[int(np.argmin(np.abs(axis)))]
        r = r - axis * (r @ axis)
    return _unit(r)


def spherical_frame(mesh: TriangleMesh, pole: str) -> SurfaceFrame:
    """A spherical frame about the bounding-box centre; ``pole`` is ``"+z"`` (stem up)
    or ``"+x"`` / ``"-x"`` (the stem at that end of the long axis, resting tilt
    included)."""
    V = np.asarray(mesh.vertices, dtype=float)
    lo, hi = V.min(axis=0), V.max(axis=0)
    centre = (lo + hi) / 2
    if pole == "+z":
        axis = np.array([0.0, 0.0, 1.0])
    else:
        tip_lo, tip_hi = V[np.argmin(V[:, 0])], V[np.argmax(V[:, 0])]
        axis = _unit(tip_hi - tip_lo) * (1.0 if pole == "+x" else -1.0)
    ref = _perp(axis, (1.0, 0.0, 0.0) if pole == "+z" else (0.0, 1.0, 0.0))
    radius = float(np.mean(np.linalg.norm(V - centre, axis=1)))
    return SurfaceFrame("spherical", tuple(centre), tuple(axis), tuple(ref), radius_m=radius)


def cylindrical_frame(mesh: TriangleMesh, pole: str) -> SurfaceFrame:
    """A cylindrical frame along the long axis (the two extreme vertices in x), the pole
    end at ``pole`` (``"+x"`` or ``"-x"``), with a quadratic centreline fitted to the
    vertices (zero for a straight body, the bend for a banana)."""
    V = np.asarray(mesh.vertices, dtype=float)
    tip_lo, tip_hi = V[np.argmin(V[:, 0])], V[np.argmax(V[:, 0])]
    axis = _unit(tip_hi - tip_lo)
    if pole == "-x":
        axis = -axis
    centre = (tip_lo + tip_hi) / 2
    ref = _perp(axis, (0.0, 1.0, 0.0))
    bi = np.cross(axis, ref)
    d = V - centre
    t = d @ axis
    A = np.stack([np.ones_like(t), t, t * t], axis=1)
    coef = []
    for e in (ref, bi):
        c, *_ = np.linalg.lstsq(A, d @ e, rcond=None)
        coef.append(tuple(float(x) for x in c))
    frame = SurfaceFrame("cylindrical", tuple(centre), tuple(axis), tuple(ref),
                         half_length_m=float(np.linalg.norm(tip_hi - tip_lo) / 2),
                         bend=(coef[0], coef[1]))
    rad = np.linalg.norm(_radial(frame, V)[0], axis=1)
    return SurfaceFrame(**{**frame.__dict__, "radius_m": float(np.median(rad))})


def _radial(frame: SurfaceFrame, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(radial vectors (N, 3) from the centreline, axial coordinate t (N,)), metres."""
    axis, ref = np.asarray(frame.axis), np.asarray(frame.ref)
    bi = np.cross(axis, ref)
    d = P - np.asarray(frame.centre_m)
    t = d @ axis
    c_ref = np.polyval(frame.bend[0][::-1], t)
    c_bi = np.polyval(frame.bend[1][::-1], t)
    radial = d - np.outer(t, axis) - np.outer(c_ref, ref) - np.outer(c_bi, bi)
    return radial, t


# --------------------------------------------------------------------------- UVs


def surface_coords(frame: SurfaceFrame, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) in texture space (both in [0, 1]: u the azimuth fraction, v the row
    fraction from the pole) of points ``P`` (N, 3), body frame, metres."""
    P = np.asarray(P, dtype=float)
    axis, ref = np.asarray(frame.axis), np.asarray(frame.ref)
    bi = np.cross(axis, ref)
    if frame.projection == "spherical":
        d = P - np.asarray(frame.centre_m)
        n = np.linalg.norm(d, axis=1)
        cos_t = np.clip((d @ axis) / np.where(n > 0, n, 1.0), -1.0, 1.0)
        v = np.arccos(cos_t) / math.pi
        radial = d - np.outer(d @ axis, axis)
    else:
        radial, t = _radial(frame, P)
        v = np.clip((frame.half_length_m - t) / (2 * frame.half_length_m), 0.0, 1.0)
    az = np.arctan2(radial @ bi, radial @ ref)
    u = np.mod(az / (2 * math.pi), 1.0)
    return u, v


def _box_uv(frame: SurfaceFrame, P: np.ndarray, N: np.ndarray) -> np.ndarray:
    """Per-corner (u, v) of flat faces: the two coordinates across the face's normal
    axis, in texture repeats."""
    k = np.argmax(np.abs(N), axis=1)
    a = np.where(k == 0, 1, 0)
    b = np.where(k == 2, 1, 2)
    rows = np.arange(len(P))
    return np.stack([P[rows, a], P[rows, b]], axis=1) / frame.period_m


def unwrap(mesh: TriangleMesh, frame: SurfaceFrame) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray, np.ndarray]:
    """(vertices, indices, normals, uvs) of ``mesh`` with one vertex per triangle corner.

    Unindexed so each triangle can take its own branch of the azimuth: a triangle
    across the wrap (u near 1 at one corner, near 0 at another) has its u values moved
    by whole turns to within half a turn of its first corner (the renderer repeats the
    texture, so u outside [0, 1] samples the right texels). A corner on the axis (a
    loft's tip) has no azimuth; it takes the mean of the triangle's other two. Near the
    poles the generators paint detail that does not depend on azimuth, so the triangles
    around a pole show no seam either.
    """
    idx = np.asarray(mesh.indices).reshape(-1)
    V = np.asarray(mesh.vertices, dtype=float)[idx]
    N = np.asarray(mesh.normals, dtype=float)[idx]
    if frame.projection == "spherical":
        V, N = _refine_near_poles(V, N, frame)
    if frame.projection == "box":
        uv = _box_uv(frame, V, N)
    else:
        u, v = surface_coords(frame, V)
        u = u.reshape(-1, 3)
        u = u - np.round(u - u[:, :1])          # same branch as the first corner
        if frame.projection == "spherical":
            d = V - np.asarray(frame.centre_m)
            off = np.linalg.norm(d - np.outer(d @ np.asarray(frame.axis), frame.axis), axis=1)
        else:
            off = np.linalg.norm(_radial(frame, V)[0], axis=1)
        on_axis = (off < 1e-4 * max(frame.radius_m, 1e-3)).reshape(-1, 3)
        for k in range(3):
            others = [j for j in range(3) if j != k]
            sel = on_axis[:, k]
            u[sel, k] = u[sel][:, others].mean(axis=1)
        uv = np.stack([u.reshape(-1), v], axis=1)
    uvs = np.stack([uv[:, 0], 1.0 - uv[:, 1]], axis=1)     # pybullet's v runs up the image
    return V, np.arange(len(V), dtype=np.int64).reshape(-1, 3), N, uvs


POLE_REFINE_RAD = 0.5
"""Triangles with a corner within this angle of a spherical frame's pole are split."""
POLE_REFINE_LEVELS = 2
"""How often: each level halves their edges. A loft's rings sit 15-22 degrees apart
and none need pass through a spherical frame's pole (a tomato's is +z, across the loft
axis), so without this the corners nearest the pole are ~13 degrees off it and a stalk
painted within 9 degrees would never be sampled; two levels bring them within ~3."""


def _refine_near_poles(V: np.ndarray, N: np.ndarray, frame: SurfaceFrame,
                       levels: int = POLE_REFINE_LEVELS) -> tuple[np.ndarray, np.ndarray]:
    """Split the (unindexed) triangles near either pole into four, ``levels`` times.

    New corners are edge midpoints on the flat triangles, so the surface (and its
    silhouette) is exactly what it was; their normals are the normalised means.
    """
    axis, centre = np.asarray(frame.axis), np.asarray(frame.centre_m)
    for _ in range(levels):
        T, TN = V.reshape(-1, 3, 3), N.reshape(-1, 3, 3)
        d = T - centre
        cos_t = np.abs((d @ axis) / np.maximum(np.linalg.norm(d, axis=2), 1e-12))
        near = (cos_t > math.cos(POLE_REFINE_RAD)).any(axis=1)
        if not near.any():
            break
        a, b, c = (T[near, k] for k in range(3))
        na, nb, nc = (TN[near, k] for k in range(3))
        ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
        nab, nbc, nca = (_unit_rows(na + nb), _unit_rows(nb + nc), _unit_rows(nc + na))
        split = np.stack([np.stack(x, axis=1) for x in
                          ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))], axis=1)
        split_n = np.stack([np.stack(x, axis=1) for x in
                            ((na, nab, nca), (nab, nb, nbc), (nca, nbc, nc), (nab, nbc, nca))],
                           axis=1)
        V = np.concatenate([T[~near], split.reshape(-1, 3, 3)]).reshape(-1, 3)
        N = np.concatenate([TN[~near], split_n.reshape(-1, 3, 3)]).reshape(-1, 3)
    return V, N


def _unit_rows(a: np.ndarray) -> np.ndarray:
    return a / np.maximum(np.linalg.norm(a, axis=1, keepdims=True), 1e-12)


# --------------------------------------------------------------------------- texel grids


def texel_grid(frame: SurfaceFrame, height: int, width: int) -> TexelGrid:
    """The surface quantities at every texel centre of an (height, width) texture."""
    j = (np.arange(width) + 0.5) / width
    i = (np.arange(height) + 0.5) / height
    az = np.broadcast_to(2 * math.pi * j[None, :], (height, width))
    axis, ref = np.asarray(frame.axis), np.asarray(frame.ref)
    bi = np.cross(axis, ref)
    radial_dir = np.cos(az)[..., None] * ref + np.sin(az)[..., None] * bi
    if frame.projection == "spherical":
        pole = np.broadcast_to(math.pi * i[:, None], (height, width))
        d = np.cos(pole)[..., None] * axis + np.sin(pole)[..., None] * radial_dir
        pts = np.asarray(frame.centre_m) + frame.radius_m * d
        length = math.pi * frame.radius_m
    elif frame.projection == "cylindrical":
        pole = np.broadcast_to(i[:, None], (height, width))
        t = frame.half_length_m * (1.0 - 2.0 * pole)
        pts = (np.asarray(frame.centre_m) + t[..., None] * axis
               + frame.radius_m * radial_dir)
        length = 2 * frame.half_length_m
    else:
        pole = np.broadcast_to(i[:, None], (height, width))
        pts = np.stack([az / (2 * math.pi) * frame.period_m, pole * frame.period_m,
                        np.zeros_like(az)], axis=-1)
        length = frame.period_m
    return TexelGrid(np.ascontiguousarray(pole), np.ascontiguousarray(az), pts, frame, length)


def texture_size(frame: SurfaceFrame) -> tuple[int, int]:
    """(height, width) of a texture with texels of about :data:`TEXEL_M` on the body."""
    if frame.projection == "box":
        w = h = frame.period_m / TEXEL_M
    else:
        w = 2 * math.pi * frame.radius_m / TEXEL_M
        h = (math.pi * frame.radius_m if frame.projection == "spherical"
             else 2 * frame.half_length_m) / TEXEL_M
    clip = lambda x: int(np.clip(round(x / 8) * 8, MIN_TEXTURE_PX, MAX_TEXTURE_PX))  # noqa: E731
    return clip(h), clip(w)


# --------------------------------------------------------------------------- primitives


def wave_noise(points_m: np.ndarray, rng: np.random.Generator, scale_m: float,
               waves: int = 16) -> np.ndarray:
    """Smooth noise over 3-D points (..., 3): a sum of plane waves of random direction
    and wavelength about ``scale_m``, normalised to unit standard deviation. Seamless
    on any surface (it is a function of 3-D position, not of texture coordinates)."""
    dirs = rng.standard_normal((waves, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    k = 2 * math.pi / scale_m * rng.uniform(0.7, 1.4, waves)
    phase = rng.uniform(0.0, 2 * math.pi, waves)
    # float32: half the time of float64, and ample for a few per cent of brightness.
    arg = points_m.astype(np.float32) @ (dirs * k[:, None]).T.astype(np.float32)
    arg += phase.astype(np.float32)
    np.sin(arg, out=arg)
    return arg.sum(axis=-1, dtype=np.float32) / np.float32(math.sqrt(waves / 2.0))


def periodic_noise(height: int, width: int, rng: np.random.Generator, cycles: float,
                   waves: int = 16) -> np.ndarray:
    """Smooth 2-D noise that tiles an (height, width) image seamlessly: plane waves with
    whole numbers of cycles across it, about ``cycles`` each way; unit std."""
    y = np.arange(height)[:, None] / height
    x = np.arange(width)[None, :] / width
    out = np.zeros((height, width))
    for _ in range(waves):
        a = 2 * math.pi * rng.uniform(0.0, 2 * math.pi)
        r = cycles * rng.uniform(0.6, 1.5)
        kx, ky = round(r * math.cos(a)), round(r * math.sin(a))
        if kx == 0 and ky == 0:
            kx = 1
        out += np.sin(2 * math.pi * (kx * x + ky * y) + rng.uniform(0.0, 2 * math.pi))
    return out / math.sqrt(waves / 2.0)


def smooth_step(x: np.ndarray, edge0: float, edge1: float) -> np.ndarray:
    """0 below ``edge0``, 1 above ``edge1``, a smooth ramp between."""
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def spots(points_m: np.ndarray, centres_m: np.ndarray, radius_m: float,
          soft_m: float) -> np.ndarray:
    """(H, W) coverage in [0, 1] of round spots of ``radius_m`` (soft edge ``soft_m``)
    at 3-D ``centres_m`` (K, 3), evaluated at the texels' proxy points."""
    if len(centres_m) == 0:
        return np.zeros(points_m.shape[:-1])
    from scipy.spatial import cKDTree

    # Only the nearest spot within reach matters: the bound makes most queries stop at
    # once (infinite distance = no spot near, coverage 0).
    dist, _ = cKDTree(centres_m).query(points_m.reshape(-1, 3),
                                       distance_upper_bound=radius_m + soft_m)
    cover = 1.0 - smooth_step(np.minimum(dist, 1.0), radius_m - soft_m, radius_m + soft_m)
    return cover.reshape(points_m.shape[:-1])


def surface_samples(grid: TexelGrid, rng: np.random.Generator, spacing_m: float,
                    keep: np.ndarray | None = None) -> np.ndarray:
    """3-D points spread over the proxy surface about ``spacing_m`` apart (a jittered
    pick of texels, thinned so no two are closer than 0.7 x spacing), only where
    ``keep`` (H, W bool) allows; (K, 3) metres."""
    pts = grid.points_m.reshape(-1, 3)
    ok = np.ones(len(pts), bool) if keep is None else keep.reshape(-1)
    # Texel areas differ across the map (a sphere's rows shrink towards the poles), so
    # draw texels with probability ~ their surface area.
    if grid.frame.projection == "spherical":
        w = np.sin(grid.pole).reshape(-1)
    else:
        w = np.ones(len(pts))
    kept = np.where(ok, w, 0.0)
    if kept.sum() <= 0:
        return np.zeros((0, 3))
    area = (4 * math.pi * grid.frame.radius_m ** 2 if grid.frame.projection == "spherical"
            else 2 * math.pi * grid.frame.radius_m * grid.length_m)
    allowed_m2 = area * kept.sum() / w.sum()
    n = max(1, int(3 * allowed_m2 / spacing_m ** 2))   # 3x oversampled, then thinned
    w = kept
    cand = pts[rng.choice(len(pts), size=n, p=w / w.sum())]
    from scipy.spatial import cKDTree

    chosen: list[int] = []
    tree = cKDTree(cand)
    taken = np.zeros(len(cand), bool)
    for k in range(len(cand)):
        if taken[k]:
            continue
        chosen.append(k)
        taken[tree.query_ball_point(cand[k], 0.7 * spacing_m)] = True
    return cand[chosen]


def _mix(a: np.ndarray, colour, t: np.ndarray) -> np.ndarray:
    """Blend image ``a`` (H, W, 3) towards ``colour`` (3,) or image by weight ``t`` (H, W)."""
    return a + (np.asarray(colour, dtype=float) - a) * t[..., None]


def _shade(a: np.ndarray, factor: np.ndarray) -> np.ndarray:
    """Scale brightness by ``factor`` (H, W): chromaticity is unchanged."""
    return a * factor[..., None]


def _lobes(az: np.ndarray, count: int, phase: float, sharpness: float) -> np.ndarray:
    """(H, W) in [0, 1]: 1 on ``count`` lobes round the axis (sepals), 0 between."""
    return np.abs(np.cos(count * (az - phase) / 2.0)) ** sharpness


# --------------------------------------------------------------------------- generators

Painter = Callable[[TexelGrid, np.ndarray, np.random.Generator], np.ndarray]


def _paint_tomato(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """A green star-shaped calyx at the stem pole (five or six narrow sepals round a
    core) and a faint blotchy variation in the red."""
    img = _shade(np.broadcast_to(base, g.pole.shape + (3,)).copy(),
                 1.0 + 0.035 * wave_noise(g.points_m, rng, 0.012))
    # Lighter, more orange "shoulders" round the calyx, fading out by 50 degrees.
    img = _mix(img, np.clip(base * (1.08, 1.5, 1.3), 0, 1), 0.25 * (1 - smooth_step(g.pole, 0.3, 0.9)))
    n = int(rng.integers(5, 7))
    core, reach = math.radians(17.0), math.radians(float(rng.uniform(36.0, 42.0)))
    edge = core + (reach - core) * _lobes(g.az, n, rng.uniform(0, 2 * math.pi), 6.0)
    calyx = 1.0 - smooth_step(g.pole - edge, -0.015, 0.015)
    green = _shade(np.broadcast_to(CALYX_GREEN, g.pole.shape + (3,)),
                   1.0 + 0.06 * wave_noise(g.points_m, rng, 0.004))
    return img + (green - img) * calyx[..., None]


def _paint_strawberry(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """Yellow achenes (seeds) dotted over the red, and green sepals (the calyx) fanning
    from the wide end (the pole, +x) over the shoulder."""
    img = _shade(np.broadcast_to(base, g.pole.shape + (3,)).copy(),
                 1.0 + 0.04 * wave_noise(g.points_m, rng, 0.008))
    n = int(rng.integers(8, 11))
    core, reach = math.radians(24.0), math.radians(float(rng.uniform(46.0, 54.0)))
    edge = core + (reach - core) * _lobes(g.az, n, rng.uniform(0, 2 * math.pi), 4.0)
    calyx = 1.0 - smooth_step(g.pole - edge, -0.02, 0.02)
    # Seeds ~3.5 mm apart (a real strawberry's achenes are 2-4 mm apart), 0.7 mm across
    # radius -- a little larger than life so the 0.7 mm camera pixels catch them.
    seeds = surface_samples(g, rng, 0.0035, keep=g.pole > reach + 0.05)
    seed = spots(g.points_m, seeds, 0.0007, 0.0002)
    img = _mix(img, ACHENE_YELLOW, 0.9 * seed)
    green = _shade(np.broadcast_to(CALYX_GREEN, g.pole.shape + (3,)),
                   1.0 + 0.08 * wave_noise(g.points_m, rng, 0.003))
    return img + (green - img) * calyx[..., None]


def _paint_apple(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """A small brown stalk in a darker stem cavity at the top, light lenticels (pale
    speckles) and a slight gradient: redder and darker at the top, lighter towards the
    bottom, with soft streaks."""
    streak = wave_noise(g.points_m * (1.0, 1.0, 0.25), rng, 0.010)
    img = _shade(np.broadcast_to(base, g.pole.shape + (3,)).copy(),
                 1.0 + 0.05 * streak - 0.08 * (1 - smooth_step(g.pole, 0.0, 0.6)))
    img = _mix(img, np.clip(base * (1.12, 2.6, 1.6), 0, 1), 0.22 * smooth_step(g.pole, 1.4, 3.0))
    dots = surface_samples(g, rng, 0.0045, keep=g.pole > 0.35)
    lent = spots(g.points_m, dots, 0.00045, 0.00015)
    img = _mix(img, np.clip(base * 1.25 + 0.18, 0, 1), 0.55 * lent)
    stalk = 1.0 - smooth_step(g.pole, math.radians(6.0), math.radians(9.0))
    return _mix(img, STEM_BROWN, stalk)


def _paint_orange(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """Dimpled peel (fine lighter and darker mottling: the oil glands, ~1.5 mm) and a
    small stem scar at the top."""
    pores = wave_noise(g.points_m, rng, 0.0018, waves=24)
    img = _shade(np.broadcast_to(base, g.pole.shape + (3,)).copy(),
                 1.0 + 0.05 * np.tanh(pores) + 0.03 * wave_noise(g.points_m, rng, 0.015))
    scar = 1.0 - smooth_step(g.pole, math.radians(6.0), math.radians(9.0))
    ring = (1.0 - smooth_step(g.pole, math.radians(9.0), math.radians(13.0))) - scar
    img = _shade(img, 1.0 - 0.12 * ring)
    return _mix(img, (0.42, 0.38, 0.14), scar)


def _paint_grape(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """Bloom: a patchy whitish-blue haze over the purple (at most a third of the way to
    white), and the pedicel's small brown scar at the stem end."""
    haze = 0.10 + 0.08 * np.tanh(wave_noise(g.points_m, rng, 0.008))
    img = _mix(np.broadcast_to(base, g.pole.shape + (3,)).copy(), BLOOM_WHITE, haze)
    scar = 1.0 - smooth_step(g.pole, math.radians(8.0), math.radians(11.0))
    return _mix(img, STEM_BROWN, scar)


def _paint_banana(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """Brown tips at both ends, fading into the yellow over a few millimetres (the stalk
    end, the pole, longer and greener), faint darker lines along the five ridges and a
    few brown freckles."""
    L = g.length_m
    s = g.pole * L                                  # metres from the stalk end
    ridges = _lobes(g.az, 5, rng.uniform(0, 2 * math.pi), 40.0)
    img = _shade(np.broadcast_to(base, g.pole.shape + (3,)).copy(),
                 1.0 - 0.06 * ridges + 0.02 * wave_noise(g.points_m, rng, 0.02))
    stalk = 1.0 - smooth_step(s, 0.007, 0.016)
    blossom = smooth_step(s, L - 0.010, L - 0.004)
    img = _mix(img, (0.45, 0.40, 0.16), stalk)
    img = _mix(img, STEM_BROWN, blossom)
    dots = surface_samples(g, rng, 0.012, keep=(s > 0.02) & (s < L - 0.02))
    freckle = spots(g.points_m, dots, 0.0006, 0.0003)
    return _mix(img, np.clip(base * (0.62, 0.50, 0.40), 0, 1), 0.7 * freckle)


def _paint_carrot(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """Fine darker rings (short arcs of the root's growth lines) along the length and a
    green stub of cut leaf stems on the crown (the wide end, the pole)."""
    L = g.length_m
    s = g.pole * L
    img = np.broadcast_to(base, g.pole.shape + (3,)).copy()
    shade = np.ones(g.pole.shape)
    for _ in range(int(L / 0.006)):
        at = rng.uniform(0.008, L - 0.004)
        arc = rng.uniform(0.3, 0.7) * 2 * math.pi
        a0 = rng.uniform(0, 2 * math.pi)
        on_arc = np.mod(g.az - a0, 2 * math.pi) < arc
        shade -= 0.10 * on_arc * (1.0 - smooth_step(np.abs(s - at), 0.0002, 0.0007))
    img = _shade(img, shade)
    stub = 1.0 - smooth_step(s, 0.003, 0.006)
    return _mix(img, STEM_GREEN, stub)


def _paint_eggplant(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """A green calyx at the stem end (the pole, the thin end at -x): a cap with pointed
    sepals reaching down the body; a faint sheen variation on the purple."""
    L = g.length_m
    s = g.pole * L
    img = _shade(np.broadcast_to(base, g.pole.shape + (3,)).copy(),
                 1.0 + 0.04 * wave_noise(g.points_m, rng, 0.02))
    n = int(rng.integers(4, 6))
    cap, reach = 0.010, float(rng.uniform(0.020, 0.026))
    edge = cap + (reach - cap) * _lobes(g.az, n, rng.uniform(0, 2 * math.pi), 3.0)
    calyx = 1.0 - smooth_step(s - edge, -0.0008, 0.0008)
    return _mix(img, DARK_CALYX_GREEN, calyx)


def _paint_pepper(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """A green stalk in the middle of the shoulders (the pole, the wide end; a spherical
    map, because the squarish loft's end is a broad face a length fraction would cover
    whole) with a darker ring round it, and a faint sheen variation on the lobes."""
    img = _shade(np.broadcast_to(base, g.pole.shape + (3,)).copy(),
                 1.0 + 0.03 * wave_noise(g.points_m, rng, 0.015))
    ring = 1.0 - smooth_step(g.pole, math.radians(9.0), math.radians(14.0))
    img = _shade(img, 1.0 - 0.15 * ring)
    stalk = 1.0 - smooth_step(g.pole, math.radians(6.0), math.radians(8.0))
    return _mix(img, STEM_GREEN, stalk)


def _paint_mango(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """A red blush on one side fading into the yellow, and a green tinge round the stem
    end (the pole, the wide end)."""
    L = g.length_m
    s = g.pole * L
    a0 = float(rng.uniform(0, 2 * math.pi))
    side = 0.5 * (1 + np.cos(g.az - a0))          # 1 on the blush side
    blush = (0.45 * smooth_step(side, 0.55, 1.0) * smooth_step(s, 0.15 * L, 0.55 * L)
             * (0.8 + 0.2 * np.tanh(wave_noise(g.points_m, rng, 0.012))))
    img = _mix(np.broadcast_to(base, g.pole.shape + (3,)).copy(), (0.86, 0.26, 0.12), blush)
    green = 0.5 * (1 - smooth_step(s, 0.004, 0.018))
    img = _mix(img, (0.50, 0.60, 0.16), green)
    stalk = 1.0 - smooth_step(s, 0.0015, 0.0025)
    return _mix(img, STEM_BROWN, stalk)


def _paint_carambola(g: TexelGrid, base: np.ndarray, rng, points: int = 5,
                     phase: float = 0.0) -> np.ndarray:
    """Lighter, slightly greener edges along the ridges (``points`` of them, the first
    at azimuth ``phase``), a faint darker groove line in each valley and small brown
    spots at the stem and blossom ends."""
    on_ridge = (0.5 * (1 + np.cos(points * (g.az - phase)))) ** 14
    in_valley = (0.5 * (1 - np.cos(points * (g.az - phase)))) ** 30
    img = np.broadcast_to(base, g.pole.shape + (3,)).copy()
    img = _mix(img, np.clip(base * (1.02, 1.10, 1.0) + (0.03, 0.05, 0.12), 0, 1), 0.6 * on_ridge)
    img = _shade(img, 1.0 - 0.10 * in_valley + 0.02 * wave_noise(g.points_m, rng, 0.01))
    ends = 1.0 - smooth_step(np.minimum(g.pole, 1.0 - g.pole) * g.length_m, 0.002, 0.004)
    return _mix(img, np.clip(base * (0.65, 0.6, 0.4), 0, 1), ends)


def _paint_cucumber(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """Pale stripes running from the blossom end (fading out along the length) and pale
    wart speckles."""
    stripes = _lobes(g.az, 10, rng.uniform(0, 2 * math.pi), 6.0)
    fade = 1.0 - smooth_step(g.pole, 0.45, 0.9)
    pale = np.clip(base * (1.5, 1.35, 1.4) + (0.06, 0.05, 0.03), 0, 1)
    img = _mix(np.broadcast_to(base, g.pole.shape + (3,)).copy(), pale, 0.45 * stripes * fade)
    dots = surface_samples(g, rng, 0.006)
    warts = spots(g.points_m, dots, 0.0006, 0.0002)
    img = _mix(img, pale, 0.6 * warts)
    return _shade(img, 1.0 + 0.03 * wave_noise(g.points_m, rng, 0.02))


def _paint_wood(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """Wood grain (tiling): stretched, warped bands of slightly darker late wood.
    Brightness only, so the colour stays uniform."""
    return _shade(np.broadcast_to(base, g.pole.shape + (3,)).copy(),
                  wood_grain(g.pole.shape, rng, contrast=0.05))


def _paint_weave(g: TexelGrid, base: np.ndarray, rng) -> np.ndarray:
    """A wicker weave (tiling): strands 1/8 of the repeat wide passing over and under,
    each strand rounded (darker at its edges) and the gaps dark. Brightness only."""
    h, w = g.pole.shape
    y = np.arange(h)[:, None] / h * 8
    x = np.arange(w)[None, :] / w * 8
    over = ((np.floor(x) + np.floor(y)) % 2).astype(bool)
    across = np.abs(np.sin(math.pi * np.where(over, y, x)))     # rounded strand profile
    along = np.abs(np.sin(math.pi * np.where(over, x, y)))
    factor = 0.80 + 0.22 * across ** 0.5 - 0.06 * (1 - along) ** 4
    factor += 0.03 * periodic_noise(h, w, rng, 6)
    return _shade(np.broadcast_to(base, (h, w, 3)).copy(), factor)


def wood_grain(shape: tuple[int, int], rng: np.random.Generator,
               contrast: float = 0.05) -> np.ndarray:
    """(H, W) brightness factors about 1 (mean 1): grain running along the columns,
    tiling seamlessly; ``contrast`` is the amplitude of the late-wood bands."""
    h, w = shape
    warp = periodic_noise(h, w, rng, 2.0)
    x = np.arange(w)[None, :] / w
    rings = int(rng.integers(9, 15))
    bands = np.sin(2 * math.pi * (rings * x + 0.35 * warp)) ** 8
    fine = periodic_noise(h, w, rng, 24.0)
    f = 1.0 - contrast * bands + 0.3 * contrast * fine
    return f / f.mean()


@dataclass(frozen=True)
class DetailKind:
    """How one kind of object is textured."""

    name: str
    projection: Projection
    pole: str
    """``"+z"``, ``"+x"`` or ``"-x"`` (see the module docstring); box: unused."""
    paint: Painter


KINDS: dict[str, DetailKind] = {
    "tomato": DetailKind("tomato", "spherical", "+z", _paint_tomato),
    "strawberry": DetailKind("strawberry", "spherical", "+x", _paint_strawberry),
    "apple": DetailKind("apple", "spherical", "+z", _paint_apple),
    "orange": DetailKind("orange", "spherical", "+z", _paint_orange),
    "grape": DetailKind("grape", "spherical", "+x", _paint_grape),
    "banana": DetailKind("banana", "cylindrical", "+x", _paint_banana),
    "carrot": DetailKind("carrot", "cylindrical", "+x", _paint_carrot),
    "eggplant": DetailKind("eggplant", "cylindrical", "-x", _paint_eggplant),
    "pepper": DetailKind("pepper", "spherical", "+x", _paint_pepper),
    "mango": DetailKind("mango", "cylindrical", "+x", _paint_mango),
    "carambola": DetailKind("carambola", "cylindrical", "+x", _paint_carambola),
    "cucumber": DetailKind("cucumber", "cylindrical", "-x", _paint_cucumber),
    "wood": DetailKind("wood", "box", "", _paint_wood),
    "wicker": DetailKind("wicker", "box", "", _paint_weave),
}
"""Generators by kind. Fruit and vegetables are keyed by category; ``wood`` and
``wicker`` by material for box-built objects (cubes, baskets)."""


def detail_kind(category: str, shape: str, material: str) -> DetailKind | None:
    """The generator for an object, or None (it keeps its flat colour)."""
    if category in KINDS and shape in ("sphere", "ellipsoid", "elongated"):
        return KINDS[category]
    if shape == "box" and material == "wood":
        return KINDS["wood"]
    if shape == "basket" and material == "wicker":
        return KINDS["wicker"]
    return None


def seed_for(name: str) -> int:
    """The generator seed of an object, from its name (stable across processes)."""
    return zlib.crc32(name.encode("utf-8"))


def _ridge_phase(mesh: TriangleMesh, frame: SurfaceFrame, points: int) -> float:
    """Azimuth (radians) of a ridge of a ridged loft, fitted to its vertices: the phase
    of the k-th circular harmonic of the radius."""
    u, _ = surface_coords(frame, np.asarray(mesh.vertices))
    r = np.linalg.norm(_radial(frame, np.asarray(mesh.vertices))[0], axis=1)
    z = np.sum((r - r.mean()) * np.exp(1j * points * 2 * math.pi * u))
    return float(np.angle(z) / points)


def textured_mesh(mesh: TriangleMesh, kind: DetailKind, base_rgb, extents_m, name: str,
                  star_points: int = 0) -> TexturedMesh:
    """Unwrap ``mesh`` and paint ``kind``'s texture for it.

    ``base_rgb`` is the object's colour (3,) in [0, 1]; ``extents_m`` its size (sets the
    box projection's repeat); ``name`` seeds the draws; ``star_points`` the ridges of a
    ridged loft (carambola).
    """
    if kind.projection == "spherical":
        frame = spherical_frame(mesh, kind.pole)
    elif kind.projection == "cylindrical":
        frame = cylindrical_frame(mesh, kind.pole)
    else:
        frame = SurfaceFrame("box", period_m=float(min(extents_m)))
    V, I, N, uvs = unwrap(mesh, frame)
    h, w = texture_size(frame)
    grid = texel_grid(frame, h, w)
    rng = np.random.default_rng([seed_for(name), zlib.crc32(kind.name.encode())])
    base = np.clip(np.asarray(base_rgb, dtype=float)[:3], 0.0, 1.0)
    if kind.name == "carambola" and star_points > 0:
        img = _paint_carambola(grid, base, rng, star_points, _ridge_phase(mesh, frame, star_points))
    else:
        img = kind.paint(grid, base, rng)
    image = np.round(np.clip(img, 0.0, 1.0) * 255).astype(np.uint8)
    log.debug("texture %s (%s): %dx%d, %d triangles", name, kind.name, w, h, len(I))
    return TexturedMesh(V, I, N, uvs, image, kind.name)


def table_texture(base_rgb, rng: np.random.Generator, size_px: int = 256) -> np.ndarray:
    """(H, W, 3) uint8: a subtle wood-grain / laminate pattern round ``base_rgb``.

    ``base_rgb`` is 0-255 (3,) (or 0-1 floats); brightness varies by a few per cent in
    grain bands and fine noise, chromaticity stays that of the base, and the mean colour
    is the base (within rounding, away from clipping).
    """
    b = np.asarray(base_rgb, dtype=float)[:3]
    if b.max() > 1.0:
        b = b / 255.0
    f = wood_grain((size_px, size_px), rng, contrast=0.04)
    img = np.clip(b[None, None, :] * f[..., None], 0.0, 1.0)
    return np.round(img * 255).astype(np.uint8)
