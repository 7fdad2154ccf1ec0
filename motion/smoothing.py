"""Post-processing of voxel paths: shortcuts that keep the clearance, and resampling.

All points are base-frame metres (F_b), shape (M, 3); ``free`` is the (nx, ny, nz) bool
array of :mod:`unimanip.motion.search` over ``grid`` (True where Φ >= r_safe).

What "a segment is free" means here, and why it keeps the clearance. A segment is free
when every voxel its interior passes through is free. This is exact voxel traversal, not
sampling: the segment is cut at every voxel-boundary plane it crosses and the voxel of
each piece is checked, so even a sliver through the corner of a blocked voxel is found
(sampling at res/2 can miss such slivers). Every point of a free segment then lies in a
free voxel (or on its boundary), within √3/2·r of that voxel's centre; as Φ is
1-Lipschitz and the centre has Φ >= r_safe, every point has clearance at least
r_safe − √3/2·r (4.1 cm for r_safe = 5 cm, r = 1 cm). That is the same guarantee the A*
path's own diagonal steps have, so shortcuts are never less safe than the path they
replace. Pieces shorter than 1e-9 of the segment (the segment grazing a voxel edge or
corner at a point, as a diagonal A* step between centres does) are not counted as
entering that voxel: a point contact adds nothing to the bound.
"""

from __future__ import annotations

import math

import numpy as np

from unimanip.errors import ConfigError
from unimanip.motion.grid import VoxelGrid

# Pieces of a segment shorter than this fraction of it are point contacts (see above).
_GRAZE = 1e-9


def _points(points_m, name: str = "points_m") -> np.ndarray:
    p = np.asarray(points_m, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 1 or not np.isfinite(p).all():
        raise ValueError(f"{name} must be a finite (M, 3) array of metres with M >= 1; "
                         f"got shape {p.shape}")
    return p


def _check_free(free, grid: VoxelGrid) -> np.ndarray:
    f = np.asarray(free)
    if f.dtype != np.bool_ or f.shape != tuple(grid.shape):
        raise ValueError(f"free must be a bool array of the grid's shape {tuple(grid.shape)}; "
                         f"got dtype {f.dtype}, shape {f.shape}")
    return f


def path_length(points_m) -> float:
    """Length of the polyline ``points_m`` (M, 3), metres (0 for a single point)."""
    p = _points(points_m)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def segment_voxels(a_m, b_m, grid: VoxelGrid) -> np.ndarray:
    """(K, 3) int64 indices of the voxels the segment a→b passes through, in order.

    May include indices outside the grid (when the segment leaves it). A zero-length
    segment gives the voxel of its point.
    """
    a = (np.asarray(a_m, dtype=float) - grid.origin) / grid.resolution_m  # voxel units
    b = (np.asarray(b_m, dtype=float) - grid.origin) / grid.resolution_m
    d = b - a
    ts = [np.array([0.0, 1.0])]
    for axis in range(3):
        if d[axis] == 0.0:
            continue
        lo, hi = sorted((a[axis], b[axis]))
        planes = np.arange(math.floor(lo) + 1, math.ceil(hi), dtype=float)  # strictly inside
        ts.append((planes - a[axis]) / d[axis])
    t = np.unique(np.concatenate(ts))
    t = t[(t >= 0.0) & (t <= 1.0)]
    if len(t) < 2:  # zero-length segment
        return np.floor(a).astype(np.int64)[None, :]
    lengths = np.diff(t)
    mids = 0.5 * (t[:-1] + t[1:])[lengths > _GRAZE]
    if len(mids) == 0:
        mids = np.array([0.5])
    idx = np.floor(a + mids[:, None] * d).astype(np.int64)
    # Consecutive pieces in the same voxel (from dropped grazes) collapse to one row.
    keep = np.ones(len(idx), dtype=bool)
    keep[1:] = np.any(idx[1:] != idx[:-1], axis=1)
    return idx[keep]


def segment_is_free(a_m, b_m, free, grid: VoxelGrid) -> bool:
    """Whether the straight segment a→b (base frame, metres) stays in free voxels.

    Exact traversal of the voxels the segment passes through (see the module docstring
    for why this keeps the clearance); False if any of them is blocked or outside the grid.
    """
    f = _check_free(free, grid)
    idx = segment_voxels(a_m, b_m, grid)
    if not bool(grid.in_bounds(idx).all()):
        return False
    return bool(f[idx[:, 0], idx[:, 1], idx[:, 2]].all())


def shortcut_path(points_m, free, grid: VoxelGrid) -> np.ndarray:
    """Greedy shortcutting: (K, 3) waypoints, K <= M, with the same endpoints.

    From each kept waypoint, the path jumps straight to the farthest later waypoint that
    can be reached through free voxels, scanning forward and stopping at the first
    segment that is not free (so O(M) segment checks). Every output segment is either a
    checked shortcut or an input segment, so the result is no less free than the input;
    by the triangle inequality it is never longer.
    """
    p = _points(points_m)
    f = _check_free(free, grid)
    m = len(p)
    if m <= 2:
        return p.copy()
    kept = [0]
    anchor = 0
    while anchor < m - 1:
        j = anchor + 1  # the input segment anchor→anchor+1 is kept as it is
        while j + 1 < m and segment_is_free(p[anchor], p[j + 1], f, grid):
            j += 1
        kept.append(j)
        anchor = j
    return p[kept].copy()


def resample_path(points_m, max_step_m: float) -> np.ndarray:
    """(L, 3) points on the same polyline with no segment longer than ``max_step_m``.

    Every input point is kept; each segment is cut into ceil(length / max_step_m) equal
    parts (a zero-length segment stays one). The new points lie on the input segments,
    so the result is exactly as free as the input. For IK waypoint spacing.
    """
    p = _points(points_m)
    if not (math.isfinite(max_step_m) and max_step_m > 0):
        raise ConfigError(f"max_step_m must be a positive length in metres; got {max_step_m}")
    if len(p) == 1:
        return p.copy()
    seg = np.diff(p, axis=0)
    n = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / max_step_m - 1e-12)).astype(int)
    # For segment i, fractions k / n_i for k = 1..n_i (its end point included, start not).
    seg_of = np.repeat(np.arange(len(seg)), n)
    k = np.arange(len(seg_of)) - np.repeat(np.cumsum(n) - n, n) + 1
    frac = (k / n[seg_of])[:, None]
    out = p[seg_of] + frac * seg[seg_of]
    out[np.cumsum(n) - 1] = p[1:]  # input points exactly, not recomputed with rounding
    return np.vstack([p[:1], out])
