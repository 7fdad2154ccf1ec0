"""Pictures of the motion stack: the occupancy voxels and an ESDF slice with the path (Figs. 6-7).

Both functions draw with matplotlib's non-interactive Agg backend and write a PNG; they
return the path written. They take the planner's own values (an OccupancyMap, Φ, a
polyline in F_b), so they work the same on a live episode and in a test.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from unimanip.motion.grid import VoxelGrid
from unimanip.motion.occupancy import OccupancyMap
from unimanip.plotting import pyplot, save_png

_MAX_VOXELS_DRAWN = 20000
"""A 3-D scatter of more points than this is slow and no clearer: surface voxels are
drawn, subsampled to this many."""


def _figure(size=(6.4, 4.8)):
    plt = pyplot()
    return plt, plt.figure(figsize=size, dpi=110)


def surface_voxels(occupied: np.ndarray) -> np.ndarray:
    """(N, 3) indices of occupied voxels with at least one free 6-neighbour (the visible shell)."""
    occ = np.asarray(occupied, dtype=bool)
    padded = np.pad(occ, 1, constant_values=False)
    interior = occ.copy()
    for axis in range(3):
        for shift in (-1, 1):
            interior &= np.roll(padded, shift, axis=axis)[1:-1, 1:-1, 1:-1]
    return np.argwhere(occ & ~interior)


def plot_occupancy(occ: OccupancyMap, out_png: str | Path, path_m: Optional[np.ndarray] = None,
                   title: str = "conservative occupancy M_final",
                   goal_m: Optional[Sequence[float]] = None) -> Path:
    """3-D view of the occupied voxels (coloured by height) and the planned tcp path."""
    plt, fig = _figure()
    ax = fig.add_subplot(111, projection="3d")
    rng = np.random.default_rng(0)
    # Occupied because something was seen there (coloured by height) versus occupied by
    # the unknown-space policy (grey): the picture should say which is which.
    seen = occ.occupied & ~occ.unknown
    assumed = occ.occupied & occ.unknown
    for mask, style in ((assumed, dict(color="0.75", alpha=0.08, s=1)),
                        (seen, dict(cmap="viridis", s=3))):
        idx = surface_voxels(mask)
        if len(idx) > _MAX_VOXELS_DRAWN:
            idx = idx[rng.choice(len(idx), _MAX_VOXELS_DRAWN, replace=False)]
        if not len(idx):
            continue
        pts = occ.grid.centre_of(idx)
        if "cmap" in style:
            style = dict(style, c=pts[:, 2])
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], marker="s", depthshade=False,
                   linewidths=0, **style)
    if path_m is not None and len(path_m):
        p = np.asarray(path_m)
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color="crimson", lw=2.5, label="tcp path")
        ax.scatter(*p[0], color="crimson", s=30, marker="o")
        ax.scatter(*p[-1], color="crimson", s=60, marker="*")
        ax.legend(loc="upper left")
    if goal_m is not None:
        ax.scatter(*np.asarray(goal_m), color="orange", s=60, marker="*")
    lo, hi = occ.grid.lower_m, occ.grid.upper_m
    ax.set_xlim(lo[0], hi[0]); ax.set_ylim(lo[1], hi[1]); ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo)
    ax.set_xlabel("x (m)"); ax.set_ylabel("y (m)"); ax.set_zlabel("z (m)")
    ax.view_init(elev=35, azim=-135)
    ax.set_title(f"{title}\n{int(seen.sum())} voxels seen occupied (colour), "
                 f"{int(assumed.sum())} unseen and assumed occupied (grey), "
                 f"{occ.grid.resolution_m * 100:.0f} cm", fontsize=8)
    return _save(plt, fig, out_png)


def plot_esdf_slice(phi_m: np.ndarray, grid: VoxelGrid, out_png: str | Path, z_m: float,
                    path_m: Optional[np.ndarray] = None, r_safe_m: Optional[float] = 0.05,
                    title: str = "ESDF Φ") -> Path:
    """Heat map of Φ in the horizontal plane at height ``z_m`` (F_b), the path projected on it.

    The r_safe contour marks the boundary of the space the search may use; the path is
    drawn solid where it lies within one voxel of the slice and dashed elsewhere.
    """
    k = int(np.clip(np.floor((z_m - grid.origin_m[2]) / grid.resolution_m), 0, grid.shape[2] - 1))
    sl = np.asarray(phi_m)[:, :, k].astype(float)
    finite = np.isfinite(sl)
    vmax = float(sl[finite].max()) if finite.any() else 1.0
    sl = np.where(finite, sl, vmax)
    plt, fig = _figure()
    ax = fig.add_subplot(111)
    lo, hi = grid.lower_m, grid.upper_m
    im = ax.imshow(sl.T, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="magma",
                   vmin=0.0, vmax=min(vmax, 0.3), aspect="equal")
    fig.colorbar(im, ax=ax, label="distance to the nearest occupied voxel (m)")
    if r_safe_m is not None:
        xs = grid.origin_m[0] + (np.arange(grid.shape[0]) + 0.5) * grid.resolution_m
        ys = grid.origin_m[1] + (np.arange(grid.shape[1]) + 0.5) * grid.resolution_m
        if sl.min() < r_safe_m < sl.max():
            ax.contour(xs, ys, sl.T, levels=[r_safe_m], colors="cyan", linewidths=1)
    if path_m is not None and len(path_m):
        p = np.asarray(path_m)
        ax.plot(p[:, 0], p[:, 1], color="white", lw=1, ls="--")
        near = np.abs(p[:, 2] - z_m) <= grid.resolution_m
        ax.scatter(p[near, 0], p[near, 1], color="white", s=8)
        ax.scatter(p[0, 0], p[0, 1], color="lime", s=40, marker="o", label="start")
        ax.scatter(p[-1, 0], p[-1, 1], color="lime", s=80, marker="*", label="goal")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel("x (m)"); ax.set_ylabel("y (m)")
    ax.set_title(f"{title} at z = {grid.origin_m[2] + (k + 0.5) * grid.resolution_m:.2f} m"
                 + (f", r_safe = {r_safe_m} m (cyan)" if r_safe_m else ""), fontsize=9)
    return _save(plt, fig, out_png)


def _save(plt, fig, out_png) -> Path:
    return save_png(fig, out_png)
