"""Orientation synthesis along a Cartesian path: Slerp with the shortest-arc rule.

The A* planner gives tcp positions only; the paper (IV-C, "Safety-Aware Trajectory
Generation") completes them to 6-DoF waypoints by spherical linear interpolation between
the start and goal orientations,

    Slerp(xi_s, xi_g; alpha) = sin((1 - alpha) theta) / sin(theta) * xi_s
                               + sin(alpha theta) / sin(theta) * xi_g,
    theta = arccos(xi_s . xi_g),

after negating xi_g when xi_s . xi_g < 0, so the rotation takes the shorter of the two
arcs that represent it (q and -q are the same rotation: S^3 double-covers SO(3)).

Conventions:

* Quaternions are scalar-last ``(x, y, z, w)``, as scipy's ``Rotation.as_quat`` and
  pybullet use (and :mod:`unimanip.geometry`). A rotation matrix ``R`` maps vectors from
  the tcp frame to the base frame F_b.
* Positions are metres in the base frame F_b; angles are radians.
* A 7-D waypoint is ``[x, y, z, qx, qy, qz, qw]``.

Unlike the paper's alpha = i / L (uniform in the waypoint index), :func:`waypoints_7d`
uses the cumulative arc-length fraction of the position path, so the tcp turns at a
constant rate per metre travelled even where the waypoints are unevenly spaced (A*
paths mix axis and diagonal steps).
"""

from __future__ import annotations

import math
from typing import Union

import numpy as np
from scipy.spatial.transform import Rotation

from unimanip.errors import KinematicsError

ArrayLike = Union[np.ndarray, list, tuple, float]

_MIN_NORM = 1e-9
"""A quaternion shorter than this has no meaningful direction."""
_SMALL_ANGLE_RAD = 1e-6
"""Below this arc angle the Slerp weights are 0/0; linear interpolation is exact to
second order there (and renormalised)."""


class QuaternionError(KinematicsError):
    """A quaternion (or rotation matrix) is malformed: wrong shape, NaN/inf or zero length."""


