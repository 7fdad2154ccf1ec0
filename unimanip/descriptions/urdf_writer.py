"""Generate the packaged URDFs of the built-in arms from their public joint tables.

The Galaxea A1 and the Realman RM65-B are written by us from the public joint tables
collected in the project's FACTS (see each robot folder's README.md), with primitive
geometry only: cylinders around joint axes and along links, boxes for the gripper and
the camera. Both arms carry the same two-finger gripper with a wrist camera, built once
by :func:`gripper_and_camera` in the ``gripper_base`` frame, so the tool conventions are
identical on every arm:

* ``gripper_base`` / ``tcp``: +z is the approach axis (pointing out of the gripper),
  the fingers close along +-y (``left_finger`` on +y), the wrist camera sits on the +x
  side. ``tcp`` is ``gripper_base`` shifted by :data:`TCP_Z_M` along +z: the point
  between the pad centres, where a grasped object's centre belongs.
* Finger joints: prismatic, 0..0.03 m each; a finger's position is its pad's distance
  from the centre plane, so the opening (pad to pad) is the sum of both.
* ``wrist_camera_link``: the D435 body, ROS body convention (x forward, y left, z up);
  ``wrist_camera_optical``: z forward, x right, y down. Image down points towards the
  fingers, image right towards ``left_finger``.

Masses are split over a link's primitives in proportion to their volume, and each
link's inertia is that of its primitives (products of inertia dropped, which keeps the
tensor physically valid and identical in pybullet and pinocchio).

Run ``python -m unimanip.descriptions.urdf_writer`` to rewrite the checked-in files, or
with ``--check`` to only report (exit status 1) whether they are out of date.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Sequence

import numpy as np
from scipy.spatial.transform import Rotation

Vec3 = tuple[float, float, float]

DESCRIPTIONS_DIR = Path(__file__).resolve().parent
"""Folder holding one sub-folder per robot (``a1/a1.urdf``, ``rm65/rm65.urdf``)."""

# --- Shared gripper (all lengths in metres, in the gripper_base frame) --------------

FINGER_ORIGIN_M: Vec3 = (0.011914, 0.014, 0.003125)
"""``left_finger`` joint origin. It is the A1 finger origin of FACTS, seg6 (-0.014,
+0.011914, 0.003125), expressed in gripper_base (= seg6 turned +90 deg about z); the
right finger sits at the point reflection about the approach axis, rotated by pi."""
FINGER_STROKE_M = 0.03
"""Travel of each finger, metres: the opening runs from 0 (pads touching) to 0.06."""
FINGER_EFFORT_N = 50.0
"""Force limit of each finger joint (two fingers: 100 N grip force)."""
FINGER_VELOCITY_MPS = 0.05
"""Speed limit of each finger joint (the opening changes at up to 0.1 m/s)."""
TCP_Z_M = 0.14
"""Distance of the tool centre point from the flange along the approach axis."""
PAD_SIZE_M: Vec3 = (0.02, 0.02, 0.05)
"""Finger pad box: width (x), thickness (y, closing axis), length (z, approach axis)."""
PALM_Z_M = 0.09
"""Front face of the gripper housing. The fingertips reach 7.5 cm beyond it, so objects
up to about 5 cm tall fit between the fingers from the top without the palm touching
them or the table; one 5 cm tall held at its centre clears the palm by 2.5 cm."""
CAMERA_BODY_M: Vec3 = (0.025, 0.09, 0.025)
"""RealSense D435 body in its own frame: depth (x, forward), width (y), height (z)."""
CAMERA_OFFSET_X_M = 0.07
"""Camera body centre, sideways from the approach axis along gripper_base +x."""
CAMERA_Z_M = 0.05
"""Camera body centre along the approach axis."""
CAMERA_TILT_RAD = math.radians(15.0)
"""Optical axis tilted from the approach axis towards it, so the region just beyond
the fingertips is in view and the fingertips show at the bottom edge of the image."""

MATERIALS: dict[str, tuple[float, float, float, float]] = {
    "white": (0.85, 0.85, 0.85, 1.0),
    "grey": (0.55, 0.56, 0.58, 1.0),
    "dark": (0.22, 0.22, 0.24, 1.0),
    "black": (0.05, 0.05, 0.05, 1.0),
    "pad": (0.12, 0.35, 0.75, 1.0),
}
"""Colours by material name, RGBA in [0, 1]."""


# --- Description model ---------------------------------------------------------------


@dataclass(frozen=True)
class Shape:
    """One primitive, used both as visual and (unless ``collide`` is False) collision."""

    kind: Literal["box", "cylinder", "sphere"]
    size: tuple[float, ...]
    """box: (x, y, z) edges; cylinder: (radius, length) along its local z; sphere: (radius,)."""
    xyz: Vec3 = (0.0, 0.0, 0.0)
    """Centre in the link frame, metres."""
    rpy: Vec3 = (0.0, 0.0, 0.0)
    """Orientation in the link frame, URDF fixed-axis roll, pitch, yaw, radians."""
    material: str = "grey"
    collide: bool = True

    @property
    def volume_m3(self) -> float:
        if self.kind == "box":
            return self.size[0] * self.size[1] * self.size[2]
        if self.kind == "cylinder":
            return math.pi * self.size[0] ** 2 * self.size[1]
        return 4.0 / 3.0 * math.pi * self.size[0] ** 3

    def inertia_about_centre(self, mass_kg: float) -> np.ndarray:
        """(3, 3) inertia of a solid primitive of this mass about its centre, in the link frame."""
        if self.kind == "box":
            x, y, z = self.size
            diag = mass_kg / 12.0 * np.array([y * y + z * z, x * x + z * z, x * x + y * y])
        elif self.kind == "cylinder":
            r, h = self.size
            side = mass_kg / 12.0 * (3.0 * r * r + h * h)
            diag = np.array([side, side, 0.5 * mass_kg * r * r])
        else:
            diag = np.full(3, 0.4 * mass_kg * self.size[0] ** 2)
        R = Rotation.from_euler("xyz", self.rpy).as_matrix()
        return R @ np.diag(diag) @ R.T


@dataclass(frozen=True)
class Link:
    name: str
    mass_kg: float
    """Total mass; tiny for the massless tcp and optical frames (pybullet needs one)."""
    shapes: tuple[Shape, ...] = ()


@dataclass(frozen=True)
class Joint:
    name: str
    kind: Literal["revolute", "prismatic", "fixed"]
    parent: str
    child: str
    xyz: Vec3 = (0.0, 0.0, 0.0)
    """Origin of the child frame in the parent frame, metres."""
    rpy: Vec3 = (0.0, 0.0, 0.0)
    axis: Vec3 = (0.0, 0.0, 1.0)
    lower: float = 0.0
    """Limits: radians (revolute) or metres (prismatic)."""
    upper: float = 0.0
    effort: float = 0.0
    """Nm (revolute) or N (prismatic)."""
    velocity: float = 0.0
    """rad/s (revolute) or m/s (prismatic)."""


@dataclass(frozen=True)
class RobotDescription:
    name: str
    """Robot (and folder / file stem) name, e.g. ``"a1"``."""
    title: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    source: str
    """One line naming the public table this description was written from."""

    @property
    def path(self) -> Path:
        return DESCRIPTIONS_DIR / self.name / f"{self.name}.urdf"

    @property
    def total_mass_kg(self) -> float:
        return sum(link.mass_kg for link in self.links)


@dataclass(frozen=True)
class ArmJoint:
    """One row of a public joint table: a revolute joint about its child's local +z."""

    xyz: Vec3
    rpy: Vec3
    lower: float
    upper: float
    effort: float
    velocity: float


