"""Where to put the wrist camera to look at something: view poses by IK on the camera frame.

One wrist view from the observation pose covers about 0.36 m x 0.48 m of table; the
scenes spread objects wider. :func:`look_at` finds joints that put the camera above a
point looking down at it, the way the observation pose looks at the middle of the
workspace: optical axis (z) down with a slight forward tilt, image "down" (y) towards
the robot, image "right" (x) to the robot's right. It tries the requested height
first and comes down in steps when the arm cannot reach that high there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from unimanip.errors import UnreachableError
from unimanip.motion.kinematics import RobotKinematics

_TILT_RAD = math.radians(6.0)
"""Forward tilt of the optical axis from straight down (the observation pose's)."""


@dataclass(frozen=True)
class ViewPose:
    q: np.ndarray
    """(n,) joints, radians."""
    base_T_camera: np.ndarray
    """(4, 4) camera optical frame in F_b at ``q``."""
    height_m: float
    """Camera height above the table plane (z = 0), metres."""


def camera_pose_looking_at(point_m: Sequence[float], height_m: float,
                           tilt_rad: float = _TILT_RAD) -> np.ndarray:
    """(4, 4) optical-frame pose ``height_m`` above ``point_m`` whose axis passes through it."""
    p = np.asarray(point_m, dtype=float)
    yaw = math.atan2(p[1], p[0]) if np.hypot(p[0], p[1]) > 1e-6 else 0.0
    radial = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    z = -math.cos(tilt_rad) * np.array([0.0, 0.0, 1.0]) + math.sin(tilt_rad) * radial
    x = np.cross(np.array([0.0, 0.0, 1.0]), radial)   # image right = robot's right
    x = -x / np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    rise = height_m - p[2]
    T[:3, 3] = p - z * (rise / -z[2])
    return T


def look_at(kin: RobotKinematics, point_m: Sequence[float], q_seed: Sequence[float],
            height_m: float = 0.46, min_height_m: float = 0.28, step_m: float = 0.03,
            pos_tol_m: float = 0.01, rot_tol_rad: float = 0.05,
            n_seeds: int = 8) -> ViewPose:
    """Joints putting the wrist camera above ``point_m`` (F_b) looking down at it.

    Tries ``height_m`` first and then lower, by ``step_m``, down to ``min_height_m``.
    Raises UnreachableError when no height works.
    """
    frame = kin.spec.camera_frame
    h = height_m
    while h >= min_height_m - 1e-9:
        target = camera_pose_looking_at(point_m, h)
        sol = kin.solve_ik_multi(target, q_seed, n_seeds=n_seeds, frame=frame,
                                 pos_tol_m=pos_tol_m, rot_tol_rad=rot_tol_rad)
        if sol.success:
            return ViewPose(sol.q, kin.frame_pose(sol.q, frame), h)
        h -= step_m
    raise UnreachableError(f"the wrist camera cannot look down at {np.round(point_m, 3).tolist()} m "
                           f"from any height between {min_height_m} and {height_m} m; the point "
                           "is outside the arm's reach")


def project(base_T_camera: np.ndarray, K: np.ndarray, point_m: Sequence[float]
            ) -> Optional[np.ndarray]:
    """Pixel (u, v) of a base-frame point in a camera, or None if it is behind the camera."""
    R, t = base_T_camera[:3, :3], base_T_camera[:3, 3]
    pc = R.T @ (np.asarray(point_m, dtype=float) - t)
    if pc[2] <= 1e-9:
        return None
    uvw = np.asarray(K) @ (pc / pc[2])
    return uvw[:2]
