"""A* over the voxel grid: the discrete path P* of the paper's safety-aware trajectory step.

The caller decides which voxels may be visited, ``free = Φ >= r_safe`` (the ESDF Φ in
metres, see the paper's V(u)); this module finds the shortest 26-connected path through
them. Planning in that eroded free space is planning for a ball of radius r_safe
around the end effector, without building the Minkowski sum.

Units and frames:

* ``free`` is a bool array of shape (nx, ny, nz) over a :class:`~unimanip.motion.grid.VoxelGrid`
  (C order, x slowest).
* ``start_idx`` / ``goal_idx`` and ``SearchResult.path_idx`` are voxel indices (i, j, k).
* Costs are metres: a step is 1, √2 or √3 voxels, times ``resolution_m``.
* :func:`plan_voxel_path` takes and returns base-frame metric points (metres, F_b).

Backends: ``"c"`` is ``_astar.c``, built into ``_libastar<EXT_SUFFIX>`` next to this file
when the package is installed and loaded with ctypes; ``"python"`` is :func:`heapq_astar`,
the plain heapq implementation (also the fallback, with one logged warning, when the
library is missing). Both use the same edge costs and the same heuristic, the 3-D octile
distance (exact on an empty 26-connected grid, so admissible and consistent), and both
break ties on f towards the deeper node (Python: larger g; C: last in, first out); they
return paths of equal cost, not necessarily the same path. The C open list is a radix
heap over f quantised to 2^-32 voxels, so its costs equal Python's to ~1e-9 voxels.
"""

from __future__ import annotations

import ctypes
import functools
import heapq
import importlib.machinery
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Sequence

import numpy as np

from unimanip.errors import (
    ConfigError,
    GoalBlockedError,
    NoPathError,
    OutsideWorkspaceError,
    PlanningError,
    StartBlockedError,
)
from unimanip.motion.grid import VoxelGrid

log = logging.getLogger(__name__)

Backend = Literal["c", "python"]

_SQRT2 = math.sqrt(2.0)
_SQRT3 = math.sqrt(3.0)
_INT32_MAX = 2**31 - 1
_LIB_STEM = "_libastar"
_ABI_VERSION = 1

# Return codes of um_astar26 (see _astar.c).
_UM_OK, _UM_NO_PATH = 0, 1
_C_ERRORS = {
    -1: "invalid arguments",
    -2: "start index outside the grid",
    -3: "goal index outside the grid",
    -4: "start voxel blocked",
    -5: "goal voxel blocked",
    -6: "out of memory",
    -7: "path buffer too small",
}


@dataclass(frozen=True)
class SearchResult:
    """A shortest voxel path and what it cost to find."""

    path_idx: np.ndarray
    """(M, 3) int64 voxel indices, ``path_idx[0]`` the start, ``path_idx[-1]`` the goal;
    consecutive rows are 26-neighbours. M = 1 when start == goal."""
    cost_m: float
    """Path length, metres (sum of step lengths × resolution)."""
    expanded: int
    """Nodes closed by the search; with no path, every voxel reachable from the start."""
    backend: str
    """Which implementation ran: "c" or "python"."""


# ---------------------------------------------------------------------------------------
# Input checks shared by every backend: typed errors that say what to do.


def _check_inputs(free, start_idx, goal_idx) -> tuple[np.ndarray, tuple[int, int, int],
                                                      tuple[int, int, int]]:
    """C-contiguous bool ``free`` and the two indices as int tuples, or a typed error."""
    free = np.asarray(free)
    if free.ndim != 3 or free.dtype != np.bool_:
        raise ValueError(f"free must be a 3-D bool array (the caller's Φ >= r_safe); got "
                         f"dtype {free.dtype}, shape {free.shape}")
    if math.prod(n + 2 for n in free.shape) > _INT32_MAX:  # the C search pads by a voxel
        raise ConfigError(f"a grid of {free.size} voxels is too large for int32 indices; "
                          f"coarsen the resolution or shrink the workspace")
    free = np.ascontiguousarray(free)
    shape = tuple(int(n) for n in free.shape)
    start = _as_index(start_idx, "start", shape)
    goal = _as_index(goal_idx, "goal", shape)
    if not free[start]:
        raise StartBlockedError(
            f"start voxel {start} is not free: it is inside an obstacle or closer to one "
            f"than r_safe. Move the start away from obstacles, lower r_safe, or exclude the "
            f"held object's mask from the occupancy.")
    if not free[goal]:
        raise GoalBlockedError(
            f"goal voxel {goal} is not free: it is inside an obstacle or closer to one "
            f"than r_safe. Lower r_safe, exclude the target's mask from the occupancy, or "
            f"choose a goal (pre-grasp) pose farther from the object.")
    return free, start, goal


