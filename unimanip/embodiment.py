"""The Embodiment protocol: everything the agent side may see of, and do with, a robot.

A real robot would give the agent exactly this: RGB-D frames from the wrist camera
with their intrinsics and pose, proprioception, and a few commands. ``unimanip.sim``
implements it with pybullet; a ROS 2 or vendor-SDK driver would implement the same.
Nothing here exposes object poses, ids or segmentation.

Frames: every pose is a 4x4 SE(3) matrix in the robot base frame F_b unless its name
says otherwise. Units: metres, radians, seconds, newtons.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Optional, Protocol, runtime_checkable

import numpy as np

from unimanip.errors import RobotError
from unimanip.robots import RobotSpec


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of one aligned RGB-D stream, pixels."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @property
    def K(self) -> np.ndarray:
        """The 3x3 camera matrix."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def vertical_fov_rad(self) -> float:
        return float(2.0 * np.arctan2(self.height / 2.0, self.fy))

    def scaled(self, width: int, height: int) -> "CameraIntrinsics":
        """The same optics at another resolution (the sensor is cropped/binned uniformly)."""
        sx, sy = width / self.width, height / self.height
        return CameraIntrinsics(width, height, self.fx * sx, self.fy * sy,
                                (self.cx + 0.5) * sx - 0.5, (self.cy + 0.5) * sy - 0.5)


@dataclass(frozen=True)
class Odometry:
    """Planar pose and velocity of a mobile base in its odometry frame."""

    x_m: float = 0.0
    y_m: float = 0.0
    yaw_rad: float = 0.0
    v_mps: float = 0.0
    omega_radps: float = 0.0


@dataclass
class Observation:
    """One synchronous snapshot from the robot's own sensors."""

    rgb: np.ndarray
    """(H, W, 3) uint8, wrist camera."""
    depth: np.ndarray
    """(H, W) float32, metres along the optical axis; 0 where the sensor gave no value."""
    intrinsics: CameraIntrinsics
    base_T_camera: np.ndarray
    """(4, 4) pose of the camera optical frame (z forward, x right, y down) in F_b."""
    joint_positions: np.ndarray
    """(n,) arm joint angles, radians, in ``RobotSpec.arm_joints`` order."""
    gripper_opening_m: float
    """Distance between the finger pads, metres."""
    base_T_tcp: np.ndarray
    """(4, 4) pose of the tool centre point in F_b."""
    stamp_s: float = 0.0
    """Robot clock (simulation time), seconds."""
    odometry: Optional[Odometry] = None
    """Base odometry for mobile bodies, else None."""


@dataclass
class RobotState:
    """Proprioception alone: what the robot reports without a camera frame (cheap; a real
    arm streams it at hundreds of hertz, the camera at 30)."""

    joint_positions: np.ndarray
    """(n,) arm joint angles, radians."""
    gripper_opening_m: float
    base_T_tcp: np.ndarray
    """(4, 4) tool centre point in F_b."""
    stamp_s: float = 0.0
    odometry: Optional[Odometry] = None


