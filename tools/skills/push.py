"""``push`` and ``pull``: slide an object along the table with the closed fingers.

No grasp: the fingers close into one pad block (the two pads, 2 cm square, centred on
the tcp), come down beside the object on the side it is pushed from, and move straight
along the table. ``pull`` is the same push from the far side, towards the robot: a
closed gripper cannot hook anything. Whether the object slid as far as asked is for the
next look to tell; the push itself expects only its pose reached.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from unimanip.agent.ops import Expect, ExpectKind, Op
from unimanip.memory.sosg import Node, Role
from unimanip.tools.skills.base import Skill, SkillContext, SkillError, hand_free, node_of
from unimanip.tools.skills.limits import RobotLimits
from unimanip.tools.skills.ops import radial_rad
from unimanip.tools.skills.press import ABOVE_TOP_M, ABOVE_TRANSIT_Z_M

Direction = Literal["forward", "back", "left", "right", "away", "toward"]

PAD_HALF_M = 0.01
"""Half the side of the closed pad block around the tcp (base xy), metres."""
PUSH_STANDOFF_M = 0.03
"""The tcp comes down this far beyond the object's side, metres: the pads 2 cm clear."""
OFFSET_MAX_M = 0.15
"""move_to's bound on each component of ``offset_m``, metres."""
TABLE_CLEARANCE_M = 0.006
"""Gap kept between the fingertips and the table while pushing, metres."""
PUSH_LOW_M = 0.03
"""The pads push centred at most this high above the object's bottom, metres: low, so
a tall object slides instead of tipping over."""
PUSH_SPEED = 0.1
"""Fraction of the joint speed limits for the push: slow, so the object slides."""
UNPUSHABLE = (Role.FIXTURE, Role.ARTICULATED, Role.SUPPORT)
"""Roles of nodes that are fixed in the workcell or carry others: never pushed."""


def direction_xy(node: Node, direction: str) -> np.ndarray:
    """Unit vector of a direction word in the base xy plane: forward +x, back -x, left
    +y, right -y (the base frame's axes); away from / toward the base along the line
    from its axis through the node."""
    r = radial_rad(node)
    return np.array({"forward": (1.0, 0.0), "back": (-1.0, 0.0), "left": (0.0, 1.0),
                     "right": (0.0, -1.0), "away": (math.cos(r), math.sin(r)),
                     "toward": (-math.cos(r), -math.sin(r))}[direction])


def half_extent_along(node: Node, d_xy: np.ndarray) -> float:
    """Half the object's box extent along the horizontal unit vector ``d_xy``, metres."""
    axes = node.kinematic.pose[:2, :2]
    ext = node.kinematic.extents_m
    return 0.5 * float(abs(d_xy @ axes[:, 0]) * ext[0] + abs(d_xy @ axes[:, 1]) * ext[1])


def push_ops(node: Node, d_xy: np.ndarray, distance_m: float, label: str,
             limits: RobotLimits = RobotLimits()) -> list[Op]:
    """Above the point :data:`PUSH_STANDOFF_M` behind ``node`` (against ``d_xy``), fingers
    closed, down to pushing height, ``distance_m`` along ``d_xy`` past first touch, back
    up. SkillError when the object is too wide for move_to's offset bound."""
    behind = -(half_extent_along(node, d_xy) + PUSH_STANDOFF_M) * d_xy
    if np.any(np.abs(behind) > OFFSET_MAX_M):
        raise SkillError(f"{label}: {node.id} is too wide to push from its side "
                         f"({np.linalg.norm(behind) * 100:.0f} cm from its centre; move_to "
                         f"goes at most {OFFSET_MAX_M * 100:.0f} cm off a node)")
    centre_z = float(node.position_m[2])
    half_h = float(node.kinematic.extents_m[2]) / 2
    top, bottom = centre_z + half_h, centre_z - half_h
    above = max(ABOVE_TRANSIT_Z_M, top + ABOVE_TOP_M)
    tcp_z = max(limits.fingertip_past_tcp_m + TABLE_CLEARANCE_M, min(centre_z, bottom + PUSH_LOW_M))
    dz = round(above - tcp_z, 3)
    travel = distance_m + PUSH_STANDOFF_M - PAD_HALF_M
    t = [round(float(v), 3) for v in travel * d_xy] + [0.0]
    return [Op(tool="move_to", args={"node": node.id, "offset_m": [round(float(behind[0]), 4),
                                                                   round(float(behind[1]), 4),
                                                                   0.0]},
               why=f"above the side of {node.id} it is pushed from"),
            Op(tool="operate", args={"gripper": "close"}, why="close the fingers into a pad"),
            Op(tool="operate", args={"frame": "base", "t": [0.0, 0.0, -dz]},
               why=f"down beside {node.id}"),
            Op(tool="operate", args={"frame": "base", "t": t, "speed": PUSH_SPEED},
               expect=[Expect(kind=ExpectKind.POSE_REACHED)],
               why=f"{label} {node.id} {distance_m * 100:.0f} cm"),
            Op(tool="operate", args={"frame": "base", "t": [0.0, 0.0, dz]}, why="back up")]


def _pushable(ctx: SkillContext, node_id: str, skill: str) -> Node:
    node = node_of(ctx, node_id, skill)
    if node.role in UNPUSHABLE:
        raise SkillError(f"{skill}: {node.id} is a {node.role.value} node (fixed or carrying "
                         "others); only free objects are pushed")
    hand_free(ctx, skill, "the fingers close into a pad to push")
    return node


class PushArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    node: str = Field(description="Id of the object to push, e.g. 'cube_1'.")
    direction: Direction = Field(
        description="Where to: 'forward' (+x), 'back' (-x), 'left' (+y), 'right' (-y) in "
        "the base frame, or 'away' from / 'toward' the robot.")
    distance_m: float = Field(0.05, ge=0.01, le=0.25, description="How far, metres.")


class Push(Skill):
    name = "push"
    description = ("Slide an object along the table without grasping it: the closed "
                   "fingers come down behind it and push it the given distance. The hand "
                   "must be empty.")
    Args = PushArgs

    def compile(self, args, ctx: SkillContext) -> list[Op]:
        a = self.parse(args)
        node = _pushable(ctx, a.node, self.name)
        return push_ops(node, direction_xy(node, a.direction), a.distance_m, self.name,
                        ctx.limits)


class PullArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    node: str = Field(description="Id of the object to pull closer, e.g. 'cube_1'.")
    distance_m: float = Field(0.05, ge=0.01, le=0.25, description="How far, metres.")


class Pull(Skill):
    name = "pull"
    description = ("Slide an object towards the robot without grasping it: the closed "
                   "fingers come down on its far side and push it closer (for a drawer "
                   "use 'open'). The hand must be empty.")
    Args = PullArgs

    def compile(self, args, ctx: SkillContext) -> list[Op]:
        a = self.parse(args)
        node = _pushable(ctx, a.node, self.name)
        return push_ops(node, direction_xy(node, "toward"), a.distance_m, self.name,
                        ctx.limits)
