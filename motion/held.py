"""Clearance of a held object: the distance field a carry plans the tcp through.

f_plan searches positions of the tool centre point, a ball of radius r_safe. An object
in the hand reaches farther: a 15 cm bottle held across its middle sticks out 7.5 cm
either side of the tcp and hangs below it. Planning the tcp with a ball that covers the
whole object, whatever way it turns, is safe but walls the hand in wherever something
stands within the object's length of the start (the object was just lifted from among
others). Instead, the held object's own sample points are carried along: at each voxel
``u`` the field is the least Φ over ``u + R(ψ) o_i``, the object's points ``o_i``
(offsets from the tcp in F_b at the start) turned about the vertical by each heading
change ψ the motion makes (the carry turns its heading from the start's to the goal's
on the way; intermediate headings are sampled). Combined with the tcp's own Φ as

    Φ_carry(u) = min(Φ(u), Φ_held(u) + r_safe - held_clearance),

the search's test Φ_carry >= r_safe keeps the tcp r_safe clear and every point of the
held object ``held_clearance`` clear, and the escape and dock tests (1 cm) are
unchanged. Offsets are rounded to whole voxels (an error under half a voxel diagonal);
the space beyond the grid counts as free, the ESDF's convention.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from unimanip.motion.grid import VoxelGrid

SAMPLE_SPACING_M = 0.04
"""Largest spacing of a held object's sample points along each side of its box, metres:
below the width of anything thin (a post, a bin wall seen as 1 cm voxels and closed)."""
HEADING_STEP_RAD = 0.35
"""Largest heading change between sampled headings of a carry, radians."""


def box_sample_points(T: np.ndarray, extents_m: Sequence[float],
                      spacing_m: float = SAMPLE_SPACING_M) -> np.ndarray:
    """(N, 3) points on and in a box (pose ``T``, full side lengths ``extents_m``): a grid
    at most ``spacing_m`` apart along each side, corners included. F of ``T``."""
    axes = [np.linspace(-e / 2, e / 2, max(2, int(math.ceil(e / spacing_m)) + 1))
            for e in np.asarray(extents_m, dtype=float)]
    local = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return local @ np.asarray(T)[:3, :3].T + np.asarray(T)[:3, 3]


def headings_between(yaw_start_rad: float, yaw_goal_rad: float,
                     step_rad: float = HEADING_STEP_RAD) -> np.ndarray:
    """Heading changes from the start's, 0 .. the shortest turn to the goal's, sampled at
    most ``step_rad`` apart (the carry slerps its orientation the shortest way)."""
    turn = (yaw_goal_rad - yaw_start_rad + math.pi) % (2 * math.pi) - math.pi
    n = max(2, int(math.ceil(abs(turn) / step_rad)) + 1)
    return np.linspace(0.0, turn, n)


def voxel_offsets(offsets_m: np.ndarray, headings_rad: Sequence[float],
                  resolution_m: float) -> np.ndarray:
    """(M, 3) distinct whole-voxel shifts of ``offsets_m`` (N, 3; F_b, from the tcp)
    turned about the vertical by each of ``headings_rad``."""
    out = []
    for psi in headings_rad:
        c, s = math.cos(psi), math.sin(psi)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        out.append(np.rint(np.asarray(offsets_m, dtype=float) @ R.T / resolution_m))
    return np.unique(np.vstack(out).astype(np.int64), axis=0)


def held_phi(phi: np.ndarray, grid: VoxelGrid, offsets_m: np.ndarray,
             headings_rad: Sequence[float]) -> np.ndarray:
    """Φ_held: at each voxel, the least Φ over the held object's points placed from it
    (``offsets_m`` (N, 3) from the tcp in F_b, turned by each of ``headings_rad``).
    Points beyond the grid read +inf (free). Same shape and dtype as ``phi``."""
    phi = np.asarray(phi)
    shifts = voxel_offsets(offsets_m, headings_rad, grid.resolution_m)
    pad = np.abs(shifts).max(axis=0) if len(shifts) else np.zeros(3, dtype=np.int64)
    padded = np.pad(phi, [(int(p), int(p)) for p in pad], constant_values=np.inf)
    nx, ny, nz = phi.shape
    out = np.full(phi.shape, np.inf, dtype=phi.dtype)
    for dx, dy, dz in shifts:
        x0, y0, z0 = pad[0] + dx, pad[1] + dy, pad[2] + dz
        np.minimum(out, padded[x0:x0 + nx, y0:y0 + ny, z0:z0 + nz], out=out)
    return out


def carry_phi(phi: np.ndarray, grid: VoxelGrid, offsets_m: np.ndarray,
              headings_rad: Sequence[float], r_safe_m: float,
              held_clearance_m: float) -> np.ndarray:
    """Φ_carry = min(Φ, Φ_held + r_safe - held_clearance) (see the module docstring)."""
    shifted = held_phi(phi, grid, offsets_m, headings_rad)
    return np.minimum(np.asarray(phi), shifted + np.float32(r_safe_m - held_clearance_m))
