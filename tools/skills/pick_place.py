"""``pick``, ``place`` and ``stack``: the transit edges of pick-and-place as skills."""

from __future__ import annotations

from typing import Literal, Optional

from pydantic import BaseModel, ConfigDict, Field, field_validator

from unimanip.agent.ops import Op
from unimanip.memory.sosg import Node
from unimanip.tools.skills.base import (Skill, SkillContext, SkillError, distinct, graspable,
                                        node_of)
from unimanip.tools.skills.ops import grasp_op, holding_after, release_op, resolve_relation

SPOT_MAX_M = 0.15
"""Largest shift of a release spot from the reference's centre per axis, metres
(move_to's ``offset_m`` bound)."""


def needs_grasp(node: Node, ctx: SkillContext, skill: str) -> bool:
    """Whether a skill must grasp ``node`` first: not when it is already in the hand;
    SkillError when something else is, or when the gripper cannot close on it."""
    if ctx.holding == node.id:
        return False
    if ctx.holding is not None:
        raise SkillError(f"{skill}: the gripper holds {ctx.holding}; put it down before "
                         f"picking up {node.id}")
    graspable(node, ctx, skill)
    return True


def take(node: Node, ctx: SkillContext, skill: str) -> list[Op]:
    """The plain top-down grasp a skill starts with, if :func:`needs_grasp`."""
    return [grasp_op(node, why=f"pick up {node.id}")] if needs_grasp(node, ctx, skill) else []


class PickArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    node: str = Field(description="Id of the object to pick up, e.g. 'orange_1'.")


class Pick(Skill):
    name = "pick"
    description = ("Pick an object up and hold it (a top-down grasp, lifted). Nothing "
                   "happens if it is already in the hand.")
    Args = PickArgs

    def compile(self, args, ctx: SkillContext) -> list[Op]:
        a = self.parse(args)
        return take(node_of(ctx, a.node, self.name), ctx, self.name)


class PlaceArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    node: str = Field(description="Id of the object to move, e.g. 'orange_1' (picked up "
                      "first unless already held).")
    reference: str = Field(description="Id of the node to put it in, on or next to.")
    relation: Literal["in", "on", "near"] = Field(
        "in", description="'in' a container ('in' something that is not one means 'on' "
        "it), 'on' a surface or object, 'near' (next to) an object.")
    spot_m: Optional[tuple[float, float]] = Field(
        None, description="Where to let go, as an (x, y) shift from the reference's centre "
        "in the base frame, metres (default: the robot picks a free spot).")

    @field_validator("spot_m")
    @classmethod
    def _spot(cls, v):
        if v is not None and any(not abs(c) <= SPOT_MAX_M for c in v):
            raise ValueError(f"spot_m components must be within +-{SPOT_MAX_M} m")
        return v


class Place(Skill):
    name = "place"
    description = ("Put an object in, on or next to another node: grasp it (unless held), "
                   "carry it there along a collision-free path, let go.")
    Args = PlaceArgs

    def compile(self, args, ctx: SkillContext) -> list[Op]:
        a = self.parse(args)
        distinct(self.name, a.node, a.reference)
        obj, ref = node_of(ctx, a.node, self.name), node_of(ctx, a.reference, self.name)
        ops = take(obj, ctx, self.name)
        rel = resolve_relation(a.relation, ref)
        extra = {} if a.spot_m is None else \
            {"offset_m": [round(float(a.spot_m[0]), 4), round(float(a.spot_m[1]), 4), 0.0]}
        return ops + [release_op(obj, ref, rel, why=f"put {obj.id} {rel} {ref.id}", **extra)]


class StackArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    nodes: list[str] = Field(min_length=2, description="Ids of the objects, bottom first: "
                             "the first stays where it is, each next one goes on the one "
                             "before it.")


class Stack(Skill):
    name = "stack"
    description = ("Stack objects into a tower, bottom first: each object after the first "
                   "is picked up and put on the one before it.")
    Args = StackArgs

    def compile(self, args, ctx: SkillContext) -> list[Op]:
        a = self.parse(args)
        distinct(self.name, *a.nodes)
        if a.nodes[0] == ctx.holding:
            raise SkillError(f"{self.name}: the bottom of the stack, {a.nodes[0]}, is in the "
                             "hand; put it down where the stack should stand first")
        for nid in a.nodes:
            node_of(ctx, nid, self.name)
        ops: list[Op] = []
        place = Place()
        for below, above in zip(a.nodes, a.nodes[1:]):
            step = place.compile({"node": above, "reference": below, "relation": "on"}, ctx)
            for op in step:
                ctx = ctx.holding_now(holding_after(op, ctx.holding))
            ops += step
        return ops
