"""Synthetic free-space grids that are hard for A*: for tests and the search benchmark.

Each case is defined in metres (a workspace box, obstacle boxes, start and goal points)
and voxelised at the requested resolution, so ``hard_cases(0.01)`` gives the full-size
grids (about 60 × 90 × 50 voxels) and ``hard_cases(0.02)`` a quick eighth of them.
``free`` is already the eroded free space (what the planner gets as Φ >= r_safe): the
6 cm hole is the part of the real hole whose centre keeps the clearance.

What makes them hard: the obstacle lies across the straight line from start to goal and
its opening is far off that line, so the heuristic points the search into a dead end and
A* must flood most of the face in front of the obstacle before it finds the way around.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class HardCase(NamedTuple):
    """One search problem: a tuple ``(free, start_idx, goal_idx)``."""

    free: np.ndarray
    """(nx, ny, nz) bool, True where the search may go."""
    start_idx: tuple[int, int, int]
    """Start voxel index."""
    goal_idx: tuple[int, int, int]
    """Goal voxel index."""


def _vox(length_m: float, resolution_m: float) -> int:
    return int(round(length_m / resolution_m))


def _block(free: np.ndarray, lo_m, hi_m, resolution_m: float) -> None:
    """Mark the voxels of the box [lo_m, hi_m) (grid frame, metres) as not free."""
    lo = [_vox(v, resolution_m) for v in lo_m]
    hi = [max(_vox(v, resolution_m), l + 1) for v, l in zip(hi_m, lo)]  # at least 1 voxel
    free[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] = False


def _open(free: np.ndarray, lo_m, hi_m, resolution_m: float) -> None:
    """Mark the voxels of the box [lo_m, hi_m) as free again (cut a hole)."""
    lo = [_vox(v, resolution_m) for v in lo_m]
    hi = [max(_vox(v, resolution_m), l + 1) for v, l in zip(hi_m, lo)]
    free[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] = True


def _idx(p_m, resolution_m: float) -> tuple[int, int, int]:
    return tuple(int(v // resolution_m) for v in p_m)


def _empty(size_m, resolution_m: float) -> np.ndarray:
    return np.ones(tuple(_vox(v, resolution_m) for v in size_m), dtype=bool)


def wall_with_hole(resolution_m: float = 0.01) -> HardCase:
    """0.6 × 0.9 × 0.5 m; a 2 cm wall across y = 0.45 m with a 6 × 6 cm hole in a corner."""
    r = resolution_m
    free = _empty((0.6, 0.9, 0.5), r)
    _block(free, (0.0, 0.44, 0.0), (0.6, 0.46, 0.5), r)
    _open(free, (0.04, 0.44, 0.04), (0.10, 0.46, 0.10), r)
    return HardCase(free, _idx((0.305, 0.105, 0.255), r), _idx((0.305, 0.805, 0.255), r))


def narrow_gap(resolution_m: float = 0.01) -> HardCase:
    """0.8 × 0.8 × 0.4 m; two blocks 20 cm deep across y with a 6 cm full-height slot between.

    The slot is a 20 cm long corridor near one side, far from the start-goal line.
    """
    r = resolution_m
    free = _empty((0.8, 0.8, 0.4), r)
    _block(free, (0.0, 0.30, 0.0), (0.64, 0.50, 0.4), r)
    _block(free, (0.70, 0.30, 0.0), (0.8, 0.50, 0.4), r)
    return HardCase(free, _idx((0.205, 0.105, 0.205), r), _idx((0.205, 0.705, 0.205), r))


def maze(resolution_m: float = 0.01) -> HardCase:
    """0.6 × 0.9 × 0.5 m; three walls, each with a 6 × 6 cm hole in a different corner."""
    r = resolution_m
    free = _empty((0.6, 0.9, 0.5), r)
    holes = [((0.04, 0.04), (0.10, 0.10)),   # low x, low z
             ((0.50, 0.40), (0.56, 0.46)),   # high x, high z
             ((0.50, 0.04), (0.56, 0.10))]   # high x, low z
    for y, ((x0, z0), (x1, z1)) in zip((0.20, 0.44, 0.68), holes):
        _block(free, (0.0, y, 0.0), (0.6, y + 0.02, 0.5), r)
        _open(free, (x0, y, z0), (x1, y + 0.02, z1), r)
    return HardCase(free, _idx((0.305, 0.055, 0.255), r), _idx((0.305, 0.855, 0.255), r))


def hard_cases(resolution_m: float = 0.01) -> dict[str, HardCase]:
    """The hard search problems by name: "wall_with_hole", "narrow_gap", "maze"."""
    return {
        "wall_with_hole": wall_with_hole(resolution_m),
        "narrow_gap": narrow_gap(resolution_m),
        "maze": maze(resolution_m),
    }
