"""UniManip: zero-shot robot manipulation through a bi-level Agentic Operational Graph."""

from unimanip.embodiment import (
    CameraIntrinsics,
    Embodiment,
    GripperResult,
    JointTrajectory,
    Observation,
    Odometry,
    TrajectoryResult,
    TrajectoryStatus,
)
from unimanip.errors import UniManipError
from unimanip.robots import RobotSpec, get_robot

__version__ = "0.1.0"

__all__ = [
    "CameraIntrinsics",
    "Embodiment",
    "GripperResult",
    "JointTrajectory",
    "Observation",
    "Odometry",
    "RobotSpec",
    "TrajectoryResult",
    "TrajectoryStatus",
    "UniManipError",
    "get_robot",
    "__version__",
]