# --- Geometry helpers ----------------------------------------------------------------


def rod(p0: Sequence[float], p1: Sequence[float], radius: float,
        material: str = "grey") -> Shape:
    """A cylinder from point ``p0`` to point ``p1`` (link frame, metres)."""
    a, b = np.asarray(p0, float), np.asarray(p1, float)
    d = b - a
    length = float(np.linalg.norm(d))
    u = d / length
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, u)
    s = float(np.linalg.norm(axis))
    if s < 1e-12:
        rpy: Vec3 = (0.0, 0.0, 0.0) if u[2] > 0 else (math.pi, 0.0, 0.0)
    else:
        rot = Rotation.from_rotvec(axis / s * math.atan2(s, float(u @ z)))
        rpy = _rpy_from_matrix(rot.as_matrix())
    centre = tuple(float(v) for v in (a + b) / 2.0)
    return Shape("cylinder", (radius, length), centre, rpy, material)  # type: ignore[arg-type]


def drum(radius: float, z0: float, z1: float, material: str = "grey") -> Shape:
    """A cylinder around the link's own z axis (its joint axis) from ``z0`` to ``z1``."""
    return Shape("cylinder", (radius, z1 - z0), (0.0, 0.0, (z0 + z1) / 2.0), material=material)


def box(size: Vec3, xyz: Vec3, material: str = "dark", rpy: Vec3 = (0.0, 0.0, 0.0)) -> Shape:
    return Shape("box", size, xyz, rpy, material)


