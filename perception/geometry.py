"""3-D geometry from one RGB-D frame: back-projection, the table plane, object boxes.

Frames and units (shared with ``unimanip.embodiment`` and ``unimanip.motion``):

- F_b, the robot base frame: metres, z up. The table top is (close to) the plane z = 0,
  but nothing here assumes it: :func:`fit_table_plane` measures it.
- The camera *optical* frame F_c: z forward along the optical axis, x right in the
  image, y down. ``Observation.base_T_camera`` maps F_c to F_b.
- Pixel ``(u, v)`` is column ``u`` (0 at the left), row ``v`` (0 at the top), centres at
  integer coordinates. The depth image holds z in F_c (metres along the optical axis,
  not the ray length); 0 means "no value". A pixel with depth ``d`` is the point
  ``p_c = d K^-1 [u, v, 1]`` in F_c and ``p_b = base_T_camera @ p_c`` in F_b.

A single wrist view sees an object's top and the sides facing the camera, never its
bottom. So an object's vertical extent runs from what it rests on (the table, a plate's
floor, the cube under it: ``support_z_m``) up to its highest point, and its centre is
the middle of that interval, not the median of the visible points (which sit near the
top). Horizontal extents come from the visible points, which do cover the object's
footprint when the camera looks down.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from unimanip.embodiment import Observation
from unimanip.motion.occupancy import backproject
from unimanip.perception.types import ObjectGeometry

__all__ = [
    "EXTENT_PERCENTILES",
    "GRASP_MIN_HEIGHT_M",
    "MAD_K",
    "TablePlane",
    "fit_table_plane",
    "masked_points",
    "object_geometry",
    "points_image",
    "table_plane",
]

MAD_K = 3.5
"""A point is a horizontal outlier when its distance from the median xy exceeds the
median distance by more than ``MAD_K`` robust standard deviations (1.4826 MAD)."""
EXTENT_PERCENTILES = (2.0, 98.0)
"""Percentiles of the points along an axis that bound an object (robust min / max)."""
TOP_PERCENTILE = 99.0
"""Percentile of the inliers' z read as the object's top (one flying pixel cannot move it)."""
GRASP_MIN_HEIGHT_M = 0.015
"""The grasp point is never lower than this above the support (finger tips clear it)."""
_MIN_MAD_M = 0.001
"""Floor on the MAD scale so a tight cluster does not reject its own points, metres."""
MAX_STAT_POINTS = 8192
"""Robust statistics (medians, percentiles, PCA) use at most this many points, taken at
an even stride; a 640x480 frame's plate has ~40,000."""
MIN_OUTLINE_POINTS = 8
"""Fewest outline points :func:`object_geometry` takes its horizontal box from."""
ISOTROPIC_RATIO = 1.5
"""When the larger PCA variance of the footprint is under this times the smaller one the
PCA direction is ill-defined (a cube's square, a disc): the axes then come from the
smallest robust bounding rectangle instead."""


# --------------------------------------------------------------------------- back-projection


def _check_frame(depth: np.ndarray, K: np.ndarray, base_T_camera: np.ndarray) -> None:
    if depth.ndim != 2:
        raise ValueError(f"depth must be an (H, W) array, got shape {depth.shape}")
    if np.shape(K) != (3, 3):
        raise ValueError(f"K must be 3x3, got shape {np.shape(K)}")
    if np.shape(base_T_camera) != (4, 4):
        raise ValueError(f"base_T_camera must be 4x4, got shape {np.shape(base_T_camera)}")