def normalise_quat(q: ArrayLike) -> np.ndarray:
    """The unit quaternion(s) along ``q``: shape ``(4,)`` or ``(N, 4)``, (x, y, z, w).

    The paper normalises the target quaternion before optimisation so the orientation
    error is well defined. The sign is kept (``q`` and ``-q`` are the same rotation).
    Raises :class:`QuaternionError` for a wrong shape, a non-finite entry or a norm below
    1e-9 (there is no rotation to recover from a zero quaternion).
    """
    a = np.asarray(q, dtype=float)
    if a.ndim not in (1, 2) or a.shape[-1] != 4:
        raise QuaternionError(f"quaternion must have shape (4,) or (N, 4) in (x, y, z, w) "
                              f"order; got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        where = "" if a.ndim == 1 else f" in row {int(np.flatnonzero(~np.isfinite(a).all(1))[0])}"
        raise QuaternionError(f"quaternion has a non-finite entry (NaN or inf){where}: "
                              f"{a if a.ndim == 1 else a[~np.isfinite(a).all(1)][0]!r}")
    n = np.linalg.norm(a, axis=-1, keepdims=True)
    if np.any(n < _MIN_NORM):
        raise QuaternionError(f"quaternion has (near) zero length {float(n.min()):.3g}; it "
                              "represents no rotation")
    return a / n


def slerp(q_s: ArrayLike, q_g: ArrayLike, t: ArrayLike) -> np.ndarray:
    """Spherical linear interpolation from ``q_s`` (t = 0) to ``q_g`` (t = 1), (x, y, z, w).

    Both inputs are normalised first. The shortest-arc rule is explicit: when
    ``q_s . q_g < 0``, ``q_g`` is replaced by ``-q_g`` (the same rotation), so the path
    turns through the rotation angle ``2 theta <= pi`` rather than ``2 pi - 2 theta``.
    The result at t = 1 may therefore be ``-q_g``; as a rotation it equals ``q_g``.

    ``t`` is a scalar (returns ``(4,)``) or a 1-D array (returns ``(len(t), 4)``); values
    outside [0, 1] extrapolate along the same great circle. Equal steps in ``t`` give
    equal rotation-angle steps (constant angular speed).
    """
    xs, xg = normalise_quat(q_s), normalise_quat(q_g)
    if xs.ndim != 1 or xg.ndim != 1:
        raise QuaternionError(f"slerp takes two single quaternions; got shapes {xs.shape} "
                              f"and {xg.shape}")
    ta = np.asarray(t, dtype=float)
    scalar = ta.ndim == 0
    ta = np.atleast_1d(ta)
    if ta.ndim != 1 or not np.all(np.isfinite(ta)):
        raise KinematicsError(f"slerp parameter t must be a finite scalar or 1-D array; got {t!r}")
    dot = float(xs @ xg)
    if dot < 0.0:  # shortest arc on S^3 (double cover of SO(3))
        xg, dot = -xg, -dot
    theta = math.acos(min(1.0, dot))
    if theta < _SMALL_ANGLE_RAD:
        out = (1.0 - ta)[:, None] * xs + ta[:, None] * xg
    else:
        s = math.sin(theta)
        w_s, w_g = np.sin((1.0 - ta) * theta) / s, np.sin(ta * theta) / s
        out = w_s[:, None] * xs + w_g[:, None] * xg
    out /= np.linalg.norm(out, axis=1, keepdims=True)  # exact unit norm despite rounding
    return out[0] if scalar else out


def quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of a 3x3 rotation matrix (base-frame axes of the tcp).

    Raises :class:`QuaternionError` for a wrong shape or non-finite entries; a slightly
    non-orthonormal matrix is mapped to the nearest rotation (scipy's method).
    """
    Ra = np.asarray(R, dtype=float)
    if Ra.shape != (3, 3) or not np.all(np.isfinite(Ra)):
        raise QuaternionError(f"rotation must be a finite 3x3 matrix; got shape {Ra.shape}")
    if np.linalg.det(Ra) <= 0.0:
        raise QuaternionError(f"3x3 block is not a rotation (det = {np.linalg.det(Ra):.3g})")
    return Rotation.from_matrix(Ra).as_quat()


def interpolate_orientations(R_start: np.ndarray, R_goal: np.ndarray,
                             fractions: ArrayLike) -> np.ndarray:
    """``(M, 3, 3)`` rotations along the shortest arc from ``R_start`` to ``R_goal``.

    ``fractions`` (M,) are the Slerp parameters (0 = start, 1 = goal).
    """
    f = np.atleast_1d(np.asarray(fractions, dtype=float))
    quats = slerp(quat_from_matrix(R_start), quat_from_matrix(R_goal), f)
    return Rotation.from_quat(quats).as_matrix().reshape(len(f), 3, 3)


def arc_length_fractions(points_m: np.ndarray) -> np.ndarray:
    """``(M,)`` cumulative arc-length fraction of each point of a polyline, 0 ... 1.

    A single point gives ``[1.0]`` (it is the goal); a polyline of zero length (all
    points equal) falls back to the index fraction i / (M - 1), the paper's alpha = i/L.
    """
    P = _check_points(points_m)
    M = len(P)
    if M == 1:
        return np.ones(1)
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    if cum[-1] <= 1e-12:
        return np.linspace(0.0, 1.0, M)
    return cum / cum[-1]


def waypoints_7d(points_m: np.ndarray, start_T: np.ndarray, goal_T: np.ndarray) -> np.ndarray:
    """``(M, 7)`` waypoints ``[x, y, z, qx, qy, qz, qw]`` along a Cartesian tcp path.

    ``points_m`` (M, 3) are base-frame positions (metres), e.g. the A* path mapped to
    metric coordinates; they are kept as given (the start/goal translations of
    ``start_T``/``goal_T`` are not substituted). Orientations are the Slerp from the
    rotation of ``start_T`` to that of ``goal_T`` at each point's cumulative arc-length
    fraction (:func:`arc_length_fractions`), so the angular speed per metre of path is
    constant. Consecutive quaternions are sign-continuous (no flip between neighbours).
    """
    P = _check_points(points_m)
    for name, T in (("start_T", start_T), ("goal_T", goal_T)):
        Ta = np.asarray(T)
        if Ta.shape != (4, 4):
            raise KinematicsError(f"{name} must be a 4x4 pose; got shape {Ta.shape}")
    f = arc_length_fractions(P)
    quats = slerp(quat_from_matrix(np.asarray(start_T)[:3, :3]),
                  quat_from_matrix(np.asarray(goal_T)[:3, :3]), f)
    return np.hstack([P, quats])


def poses_from_waypoints(waypoints: np.ndarray) -> np.ndarray:
    """``(M, 4, 4)`` base-frame poses from ``(M, 7)`` waypoints [x, y, z, qx, qy, qz, qw].

    Quaternions are normalised (the paper's ||xi_des|| = 1); a NaN, infinite or zero
    quaternion raises :class:`QuaternionError` naming the waypoint.
    """
    W = np.asarray(waypoints, dtype=float)
    if W.ndim != 2 or W.shape[1] != 7:
        raise KinematicsError(f"waypoints must have shape (M, 7) [x, y, z, qx, qy, qz, qw]; "
                              f"got {W.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(W), axis=1))
    if bad.size:
        raise QuaternionError(f"waypoint {int(bad[0])} has a non-finite entry: {W[bad[0]]!r}")
    norms = np.linalg.norm(W[:, 3:], axis=1)
    zero = np.flatnonzero(norms < _MIN_NORM)
    if zero.size:
        raise QuaternionError(f"waypoint {int(zero[0])} has a zero-length quaternion")
    T = np.tile(np.eye(4), (len(W), 1, 1))
    if len(W):
        T[:, :3, :3] = Rotation.from_quat(W[:, 3:] / norms[:, None]).as_matrix()
    T[:, :3, 3] = W[:, :3]
    return T


def _check_points(points_m: np.ndarray) -> np.ndarray:
    P = np.asarray(points_m, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3 or len(P) == 0:
        raise KinematicsError(f"path points must have shape (M, 3), M >= 1, metres in F_b; "
                              f"got {P.shape}")
    if not np.all(np.isfinite(P)):
        raise KinematicsError("path points contain NaN or inf")
    return P