def frame_link(name: str) -> Link:
    """A geometry-free frame (tcp, optical frame) with a mass pybullet accepts."""
    return Link(name, 1e-4)


def _rpy_from_matrix(R: np.ndarray) -> Vec3:
    """URDF roll, pitch, yaw of a rotation matrix, R = Rz(yaw) Ry(pitch) Rx(roll).

    At pitch = +-90 deg (a rod along +-x) yaw is set to 0 and the roll absorbs it.
    """
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(R[2, 0]) < 1.0 - 1e-12:
        return (math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0]))
    sign = -1.0 if R[2, 0] < 0 else 1.0
    return (math.atan2(-sign * R[0, 1], R[1, 1]), pitch, 0.0)


# --- The shared gripper and wrist camera ---------------------------------------------


def gripper_and_camera(parent: str, mount_xyz: Vec3 = (0.0, 0.0, 0.0),
                       mount_rpy: Vec3 = (0.0, 0.0, 0.0)) -> tuple[list[Link], list[Joint]]:
    """The two-finger gripper, tcp and wrist camera, mounted on ``parent`` (the flange).

    ``mount_xyz``/``mount_rpy`` place ``gripper_base`` in the flange frame. All numbers
    below are in the gripper_base frame (see the module docstring for its axes).
    """
    pad_w, pad_t, pad_l = PAD_SIZE_M
    stem_t = 0.008
    links: list[Link] = [
        Link("gripper_base", 0.55, (
            # Flange adapter, then the housing that holds the finger rails.
            Shape("cylinder", (0.032, 0.01), (0.0, 0.0, 0.005), material="dark"),
            box((0.06, 0.10, PALM_Z_M - 0.01), (0.0, 0.0, (PALM_Z_M + 0.01) / 2.0)),
            # Bracket from the housing to the back of the camera.
            box((CAMERA_OFFSET_X_M - CAMERA_BODY_M[2] / 2.0 - 0.03, 0.03, 0.015),
                ((0.03 + CAMERA_OFFSET_X_M - CAMERA_BODY_M[2] / 2.0) / 2.0, 0.0,
                 CAMERA_Z_M - 0.005), material="grey"),
        )),
    ]
    joints: list[Joint] = [Joint("gripper_base_joint", "fixed", parent, "gripper_base",
                                 mount_xyz, mount_rpy)]

    # Both fingers share one geometry in their own frames; the right one is the left
    # turned by pi about the approach axis (as the vendor's finger origins are). In a
    # finger frame the pad's inner face is at y = -FINGER_ORIGIN_M[1] when closed, which
    # is the gripper's centre plane, so a finger's joint position is its pad's distance
    # from that plane.
    ox, oy, oz = FINGER_ORIGIN_M
    pad_z0 = TCP_Z_M - pad_l / 2.0
    finger_shapes = (
        # The stem from the rail to the pad, set back 4 mm so only the pad touches.
        box((pad_w, stem_t, pad_z0 - 0.05), (-ox, -oy + 0.004 + stem_t / 2.0,
                                              (0.05 + pad_z0) / 2.0 - oz), "dark"),
        box(PAD_SIZE_M, (-ox, -oy + pad_t / 2.0, TCP_Z_M - oz), "pad"),
    )
    for side, sign, yaw in (("left", 1.0, 0.0), ("right", -1.0, math.pi)):
        links.append(Link(f"{side}_finger", 0.04, finger_shapes))
        joints.append(Joint(f"{side}_finger_joint", "prismatic", "gripper_base",
                            f"{side}_finger", (sign * ox, sign * oy, oz), (0.0, 0.0, yaw),
                            (0.0, 1.0, 0.0), 0.0, FINGER_STROKE_M, FINGER_EFFORT_N,
                            FINGER_VELOCITY_MPS))

    links.append(frame_link("tcp"))
    joints.append(Joint("tcp_joint", "fixed", "gripper_base", "tcp", (0.0, 0.0, TCP_Z_M)))

    # Camera body axes in gripper_base: forward (x_c) is the approach axis tilted
    # towards the tcp axis (-x), up (z_c) points away from it, y_c = z_c x x_c.
    t = CAMERA_TILT_RAD
    x_c = np.array([-math.sin(t), 0.0, math.cos(t)])
    z_c = np.array([math.cos(t), 0.0, math.sin(t)])
    R_cam = np.column_stack([x_c, np.cross(z_c, x_c), z_c])
    links.append(Link("wrist_camera_link", 0.072,
                      (box(CAMERA_BODY_M, (0.0, 0.0, 0.0), "black"),)))
    joints.append(Joint("wrist_camera_joint", "fixed", "gripper_base", "wrist_camera_link",
                        (CAMERA_OFFSET_X_M, 0.0, CAMERA_Z_M), _rpy_from_matrix(R_cam)))
    links.append(frame_link("wrist_camera_optical"))
    # The standard ROS body-to-optical rotation; the optical centre on the front face.
    joints.append(Joint("wrist_camera_optical_joint", "fixed", "wrist_camera_link",
                        "wrist_camera_optical", (CAMERA_BODY_M[0] / 2.0, 0.0, 0.0),
                        (-math.pi / 2.0, 0.0, -math.pi / 2.0)))
    return links, joints


