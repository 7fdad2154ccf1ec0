"""Distance field over the conservative occupancy (paper IV-C, "Safety-Aware Trajectories").

Phi(u) = dist(u, {u' | M_final(u') = 1}): the Euclidean distance, metres, from the centre
of voxel u to the centre of the nearest occupied voxel; 0 on occupied voxels. Like the
paper's ESDF it is unsigned (no negative values inside obstacles): the planner only asks
``Phi >= r_safe``, which is planning in free space eroded by a ball of radius r_safe.

Conventions:

- Outside the grid is **free** by default (``outside="free"``): the workspace box is
  where the map has evidence, and the occupancy's unknown policy already decides what
  unseen space inside it is. ``outside="occupied"`` treats every voxel centre just
  beyond the faces as occupied, so Phi also keeps r_safe from the workspace boundary.
- With no occupied voxel at all (and ``outside="free"``) Phi is ``+inf`` everywhere:
  every clearance test passes and no finite number would be honest.

Backends: the ``edt`` package (multi-label anisotropic EDT, multi-threaded; about 4x
faster than scipy on a 60 x 90 x 52 grid with 2 threads) when installed, else
``scipy.ndimage.distance_transform_edt``; both give the exact Euclidean transform.
"""

from __future__ import annotations

import logging
import os
import time
from typing import Literal, Optional, Union

import numpy as np
from scipy import ndimage

from unimanip.errors import OutsideWorkspaceError, PlanningError
from unimanip.motion.grid import VoxelGrid
from unimanip.motion.occupancy import OccupancyMap

try:  # optional accelerator; scipy gives the same numbers
    import edt as _edt
except ImportError:  # pragma: no cover - exercised only where edt is missing
    _edt = None

__all__ = ["compute_esdf", "esdf_at", "free_space", "has_edt"]

log = logging.getLogger(__name__)

Outside = Literal["free", "occupied"]
Backend = Literal["auto", "edt", "scipy"]


def has_edt() -> bool:
    """Whether the faster ``edt`` backend is importable."""
    return _edt is not None


def _occupancy_array(occ: Union[OccupancyMap, np.ndarray],
                     resolution_m: Optional[float]) -> tuple[np.ndarray, float]:
    if isinstance(occ, OccupancyMap):
        if resolution_m is not None and not np.isclose(resolution_m, occ.grid.resolution_m):
            raise PlanningError(f"resolution_m {resolution_m} disagrees with the occupancy "
                                f"map's grid ({occ.grid.resolution_m} m); omit it")
        return occ.occupied, occ.grid.resolution_m
    m = np.asarray(occ)
    if m.ndim != 3 or m.dtype != bool:
        raise PlanningError(f"occupancy must be an OccupancyMap or a 3-D bool array; got "
                            f"{m.dtype} array of shape {m.shape}")
    if resolution_m is None or not (np.isfinite(resolution_m) and resolution_m > 0):
        raise PlanningError("a bool occupancy array needs resolution_m, the voxel side in "
                            f"metres (> 0); got {resolution_m}")
    return m, float(resolution_m)


def compute_esdf(occ: Union[OccupancyMap, np.ndarray], resolution_m: Optional[float] = None,
                 *, outside: Outside = "free", backend: Backend = "auto", threads: int = 2,
                 timings_ms: Optional[dict] = None) -> np.ndarray:
    """Phi, float32 (nx, ny, nz) metres: distance from each voxel centre to the nearest
    occupied voxel centre (0 on occupied voxels).

    Args:
        occ: an OccupancyMap (its ``occupied``, M_final) or a bool array.
        resolution_m: voxel side, metres; required for a bare array.
        outside: what lies beyond the grid's faces, ``"free"`` (default) or ``"occupied"``.
        backend: ``"edt"``, ``"scipy"`` or ``"auto"`` (edt when installed).
        threads: worker threads of the edt backend.
        timings_ms: if given, ``timings_ms["esdf"]`` receives the wall time.

    Returns +inf everywhere when nothing is occupied and ``outside="free"``.
    """
    t0 = time.perf_counter()
    occupied, r = _occupancy_array(occ, resolution_m)
    if outside not in ("free", "occupied"):
        raise PlanningError(f"outside must be 'free' or 'occupied'; got {outside!r}")
    if backend not in ("auto", "edt", "scipy"):
        raise PlanningError(f"backend must be 'auto', 'edt' or 'scipy'; got {backend!r}")
    if backend == "edt" and _edt is None:
        raise PlanningError("the edt backend is not installed (pip install edt); "
                            "use backend='scipy' or 'auto'")
    use_edt = backend == "edt" or (backend == "auto" and _edt is not None)

    if outside == "free" and not occupied.any():
        phi = np.full(occupied.shape, np.inf, dtype=np.float32)
    elif use_edt:
        free = np.ascontiguousarray(~occupied).view(np.uint8)  # uint8 is edt's fast path
        phi = _edt.edt(free, anisotropy=(r, r, r), black_border=(outside == "occupied"),
                       parallel=max(1, min(int(threads), os.cpu_count() or 1)))
        phi = np.asarray(phi, dtype=np.float32)
    else:
        free = ~occupied
        if outside == "occupied":
            free = np.pad(free, 1, constant_values=False)
        phi = ndimage.distance_transform_edt(free, sampling=r).astype(np.float32)
        if outside == "occupied":
            phi = np.ascontiguousarray(phi[1:-1, 1:-1, 1:-1])

    ms = (time.perf_counter() - t0) * 1e3
    if timings_ms is not None:
        timings_ms["esdf"] = ms
    log.debug("esdf %s (%s, outside %s): %.1f ms", occupied.shape,
              "edt" if use_edt else "scipy", outside, ms)
    return phi