def _as_index(idx, which: str, shape: tuple[int, int, int]) -> tuple[int, int, int]:
    a = np.asarray(idx)
    if a.shape != (3,) or a.dtype.kind not in "iu":
        raise ValueError(f"{which}_idx must be 3 integer voxel indices; got {idx!r}")
    t = tuple(int(v) for v in a)
    if not all(0 <= v < n for v, n in zip(t, shape)):
        raise OutsideWorkspaceError(
            f"{which} voxel {t} is outside the grid of shape {shape}: enlarge the workspace "
            f"bounds to include the {which}, or move the {which} inside them.")
    return t


def _flat(idx: tuple[int, int, int], shape: tuple[int, int, int]) -> int:
    return (idx[0] * shape[1] + idx[1]) * shape[2] + idx[2]


def _unflat(flat: np.ndarray, shape: tuple[int, int, int]) -> np.ndarray:
    return np.stack(np.unravel_index(np.asarray(flat, dtype=np.int64), shape),
                    axis=1).astype(np.int64)


def _no_path(start, goal, reachable: int, free: np.ndarray) -> NoPathError:
    n_free = int(np.count_nonzero(free))
    return NoPathError(
        f"no path from voxel {start} to voxel {goal} keeps the required clearance: only "
        f"{reachable} of the grid's {n_free} free voxels are reachable from the start. "
        f"Lower r_safe, or exclude the target's mask from the occupancy, or check that the "
        f"workspace bounds leave room to go around the obstacles.")


# ---------------------------------------------------------------------------------------
# Python backend: plain heapq A* with lazy deletion (the benchmark's baseline).

# The 26 neighbour offsets with their step lengths in voxels.
_NEIGHBOURS = tuple(
    (dx, dy, dz, (1.0, _SQRT2, _SQRT3)[abs(dx) + abs(dy) + abs(dz) - 1])
    for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)
    if (dx, dy, dz) != (0, 0, 0)
)


def _octile(dx: int, dy: int, dz: int) -> float:
    """3-D octile distance in voxels, computed exactly as _astar.c does (same rounding)."""
    a, b, c = sorted((abs(dx), abs(dy), abs(dz)), reverse=True)
    return a + (_SQRT2 - 1.0) * b + (_SQRT3 - _SQRT2) * c


def _search_python(free: np.ndarray, start, goal, use_heuristic: bool
                   ) -> tuple[np.ndarray | None, float, int]:
    """(flat path or None, cost in voxels, expanded) by heapq A* (Dijkstra if no h)."""
    nx, ny, nz = free.shape
    syz = ny * nz
    s, t = _flat(start, free.shape), _flat(goal, free.shape)
    if s == t:
        return np.array([s]), 0.0, 0
    is_free = free.ravel().tolist()  # list indexing is much faster than numpy scalars
    gx, gy, gz = goal
    steps = [(dx, dy, dz, (dx * ny + dy) * nz + dz, w) for dx, dy, dz, w in _NEIGHBOURS]
    g = {s: 0.0}
    parent = {s: -1}
    closed = bytearray(free.size)
    h0 = _octile(start[0] - gx, start[1] - gy, start[2] - gz) if use_heuristic else 0.0
    # Entries (f, -g, node): smallest f first, ties to the larger g, as in the C heap.
    heap = [(h0, -0.0, s)]
    expanded = 0
    while heap:
        _, neg_g, u = heapq.heappop(heap)
        if closed[u]:
            continue  # a stale entry: u was already closed with a smaller g
        closed[u] = 1
        expanded += 1
        if u == t:
            path = [u]
            while parent[path[-1]] != -1:
                path.append(parent[path[-1]])
            return np.array(path[::-1]), g[t], expanded
        gu = -neg_g
        ux, rem = divmod(u, syz)
        uy, uz = divmod(rem, nz)
        for dx, dy, dz, off, w in steps:
            x, y, z = ux + dx, uy + dy, uz + dz
            if not (0 <= x < nx and 0 <= y < ny and 0 <= z < nz):
                continue
            v = u + off
            if not is_free[v] or closed[v]:
                continue
            gv = gu + w
            if gv < g.get(v, math.inf):
                g[v] = gv
                parent[v] = u
                hv = _octile(x - gx, y - gy, z - gz) if use_heuristic else 0.0
                heapq.heappush(heap, (gv + hv, -gv, v))
    return None, math.inf, expanded


# ---------------------------------------------------------------------------------------
# C backend.