def points_image(depth_m: np.ndarray, K: np.ndarray, base_T_camera: np.ndarray) -> np.ndarray:
    """(H, W, 3) float32: the F_b point of every pixel, metres (meaningless where depth is 0).

    Pixel ``(u, v)`` with depth ``d`` maps to ``base_T_camera @ (d K^-1 [u, v, 1])``.
    float32 keeps it fast; its 0.1 micrometre resolution at 1 m is ample.
    """
    depth_m = np.asarray(depth_m)
    _check_frame(depth_m, K, base_T_camera)
    h, w = depth_m.shape
    T = np.asarray(base_T_camera, dtype=float)
    # Base-frame ray of pixel (u, v): R K^-1 [u, v, 1] = u a + v b + c.
    M = (T[:3, :3] @ np.linalg.inv(np.asarray(K, dtype=float))).astype(np.float32)
    t = T[:3, 3].astype(np.float32)
    u = np.arange(w, dtype=np.float32)
    v = np.arange(h, dtype=np.float32)
    d = depth_m.astype(np.float32, copy=False)
    out = np.empty((h, w, 3), dtype=np.float32)
    for c in range(3):
        ray = (M[c, 0] * u)[None, :] + (M[c, 1] * v + M[c, 2])[:, None]
        np.multiply(ray, d, out=out[..., c])
        out[..., c] += t[c]
    return out