def arm(table: Sequence[ArmJoint], base: Link,
        arm_links: Sequence[Link]) -> tuple[list[Link], list[Joint]]:
    """The serial chain ``base_link -> link1 .. link6`` from a joint table."""
    links = [base, *arm_links]
    joints = [
        Joint(f"joint{i}", "revolute", links[i - 1].name, links[i].name, row.xyz, row.rpy,
              (0.0, 0.0, 1.0), row.lower, row.upper, row.effort, row.velocity)
        for i, row in enumerate(table, start=1)
    ]
    return links, joints


# --- Galaxea A1 ----------------------------------------------------------------------

A1_TABLE: tuple[ArmJoint, ...] = (
    # FACTS "Galaxea A1" joint table, verbatim (the FK regression there was made with
    # these rounded angles). Velocities: the simulation-safe values of FACTS.
    ArmJoint((-0.0011147, 0.0, 0.0892), (0.0, 0.0, 3.1416), -2.8798, 2.8798, 40.0, 3.14),
    ArmJoint((0.0, -4e-5, 0.0615), (1.5708, 0.0, 0.0), 0.0, 3.1415, 40.0, 3.14),
    ArmJoint((0.34928, 0.02, 0.0), (0.0, 0.0, 1.5708), -3.3161, 0.0, 27.0, 3.14),
    ArmJoint((0.07, -0.00395, -4e-5), (-1.5708, 1.5708, 0.0), -2.8798, 2.8798, 7.0, 6.28),
    ArmJoint((0.0, 0.0, 0.2776), (-1.5708, 0.0, 3.1416), -1.6581, 1.6581, 7.0, 6.28),
    ArmJoint((0.0, -0.1575, -0.00023266), (1.5708, 0.0, 0.0), -2.8798, 2.8798, 7.0, 6.28),
)


def galaxea_a1() -> RobotDescription:
    """Galaxea A1 with our two-finger gripper and D435 wrist camera (6.0 kg in all)."""
    t = A1_TABLE
    base = Link("base_link", 1.0, (drum(0.06, 0.0, 0.08, "white"),))
    arm_links = [
        Link("link1", 0.9, (drum(0.05, -0.005, 0.045, "white"),)),
        Link("link2", 1.3, (drum(0.05, -0.05, 0.05, "white"),
                            rod((0.0, 0.0, 0.0), t[2].xyz, 0.035))),
        Link("link3", 0.8, (drum(0.045, -0.045, 0.045, "white"),
                            rod((0.0, 0.0, 0.0), t[3].xyz, 0.035))),
        Link("link4", 0.6, (drum(0.032, 0.0, t[4].xyz[2] - 0.02),)),
        Link("link5", 0.5, (drum(0.035, -0.0375, 0.0375, "white"),
                            rod((0.0, 0.0, 0.0), (0.0, -0.135, 0.0), 0.03))),
        Link("link6", 0.2, (drum(0.032, -0.025, 0.0, "dark"),)),
    ]
    links, joints = arm(t, base, arm_links)
    # gripper_base = seg6 turned +90 deg about the approach axis: the fingers close
    # along seg6 x (where FACTS puts them, at x = +-0.014) and the camera sits on seg6 +y,
    # the top of the wrist in the zero pose.
    g_links, g_joints = gripper_and_camera("link6", mount_rpy=(0.0, 0.0, math.pi / 2.0))
    return RobotDescription("a1", "Galaxea A1", tuple(links + g_links), tuple(joints + g_joints),
                            "FACTS.md, Galaxea A1 joint table (public A1 description)")


