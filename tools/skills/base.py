"""The skill interface: a named call with a pydantic argument schema that compiles into
tool ops (``move_to`` / ``operate``) for one robot.

A tool moves the robot; a skill only writes ops. What the ``rule`` brain knew alone --
how to pour, insert, press, open a drawer -- is a skill, so every brain gets the same
motion: the ``openai`` and ``hf`` brains read the skills' specs beside the tools' and may
answer ``{"tool": "pour", "args": {"node": "cup_1", "into": "bowl_1"}}``; the agent
expands that (:func:`unimanip.tools.skills.registry.expand`) with the robot's own
:class:`~unimanip.tools.skills.limits.RobotLimits` before validating and running the
ops. Skills are registered in the ``unimanip.skills`` entry-point group.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, ClassVar, Optional

from pydantic import BaseModel, ValidationError

from unimanip.agent.brains.base import ToolSpec
from unimanip.agent.ops import Op
from unimanip.errors import UniManipError
from unimanip.memory.sosg import SOSG, Node
from unimanip.tools.skills.limits import RobotLimits

SPEC_NOTE = ("A skill: the agent expands this call into move_to/operate operations for this "
             "robot (post-conditions included), so write it as one operation.")
"""Ends every skill's description, so a brain knows it is not a primitive."""


class SkillError(UniManipError):
    """A skill call that cannot compile: bad arguments, an unknown or absent node, an
    object the gripper cannot take, a drawer without a handle, ..."""


@dataclass(frozen=True)
class SkillContext:
    """What a skill compiles against: the scene graph, the robot's limits, the hand."""

    sosg: SOSG
    limits: RobotLimits = RobotLimits()
    holding: Optional[str] = None
    """Node id the gripper holds when the skill starts (after the plan's earlier ops):
    a skill grasps only what is not already in the hand."""

    def holding_now(self, node_id: Optional[str]) -> "SkillContext":
        return replace(self, holding=node_id)


class Skill:
    """Base class of skills. Subclasses set ``name``, ``description``, ``Args`` (a
    pydantic model with ``extra="forbid"``, node ids as str) and :meth:`compile`."""

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    Args: ClassVar[type[BaseModel]]

    def spec(self) -> ToolSpec:
        return ToolSpec(self.name, f"{self.description} {SPEC_NOTE}",
                        self.Args.model_json_schema())

    def parse(self, args: Any) -> BaseModel:
        """Arguments as the skill's model; SkillError says which field is wrong."""
        if isinstance(args, self.Args):
            return args
        if not isinstance(args, dict):
            raise SkillError(f"{self.name}: arguments must be an object of named values, "
                             f"got {type(args).__name__}")
        try:
            return self.Args.model_validate(args)
        except ValidationError as exc:
            problems = "; ".join(f"{'.'.join(str(p) for p in e['loc']) or 'arguments'}: "
                                 f"{e['msg']}" for e in exc.errors())
            raise SkillError(f"{self.name}: invalid arguments ({problems}); arguments: "
                             f"{', '.join(self.Args.model_fields)}") from None

    def compile(self, args: Any, ctx: SkillContext) -> list[Op]:  # pragma: no cover
        """The ops of this call (``args`` a dict or an ``Args``); raises SkillError."""
        raise NotImplementedError


# --------------------------------------------------------------------------- checks


def node_of(ctx: SkillContext, node_id: str, skill: str) -> Node:
    """The present SOSG node ``node_id``, or SkillError naming the known ones."""
    if node_id not in ctx.sosg:
        known = ", ".join(n.id for n in ctx.sosg.nodes()) or "(none)"
        raise SkillError(f"{skill}: there is no node {node_id!r} in the scene graph; "
                         f"known nodes: {known}")
    node = ctx.sosg.get(node_id)
    if not node.present:
        raise SkillError(f"{skill}: {node_id} is no longer in the scene (it was seen gone); "
                         "use an object that is there")
    return node


def graspable(node: Node, ctx: SkillContext, skill: str) -> Node:
    """``node`` if the gripper can close on it, else SkillError with its width."""
    width = node.kinematic.aperture_m
    if width <= 0:
        raise SkillError(f"{skill}: {node.id} has no width to grasp by (aperture 0); it is "
                         "not something the gripper picks up")
    if width > ctx.limits.gripper_max_width_m:
        raise SkillError(f"{skill}: {node.id} is {width * 100:.0f} cm across; the gripper of "
                         f"the {ctx.limits.robot} opens to "
                         f"{ctx.limits.gripper_max_width_m * 100:.0f} cm")
    return node


def distinct(skill: str, *node_ids: str) -> None:
    """SkillError when a call names one object in two roles."""
    seen: set[str] = set()
    for nid in node_ids:
        if nid in seen:
            raise SkillError(f"{skill}: {nid} is named twice; the object and the place it "
                             "goes must be different nodes")
        seen.add(nid)


def hand_free(ctx: SkillContext, skill: str, why: str) -> None:
    """SkillError when the gripper holds something the skill would have to let go of."""
    if ctx.holding is not None:
        raise SkillError(f"{skill}: the gripper holds {ctx.holding}; put it down first ({why})")