@dataclass
class JointTrajectory:
    """A time-stamped joint-space path: ``positions[i]`` is to be reached at ``times_s[i]``."""

    times_s: np.ndarray
    """(N,) strictly increasing, seconds from the start of execution; first is 0."""
    positions: np.ndarray
    """(N, n) arm joint angles, radians."""

    def __post_init__(self) -> None:
        self.times_s = np.asarray(self.times_s, dtype=float).reshape(-1)
        self.positions = np.atleast_2d(np.asarray(self.positions, dtype=float))

    def validate(self, spec: RobotSpec, velocity_margin: float = 1.05) -> None:
        """Raise RobotError unless the trajectory is well-formed and within limits."""
        t, q = self.times_s, self.positions
        if q.ndim != 2 or q.shape[1] != spec.dof:
            raise RobotError(f"trajectory has shape {q.shape}; expected (N, {spec.dof})")
        if len(t) != len(q) or len(t) < 1:
            raise RobotError(f"trajectory has {len(t)} time stamps for {len(q)} points")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
            raise RobotError("trajectory contains NaN or infinite values")
        if abs(t[0]) > 1e-9 or np.any(np.diff(t) <= 0):
            raise RobotError("trajectory time stamps must start at 0 and strictly increase")
        if not all(spec.within_limits(row, tol=1e-4) for row in q):
            worst = np.argmax(np.maximum(q - spec.joint_upper, np.array(spec.joint_lower) - q).max(1))
            raise RobotError(f"trajectory point {worst} is outside the joint limits of {spec.name}")
        if len(t) > 1:
            speed = np.abs(np.diff(q, axis=0)) / np.diff(t)[:, None]
            over = speed / (np.asarray(spec.velocity_limits) * velocity_margin)
            if np.any(over > 1.0):
                seg, joint = np.unravel_index(np.argmax(over), over.shape)
                raise RobotError(
                    f"trajectory segment {seg} moves {spec.arm_joints[joint]} at "
                    f"{speed[seg, joint]:.2f} rad/s, over its limit "
                    f"{spec.velocity_limits[joint]:.2f} rad/s; slow it down"
                )


class TrajectoryStatus(str, enum.Enum):
    REACHED = "reached"
    """The last point was reached within tolerance."""
    CONTACT = "contact"
    """Stopped early: an unexpected contact force on the arm."""
    LIMIT = "limit"
    """Refused or stopped at a joint, velocity or workspace limit."""
    TIMEOUT = "timeout"
    """Time ran out before the last point was reached (e.g. blocked)."""


@dataclass
class TrajectoryResult:
    """What happened when a joint trajectory was executed."""

    status: TrajectoryStatus
    final_q: np.ndarray
    """(n,) joint angles when execution ended, radians."""
    duration_s: float
    message: str = ""
    contacts: list[str] = field(default_factory=list)
    """Names of what the arm touched when it stopped for contact."""

    @property
    def reached(self) -> bool:
        return self.status is TrajectoryStatus.REACHED


@dataclass
class GripperResult:
    """What the gripper did."""

    opening_m: float
    """Final distance between the finger pads, metres."""
    commanded_m: float
    """Width that was asked for, metres."""
    blocked: bool
    """True when the fingers stopped short of the command (something between them)."""


@runtime_checkable
class Embodiment(Protocol):
    """A robot the agent can drive. Use as a context manager: ``with body: ...``."""

    spec: RobotSpec

    def connect(self) -> None: ...

    def close(self) -> None: ...

    def observe(self) -> Observation: ...

    def state(self) -> RobotState: ...

    def follow_joint_trajectory(self, trajectory: JointTrajectory,
                                stop_on_contact: bool = True) -> TrajectoryResult: ...

    def set_gripper(self, width_m: float, force_n: float = 40.0) -> GripperResult: ...

    @property
    def is_mobile(self) -> bool: ...

    def drive(self, v_mps: float, omega_radps: float, duration_s: float) -> Odometry: ...

    def odometry(self) -> Optional[Odometry]: ...


class EmbodimentBase:
    """Lifecycle and defaults shared by implementations (a fixed arm by default)."""

    spec: RobotSpec

    def connect(self) -> None:  # pragma: no cover - trivial default
        pass

    def close(self) -> None:  # pragma: no cover - trivial default
        pass

    def __enter__(self):
        self.connect()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def is_mobile(self) -> bool:
        return False

    def state(self) -> RobotState:
        """Proprioception; this default takes a whole observation (override it cheaply)."""
        obs = self.observe()  # type: ignore[attr-defined]
        return RobotState(obs.joint_positions, obs.gripper_opening_m, obs.base_T_tcp,
                          obs.stamp_s, obs.odometry)

    def drive(self, v_mps: float, omega_radps: float, duration_s: float) -> Odometry:
        raise RobotError(f"{self.spec.title} is a fixed arm; it has no base to drive")

    def odometry(self) -> Optional[Odometry]:
        return None