# --- Realman RM65-B ------------------------------------------------------------------

_DEG = math.pi / 180.0
RM65_TABLE: tuple[ArmJoint, ...] = (
    # FACTS "Realman RM65-B": URDF origins equivalent to the published modified-DH
    # table, limits from that table, speeds 180/180/225/225/225/225 deg/s. Efforts are
    # our estimate (no public figure): 5 kg payload at 0.61 m plus the arm's own weight.
    ArmJoint((0.0, 0.0, 0.2405), (0.0, 0.0, 0.0), -3.1, 3.1, 60.0, 180 * _DEG),
    ArmJoint((0.0, 0.0, 0.0), (1.5708, -1.5708, 0.0), -2.268, 2.268, 60.0, 180 * _DEG),
    ArmJoint((0.256, 0.0, 0.0), (0.0, 0.0, 1.5708), -2.355, 2.355, 30.0, 225 * _DEG),
    ArmJoint((0.0, -0.21, 0.0), (1.5708, 0.0, 0.0), -3.1, 3.1, 10.0, 225 * _DEG),
    ArmJoint((0.0, 0.0, 0.0), (-1.5708, 0.0, 0.0), -2.233, 2.233, 10.0, 225 * _DEG),
    ArmJoint((0.0, -0.144, 0.0), (1.5708, 0.0, 0.0), -6.28, 6.28, 10.0, 225 * _DEG),
)


def realman_rm65() -> RobotDescription:
    """Realman RM65-B (7.2 kg arm) with the same gripper and camera as the A1 (+0.7 kg)."""
    t = RM65_TABLE
    base = Link("base_link", 1.2, (drum(0.065, 0.0, 0.1, "white"),))
    arm_links = [
        Link("link1", 1.3, (drum(0.05, -0.135, -0.02, "white"),)),
        Link("link2", 1.6, (drum(0.05, -0.05, 0.05, "white"),
                            rod((0.0, 0.0, 0.0), t[2].xyz, 0.04))),
        Link("link3", 1.1, (drum(0.045, -0.045, 0.045, "white"),
                            rod((0.0, 0.0, 0.0), (0.0, -0.15, 0.0), 0.035))),
        Link("link4", 0.8, (drum(0.036, -0.06, 0.0, "white"),)),
        Link("link5", 0.8, (drum(0.036, -0.04, 0.04, "white"),
                            rod((0.0, 0.0, 0.0), (0.0, -0.124, 0.0), 0.032))),
        Link("link6", 0.4, (drum(0.032, -0.02, 0.0, "dark"),)),
    ]
    links, joints = arm(t, base, arm_links)
    g_links, g_joints = gripper_and_camera("link6")
    return RobotDescription("rm65", "Realman RM65-B", tuple(links + g_links),
                            tuple(joints + g_joints),
                            "FACTS.md, Realman RM65-B modified-DH table and its URDF origins")


ROBOTS = {"a1": galaxea_a1, "rm65": realman_rm65}
"""The descriptions this module writes, by folder name."""


# --- URDF text -----------------------------------------------------------------------


def _num(v: float) -> str:
    """A float with 9 significant digits and no negative zero (stable diffs)."""
    s = f"{float(v):.9g}"
    return "0" if s in ("-0", "0") else s


def _vec(v: Sequence[float]) -> str:
    return " ".join(_num(x) for x in v)


def _geometry(shape: Shape) -> str:
    if shape.kind == "box":
        return f'<box size="{_vec(shape.size)}"/>'
    if shape.kind == "cylinder":
        return f'<cylinder radius="{_num(shape.size[0])}" length="{_num(shape.size[1])}"/>'
    return f'<sphere radius="{_num(shape.size[0])}"/>'


