"""Robot descriptions: what the agent side may know about its own body.

A :class:`RobotSpec` is the robot's own description (URDF, joint names and limits,
tool centre point, wrist camera mount) -- the same facts a real robot's driver would
publish. Built-in robots are registered in the ``unimanip.robots`` entry-point group
exactly as a third-party package would register its own; :func:`get_robot` looks a
name up there.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from unimanip.registry import Registry


@dataclass(frozen=True)
class RobotSpec:
    """A robot arm with a two-finger gripper and an eye-in-hand camera."""

    name: str
    """Registry name, e.g. ``"a1"``."""
    title: str
    """Human-readable name, e.g. ``"Galaxea A1"``."""
    urdf_path: Path
    """The URDF file (primitive geometry, written by us from public joint tables)."""
    arm_joints: tuple[str, ...]
    """Revolute arm joints in chain order (base to wrist)."""
    finger_joints: tuple[str, str]
    """The two prismatic finger joints; the gripper opening is the sum of both, metres."""
    base_link: str
    """The URDF root link: its frame is the robot base frame F_b."""
    flange_link: str
    """The last arm link; the gripper is mounted on it."""
    tcp_frame: str
    """The tool centre point between the fingertips; +z is the approach axis."""
    camera_frame: str
    """The wrist camera's optical frame (z forward, x right, y down)."""
    joint_lower: tuple[float, ...]
    """Lower joint limits of ``arm_joints``, radians."""
    joint_upper: tuple[float, ...]
    """Upper joint limits of ``arm_joints``, radians."""
    velocity_limits: tuple[float, ...]
    """Joint speed limits of ``arm_joints``, rad/s (simulation-safe values)."""
    gripper_max_width_m: float = 0.06
    """Largest opening between the finger pads, metres."""
    gripper_max_force_n: float = 100.0
    """Rated grip force, newtons."""
    home_q: tuple[float, ...] = ()
    """A compact, collision-free rest configuration, radians."""
    observe_q: tuple[float, ...] = ()
    """Configuration from which the wrist camera looks down at the table workspace."""
    reach_m: float = 0.6
    """Horizontal distance from the base axis that top-down grasps can reach, metres."""
    min_reach_m: float = 0.2
    """Closest horizontal distance for comfortable top-down grasps, metres."""
    notes: str = field(default="", compare=False)
    """Where the numbers came from and what we changed."""

    @property
    def dof(self) -> int:
        return len(self.arm_joints)

    def clip(self, q) -> np.ndarray:
        """Joint vector clipped into the limits."""
        return np.clip(np.asarray(q, dtype=float), self.joint_lower, self.joint_upper)

    def within_limits(self, q, tol: float = 1e-6) -> bool:
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= np.asarray(self.joint_lower) - tol)
                    and np.all(q <= np.asarray(self.joint_upper) + tol))


def description_path(robot: str, filename: str) -> Path:
    """Path of a packaged robot-description file, e.g. ``("a1", "a1.urdf")``."""
    return Path(str(resources.files("unimanip.descriptions") / robot / filename))


ROBOTS: Registry[RobotSpec] = Registry("unimanip.robots", kind="robot")


def get_robot(name: str) -> RobotSpec:
    """The robot registered under ``name`` (raises PluginError listing the known ones)."""
    return ROBOTS.get(name)