def masked_points(obs: Observation, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """F_b points (N, 3) float64 metres and their colours (N, 3) uint8 under ``mask``.

    Only pixels of ``mask`` (H, W) bool with a valid depth (> 0) give points; row ``n``
    is the ``n``-th such pixel in row-major order (the same order for both arrays).
    """
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != obs.depth.shape:
        raise ValueError(f"mask has shape {mask.shape}; the frame is {obs.depth.shape}")
    sel = mask & (obs.depth > 0)
    pts = backproject(obs.depth, obs.intrinsics.K, obs.base_T_camera, sel)
    return np.ascontiguousarray(pts), obs.rgb[sel]


# --------------------------------------------------------------------------- table plane


@dataclass(frozen=True)
class TablePlane:
    """A plane ``{p in F_b : normal . p = offset_m}`` with ``normal`` unit and pointing up."""

    normal: np.ndarray
    """(3,) unit normal in F_b, ``normal[2] > 0``."""
    offset_m: float
    """Signed distance of the plane from the F_b origin along ``normal``, metres."""
    inlier_fraction: float = 1.0
    """Share of the fitted points within the inlier threshold (dimensionless)."""
    sigma_m: float = 0.0
    """Robust spread of the inliers about the plane (1.4826 MAD), metres: the sensor
    noise at the table, which sets how high above it an object must rise."""

    def height(self, points_m: np.ndarray) -> np.ndarray:
        """Signed height of F_b points (..., 3) above the plane, metres (float32 stays float32)."""
        p = np.asarray(points_m)
        if p.dtype == np.float32:
            return p @ self.normal.astype(np.float32) - np.float32(self.offset_m)
        return p.astype(float) @ self.normal - self.offset_m

    def z_at(self, x_m: float, y_m: float) -> float:
        """Base z of the plane above the F_b point (x, y), metres."""
        n = self.normal
        return float((self.offset_m - n[0] * x_m - n[1] * y_m) / n[2])


def _plane_from_three(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals (M, 3) and offsets (M,) of the planes through triples p (M, 3, 3)."""
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    norm = np.linalg.norm(n, axis=1)
    n = n / np.where(norm > 0, norm, 1.0)[:, None]
    n *= np.where(n[:, 2] < 0, -1.0, 1.0)[:, None]
    n[norm <= 1e-12] = 0.0
    return n, np.einsum("ij,ij->i", n, p[:, 0])


def fit_table_plane(points_m: np.ndarray, *, inlier_m: float = 0.004,
                    iterations: int = 128, max_tilt_rad: float = np.deg2rad(25.0),
                    max_points: int = 4000, seed: int = 0, refinements: int = 3,
                    min_band_m: float = 0.0015) -> TablePlane:
    """RANSAC fit of the dominant, roughly horizontal plane of F_b points (N, 3).

    Deterministic: ``seed`` fixes the generator; at most ``max_points`` points, taken at
    an even stride, are used. Each of ``iterations`` hypotheses is the plane through
    three random points; hypotheses whose normal is more than ``max_tilt_rad`` from F_b
    +z are discarded (the table is under the robot; walls and box sides are not). The
    hypothesis with the least truncated quadratic loss ``sum min(r^2, inlier_m^2)``
    (MSAC) wins and is refined
    ``refinements`` times by least squares (the smallest principal axis of its inliers),
    each time re-selecting the inliers within 3 robust sigmas (at least ``min_band_m``,
    at most ``inlier_m``), so a parallel surface a few millimetres up (a plate floor)
    cannot tilt the fit towards itself.

    Why RANSAC rather than the mode of z: the camera pose is known, so the table's *z*
    would be the mode of a z histogram if the table were exactly level in F_b. RANSAC
    does not need that (a mobile base on a slope, a calibration error of a degree,
    which tilts a 0.5 m-wide view by ~9 mm) and costs ~2 ms.

    Nothing rests below the table: when at least ``BELOW_TABLE_FRACTION`` of the points
    lie more than ``BELOW_TABLE_M`` under the winning plane, that plane is the top of
    something big that fills the view (a cabinet seen from close above) and the fit is
    redone on the points below it (at most twice).

    Raises ValueError when fewer than 3 points are given or no hypothesis is valid.
    """
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) < 3:
        raise ValueError(f"a plane needs at least 3 points, got {len(pts)}")
    if len(pts) > max_points:
        pts = pts[:: -(-len(pts) // max_points)]
    kwargs = dict(inlier_m=inlier_m, iterations=iterations, max_tilt_rad=max_tilt_rad,
                  seed=seed, refinements=refinements, min_band_m=min_band_m)
    plane = _fit_plane(pts, **kwargs)
    for _ in range(2):
        below = plane.height(pts) < -BELOW_TABLE_M
        if below.mean() < BELOW_TABLE_FRACTION or below.sum() < 50:
            break
        try:
            lower = _fit_plane(pts[below], **kwargs)
        except ValueError:
            break
        # the inlier fraction is reported over all the points, as for a direct fit
        inl = np.abs(lower.height(pts)) <= 3 * max(lower.sigma_m, min_band_m)
        plane = TablePlane(lower.normal, lower.offset_m, float(inl.mean()), lower.sigma_m)
    return plane


BELOW_TABLE_M = 0.02
"""Points this far under a fitted plane count as below it, metres."""
BELOW_TABLE_FRACTION = 0.1
"""Share of the points below a fitted plane that makes it an object's top, not the table."""


def _fit_plane(pts: np.ndarray, *, inlier_m: float, iterations: int, max_tilt_rad: float,
               seed: int, refinements: int, min_band_m: float) -> TablePlane:
    """One MSAC fit (see :func:`fit_table_plane`) of finite points (N, 3)."""
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(pts), size=(iterations, 3))
    normals, offsets = _plane_from_three(pts[idx])
    ok = normals[:, 2] >= np.cos(max_tilt_rad)
    if not ok.any():
        raise ValueError("no near-horizontal plane among the points; is the camera looking "
                         "at the table?")
    normals, offsets = normals[ok], offsets[ok]
    resid = pts @ normals.T - offsets[None, :]  # (N, M)
    # MSAC score (truncated quadratic loss) rather than an inlier count: among planes
    # with as many points in the band it prefers the tightest, so a plane tilted to
    # take in both the table and a plate floor 5 mm up loses to the table itself.
    cost = np.minimum(resid * resid, inlier_m * inlier_m).sum(axis=0)
    best = int(np.argmin(cost))
    n, off = normals[best], offsets[best]
    band = inlier_m
    inl = np.abs(pts @ n - off) <= band
    for _ in range(refinements):
        q = pts[inl]
        if len(q) < 3:
            break
        c = q.mean(axis=0)
        _, _, vt = np.linalg.svd(q - c, full_matrices=False)
        n_new = vt[2] * (1.0 if vt[2, 2] >= 0 else -1.0)
        if n_new[2] < np.cos(max_tilt_rad):
            break
        n, off = n_new, float(n_new @ c)
        r = pts[inl] @ n - off
        sigma = 1.4826 * float(np.median(np.abs(r - np.median(r))))
        # Tighten the band to 3 sigma of the current inliers: a plate floor a few
        # millimetres up no longer pulls (tilts) the plane towards itself.
        band = float(np.clip(3.0 * sigma, min_band_m, inlier_m))
        inl = np.abs(pts @ n - off) <= band
    r = pts[inl] @ n - off
    sigma = float(1.4826 * np.median(np.abs(r - np.median(r)))) if len(r) else 0.0
    return TablePlane(np.asarray(n, dtype=float), float(off), float(inl.mean()), sigma)


def table_plane(points_m: np.ndarray, **kwargs) -> tuple[np.ndarray, float]:
    """``(normal (3,), offset_m)`` of the table plane ``normal . p = offset_m`` in F_b.

    ``normal`` is unit and points up; the height of a point above the table is
    ``normal . p - offset_m``. See :func:`fit_table_plane` (keyword arguments pass on).
    """
    plane = fit_table_plane(points_m, **kwargs)
    return plane.normal, plane.offset_m


# --------------------------------------------------------------------------- object geometry


def _stride(n: int) -> int:
    """Even stride that leaves at most ``MAX_STAT_POINTS`` of ``n`` items."""
    return max(1, -(-n // MAX_STAT_POINTS))


def _quantiles(x: np.ndarray, q: tuple[float, ...]) -> np.ndarray:
    """Order statistics of 1-D ``x`` at percentiles ``q`` (nearest rank; no interpolation).

    One ``np.partition`` instead of ``np.percentile``'s sort-and-interpolate: the same
    robust statistic to within one point's spacing, at a fraction of the overhead.
    """
    n = len(x)
    ranks = tuple(sorted({int(round(v / 100.0 * (n - 1))) for v in q}))
    part = np.partition(x, ranks)
    return np.array([part[int(round(v / 100.0 * (n - 1)))] for v in q])


def _horizontal_inliers(xy: np.ndarray) -> np.ndarray:
    """Bool (N,): points whose xy distance from the median is not a MAD outlier."""
    med = np.array([_quantiles(xy[:, 0], (50.0,))[0], _quantiles(xy[:, 1], (50.0,))[0]])
    r = np.hypot(xy[:, 0] - med[0], xy[:, 1] - med[1])
    r_med = _quantiles(r, (50.0,))[0]
    mad = max(1.4826 * float(_quantiles(np.abs(r - r_med), (50.0,))[0]), _MIN_MAD_M)
    return r <= r_med + MAD_K * mad


def _principal_axis(xy: np.ndarray) -> np.ndarray:
    """(2,) unit long horizontal axis of the footprint points ``xy`` (N, 2).

    PCA of the points; for a nearly isotropic footprint (variance ratio under
    ``ISOTROPIC_RATIO``) the direction minimising the area of the robust (2-98 %)
    bounding rectangle of at most 600 of the points (searched at 6 degrees over 90, then
    at 1 degree around the best), with the rectangle's longer side as the axis.
    Sign: the larger component is positive (x on a tie).
    """
    d = xy - xy.mean(axis=0)
    cov = d.T @ d / max(len(d) - 1, 1)
    evals, evecs = np.linalg.eigh(cov)
    a = evecs[:, int(np.argmax(evals))]
    if evals[1] < ISOTROPIC_RATIO * max(evals[0], 1e-18):
        sub = np.ascontiguousarray(d[:: max(1, len(d) // 600)].T)  # (2, n)
        n = sub.shape[1]
        k_lo = int(round(EXTENT_PERCENTILES[0] / 100.0 * (n - 1)))
        k_hi = int(round(EXTENT_PERCENTILES[1] / 100.0 * (n - 1)))

        def spans(M: np.ndarray) -> np.ndarray:
            """Robust span of each row of M (order statistics at the percentile ranks)."""
            part = np.partition(M, (k_lo, k_hi), axis=1)
            return part[:, k_hi] - part[:, k_lo]

        def rect(deg: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            ang = np.deg2rad(deg)
            u = np.stack([np.cos(ang), np.sin(ang)])  # (2, A)
            return u, spans(u.T @ sub), spans(np.stack([-u[1], u[0]]).T @ sub)

        u, su, sv = rect(np.arange(0.0, 90.0, 6.0))            # coarse, then 1 degree
        best = 6.0 * int(np.argmin(su * sv))
        u, su, sv = rect(best + np.arange(-5.0, 6.0, 1.0))
        k = int(np.argmin(su * sv))
        a = u[:, k] if su[k] >= sv[k] else np.array([-u[1, k], u[0, k]])
    if a[int(np.argmax(np.abs(a)))] < 0:
        a = -a
    return a / np.linalg.norm(a)


def object_geometry(points_m: np.ndarray, rgb: Optional[np.ndarray] = None,
                    table_z_m: float = 0.0,
                    outline_m: Optional[np.ndarray] = None) -> ObjectGeometry:
    """An object's centre, axes, extents and top-down grasp from its F_b points (N, 3).

    ``table_z_m`` is the base z of what the object rests on (the table, or a plate floor
    or another object when the caller knows it): a top-down view does not see an
    object's bottom, so its vertical extent is taken from there to its top.

    - Statistics use at most ``MAX_STAT_POINTS`` points, an even stride over the given
      ones (a pixel grid's points are spatially uniform, so percentiles move by well
      under a millimetre); ``n_points`` is the estimated inlier count of all of them.
    - Inliers: points not below ``table_z_m - 5 mm`` whose horizontal distance from
      the median xy is within ``median + MAD_K * 1.4826 MAD`` of the distances (flying
      pixels at the silhouette, stray points of a neighbour).
    - Axes: PCA of the inliers' xy; column 0 the principal (longest) horizontal
      direction, signed so that its larger F_b component is positive (x on a tie);
      column 1 = base z x column 0; column 2 = base +z (right-handed, z up). A nearly
      isotropic footprint (a cube) takes the sides of its smallest robust bounding
      rectangle instead, so the fingers close across faces, not across a diagonal.
    - Extents: along columns 0 and 1 the span between the 2nd and 98th percentiles of
      the coordinates; along z from ``table_z_m`` to the top (99th percentile of the
      inliers' z). The horizontal span is taken over ``outline_m`` when it is given
      (at least ``MIN_OUTLINE_POINTS`` F_b points of the mask's outline pixels, as
      :func:`unimanip.perception.segmentation.segment_frame` passes): seen from above
      the outline *is* the footprint's edge, and its projection on an axis piles up at
      the extremes, so its robust span is within a pixel of the true one. Over all the
      points, the 2-98 % span of a disc's footprint is 12 % short of its diameter
      (4 % for a rectangle's side): a 50 mm orange measures 44 mm.
    - Centre: in xy the middle of that robust box along the axes, not the median of
      the points: the visible points of a fruit seen obliquely crowd on the side facing
      the camera (the median is 4-8 mm off at the image edges, the box middle 1-4 mm),
      while the silhouette, and so the box, stays centred; a curved banana's median
      lies on its arc, its box middle at its geometric centre. z is the middle of
      ``[table_z_m, top]``.
    - Grasp: tcp +z along base -z (approach from above), tcp +x along the principal
      axis, tcp +y = z x x (the fingers sit on +-y and close along the narrow axis), at
      the centre's xy and at the object's middle height, but not lower than
      ``GRASP_MIN_HEIGHT_M`` above ``table_z_m``. ``aperture_m`` is the narrow extent.
    - ``mean_rgb`` is the mean of ``rgb`` (N, 3) over the (subsampled) inliers when given.
    - Axes, inliers, top and ``n_points`` always come from ``points_m``.

    Raises ValueError for fewer than 3 finite points.
    """
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    if rgb is not None:
        rgb = np.asarray(rgb).reshape(-1, 3)
        if len(rgb) != len(pts):
            raise ValueError(f"rgb has {len(rgb)} rows for {len(pts)} points")
    n_all = len(pts)
    k = _stride(n_all)
    P = pts[::k]
    C = rgb[::k] if rgb is not None else None
    keep = np.all(np.isfinite(P), axis=1)
    if keep.sum() < 3:
        raise ValueError(f"object_geometry needs at least 3 finite points, got {int(keep.sum())}")
    above = keep & (P[:, 2] >= table_z_m - 0.005)
    if above.sum() >= 3:
        keep = above
    idx = np.flatnonzero(keep)
    inl = _horizontal_inliers(P[idx, :2])
    if inl.sum() >= 3:
        idx = idx[inl]
    n_inliers = int(round(len(idx) * n_all / len(P)))
    P = P[idx]
    C = C[idx] if C is not None else None

    xy = P[:, :2]
    a = _principal_axis(xy)
    ax = np.array([a[0], a[1], 0.0])
    ay = np.array([-a[1], a[0], 0.0])  # base z x ax
    az = np.array([0.0, 0.0, 1.0])
    axes = np.column_stack([ax, ay, az])

    lo_p, hi_p = EXTENT_PERCENTILES
    box_xy = xy
    if outline_m is not None:
        o = np.asarray(outline_m, dtype=float).reshape(-1, 3)
        o = o[np.all(np.isfinite(o), axis=1) & (o[:, 2] >= table_z_m - 0.005)]
        if len(o) >= MIN_OUTLINE_POINTS:
            box_xy = o[:: _stride(len(o)), :2]
    s = box_xy @ a
    t = box_xy @ ay[:2]
    s_lo, s_hi = _quantiles(s, (lo_p, hi_p))
    t_lo, t_hi = _quantiles(t, (lo_p, hi_p))
    centre_xy = 0.5 * (s_lo + s_hi) * a + 0.5 * (t_lo + t_hi) * ay[:2]
    top = float(_quantiles(P[:, 2], (TOP_PERCENTILE,))[0])
    height = max(top - table_z_m, 0.0)
    extents = np.array([s_hi - s_lo, t_hi - t_lo, height])
    centre = np.array([centre_xy[0], centre_xy[1], table_z_m + 0.5 * height])

    grasp = np.eye(4)
    z_tcp = np.array([0.0, 0.0, -1.0])
    grasp[:3, 0] = ax
    grasp[:3, 1] = np.cross(z_tcp, ax)
    grasp[:3, 2] = z_tcp
    grasp[:3, 3] = [centre[0], centre[1], max(centre[2], table_z_m + GRASP_MIN_HEIGHT_M)]

    mean_rgb = C.mean(axis=0, dtype=float) if C is not None else np.zeros(3)
    return ObjectGeometry(
        footprint_fill=footprint_fill(box_xy, a, ay[:2], (s_lo, s_hi), (t_lo, t_hi)),
        footprint_solidity=footprint_solidity(xy, k),
        centroid_m=centre,
        extents_m=extents,
        axes=axes,
        grasp_T=grasp,
        aperture_m=float(extents[1]),
        top_z_m=top,
        n_points=n_inliers,
        mean_rgb=mean_rgb,
    )


def footprint_fill(xy: np.ndarray, ax: np.ndarray, ay: np.ndarray,
                   s_span: tuple[float, float], t_span: tuple[float, float]) -> float:
    """Area of the convex hull of the footprint points ``xy`` (N, 2), clipped to their
    robust box (``s_span`` along unit ``ax``, ``t_span`` along ``ay``, metres), over
    the box's area: about 1 for a rectangle seen whole, pi/4 = 0.785 for a disc or an
    ellipse. NaN for fewer than 3 points or a degenerate box.

    Clipping to the box keeps the 2 % of outline points beyond each percentile from
    pushing a rectangle's ratio past 1 (measured 0.98-1.005 for whole open bins;
    0.80-0.83 for bowls and plates). A view that cuts the object off measures the
    hull of what it sees, which says little (0.6-0.96): callers use the ratio only
    from views that saw the object whole.
    """
    from scipy.spatial import ConvexHull, QhullError

    area_box = (s_span[1] - s_span[0]) * (t_span[1] - t_span[0])
    if len(xy) < 3 or area_box <= 1e-8:
        return float("nan")
    st = np.column_stack([np.clip(xy @ ax, *s_span), np.clip(xy @ ay, *t_span)])
    try:
        hull = ConvexHull(st)
    except QhullError:  # collinear points
        return float("nan")
    return float(hull.volume / area_box)   # a 2-D hull's "volume" is its area


SOLIDITY_CELL_M = 0.005
"""Grid cell of :func:`footprint_solidity` for a full-density cloud, metres."""


def footprint_solidity(xy: np.ndarray, stride: int = 1) -> float:
    """Share of the footprint's convex hull that the points cover: their xy (N, 2)
    rasterised on a :data:`SOLIDITY_CELL_M` grid (wider by sqrt(``stride``) for a cloud
    thinned by that stride), occupied cells over the hull's area in cells. About 0.9-1
    for anything solid seen from above (fruit, a cube, a bowl), about half for a bar
    on two posts (a drawer handle: the table shows between the posts). NaN for fewer
    than 3 points."""
    from scipy.spatial import ConvexHull, QhullError

    if len(xy) < 3:
        return float("nan")
    cell = SOLIDITY_CELL_M * float(np.sqrt(max(stride, 1)))
    try:
        hull = ConvexHull(xy)
    except QhullError:
        return float("nan")
    cells = len(np.unique(np.floor(xy / cell).astype(np.int64), axis=0))
    # A hull of cells is larger than the hull of their points by about half a cell all
    # round: compare with the hull grown by that margin.
    grown = hull.volume + hull.area * cell / 2 + np.pi * (cell / 2) ** 2
    return float(min(1.0, cells * cell * cell / grown))


def fit_circle_xy(points_xy: np.ndarray, iterations: int = 3) -> tuple[np.ndarray, float, float]:
    """Least-squares circle through 2-D points: (centre (2,), radius, rms residual), metres.

    The algebraic (Kasa) fit, then ``iterations`` rounds that drop points more than
    2.5 x the rms from the circle (the cut edge of a mask, a neighbour's pixels).
    """
    p = np.asarray(points_xy, dtype=float).reshape(-1, 2)
    if len(p) < 3:
        raise ValueError("a circle needs at least 3 points")
    keep = np.ones(len(p), dtype=bool)
    c, r, rms = p.mean(axis=0), 0.0, np.inf
    for _ in range(iterations + 1):
        q = p[keep]
        A = np.column_stack([2 * q, np.ones(len(q))])
        b = (q ** 2).sum(axis=1)
        sol, *_ = np.linalg.lstsq(A, b, rcond=None)
        c = sol[:2]
        r = float(np.sqrt(max(sol[2] + c @ c, 0.0)))
        d = np.abs(np.linalg.norm(p - c, axis=1) - r)
        rms = float(np.sqrt(np.mean(d[keep] ** 2)))
        new = d <= max(2.5 * rms, 1e-4)
        if new.sum() < 3 or np.array_equal(new, keep):
            break
        keep = new
    return c, r, rms


def outline_points(obs: Observation, mask: np.ndarray, border_px: int = 2) -> np.ndarray:
    """(N, 3) F_b points of a mask's outer outline where it is the object's real edge.

    An object cut by the image border, or hidden in part by something in front of it
    (the gripper's fingers, another object), has outline pixels that are not its edge.
    Kept are only outer-outline pixels (holes filled: the fruit lying in a plate makes
    none) away from the image border whose neighbours outside the mask all lie farther
    from the camera (the background behind a real edge), none invalid or nearer.
    """
    from scipy import ndimage

    m = ndimage.binary_fill_holes(np.asarray(mask, dtype=bool))
    depth = np.asarray(obs.depth, dtype=np.float32)
    inner = ndimage.binary_erosion(m, structure=np.ones((3, 3), bool), border_value=0)
    edge = m & ~inner
    edge[:border_px] = edge[-border_px:] = False
    edge[:, :border_px] = edge[:, -border_px:] = False
    # The nearest outside neighbour of each pixel: occluders and holes read as near.
    outside = np.where(m, np.inf, np.where(depth > 0, depth, 0.0)).astype(np.float32)
    nearest_out = ndimage.minimum_filter(outside, size=3, mode="nearest")
    edge &= nearest_out > depth + 0.01
    points, _ = masked_points(obs, edge)
    return points
