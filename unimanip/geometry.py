"""SE(3) helpers shared by every module.

Poses are 4x4 homogeneous matrices (float64) that map points from the child frame to
the parent frame: ``p_parent = T_parent_child @ p_child``. Names say the frames, e.g.
``base_T_camera``. Quaternions are scalar-last ``(x, y, z, w)`` as in pybullet and
scipy unless a name says otherwise.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def pose(position=(0.0, 0.0, 0.0), quat_xyzw=(0.0, 0.0, 0.0, 1.0)) -> np.ndarray:
    """A 4x4 pose from a position (metres) and a unit quaternion (x, y, z, w)."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(np.asarray(quat_xyzw, dtype=float)).as_matrix()
    T[:3, 3] = np.asarray(position, dtype=float)
    return T


def pose_from_rpy(position=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    """A 4x4 pose from a position and URDF-style fixed-axis roll, pitch, yaw (radians)."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
    T[:3, 3] = np.asarray(position, dtype=float)
    return T


def position(T: np.ndarray) -> np.ndarray:
    """The translation part of a pose, metres."""
    return np.asarray(T)[:3, 3].copy()


def quat_xyzw(T: np.ndarray) -> np.ndarray:
    """The rotation part of a pose as a unit quaternion (x, y, z, w)."""
    return Rotation.from_matrix(np.asarray(T)[:3, :3]).as_quat()


def invert(T: np.ndarray) -> np.ndarray:
    """The inverse of a rigid transform, without a general matrix inverse."""
    R = T[:3, :3]
    Ti = np.eye(4)
    Ti[:3, :3] = R.T
    Ti[:3, 3] = -R.T @ T[:3, 3]
    return Ti


def rotation_angle(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Geodesic angle (radians) between two rotation matrices."""
    cos = (np.trace(R_a.T @ R_b) - 1.0) / 2.0
    return float(np.arccos(np.clip(cos, -1.0, 1.0)))


def top_down(position_m, yaw_rad: float = 0.0) -> np.ndarray:
    """A pose whose +z axis points straight down (a top-down approach), rotated by yaw.

    The x axis lies in the horizontal plane at angle ``yaw_rad`` from the base +x axis.
    """
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    x = np.array([c, s, 0.0])
    z = np.array([0.0, 0.0, -1.0])
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = x, y, z
    T[:3, 3] = np.asarray(position_m, dtype=float)
    return T