def _check_phi(phi: np.ndarray, grid: VoxelGrid) -> np.ndarray:
    p = np.asarray(phi)
    if p.shape != tuple(grid.shape):
        raise PlanningError(f"distance field shape {p.shape} does not match the grid "
                            f"{tuple(grid.shape)}")
    return p


def esdf_at(phi: np.ndarray, grid: VoxelGrid, points_m: np.ndarray, *,
            method: Literal["trilinear", "nearest"] = "trilinear",
            fill_value: Optional[float] = None) -> np.ndarray:
    """(N,) float64 Phi at base-frame points (N, 3), metres.

    ``"trilinear"`` interpolates between voxel centres (clamped to the outermost centres
    in the half voxel along each face); ``"nearest"`` returns the value of the voxel
    holding the point. Points outside the grid's box raise OutsideWorkspaceError, unless
    ``fill_value`` is given, which they then get.
    """
    phi = _check_phi(phi, grid)
    p = np.asarray(points_m, dtype=float).reshape(-1, 3)
    if method not in ("trilinear", "nearest"):
        raise PlanningError(f"method must be 'trilinear' or 'nearest'; got {method!r}")
    inside = grid.contains(p) & np.isfinite(p).all(axis=1)
    if not inside.all() and fill_value is None:
        bad = p[~inside][0]
        raise OutsideWorkspaceError(
            f"{int((~inside).sum())} of {len(p)} query points lie outside the occupancy grid "
            f"[{grid.lower_m.round(3).tolist()}, {grid.upper_m.round(3).tolist()}] m, e.g. "
            f"{bad.round(4).tolist()}; pass fill_value to accept them")
    out = np.full(len(p), np.nan if fill_value is None else float(fill_value))
    q = p[inside]
    if method == "nearest":
        i = grid.index_of(q)
        out[inside] = phi[i[:, 0], i[:, 1], i[:, 2]]
        return out
    out[inside] = _trilinear(phi, grid, q)
    return out


def _trilinear(phi: np.ndarray, grid: VoxelGrid, q: np.ndarray) -> np.ndarray:
    n = np.asarray(grid.shape)
    f = np.clip((q - grid.origin) / grid.resolution_m - 0.5, 0, n - 1)
    i0 = np.minimum(np.floor(f).astype(np.int64), np.maximum(n - 2, 0))
    t = f - i0
    i1 = np.minimum(i0 + 1, n - 1)
    val = np.zeros(len(q))
    for cx in (0, 1):
        wx = t[:, 0] if cx else 1 - t[:, 0]
        ix = i1[:, 0] if cx else i0[:, 0]
        for cy in (0, 1):
            wy = t[:, 1] if cy else 1 - t[:, 1]
            iy = i1[:, 1] if cy else i0[:, 1]
            for cz in (0, 1):
                wz = t[:, 2] if cz else 1 - t[:, 2]
                iz = i1[:, 2] if cz else i0[:, 2]
                w = wx * wy * wz
                v = phi[ix, iy, iz].astype(float)
                # Skip zero weights so an all-inf field gives inf, not inf * 0 = NaN.
                val += w * np.where(w > 0, v, 0.0)
    return val


def free_space(phi: np.ndarray, r_safe_m: float = 0.05) -> np.ndarray:
    """V(u) = [Phi(u) >= r_safe]: voxels a point robot may occupy with clearance r_safe."""
    if not (np.isfinite(r_safe_m) and r_safe_m >= 0):
        raise PlanningError(f"r_safe_m must be a clearance >= 0 in metres; got {r_safe_m}")
    return np.asarray(phi) >= np.float32(r_safe_m)
