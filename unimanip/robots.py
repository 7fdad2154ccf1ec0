"""Robot descriptions: what the agent side may know about its own body.

A :class:`RobotSpec` is the robot's own description (URDF, joint names and limits,
tool centre point, wrist camera mount) -- the same facts a real robot's driver would
publish. Built-in robots are registered in the ``unimanip.robots`` entry-point group
exactly as a third-party package would register its own; :func:`get_robot` looks a
name up there.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from unimanip.errors import ConfigError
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
    fingertip_past_tcp_m: float = 0.025
    """How far the finger pads reach past the tcp along its approach axis (+z), metres.
    Tools keep the fingertips this much plus a margin above the table."""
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


# --- Built-in robots -------------------------------------------------------------------

_ARM_JOINTS = tuple(f"joint{i}" for i in range(1, 7))
_FINGER_JOINTS = ("left_finger_joint", "right_finger_joint")


def urdf_joint_limits(urdf_path: Path, joints: tuple[str, ...]
                      ) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """(lower, upper, velocity) limits of ``joints`` as written in a URDF file.

    The spec reads them from the file so that the two can never disagree. Radians and
    rad/s for revolute joints.
    """
    found = {}
    for joint in ET.parse(urdf_path).getroot().iter("joint"):
        limit = joint.find("limit")
        if limit is not None:
            found[joint.get("name")] = tuple(float(limit.get(k, "nan"))
                                             for k in ("lower", "upper", "velocity"))
    missing = [j for j in joints if j not in found]
    if missing:
        raise ConfigError(f"{urdf_path} has no joint(s) {missing} with a <limit>; "
                          "check the joint names in the robot spec")
    rows = [found[j] for j in joints]
    return tuple(r[0] for r in rows), tuple(r[1] for r in rows), tuple(r[2] for r in rows)


def _builtin(name: str, title: str, notes: str, **numbers) -> RobotSpec:
    urdf = description_path(name, f"{name}.urdf")
    lower, upper, velocity = urdf_joint_limits(urdf, _ARM_JOINTS)
    return RobotSpec(
        name=name, title=title, urdf_path=urdf, arm_joints=_ARM_JOINTS,
        finger_joints=_FINGER_JOINTS, base_link="base_link", flange_link="link6",
        tcp_frame="tcp", camera_frame="wrist_camera_optical", joint_lower=lower,
        joint_upper=upper, velocity_limits=velocity, gripper_max_width_m=0.06,
        gripper_max_force_n=100.0, notes=notes, **numbers)


def galaxea_a1() -> RobotSpec:
    """The Galaxea A1 6-DoF arm with a two-finger gripper and a wrist D435 (fixed base).

    URDF written by us from the public A1 joint table (see descriptions/a1/README.md).
    Speeds: 3.14 rad/s (J1-J3), 6.28 rad/s (J4-J6), simulation-safe values.
    """
    return _builtin(
        "a1", "Galaxea A1",
        notes="Joint table from the public A1 description (FACTS.md); primitive geometry, "
              "gripper, tcp and wrist camera by us. See unimanip/descriptions/a1/README.md.",
        # tcp at (0.25, 0, 0.30) m, approach axis 20 deg off straight down (outwards).
        # Of the two wrist branches, the one with J5 < 0: every joint is then at least
        # 1 rad below its upper limit.
        home_q=(0.0, 1.18, -1.28, 1.5708, -1.33, -1.5708),
        # Camera 0.46 m above the table, optical axis 6 deg off straight down through
        # (0.38, 0, 0); higher is out of reach of J5 (+-95 deg) for a downward view.
        observe_q=(-0.0012, 1.367, -1.6526, 1.5712, -1.4899, -1.572),
        # Top-down tcp poses, every yaw (mod pi), azimuth +-90 deg, solve collision-free
        # from 0.12 m out to 0.58 m at tcp heights 0.01-0.12 m, but only to 0.52 m at
        # 0.20 m (a transit height): 0.50 keeps grasp and transit above it reachable.
        reach_m=0.50,
        min_reach_m=0.15,
    )


def realman_rm65() -> RobotSpec:
    """The Realman RM65-B 6-DoF arm with the same gripper and wrist D435 as the A1.

    URDF written by us from the published modified-DH table (see
    descriptions/rm65/README.md). Speeds 180, 180, 225, 225, 225, 225 deg/s.
    """
    return _builtin(
        "rm65", "Realman RM65-B",
        notes="Modified-DH table and URDF origins from the public RM65-B spec (FACTS.md); "
              "primitive geometry, gripper, tcp and wrist camera by us. See "
              "unimanip/descriptions/rm65/README.md.",
        # tcp at (0.25, 0, 0.30) m, approach axis 20 deg off straight down (outwards).
        home_q=(0.0, 0.17, -1.38, 0.0, -1.58, 0.0),
        # Camera 0.45 m above the table, optical axis 8 deg off straight down through
        # (0.38, 0, 0): about as high as the 0.47 m shoulder-to-wrist reach allows.
        observe_q=(0.0, -0.0018, -0.9774, 0.0, -1.7609, 0.0),
        # Top-down tcp poses, every yaw (mod pi), azimuth +-90 deg, solve collision-free
        # from 0.17 m out to 0.44 m at tcp heights 0.01-0.12 m, but only to 0.40 m at
        # 0.20 m (a transit height): 0.38 keeps grasp and transit above it reachable.
        reach_m=0.38,
        min_reach_m=0.20,
    )
