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
                           tilt_rad: float = _TILT_RAD, yaw_rad: Optional[float] = None
                           ) -> np.ndarray:
    """(4, 4) optical-frame pose ``height_m`` above ``point_m`` whose axis passes through it.

    ``yaw_rad`` is the heading of image "up" about +z (0: image up = +x, away from the
    robot); by default the radial direction from the base to the point.
    """
    p = np.asarray(point_m, dtype=float)
    if yaw_rad is not None:
        yaw = float(yaw_rad)
    else:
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
            n_seeds: int = 8, tilt_rad: float = _TILT_RAD,
            yaw_rad: Optional[float] = None) -> ViewPose:
    """Joints putting the wrist camera above ``point_m`` (F_b) looking down at it.

    Tries ``height_m`` first and then lower, by ``step_m``, down to ``min_height_m``.
    Raises UnreachableError when no height works.
    """
    frame = kin.spec.camera_frame
    h = height_m
    while h >= min_height_m - 1e-9:
        target = camera_pose_looking_at(point_m, h, tilt_rad, yaw_rad)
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


def footprint_m(height_m: float, fx: float = 615.0, width_px: int = 640,
                height_px: int = 480) -> tuple[float, float]:
    """(across, along) size of a straight-down camera's view of the table, metres.

    ``across`` is along the image x axis (the robot's left-right for the views here),
    ``along`` along the image y axis (towards and away from the robot).
    """
    return height_m * width_px / fx, height_m * height_px / fx


def scan_views(kin: RobotKinematics, q_seed: Sequence[float],
               region_x_m: tuple[float, float] = (0.24, 0.54),
               region_y_m: tuple[float, float] = (-0.32, 0.32),
               height_m: float = 0.46, margin: float = 0.05,
               finger_band: float = 0.22, intrinsics=None) -> list[ViewPose]:
    """Straight-down view poses whose images together cover a table region (F_b metres).

    Returned far row first, each row left to right.

    One wrist view from 0.46 m sees about 0.48 m across and 0.36 m along; the scenes
    spread objects over 0.64 m across, so a single view misses some. The views look
    straight down (image up = +x), laid left to right along y so that every point of
    the region lies at least ``margin`` (a fraction of the image) inside some image;
    objects seen twice are fused by the SOSG's matching. The gripper's fingers hide the
    bottom ``finger_band`` of each image (the side towards the robot), so a row of views
    covers only the rest and sits that much nearer the robot. ``intrinsics`` (a
    CameraIntrinsics) sets the footprint; the D435 colour camera's by default.
    """
    # The height the arm can look straight down from, tried at the region's far left
    # corner (the hardest to reach); the number of views follows from its footprint.
    corner = (region_x_m[1] - 0.1, region_y_m[1] - 0.1, 0.0)
    height_m = look_at(kin, corner, q_seed, height_m=height_m, tilt_rad=0.0,
                       yaw_rad=0.0).height_m
    across, along = footprint_m(height_m, *_image_size(intrinsics))
    views, q = [], np.asarray(q_seed, dtype=float)
    usable_along = along * (1.0 - margin - finger_band)
    shift = _finger_band_shift_m(along, margin, finger_band)
    xs = [x - shift for x in _centres(region_x_m, usable_along)][::-1]   # far row first
    ys = _centres(region_y_m, across * (1.0 - 2.0 * margin))[::-1]  # left to right
    for x in xs:
        for y in ys:
            v = look_at(kin, (x, y, 0.0), q, height_m=height_m, min_height_m=height_m,
                        tilt_rad=0.0, yaw_rad=0.0)
            views.append(v)
            q = v.q
    return views


def look_at_clear_of_fingers(kin: RobotKinematics, point_m: Sequence[float],
                             q_seed: Sequence[float], height_m: float = 0.46,
                             margin: float = 0.05, finger_band: float = 0.22,
                             intrinsics=None) -> ViewPose:
    """A straight-down view (image up = +x) that puts ``point_m`` (F_b) at the centre of
    the part of the image the fingers leave free, not at the image centre: a box centred
    in the image reaches into the bottom ``finger_band`` sooner and reads as cut off.
    Raises UnreachableError like :func:`look_at`."""
    along = footprint_m(height_m - float(point_m[2]), *_image_size(intrinsics))[1]
    shift = _finger_band_shift_m(along, margin, finger_band)
    aim = (float(point_m[0]) - shift, float(point_m[1]), float(point_m[2]))
    return look_at(kin, aim, q_seed, height_m=height_m, tilt_rad=0.0, yaw_rad=0.0)


def _image_size(intrinsics=None) -> tuple[float, int, int]:
    """(fx, width, height) of ``intrinsics``, the D435 colour camera's when None."""
    if intrinsics is None:
        return 615.0, 640, 480
    return intrinsics.fx, intrinsics.width, intrinsics.height


def _finger_band_shift_m(along_m: float, margin: float, finger_band: float) -> float:
    """How far towards the robot (-x) to aim a straight-down view so that a point lands at
    the centre of the image part between the top ``margin`` and the bottom
    ``finger_band`` (fractions), for a view ``along_m`` long on the table, metres."""
    return (finger_band - margin) * along_m / 2.0


def _centres(interval: tuple[float, float], usable: float) -> list[float]:
    """Centres of the fewest windows of width ``usable`` that cover ``interval``."""
    lo, hi = interval
    n = max(1, int(math.ceil((hi - lo) / usable - 1e-9)))
    if n == 1:
        return [0.5 * (lo + hi)]
    half = usable / 2.0
    return list(np.linspace(lo + half, hi - half, n))