def link_inertia(link: Link) -> tuple[np.ndarray, np.ndarray]:
    """Centre of mass (3,) and diagonal inertia (3,) about it, in the link frame."""
    if not link.shapes:
        return np.zeros(3), np.full(3, 1e-9)
    volumes = np.array([s.volume_m3 for s in link.shapes])
    masses = link.mass_kg * volumes / volumes.sum()
    centres = np.array([s.xyz for s in link.shapes])
    com = masses @ centres / link.mass_kg
    inertia = np.zeros((3, 3))
    for shape, m, c in zip(link.shapes, masses, centres):
        d = c - com
        inertia += shape.inertia_about_centre(m) + m * (d @ d * np.eye(3) - np.outer(d, d))
    return com, np.diag(inertia).copy()


def _link_xml(link: Link) -> list[str]:
    com, inertia = link_inertia(link)
    out = [f'  <link name="{link.name}">',
           "    <inertial>",
           f'      <origin xyz="{_vec(com)}" rpy="0 0 0"/>',
           f'      <mass value="{_num(link.mass_kg)}"/>',
           f'      <inertia ixx="{_num(inertia[0])}" ixy="0" ixz="0" iyy="{_num(inertia[1])}" '
           f'iyz="0" izz="{_num(inertia[2])}"/>',
           "    </inertial>"]
    for shape in link.shapes:
        origin = f'<origin xyz="{_vec(shape.xyz)}" rpy="{_vec(shape.rpy)}"/>'
        out += ["    <visual>", f"      {origin}",
                f"      <geometry>{_geometry(shape)}</geometry>",
                f'      <material name="{shape.material}"/>', "    </visual>"]
        if shape.collide:
            out += ["    <collision>", f"      {origin}",
                    f"      <geometry>{_geometry(shape)}</geometry>", "    </collision>"]
    out.append("  </link>")
    return out


def _joint_xml(joint: Joint) -> list[str]:
    out = [f'  <joint name="{joint.name}" type="{joint.kind}">',
           f'    <parent link="{joint.parent}"/>',
           f'    <child link="{joint.child}"/>',
           f'    <origin xyz="{_vec(joint.xyz)}" rpy="{_vec(joint.rpy)}"/>']
    if joint.kind != "fixed":
        out += [f'    <axis xyz="{_vec(joint.axis)}"/>',
                f'    <limit lower="{_num(joint.lower)}" upper="{_num(joint.upper)}" '
                f'effort="{_num(joint.effort)}" velocity="{_num(joint.velocity)}"/>']
    out.append("  </joint>")
    return out


def render(robot: RobotDescription) -> str:
    """The URDF text of ``robot``; links and joints in chain order."""
    lines = ['<?xml version="1.0"?>',
             f"<!-- {robot.title}: generated by unimanip.descriptions.urdf_writer; do not edit.",
             f"     Written by us from {robot.source}, with primitive geometry.",
             f"     Total mass {robot.total_mass_kg:.2f} kg. Provenance: README.md next to this"
             " file. -->",
             f'<robot name="{robot.name}">']
    used = sorted({s.material for link in robot.links for s in link.shapes})
    for name in used:
        rgba = _vec(MATERIALS[name])
        lines.append(f'  <material name="{name}"><color rgba="{rgba}"/></material>')
    children = {j.child: j for j in robot.joints}
    for link in robot.links:
        if link.name in children:
            lines += _joint_xml(children[link.name])
        lines += _link_xml(link)
    lines += ["</robot>", ""]
    return "\n".join(lines)


def stale_files() -> list[Path]:
    """Checked-in URDFs whose text differs from what this module generates."""
    return [robot.path for robot in (build() for build in ROBOTS.values())
            if not robot.path.is_file() or robot.path.read_text() != render(robot)]


def write_all() -> list[Path]:
    """(Re)write every description; returns the paths written."""
    written = []
    for build in ROBOTS.values():
        robot = build()
        robot.path.parent.mkdir(parents=True, exist_ok=True)
        robot.path.write_text(render(robot))
        written.append(robot.path)
    return written


_MODULE = "unimanip.descriptions.urdf_writer"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="only report whether the checked-in URDFs are up to date")
    args = parser.parse_args(argv)
    if args.check:
        stale = stale_files()
        for path in stale:
            sys.stderr.write(f"out of date: {path}; run python -m {_MODULE}\n")
        return 1 if stale else 0
    for path in write_all():
        sys.stdout.write(f"wrote {path}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