@functools.cache
def _library() -> ctypes.CDLL | None:
    """The compiled A* library next to this file, or None (with the reason logged once)."""
    here = Path(__file__).resolve().parent
    # setuptools names the library like an extension module: _libastar.cpython-311-....so
    candidates = [here / f"{_LIB_STEM}{sfx}" for sfx in importlib.machinery.EXTENSION_SUFFIXES]
    found = [p for p in candidates if p.is_file()]
    if not found:
        log.warning("the compiled A* library (%s*) is not installed next to %s; using the "
                    "pure-Python A*, which is 10-100x slower. Reinstall with a C compiler "
                    "available: pip install -c constraints.txt -e '.[dev]'", _LIB_STEM, here)
        return None
    try:
        lib = ctypes.CDLL(str(found[0]))
        if lib.um_astar_abi_version() != _ABI_VERSION:
            raise OSError(f"ABI version {lib.um_astar_abi_version()}, expected {_ABI_VERSION}")
    except (OSError, AttributeError) as exc:
        log.warning("the compiled A* library %s cannot be used (%s); using the pure-Python "
                    "A*. Reinstall: pip install -c constraints.txt -e '.[dev]'", found[0], exc)
        return None
    i32, p_i32 = ctypes.c_int32, ctypes.POINTER(ctypes.c_int32)
    lib.um_astar26.argtypes = [ctypes.c_void_p, i32, i32, i32, i32, i32, i32,
                               ctypes.c_void_p, i32, p_i32, ctypes.POINTER(ctypes.c_double),
                               ctypes.POINTER(ctypes.c_int64)]
    lib.um_astar26.restype = ctypes.c_int
    log.debug("A* C library loaded from %s", found[0])
    return lib


def c_backend_available() -> bool:
    """Whether the compiled A* library is installed and loads."""
    return _library() is not None


def _search_c(lib: ctypes.CDLL, free: np.ndarray, start, goal, use_heuristic: bool
              ) -> tuple[np.ndarray | None, float, int]:
    """As :func:`_search_python`, by the C library."""
    mask = free.view(np.uint8)  # bool is one byte 0/1: no copy
    n = free.size
    # A path visits each voxel at most once, so n entries always suffice; np.empty maps
    # the pages lazily, so only the part the path writes is ever touched.
    path = np.empty(n, dtype=np.int32)
    length, cost, expanded = ctypes.c_int32(0), ctypes.c_double(0.0), ctypes.c_int64(0)
    rc = lib.um_astar26(mask.ctypes.data, *free.shape, _flat(start, free.shape),
                        _flat(goal, free.shape), int(use_heuristic), path.ctypes.data, n,
                        ctypes.byref(length), ctypes.byref(cost), ctypes.byref(expanded))
    if rc == _UM_NO_PATH:
        return None, math.inf, int(expanded.value)
    if rc != _UM_OK:
        # Inputs were checked above, so this is a bug or memory exhaustion, not user error.
        raise PlanningError(f"the C A* failed: {_C_ERRORS.get(rc, f'code {rc}')}")
    return path[: length.value].copy(), float(cost.value), int(expanded.value)


# ---------------------------------------------------------------------------------------
# Public API.

def _run(free, start_idx, goal_idx, resolution_m: float, backend: str,
         use_heuristic: bool) -> SearchResult:
    if not (math.isfinite(resolution_m) and resolution_m > 0):
        raise ConfigError(f"resolution_m must be a positive length in metres; got {resolution_m}")
    if backend not in ("c", "python"):
        raise ConfigError(f"unknown A* backend {backend!r}; use 'c' or 'python'")
    free, start, goal = _check_inputs(free, start_idx, goal_idx)
    lib = _library() if backend == "c" else None  # None: _library() logged why, once
    if lib is None:
        backend = "python"
    if lib is not None:
        flat, cost_vox, expanded = _search_c(lib, free, start, goal, use_heuristic)
    else:
        flat, cost_vox, expanded = _search_python(free, start, goal, use_heuristic)
    if flat is None:
        raise _no_path(start, goal, expanded, free)
    return SearchResult(_unflat(flat, free.shape), cost_vox * resolution_m, expanded, backend)


def astar(free, start_idx, goal_idx, *, resolution_m: float = 0.01,
          backend: Backend = "c") -> SearchResult:
    """Shortest 26-connected path over the True voxels of ``free``.

    Args:
        free: (nx, ny, nz) bool, True where the voxel may be visited (Φ >= r_safe).
        start_idx, goal_idx: (3,) integer voxel indices.
        resolution_m: voxel side, metres (scales the cost only).
        backend: "c" (the compiled library; falls back to "python" with one warning if it
            is missing) or "python".

    Raises:
        OutsideWorkspaceError: start or goal index outside the grid.
        StartBlockedError / GoalBlockedError: start / goal voxel not free.
        NoPathError: no free path joins them (the message gives how many voxels the start
            reaches).
    """
    return _run(free, start_idx, goal_idx, resolution_m, backend, use_heuristic=True)


