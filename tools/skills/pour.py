"""``pour``: grasp a vessel near its rim, carry it over a receiver, tip it, tip it back.

The contents run out only once the vessel's axis is past horizontal
(:data:`POUR_TILT_RAD` from upright), and the tip turns the tcp about the fingers'
closing axis (its y; about x it would pour onto a finger). What the wrist cannot tip
the grasp does: the vessel is grasped with the gripper leaning
:meth:`RobotLimits.lean_for_tilt <unimanip.tools.skills.limits.RobotLimits.lean_for_tilt>`
off straight down about that same axis, so the wrist turns only the rest. On the A1
(wrist bend +-95 degrees) that is a 0.5 rad lean and a 1.385 rad tip; the RM65 (+-128
degrees) tips the whole 1.885 rad from a top-down grasp.
"""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict, Field

from unimanip.agent.ops import Expect, ExpectKind, Op
from unimanip.memory.sosg import Node
from unimanip.tools.skills.base import Skill, SkillContext, SkillError, distinct, node_of
from unimanip.tools.skills.limits import LEAN_MAX_RAD, RobotLimits
from unimanip.tools.skills.ops import carry_op, grasp_op, radial_rad
from unimanip.tools.skills.pick_place import needs_grasp

POUR_TILT_RAD = math.radians(108)
"""How far a vessel is tipped from upright to pour, radians: its axis 18 degrees below
horizontal (the contents run out only past horizontal)."""
POUR_GRASP_RAISE_M = 0.025
"""The vessel is grasped this much higher than move_to's default for a tall object (the
tcp 4.5 cm below its top), metres: 2 cm below the rim, so the mouth, which the tip
swings about the tcp, stays over the receiver."""
POUR_GRASP_HEADING_RAD = math.pi / 2
"""Gripper heading at the grasp from the radial direction (base to object), radians:
across it, where the wrist leans furthest (either way: move_to tries a half turn too)."""
POUR_HEADING_RAD = -math.pi / 4
"""Gripper heading over the receiver from the radial direction, radians: there the wrist
(the A1's in its usual J5 < 0 branch; the RM65's either way) tips the gripper furthest
about its y axis."""
POUR_OFFSET_M = 0.05
"""The tcp is held this far from the receiver's centre along the gripper's x axis,
metres: tipped, the vessel's mouth is 2 cm the other way from the tcp and the drops run
on about 3 cm, towards the centre."""
POUR_SPEED = 0.15
"""Fraction of the joint speed limits for the tip and back: slow, so the contents run
out over the rim instead of being flung."""

_A1 = RobotLimits()


def pour_lean_rad(limits: RobotLimits = _A1) -> float:
    """The grasp lean of a pour on this arm, radians (>= 0), or SkillError when even
    move_to's largest lean leaves the wrist too short."""
    lean = limits.lean_for_tilt(POUR_TILT_RAD)
    if lean > LEAN_MAX_RAD:
        raise SkillError(f"pour: the {limits.robot}'s wrist tips a gripper "
                         f"{math.degrees(limits.wrist_tip_max_rad):.0f} degrees; a pour needs "
                         f"{math.degrees(POUR_TILT_RAD):.0f}, more than a leaning grasp "
                         f"({LEAN_MAX_RAD} rad) can make up")
    return lean


def pour_grasp_op(obj: Node, limits: RobotLimits = _A1) -> Op:
    """Grasp a vessel to pour from: high, across its radial direction, leaning by
    :func:`pour_lean_rad` (none on an arm whose wrist tips far enough)."""
    yaw = math.remainder(radial_rad(obj) + POUR_GRASP_HEADING_RAD, 2 * math.pi)
    lean = pour_lean_rad(limits)
    shape = {"yaw_rad": round(yaw, 4)}
    if lean:
        shape["lean_rad"] = -lean
    shape["lower_m"] = -POUR_GRASP_RAISE_M
    how = "leaning, " if lean else ""
    return grasp_op(obj, why=f"pick up {obj.id} near its rim, {how}to pour it", **shape)


def pour_ops(obj: Node, ref: Node, limits: RobotLimits = _A1) -> list[Op]:
    """Pour ``obj`` (held, grasped by :func:`pour_grasp_op`) into ``ref``: over the
    receiver (upright gripper: the vessel leans by the grasp's lean), tip it about the
    gripper's y axis to ``POUR_TILT_RAD`` from upright, tip it back. Each step expects
    the vessel still held (what the robot can check; whether the contents went in is
    not something it sees)."""
    yaw = math.remainder(radial_rad(ref) + POUR_HEADING_RAD, 2 * math.pi)
    off = [round(POUR_OFFSET_M * math.cos(yaw), 4), round(POUR_OFFSET_M * math.sin(yaw), 4), 0.0]
    tip = round(POUR_TILT_RAD - pour_lean_rad(limits), 4)
    held = [Expect(kind=ExpectKind.HOLDING, subject=obj.id)]
    carry = carry_op(obj, ref)
    carry.args.update(yaw_rad=round(yaw, 4), offset_m=off)
    return [carry,
            Op(tool="operate", args={"frame": "ee", "r": [0.0, tip, 0.0], "speed": POUR_SPEED},
               expect=held, why=f"tip {obj.id} over {ref.id} to pour"),
            Op(tool="operate", args={"frame": "ee", "r": [0.0, -tip, 0.0], "speed": POUR_SPEED},
               expect=[e.model_copy() for e in held], why=f"tip {obj.id} back upright")]


class PourArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    node: str = Field(description="Id of the vessel to pour from, e.g. 'cup_1' or "
                      "'bottle_1' (grasped first unless already held).")
    into: str = Field(description="Id of the receiver, e.g. 'bowl_1'.")


class Pour(Skill):
    name = "pour"
    description = ("Pour from a vessel into a receiver: grasp it near its rim (leaning where "
                   "the wrist needs it), carry it over the receiver, tip it past horizontal "
                   "about the fingers' closing axis, tip it back; it stays in the hand.")
    Args = PourArgs

    def compile(self, args, ctx: SkillContext) -> list[Op]:
        a = self.parse(args)
        distinct(self.name, a.node, a.into)
        obj, ref = node_of(ctx, a.node, self.name), node_of(ctx, a.into, self.name)
        # A vessel already in the hand is not grasped again. Taken by a plain grasp, it
        # then ends the tip short of POUR_TILT_RAD by this arm's lean (as the rule brain's
        # "pick it up, then pour it" always did): pour an unheld vessel to get the lean.
        grasp = [pour_grasp_op(obj, ctx.limits)] if needs_grasp(obj, ctx, self.name) else []
        return grasp + pour_ops(obj, ref, ctx.limits)
