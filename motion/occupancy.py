"""Conservative voxel occupancy from one depth frame (paper IV-C, "Defensive Reconstruction").

Everything here is in the robot base frame F_b (metres, z up, table top at z = 0) unless
a name says otherwise. The camera pose ``base_T_cam`` is the 4x4 SE(3) transform of the
camera's OpenCV *optical* frame (z forward, x right, y down); a camera-frame point
``(x, y, z)`` images at ``u = fx x/z + s y/z + cx``, ``v = fy y/z + cy`` (pixel centres
at integer coordinates) and the depth image holds that ``z`` in metres, 0 = no value.

Pipeline of :func:`build_occupancy` (timings in ``OccupancyMap.timings_ms``):

1. ``depth_filter`` - range gate ``[min_depth_m, max_depth_m]`` (outside reads as no
   value), then fill *small* holes: an invalid pixel takes the **smallest** depth among
   its valid 8-neighbours, repeated ``hole_fill_px`` times; an invalid region that this
   does not fill completely (wider than about ``2 * hole_fill_px`` pixels: the gripper's
   fingers, the sky beyond range) is left invalid as a whole. The closest depth is the
   conservative choice: it puts the surface nearer the camera, i.e. shrinks free space.
2. ``backproject`` - ``p_cam = d K^-1 [u, v, 1]``, ``p_b = base_T_cam p_cam``, skipping
   pixels of the exclusion masks (the target or held object).
3. ``voxelise`` - M_init: a voxel is occupied when at least ``min_points_per_voxel``
   points fall into its cell (points outside the workspace are dropped).
4. ``closing`` - M_closed = (M_init (+) K) (-) K with a cube or ball K of radius
   ``closing_radius_vox``. Border handling: the space *outside* the grid counts as free
   and the closing is that of the unbounded grid, restricted to the workspace (i.e.
   ``scipy.ndimage.binary_closing(np.pad(M, r), K)`` cropped back). This keeps the
   closing extensive (M_init is a subset of M_closed). scipy's un-padded
   ``binary_closing`` instead erodes every voxel within ``r`` of a grid face, which would
   delete observed obstacles touching the workspace boundary.
5. ``gravity`` - M_final(u, v, w) = OR_{k >= w} M_closed(u, v, k): everything under an
   occupied voxel is occupied (the cavity under a basket rim cannot be traversed).
6. ``unknown`` - every voxel is *observed free* when its centre projects inside the
   image onto a valid pixel of depth d and lies in front of that surface by more than
   ``free_margin_vox`` voxels (``z_cam < d - margin``); *occupied* when M_final says
   so; else *unknown* (outside the frustum, behind the camera, behind a measured
   surface, on an invalid pixel). The policy ``unknown`` then decides:

   - ``"occupied_below"`` (default): unknown voxels whose centre is at or below
     ``unknown_ceiling_m`` (0.10 m above the table) are occupied, those above are free.
     Something we did not see may stand on the table (a single wrist view sees a narrow
     cone; objects cast long shadows), but the arm transits high above the table, and
     calling *all* unseen space occupied would wall the start in: the camera never
     sees the space around and behind itself. Objects taller than the ceiling that are
     entirely unseen are the residual risk; raise the ceiling (or use ``"occupied"``)
     for tall clutter.
   - ``"occupied"``: every unknown voxel is occupied (safest; needs a well-covering
     view, otherwise start and goal are often enclosed).
   - ``"free"``: the paper's map as written (only closing + gravity); unseen space is
     free.

   Unknown voxels are not gravity-filled: an observed-free voxel under an unknown one
   was seen empty, and that observation wins.
7. ``exclusions`` - voxels whose centre lies in an :class:`ExclusionBox` are cleared
   last (after gravity and the unknown policy, and not re-filled), so a grasp goal or a
   container's inside is not reported as an obstacle.

Exclusions, what they do and do not do:

- A pixel mask removes what its pixels *saw* (no points, so no voxels, no closing
  spill-over and no gravity column under a held object). It does not reveal what those
  pixels *hid*: the rays are still observed free up to the masked surface and unknown
  behind it, so the unknown policy still applies in the object's shadow. To clear the
  goal region itself, pass an ExclusionBox of the object's extents as well.
- A box clears voxels from the final map. With ``drop_points=True`` its points are also
  dropped before voxelising, so they seed no gravity column below the box: use that for
  things hanging above free space, e.g. the gripper's own finger rims seen by the wrist
  camera (0.11-0.15 m, just beyond the sensor's minimum range).

Flying pixels at depth edges become isolated occupied voxels with a column below them,
which is conservative; ``min_points_per_voxel > 1`` suppresses them at the cost of thin
structures far from the camera.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace
from typing import Iterable, Literal, Optional, Sequence

import numpy as np
from scipy import ndimage

from unimanip.errors import ConfigError, PlanningError
from unimanip.motion.grid import VoxelGrid

__all__ = [
    "ExclusionBox",
    "OccupancyConfig",
    "OccupancyMap",
    "backproject",
    "box_voxel_mask",
    "build_occupancy",
    "check_depth",
    "check_intrinsics",
    "check_pose",
    "closing",
    "depth_validity",
    "fill_depth_holes",
    "gravity_fill",
    "observed_free",
    "occupancy_from_points",
    "points_in_box",
    "structuring_element",
    "voxelise",
]

log = logging.getLogger(__name__)

UnknownPolicy = Literal["occupied_below", "occupied", "free"]
_UNKNOWN_POLICIES = ("occupied_below", "occupied", "free")
_CLOSING_SHAPES = ("cube", "ball")
_MAX_GRID_VOXELS = 20_000_000
"""Refuse grids beyond this many voxels: a typo in the resolution would otherwise
allocate gigabytes (the default workspace at 1 cm is 60 x 90 x 52 = 280,800)."""
_ROTATION_TOL = 1e-4
"""Largest |R^T R - I| entry accepted for a camera or box rotation (float32 round trips)."""


# --------------------------------------------------------------------------- config


@dataclass(frozen=True)
class OccupancyConfig:
    """Settings of the conservative occupancy map, with defaults that run.

    Lengths are metres in the base frame F_b; ``*_vox`` are voxel counts, ``*_px``
    pixel counts.
    """

    workspace_lower_m: tuple[float, float, float] = (0.05, -0.45, -0.02)
    """Min corner of the mapped box (base frame, metres)."""
    workspace_upper_m: tuple[float, float, float] = (0.65, 0.45, 0.50)
    """Max corner of the mapped box (rounded up to whole voxels)."""
    resolution_m: float = 0.01
    """Voxel side r (the paper's 1 cm)."""
    min_points_per_voxel: int = 1
    """Points a voxel needs to count as occupied in M_init (the paper's "any point" = 1)."""
    closing_radius_vox: int = 1
    """Radius of the closing kernel K in voxels; 0 disables the closing."""
    closing_shape: Literal["cube", "ball"] = "cube"
    """K = the (2r+1)^3 cube, or the voxels within Euclidean distance r (r=1: 6-cross)."""
    min_depth_m: float = 0.11
    """Depth below this reads as no value (the D435's minimum range)."""
    max_depth_m: float = 2.0
    """Depth beyond this reads as no value (far, noisy returns)."""
    hole_fill_px: int = 2
    """Fill invalid regions up to about twice this many pixels across; 0 disables."""
    min_depth_support: int = 2
    """A valid pixel needs this many of its 8 neighbours at about its depth (within
    ``depth_support_tol_m`` or 3 % of the depth) or it is dropped as a "flying pixel" or
    speckle; 0 disables. One such point in mid-air becomes, after the gravity fill, a
    pillar down to the table (seen at the finger pads' edges)."""
    depth_support_tol_m: float = 0.01
    """Absolute part of the depth agreement a supporting neighbour needs, metres."""
    unknown: UnknownPolicy = "occupied_below"
    """What unobserved voxels count as (see the module docstring)."""
    unknown_ceiling_m: float = 0.10
    """Base-frame z at or below which unknown voxels are occupied (``occupied_below``)."""
    free_margin_vox: float = 1.0
    """A voxel is observed free only this many voxels in front of the measured surface."""

    def __post_init__(self) -> None:
        lo = np.asarray(self.workspace_lower_m, dtype=float)
        hi = np.asarray(self.workspace_upper_m, dtype=float)
        if lo.shape != (3,) or hi.shape != (3,) or not (np.isfinite(lo).all()
                                                        and np.isfinite(hi).all()):
            raise ConfigError("OccupancyConfig.workspace_lower_m / workspace_upper_m must be "
                              f"finite 3-vectors in metres; got {self.workspace_lower_m}, "
                              f"{self.workspace_upper_m}")
        if np.any(hi <= lo):
            raise ConfigError(f"OccupancyConfig.workspace_upper_m {hi.tolist()} must exceed "
                              f"workspace_lower_m {lo.tolist()} on every axis")
        if not (np.isfinite(self.resolution_m) and self.resolution_m > 0):
            raise ConfigError("OccupancyConfig.resolution_m must be a positive length in "
                              f"metres (the paper uses 0.01); got {self.resolution_m}")
        n_vox = float(np.prod(np.ceil((hi - lo) / self.resolution_m)))
        if n_vox > _MAX_GRID_VOXELS:
            raise ConfigError(f"OccupancyConfig: a {self.resolution_m} m grid over the "
                              f"workspace has {n_vox:.3g} voxels (limit {_MAX_GRID_VOXELS:.3g}); "
                              "use a coarser resolution or a smaller workspace")
        _check_int(self.min_points_per_voxel, "min_points_per_voxel", 1)
        _check_int(self.closing_radius_vox, "closing_radius_vox", 0)
        _check_int(self.hole_fill_px, "hole_fill_px", 0)
        _check_int(self.min_depth_support, "min_depth_support", 0)
        if self.min_depth_support > 8:
            raise ConfigError(f"min_depth_support counts 8-neighbours (0-8); got "
                              f"{self.min_depth_support}")
        if not (np.isfinite(self.depth_support_tol_m) and self.depth_support_tol_m >= 0):
            raise ConfigError(f"depth_support_tol_m must be a depth >= 0 in metres; got "
                              f"{self.depth_support_tol_m}")
        if self.closing_shape not in _CLOSING_SHAPES:
            raise ConfigError(f"OccupancyConfig.closing_shape must be one of {_CLOSING_SHAPES}; "
                              f"got {self.closing_shape!r}")
        if not (np.isfinite(self.min_depth_m) and np.isfinite(self.max_depth_m)
                and 0 <= self.min_depth_m < self.max_depth_m):
            raise ConfigError("OccupancyConfig needs 0 <= min_depth_m < max_depth_m (metres); "
                              f"got {self.min_depth_m} and {self.max_depth_m}")
        if self.unknown not in _UNKNOWN_POLICIES:
            raise ConfigError(f"OccupancyConfig.unknown must be one of {_UNKNOWN_POLICIES}; "
                              f"got {self.unknown!r}")
        if not np.isfinite(self.unknown_ceiling_m):
            raise ConfigError("OccupancyConfig.unknown_ceiling_m must be a finite height in "
                              f"metres; got {self.unknown_ceiling_m}")
        if not (np.isfinite(self.free_margin_vox) and self.free_margin_vox >= 0):
            raise ConfigError("OccupancyConfig.free_margin_vox must be >= 0 voxels; "
                              f"got {self.free_margin_vox}")

    @property
    def grid(self) -> VoxelGrid:
        """The voxel grid over the workspace box."""
        return VoxelGrid.from_bounds(self.workspace_lower_m, self.workspace_upper_m,
                                     self.resolution_m)


def _check_int(value, name: str, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ConfigError(f"OccupancyConfig.{name} must be an integer >= {minimum}; got {value!r}")


# --------------------------------------------------------------------------- inputs


def check_depth(depth_m) -> np.ndarray:
    """``depth_m`` as a float array (H, W) in metres; raises PlanningError if it is not one."""
    d = np.asarray(depth_m)
    if d.ndim != 2 or min(d.shape, default=0) < 1:
        raise PlanningError(f"depth image must be a 2-D (H, W) array of metres; got shape "
                            f"{d.shape}")
    if not np.issubdtype(d.dtype, np.floating):
        raise PlanningError(f"depth image must be float metres (0 = no value); got dtype "
                            f"{d.dtype}. Convert raw sensor units first, e.g. "
                            "depth_mm.astype(np.float32) / 1000")
    return d


def _as_float(x) -> Optional[np.ndarray]:
    """``x`` as a float array, or None when it is not numeric (ragged lists, strings)."""
    try:
        return np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        return None


def _shape_of(x) -> str:
    a = _as_float(x)
    return f"shape {a.shape}" if a is not None else f"a non-numeric {type(x).__name__}"


def check_intrinsics(K) -> np.ndarray:
    """``K`` as a (3, 3) float pinhole matrix; raises PlanningError if it is not one."""
    k = _as_float(K)
    if k is None or k.shape != (3, 3):
        raise PlanningError(f"camera intrinsics K must be a 3x3 matrix [[fx, s, cx], "
                            f"[0, fy, cy], [0, 0, 1]]; got {_shape_of(K)}")
    if not np.isfinite(k).all():
        raise PlanningError("camera intrinsics K contains non-finite values; pass the "
                            "calibrated 3x3 matrix of the depth stream")
    if not (k[0, 0] > 0 and k[1, 1] > 0) or not np.allclose(k[2], [0, 0, 1]) or k[1, 0] != 0:
        raise PlanningError("camera intrinsics K must be upper triangular with fx, fy > 0 and "
                            f"last row [0, 0, 1]; got {k.tolist()}")
    return k


def check_pose(T, what: str = "camera pose base_T_cam") -> np.ndarray:
    """``T`` as a (4, 4) rigid transform; raises PlanningError if it is not one."""
    t = _as_float(T)
    if t is None or t.shape != (4, 4):
        raise PlanningError(f"{what} must be a 4x4 homogeneous transform; got "
                            f"{_shape_of(T)}")
    if not np.isfinite(t).all():
        raise PlanningError(f"{what} contains non-finite values (NaN or inf)")
    R = t[:3, :3]
    err = float(np.abs(R.T @ R - np.eye(3)).max())
    if not np.allclose(t[3], [0, 0, 0, 1]) or err > _ROTATION_TOL or np.linalg.det(R) <= 0:
        raise PlanningError(f"{what} is not rigid: its rotation must be orthonormal with "
                            f"det +1 and its last row [0, 0, 0, 1] (|R^T R - I| = {err:.2g}, "
                            f"det = {np.linalg.det(R):.4g}); re-orthonormalise it")
    return t


def _check_mask(mask, shape: tuple[int, int]) -> np.ndarray:
    m = np.asarray(mask)
    if m.shape != shape:
        raise PlanningError(f"exclusion pixel mask has shape {m.shape} but the depth image "
                            f"is {shape}; masks must be (H, W) like the depth")
    if m.dtype != bool and not np.issubdtype(m.dtype, np.integer):
        raise PlanningError("exclusion pixel mask must be bool (True = drop the pixel) or 0/1 "
                            f"integers; got dtype {m.dtype}")
    return m.astype(bool, copy=False)


# --------------------------------------------------------------------------- exclusions


@dataclass(frozen=True, eq=False)
class ExclusionBox:
    """An oriented box in the base frame whose voxels are cleared from the final map.

    A voxel is cleared when its centre lies in the closed box
    ``|R^T (c - t)| <= half_extents_m`` (componentwise), with ``pose = [[R, t], [0, 1]]``.
    """

    pose: np.ndarray
    """4x4 base_T_box: the box centre and axes in F_b."""
    half_extents_m: tuple[float, float, float]
    """Half side lengths along the box's own x, y, z axes, metres."""
    drop_points: bool = False
    """Also drop the points inside the box before voxelising (see the module docstring)."""
    label: str = ""
    """What the box is, for logs (e.g. ``"fingers"``, ``"target:orange"``)."""

    def __post_init__(self) -> None:
        pose = check_pose(self.pose, f"exclusion box {self.label!r} pose").copy()
        pose.setflags(write=False)
        h = np.asarray(self.half_extents_m, dtype=float)
        if h.shape != (3,) or not np.isfinite(h).all() or np.any(h < 0):
            raise PlanningError(f"exclusion box {self.label!r} half_extents_m must be three "
                                f"finite lengths >= 0 in metres; got {self.half_extents_m}")
        object.__setattr__(self, "pose", pose)
        object.__setattr__(self, "half_extents_m", tuple(float(v) for v in h))

    @classmethod
    def axis_aligned(cls, centre_m, half_extents_m, **kwargs) -> "ExclusionBox":
        """A box aligned with the base axes around ``centre_m`` (metres)."""
        T = np.eye(4)
        T[:3, 3] = np.asarray(centre_m, dtype=float)
        return cls(T, tuple(half_extents_m), **kwargs)

    def corners_m(self) -> np.ndarray:
        """(8, 3) base-frame corners, metres."""
        signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, -1).T
        local = signs * np.asarray(self.half_extents_m)
        return local @ self.pose[:3, :3].T + self.pose[:3, 3]


_BOX_TOL_M = 1e-9
"""Slack on the box faces so a centre exactly on a face counts as inside despite rounding."""


def points_in_box(points_m: np.ndarray, box: ExclusionBox) -> np.ndarray:
    """(N,) bool: which base-frame points (N, 3) lie in the closed box."""
    p = np.asarray(points_m, dtype=float).reshape(-1, 3)
    h = np.asarray(box.half_extents_m) + _BOX_TOL_M
    corners = box.corners_m()
    # Cheap axis-aligned prefilter first: a frame has ~300k points, a box holds few.
    cand = np.ones(len(p), dtype=bool)
    lo = corners.min(axis=0) - _BOX_TOL_M
    hi = corners.max(axis=0) + _BOX_TOL_M
    for c in range(3):
        cand &= (p[:, c] >= lo[c]) & (p[:, c] <= hi[c])
    idx = np.flatnonzero(cand)
    local = (p[idx] - box.pose[:3, 3]) @ box.pose[:3, :3]  # R^T (p - t), row-wise
    cand[idx] = np.all(np.abs(local) <= h, axis=1)
    return cand


def box_voxel_mask(grid: VoxelGrid, box: ExclusionBox) -> np.ndarray:
    """(nx, ny, nz) bool: voxels of ``grid`` whose centre lies in ``box``.

    Only the sub-grid under the box's axis-aligned bounds is tested, so small boxes in a
    big grid cost little.
    """
    mask = np.zeros(grid.shape, dtype=bool)
    corners = box.corners_m()
    r = grid.resolution_m
    # Voxel i's centre is origin + (i + 0.5) r; these bounds include every centre in the box.
    lo = np.floor((corners.min(axis=0) - grid.origin) / r - 0.5).astype(int)
    hi = np.ceil((corners.max(axis=0) - grid.origin) / r - 0.5).astype(int) + 1
    lo = np.clip(lo, 0, grid.shape)
    hi = np.clip(hi, 0, grid.shape)
    if np.any(hi <= lo):
        return mask
    axes = [grid.origin[a] + (np.arange(lo[a], hi[a]) + 0.5) * r for a in range(3)]
    centres = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    inside = points_in_box(centres.reshape(-1, 3), box).reshape(centres.shape[:3])
    mask[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] = inside
    return mask


def _boxes_mask(grid: VoxelGrid, boxes: Sequence[ExclusionBox]) -> np.ndarray:
    mask = np.zeros(grid.shape, dtype=bool)
    for box in boxes:
        mask |= box_voxel_mask(grid, box)
    return mask


def _check_boxes(boxes: Iterable[ExclusionBox]) -> tuple[ExclusionBox, ...]:
    boxes = tuple(boxes)
    for b in boxes:
        if not isinstance(b, ExclusionBox):
            raise PlanningError("exclude_boxes must hold ExclusionBox objects; got "
                                f"{type(b).__name__}")
    return boxes


# --------------------------------------------------------------------------- the map


@dataclass(frozen=True, eq=False)
class OccupancyMap:
    """The conservative occupancy of one observation.

    Arrays are (nx, ny, nz) bool over ``grid`` (x slowest, z = up).
    """

    grid: VoxelGrid
    occupied: np.ndarray
    """M_final: closing + gravity fill + unknown policy, minus exclusion boxes."""
    initial: np.ndarray
    """M_init: voxels holding at least ``min_points_per_voxel`` points."""
    unknown: np.ndarray
    """Voxels neither observed free nor occupied by closing + gravity (before the policy;
    exclusion boxes do not change it)."""
    timings_ms: dict[str, float] = field(default_factory=dict)
    """Wall time of each stage, milliseconds."""
    n_points: int = 0
    """Back-projected points (valid pixels outside the exclusion masks)."""
    n_points_in_grid: int = 0
    """Of those, the points inside the workspace box."""
    excluded: Optional[np.ndarray] = None
    """Voxels cleared by exclusion boxes (None = no box)."""

    def with_exclusions(self, boxes: Iterable[ExclusionBox]) -> "OccupancyMap":
        """A copy with the voxels of ``boxes`` also cleared.

        Only voxels are cleared: points are gone at this stage, so ``drop_points`` has no
        effect here (columns already filled under a box stay filled).
        """
        boxes = _check_boxes(boxes)
        if not boxes:
            return self
        cleared = _boxes_mask(self.grid, boxes)
        excluded = cleared if self.excluded is None else (self.excluded | cleared)
        return replace(self, occupied=self.occupied & ~cleared, excluded=excluded)

    def occupied_at(self, points_m: np.ndarray) -> np.ndarray:
        """(N,) bool: whether each base-frame point (N, 3) falls in an occupied voxel.

        Points outside the workspace box count as free (the ESDF's default convention).
        """
        idx = self.grid.index_of(points_m)
        inside = self.grid.in_bounds(idx)
        out = np.zeros(len(idx), dtype=bool)
        i = idx[inside]
        out[inside] = self.occupied[i[:, 0], i[:, 1], i[:, 2]]
        return out


# --------------------------------------------------------------------------- depth


def depth_validity(depth_m: np.ndarray, min_depth_m: float, max_depth_m: float) -> np.ndarray:
    """(H, W) bool: finite depth within ``[min_depth_m, max_depth_m]`` (0 = no value)."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(depth_m) & (depth_m >= min_depth_m) & (depth_m <= max_depth_m) \
            & (depth_m > 0)


_EIGHT = np.ones((3, 3), dtype=bool)


def fill_depth_holes(depth_m: np.ndarray, valid: np.ndarray,
                     max_px: int) -> tuple[np.ndarray, np.ndarray]:
    """Fill small invalid regions with the closest valid neighbouring depth.

    ``max_px`` times, every invalid pixel with a valid 8-neighbour takes the smallest
    such depth (a min filter over valid pixels). Invalid 8-connected regions that are not
    filled completely by then are restored to invalid as a whole, so only holes up to
    about ``2 * max_px`` pixels across are filled; big unseen areas stay unseen.

    Returns ``(depth, valid)``: float32 depth (0 where invalid) and the new validity.
    """
    d = np.where(valid, depth_m, 0).astype(np.float32)
    invalid = ~valid
    if max_px <= 0 or not invalid.any() or not valid.any():
        return d, valid.copy()
    cur = np.where(valid, d, np.float32(np.inf))
    ok = valid.copy()
    for _ in range(max_px):
        nearest = _min3x3(cur)
        new = ~ok & (nearest < np.inf)
        if not new.any():
            break
        cur[new] = nearest[new]
        ok |= new
    if not ok.all():
        labels, n = ndimage.label(invalid, structure=_EIGHT)
        unfilled = np.zeros(n + 1, dtype=bool)
        unfilled[labels[~ok]] = True
        unfilled[0] = False
        ok &= ~unfilled[labels]
    return np.where(ok, cur, np.float32(0)), ok


def unsupported_pixels(depth_m: np.ndarray, valid: np.ndarray, tol_m: float,
                       min_support: int = 2, rel_tol: float = 0.03) -> np.ndarray:
    """(H, W) bool: valid pixels with fewer than ``min_support`` 8-neighbours at their depth.

    A neighbour supports a pixel when both are valid and their depths differ by at most
    ``max(tol_m, rel_tol * depth)``. Real surfaces, even seen obliquely at a depth edge,
    have several supporting neighbours; "flying pixels" between a foreground edge and
    the background, and single-pixel speckles, have none.
    """
    d = np.where(valid, depth_m, np.nan).astype(np.float32)
    tol = np.maximum(np.float32(tol_m), np.float32(rel_tol) * d)
    support = np.zeros(d.shape, dtype=np.uint8)
    H, W = d.shape
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dy == 0 and dx == 0:
                continue
            ys = slice(max(dy, 0), H + min(dy, 0))
            yd = slice(max(-dy, 0), H + min(-dy, 0))
            xs = slice(max(dx, 0), W + min(dx, 0))
            xd = slice(max(-dx, 0), W + min(-dx, 0))
            with np.errstate(invalid="ignore"):
                close = np.abs(d[ys, xs] - d[yd, xd]) <= tol[yd, xd]
            support[yd, xd] += close
    return valid & (support < min_support)


def _min3x3(a: np.ndarray) -> np.ndarray:
    """3x3 minimum filter with +inf beyond the image (separable shifted minima)."""
    rows = a.copy()
    np.minimum(rows[:, 1:], a[:, :-1], out=rows[:, 1:])
    np.minimum(rows[:, :-1], a[:, 1:], out=rows[:, :-1])
    out = rows.copy()
    np.minimum(out[1:], rows[:-1], out=out[1:])
    np.minimum(out[:-1], rows[1:], out=out[:-1])
    return out


# --------------------------------------------------------------------------- geometry


def backproject(depth_m: np.ndarray, K: np.ndarray, base_T_cam: np.ndarray,
                pixel_mask: Optional[np.ndarray] = None) -> np.ndarray:
    """(N, 3) base-frame points (metres) of the pixels selected by ``pixel_mask``.

    ``pixel_mask`` (H, W) bool defaults to ``depth_m > 0``. Row ``n`` is pixel
    ``(u, v)`` = the ``n``-th True of the mask in row-major order, at
    ``base_T_cam @ (d K^-1 [u, v, 1])``. The array is column-major (each coordinate
    contiguous), which is what voxelising reads.
    """
    if pixel_mask is None:
        pixel_mask = depth_m > 0
    v, u = np.nonzero(pixel_mask)
    d = depth_m[v, u].astype(float)
    # Base-frame ray of pixel (u, v): R K^-1 [u, v, 1] = u a + v b + c, so each base
    # coordinate is t + d (u a + v b + c): three fused passes, no (N, 3) matmul.
    M = base_T_cam[:3, :3] @ np.linalg.inv(K)
    t = base_T_cam[:3, 3]
    uf, vf = u.astype(float), v.astype(float)
    out = np.empty((3, len(d)))
    for c in range(3):
        np.multiply(uf, M[c, 0], out=out[c])
        out[c] += M[c, 1] * vf
        out[c] += M[c, 2]
        out[c] *= d
        out[c] += t[c]
    return out.T


def voxelise(points_m: np.ndarray, grid: VoxelGrid, min_points: int = 1) -> np.ndarray:
    """(nx, ny, nz) bool: voxels holding at least ``min_points`` of ``points_m`` (N, 3).

    A point belongs to voxel ``floor((p - origin) / r)`` (:meth:`VoxelGrid.index_of`);
    points outside the grid are ignored.
    """
    return _voxelise(points_m, grid, min_points)[0]


def _voxelise(points_m: np.ndarray, grid: VoxelGrid, min_points: int) -> tuple[np.ndarray, int]:
    """:func:`voxelise` and the number of points inside the grid."""
    p = np.asarray(points_m, dtype=float).reshape(-1, 3)
    flat = np.zeros(len(p), dtype=np.int64)
    ok = np.ones(len(p), dtype=bool)
    o, r = grid.origin, grid.resolution_m
    with np.errstate(invalid="ignore"):  # NaN points: their ``ok`` is False anyway
        for c, n in enumerate(grid.shape):
            i = np.floor((p[:, c] - o[c]) / r)
            ok &= (i >= 0) & (i < n)
            flat *= n
            flat += i.astype(np.int64)
    flat = flat[ok]
    if min_points <= 1:
        occ = np.zeros(grid.size, dtype=bool)
        occ[flat] = True
    else:
        occ = np.bincount(flat, minlength=grid.size) >= min_points
    return occ.reshape(grid.shape), len(flat)


def structuring_element(radius_vox: int, shape: str = "cube") -> np.ndarray:
    """(2r+1,)*3 bool kernel K: the full cube, or the voxels within distance r ("ball")."""
    if shape not in _CLOSING_SHAPES:
        raise ConfigError(f"structuring element shape must be one of {_CLOSING_SHAPES}; "
                          f"got {shape!r}")
    r = int(radius_vox)
    if shape == "cube":
        return np.ones((2 * r + 1,) * 3, dtype=bool)
    o = np.arange(-r, r + 1)
    dx, dy, dz = np.meshgrid(o, o, o, indexing="ij")
    return dx**2 + dy**2 + dz**2 <= r * r


def _shift_or(m: np.ndarray, r: int, combine) -> np.ndarray:
    """Separable max (``np.logical_or``) or min (``np.logical_and``) over a (2r+1)^3 cube.

    Cells near the array faces combine only the neighbours that exist (callers pad).
    """
    out = m.copy()
    for axis in range(3):
        src = out.copy()
        for s in range(1, r + 1):
            hi = [slice(None)] * 3
            lo = [slice(None)] * 3
            hi[axis] = slice(s, None)
            lo[axis] = slice(None, -s)
            combine(out[tuple(hi)], src[tuple(lo)], out=out[tuple(hi)])
            combine(out[tuple(lo)], src[tuple(hi)], out=out[tuple(lo)])
    return out


def closing(mask: np.ndarray, radius_vox: int = 1, shape: str = "cube") -> np.ndarray:
    """3-D binary closing (mask (+) K) (-) K, with free space outside the grid.

    Equals ``scipy.ndimage.binary_closing(np.pad(mask, r), K)[r:-r, r:-r, r:-r]`` for
    ``K = structuring_element(r, shape)``: the closing of the unbounded grid whose
    outside is empty. Away from the faces (at least ``r`` voxels in) this is scipy's
    plain ``binary_closing(mask, K)``; near them it keeps every voxel of ``mask``.
    The cube runs as separable shifted ORs/ANDs (about 30x faster than
    ``binary_dilation`` at 1 cm); the ball uses scipy.
    """
    m = np.asarray(mask, dtype=bool)
    r = int(radius_vox)
    if r <= 0:
        return m.copy()
    padded = np.pad(m, r)
    if shape == "cube":
        dilated = _shift_or(padded, r, np.logical_or)
        closed = _shift_or(dilated, r, np.logical_and)
    else:
        K = structuring_element(r, shape)
        dilated = ndimage.binary_dilation(padded, structure=K)
        closed = ndimage.binary_erosion(dilated, structure=K, border_value=1)
    return np.ascontiguousarray(closed[r:-r, r:-r, r:-r])


def gravity_fill(mask: np.ndarray) -> np.ndarray:
    """M(u, v, w) = OR_{k >= w} mask(u, v, k): every voxel below an occupied one (z axis 2)."""
    m = np.asarray(mask, dtype=bool)
    return np.ascontiguousarray(np.logical_or.accumulate(m[:, :, ::-1], axis=2)[:, :, ::-1])


def observed_free(grid: VoxelGrid, depth_m: np.ndarray, valid: np.ndarray, K: np.ndarray,
                  base_T_cam: np.ndarray, margin_m: float) -> np.ndarray:
    """(nx, ny, nz) bool: voxels the camera saw empty.

    A voxel is observed free when its centre, in the camera frame, is in front of the
    camera (z > 0), images at a pixel ``(round(u), round(v))`` inside the image whose
    depth ``d`` is valid, and ``z < d - margin_m``. All centres are projected at once;
    the lattice is affine, so camera coordinates are sums of three per-axis vectors.
    """
    H, W = depth_m.shape
    Rc = base_T_cam[:3, :3].T  # cam_R_base
    r = grid.resolution_m
    base = Rc @ (grid.origin - base_T_cam[:3, 3])
    steps = [(np.arange(n) + 0.5) * r for n in grid.shape]
    # cam_c[i, j, k] = base_c + Rc[c, 0] x_i + Rc[c, 1] y_j + Rc[c, 2] z_k, summed in
    # float64 and then kept in float32 (sub-micrometre error, half the memory traffic).
    x, y, z = [(base[c] + (Rc[c, 0] * steps[0])[:, None, None]
                + (Rc[c, 1] * steps[1])[None, :, None]
                + (Rc[c, 2] * steps[2])[None, None, :]).astype(np.float32) for c in range(3)]
    front = z > np.float32(1e-6)
    inv_z = np.divide(np.float32(1), z, out=np.zeros_like(z), where=front)
    fx, s, cx, fy, cy = (np.float32(K[0, 0]), np.float32(K[0, 1]), np.float32(K[0, 2]),
                         np.float32(K[1, 1]), np.float32(K[1, 2]))
    u = np.floor((fx * x + s * y) * inv_z + (cx + np.float32(0.5)))
    v = np.floor(fy * y * inv_z + (cy + np.float32(0.5)))
    inside = front & (u >= 0) & (u < W) & (v >= 0) & (v < H)
    ui = np.clip(u, 0, W - 1).astype(np.intp)
    vi = np.clip(v, 0, H - 1).astype(np.intp)
    d = np.where(valid, depth_m, 0).astype(np.float32).ravel()[vi * W + ui]
    return inside & (d > 0) & (z < d - np.float32(margin_m))


def _unknown_occupied(grid: VoxelGrid, unknown: np.ndarray, config: OccupancyConfig) -> np.ndarray:
    if config.unknown == "free":
        return np.zeros_like(unknown)
    if config.unknown == "occupied":
        return unknown.copy()
    zc = grid.origin[2] + (np.arange(grid.shape[2]) + 0.5) * grid.resolution_m
    return unknown & (zc <= config.unknown_ceiling_m)[None, None, :]


# --------------------------------------------------------------------------- pipelines


class _Clock:
    """Collects per-stage wall times in milliseconds."""

    def __init__(self) -> None:
        self.ms: dict[str, float] = {}
        self._t = time.perf_counter()
        self._t0 = self._t

    def lap(self, name: str) -> None:
        now = time.perf_counter()
        self.ms[name] = (now - self._t) * 1e3
        self._t = now

    def total(self) -> dict[str, float]:
        self.ms["total"] = (time.perf_counter() - self._t0) * 1e3
        return self.ms


def _drop_box_points(points: np.ndarray, boxes: Sequence[ExclusionBox]) -> np.ndarray:
    keep = np.ones(len(points), dtype=bool)
    for b in boxes:
        if b.drop_points:
            keep &= ~points_in_box(points, b)
    return points if keep.all() else points[keep]


def _close_and_fill(initial: np.ndarray, config: OccupancyConfig, clock: _Clock) -> np.ndarray:
    closed = closing(initial, config.closing_radius_vox, config.closing_shape)
    clock.lap("closing")
    filled = gravity_fill(closed)
    clock.lap("gravity")
    return filled


def build_occupancy(depth_m, K, base_T_cam, config: OccupancyConfig = OccupancyConfig(),
                    exclude_pixel_masks: Sequence[np.ndarray] = (),
                    exclude_boxes: Sequence[ExclusionBox] = ()) -> OccupancyMap:
    """M_final of one RGB-D observation (see the module docstring for the stages).

    Args:
        depth_m: (H, W) float z-depth, metres, 0 (or NaN) = no value.
        K: (3, 3) pinhole intrinsics, pixels.
        base_T_cam: (4, 4) pose of the camera optical frame in the base frame F_b.
        config: grid, closing, depth and unknown-space settings.
        exclude_pixel_masks: (H, W) bool masks; their pixels give no points.
        exclude_boxes: boxes cleared from the final map.

    Raises:
        PlanningError: malformed depth, K, pose, mask or box, or a frame with no valid
            depth pixel in range.
    """
    clock = _Clock()
    depth = check_depth(depth_m)
    K = check_intrinsics(K)
    T = check_pose(base_T_cam)
    masks = [_check_mask(m, depth.shape) for m in exclude_pixel_masks]
    boxes = _check_boxes(exclude_boxes)
    grid = config.grid

    valid = depth_validity(depth, config.min_depth_m, config.max_depth_m)
    if not valid.any():
        raise PlanningError(
            f"depth frame has no valid pixels in [{config.min_depth_m}, {config.max_depth_m}] m "
            f"({depth.shape[1]}x{depth.shape[0]}, all 0/NaN or out of range); check the camera "
            "stream and the depth units (metres), or take a new observation")
    if config.min_depth_support > 0:
        valid &= ~unsupported_pixels(depth, valid, config.depth_support_tol_m,
                                     config.min_depth_support)
    depth_f, valid = fill_depth_holes(depth, valid, config.hole_fill_px)
    clock.lap("depth_filter")

    keep = valid.copy()
    for m in masks:
        keep &= ~m
    points = _drop_box_points(backproject(depth_f, K, T, keep), boxes)
    clock.lap("backproject")

    initial, n_in = _voxelise(points, grid, config.min_points_per_voxel)
    clock.lap("voxelise")
    if n_in == 0:
        log.warning("no depth point fell in the workspace %s..%s m (%d points in frame): the "
                    "map holds only the unknown-space policy; is the camera pose right?",
                    grid.lower_m.round(3).tolist(), grid.upper_m.round(3).tolist(), len(points))

    filled = _close_and_fill(initial, config, clock)

    free = observed_free(grid, depth_f, valid, K, T, config.free_margin_vox * grid.resolution_m)
    unknown = ~free & ~filled
    occupied = filled | _unknown_occupied(grid, unknown, config)
    clock.lap("unknown")

    return _finish(grid, occupied, initial, unknown, boxes, clock, len(points), n_in)


def _finish(grid: VoxelGrid, occupied: np.ndarray, initial: np.ndarray, unknown: np.ndarray,
            boxes: Sequence[ExclusionBox], clock: "_Clock", n_points: int,
            n_in: int) -> OccupancyMap:
    """Clear the exclusion boxes (last, never re-filled) and assemble the map."""
    excluded = None
    if boxes:
        excluded = _boxes_mask(grid, boxes)
        occupied &= ~excluded
    clock.lap("exclusions")
    occ = OccupancyMap(grid, occupied, initial, unknown, clock.total(), n_points, n_in, excluded)
    _log_map(occ)
    return occ


def occupancy_from_points(points_base_m: np.ndarray,
                          config: OccupancyConfig = OccupancyConfig(),
                          exclude_boxes: Sequence[ExclusionBox] = (),
                          grid: Optional[VoxelGrid] = None) -> OccupancyMap:
    """M_final from a base-frame point cloud (N, 3), metres, with no camera.

    Voxelise, close, gravity-fill and clear the boxes, as :func:`build_occupancy` does.
    With no camera there is no visibility: ``unknown`` is all False and the unknown
    policy is not applied. ``grid`` overrides the config's workspace grid.
    """
    clock = _Clock()
    p = np.asarray(points_base_m, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or not np.isfinite(p).all():
        raise PlanningError(f"points must be a finite (N, 3) array of base-frame metres; got "
                            f"shape {p.shape}")
    boxes = _check_boxes(exclude_boxes)
    grid = grid if grid is not None else config.grid
    clock.lap("backproject")
    p = _drop_box_points(p, boxes)
    initial, n_in = _voxelise(p, grid, config.min_points_per_voxel)
    clock.lap("voxelise")
    occupied = _close_and_fill(initial, config, clock)
    unknown = np.zeros(grid.shape, dtype=bool)
    clock.lap("unknown")
    occ = _finish(grid, occupied, initial, unknown, boxes, clock, len(p), n_in)
    return occ


def _log_map(occ: OccupancyMap) -> None:
    if log.isEnabledFor(logging.DEBUG):
        t = ", ".join(f"{k} {v:.1f}" for k, v in occ.timings_ms.items())
        log.debug("occupancy %s: %d points (%d in grid), %d initial, %d occupied, %d unknown "
                  "voxels; ms: %s", occ.grid.shape, occ.n_points, occ.n_points_in_grid,
                  int(occ.initial.sum()), int(occ.occupied.sum()), int(occ.unknown.sum()), t)
