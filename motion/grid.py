"""The voxel grid every occupancy, distance and search array in motion/ is indexed by.

A :class:`VoxelGrid` is an axis-aligned box in the robot base frame F_b cut into cubes
of side ``resolution_m``. Voxel ``(i, j, k)`` covers
``origin_m + resolution_m * [i, i+1) x [j, j+1) x [k, k+1)``; its centre is
``origin_m + resolution_m * (i + 0.5, j + 0.5, k + 0.5)``. Arrays over the grid have
shape ``grid.shape`` = (nx, ny, nz), C order, x slowest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from unimanip.errors import ConfigError


@dataclass(frozen=True)
class VoxelGrid:
    """An axis-aligned voxel grid in the base frame (metres)."""

    origin_m: tuple[float, float, float]
    """Base-frame min corner of voxel (0, 0, 0), metres."""
    resolution_m: float
    """Voxel side length r, metres."""
    shape: tuple[int, int, int]
    """(nx, ny, nz) voxel counts."""

    def __post_init__(self) -> None:
        if not (np.isfinite(self.resolution_m) and self.resolution_m > 0):
            raise ConfigError(f"voxel resolution must be a positive length in metres; "
                              f"got {self.resolution_m}")
        if len(self.shape) != 3 or min(self.shape) < 1:
            raise ConfigError(f"voxel grid shape must be three positive counts; got {self.shape}")
        if len(self.origin_m) != 3 or not np.all(np.isfinite(self.origin_m)):
            raise ConfigError(f"voxel grid origin must be a finite 3-vector; got {self.origin_m}")

    @classmethod
    def from_bounds(cls, lower_m, upper_m, resolution_m: float) -> "VoxelGrid":
        """The grid covering the box ``[lower_m, upper_m]`` (base frame, metres).

        The upper side is rounded up to whole voxels, so the grid covers at least the box.
        """
        lo = np.asarray(lower_m, dtype=float)
        hi = np.asarray(upper_m, dtype=float)
        if lo.shape != (3,) or hi.shape != (3,) or not (np.isfinite(lo).all() and np.isfinite(hi).all()):
            raise ConfigError(f"workspace bounds must be two finite 3-vectors; got {lower_m}, {upper_m}")
        if np.any(hi <= lo):
            raise ConfigError(f"workspace upper bound {hi.tolist()} must exceed the lower bound "
                              f"{lo.tolist()} on every axis")
        if not (np.isfinite(resolution_m) and resolution_m > 0):
            raise ConfigError(f"voxel resolution must be positive; got {resolution_m}")
        n = np.ceil((hi - lo) / resolution_m - 1e-9).astype(int)
        return cls(tuple(float(v) for v in lo), float(resolution_m), tuple(int(v) for v in n))

    @property
    def origin(self) -> np.ndarray:
        """(3,) base-frame min corner, metres."""
        return np.asarray(self.origin_m, dtype=float)

    @property
    def lower_m(self) -> np.ndarray:
        return self.origin

    @property
    def upper_m(self) -> np.ndarray:
        """(3,) base-frame max corner, metres."""
        return self.origin + self.resolution_m * np.asarray(self.shape, dtype=float)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def index_of(self, points_m: np.ndarray) -> np.ndarray:
        """(N, 3) int64 voxel indices holding base-frame ``points_m`` (N, 3); may be out of bounds."""
        p = np.asarray(points_m, dtype=float).reshape(-1, 3)
        return np.floor((p - self.origin) / self.resolution_m).astype(np.int64)

    def centre_of(self, index: np.ndarray) -> np.ndarray:
        """(N, 3) base-frame centres (metres) of voxel indices (N, 3)."""
        idx = np.asarray(index, dtype=float).reshape(-1, 3)
        return self.origin + (idx + 0.5) * self.resolution_m

    def in_bounds(self, index: np.ndarray) -> np.ndarray:
        """(N,) bool: which voxel indices (N, 3) lie inside the grid."""
        idx = np.asarray(index).reshape(-1, 3)
        return np.all((idx >= 0) & (idx < np.asarray(self.shape)), axis=1)

    def contains(self, points_m: np.ndarray) -> np.ndarray:
        """(N,) bool: which base-frame points (N, 3) lie inside the grid's box."""
        return self.in_bounds(self.index_of(points_m))

    def centres(self) -> np.ndarray:
        """(nx, ny, nz, 3) base-frame centres of every voxel, metres (allocates)."""
        axes = [self.origin_m[a] + (np.arange(self.shape[a]) + 0.5) * self.resolution_m
                for a in range(3)]
        return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
