"""What a skill needs to know about the arm it compiles for: :class:`RobotLimits`.

Skills turn a call ("pour cup_1 into bowl_1") into ``move_to`` / ``operate`` ops, and a
few of those ops depend on the body: how wide the gripper opens, how far the pads reach
past the tcp, and how far the wrist can tip a top-down gripper about the fingers'
closing axis (the pour). :meth:`RobotLimits.from_spec` reads them from the robot's own
description (:class:`~unimanip.robots.RobotSpec`), so the RM65 is never given the A1's
numbers; the defaults are the A1's, so code that names no robot behaves as before.

The wrist tilt, measured (``RobotKinematics`` IK, joint limits only, tcp tipped about
its y from straight down in 2.5 degree steps, heading 45 degrees off the radial
direction as the pour uses, tcp 0.15-0.25 m high, 0.22-0.38 m out):

============  =====================  ===========================
arm           wrist bend J5 limit    measured largest tilt
============  =====================  ===========================
Galaxea A1    +-1.6581 rad (95 deg)  80-112 deg, mostly 95
Realman RM65  +-2.233 rad (128 deg)  127.5-132.5 deg
============  =====================  ===========================

so the tilt a top-down gripper can reach is, to a few degrees, the limit of the wrist's
bending joint (the one before the flange's roll, J5 on both 6-axis arms):
``wrist_tilt_max_rad`` is that limit. A tip is kept :data:`WRIST_MARGIN_RAD` inside it
(the A1 fell to 80 degrees at 0.25 m, and a joint driven to its stop stalls the arm).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from unimanip.robots import RobotSpec

A1_WRIST_BEND_LIMIT_RAD = 1.6581
"""The Galaxea A1's J5 limit (+-95 degrees, its URDF), radians: the default tilt range."""
WRIST_MARGIN_RAD = math.radians(15)
"""How far inside the wrist's bend limit a tip stays, radians (see the module docstring)."""
LEAN_STEP_RAD = 0.05
"""A grasp lean is rounded up to a multiple of this, radians: leaning a little more keeps
the wrist inside its margin, and round numbers read well in a plan."""
LEAN_MAX_RAD = 1.0
"""The largest lean ``move_to`` takes (its ``lean_rad`` bound), radians."""


@dataclass(frozen=True)
class RobotLimits:
    """The body's limits a skill compiles with. Lengths in metres, angles in radians."""

    robot: str = "a1"
    """Registry name of the robot these limits are of (for messages)."""
    gripper_max_width_m: float = 0.06
    """Largest opening between the finger pads: wider objects cannot be grasped."""
    fingertip_past_tcp_m: float = 0.025
    """How far the finger pads reach past the tcp along its approach axis."""
    wrist_tilt_max_rad: float = A1_WRIST_BEND_LIMIT_RAD
    """How far the wrist tips a top-down gripper about its y (the closing axis) at most:
    the wrist bend joint's limit (see the module docstring)."""

    @classmethod
    def from_spec(cls, spec: RobotSpec) -> "RobotLimits":
        """The limits of the arm ``spec`` describes (pure: reads the spec, nothing else).

        The wrist bend joint is the second-to-last arm joint (J5 of a 6-axis arm, before
        the flange's roll); its tilt range is the smaller side of its limits, since a tip
        may run either way depending on the wrist's branch. An arm laid out otherwise
        builds its :class:`RobotLimits` by hand.
        """
        bend = len(spec.arm_joints) - 2
        tilt = min(-float(spec.joint_lower[bend]), float(spec.joint_upper[bend])) \
            if bend >= 0 else 0.0
        return cls(robot=spec.name, gripper_max_width_m=float(spec.gripper_max_width_m),
                   fingertip_past_tcp_m=float(spec.fingertip_past_tcp_m),
                   wrist_tilt_max_rad=max(0.0, tilt))

    @property
    def wrist_tip_max_rad(self) -> float:
        """The largest tip of a top-down gripper a skill asks of the wrist, radians: the
        tilt range less :data:`WRIST_MARGIN_RAD`."""
        return max(0.0, self.wrist_tilt_max_rad - WRIST_MARGIN_RAD)

    def lean_for_tilt(self, tilt_rad: float) -> float:
        """The grasp lean (radians, >= 0) that lets a held vessel reach ``tilt_rad`` from
        upright while the wrist tips at most :attr:`wrist_tip_max_rad`: what the wrist
        cannot do the grasp does, rounded up to :data:`LEAN_STEP_RAD`.

        A1: 108 deg - (95 - 15) deg = 28 deg = 0.489 rad -> 0.50 rad (the wrist turns
        1.385 rad). RM65: 108 deg < (128 - 15) deg -> 0 (a top-down grasp, the wrist
        turns the whole 1.885 rad).
        """
        short = float(tilt_rad) - self.wrist_tip_max_rad
        if short <= 1e-9:
            return 0.0
        return round(math.ceil(short / LEAN_STEP_RAD - 1e-9) * LEAN_STEP_RAD, 4)