def heapq_astar(free, start_idx, goal_idx, *, resolution_m: float = 0.01) -> SearchResult:
    """The plain-Python heapq A*: same costs, heuristic and errors as :func:`astar`.

    The baseline the benchmark measures the C backend against.
    """
    return _run(free, start_idx, goal_idx, resolution_m, "python", use_heuristic=True)


def dijkstra(free, start_idx, goal_idx, *, resolution_m: float = 0.01,
             backend: Backend = "python") -> SearchResult:
    """Reference shortest path: the same search with heuristic 0 (uniform-cost search)."""
    return _run(free, start_idx, goal_idx, resolution_m, backend, use_heuristic=False)


def plan_voxel_path(phi_m, grid: VoxelGrid, start_m: Sequence[float], goal_m: Sequence[float],
                    r_safe_m: float = 0.05, backend: Backend = "c"
                    ) -> tuple[np.ndarray, SearchResult]:
    """A* between two base-frame points over the voxels with clearance Φ >= r_safe.

    Args:
        phi_m: (nx, ny, nz) float ESDF Φ over ``grid``, metres (NaN counts as blocked).
        grid: the voxel grid Φ is defined on.
        start_m, goal_m: (3,) base-frame points, metres.
        r_safe_m: required clearance, metres (the paper uses 0.05).

    Returns:
        ``(waypoints_m, result)``: waypoints (M + 2, 3) metres in the base frame: the exact
        ``start_m``, the centres of the M path voxels, the exact ``goal_m`` (a point equal
        to its predecessor is dropped). Every segment stays within the voxels of the path:
        the first and last lie inside the start and goal voxels. ``result`` is the voxel
        search result.
    """
    phi = np.asarray(phi_m, dtype=float)
    if phi.shape != tuple(grid.shape):
        raise ValueError(f"phi_m has shape {phi.shape} but the grid is {tuple(grid.shape)}")
    if not (math.isfinite(r_safe_m) and r_safe_m >= 0):
        raise ConfigError(f"r_safe_m must be a non-negative length in metres; got {r_safe_m}")
    points = {}
    for which, p in (("start", start_m), ("goal", goal_m)):
        q = np.asarray(p, dtype=float)
        if q.shape != (3,) or not np.isfinite(q).all():
            raise ValueError(f"{which}_m must be a finite 3-vector in metres; got {p!r}")
        if not grid.contains(q)[0]:
            raise OutsideWorkspaceError(
                f"{which} {np.round(q, 4).tolist()} m is outside the planning workspace "
                f"{np.round(grid.lower_m, 4).tolist()}..{np.round(grid.upper_m, 4).tolist()} m "
                f"(grid shape {tuple(grid.shape)}): enlarge the workspace bounds or move the "
                f"{which} inside them.")
        points[which] = q
    free = phi >= r_safe_m  # NaN compares False: unknown clearance is not free
    s_idx, g_idx = grid.index_of(points["start"])[0], grid.index_of(points["goal"])[0]
    for which, idx, err in (("start", s_idx, StartBlockedError), ("goal", g_idx, GoalBlockedError)):
        if not free[tuple(idx)]:
            hint = ("move the start away from obstacles, or exclude the held object's mask "
                    "from the occupancy" if which == "start" else
                    "exclude the target's mask from the occupancy, or choose a goal "
                    "(pre-grasp) pose farther from the object")
            raise err(f"{which} {np.round(points[which], 4).tolist()} m has clearance "
                      f"Φ = {phi[tuple(idx)]:.3f} m, below r_safe = {r_safe_m:.3f} m: lower "
                      f"r_safe, or {hint}.")
    result = astar(free, s_idx, g_idx, resolution_m=grid.resolution_m, backend=backend)
    raw = np.vstack([points["start"], grid.centre_of(result.path_idx), points["goal"]])
    keep = np.ones(len(raw), dtype=bool)
    keep[1:] = np.any(np.abs(np.diff(raw, axis=0)) > 1e-12, axis=1)
    waypoints = raw[keep]
    if len(waypoints) == 1:  # start == goal == a voxel centre: still a 2-point path
        waypoints = np.vstack([waypoints, waypoints])
    return waypoints, result
