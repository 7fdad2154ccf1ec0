"""The tool interface: a named operation with a pydantic argument schema and a description
a brain reads, run against a :class:`ToolContext`.

Tools are the primitive library T_c of the paper (section IV-B). A tool parses and
checks its arguments *before* anything moves (:meth:`Tool.prepare` raises
:class:`ToolArgumentError` for a bad value or an unknown node), then :meth:`Tool.run`
drives the robot through the Embodiment protocol and reports a :class:`ToolResult`.
Tools are registered in the ``unimanip.tools`` entry-point group; the built-ins the
same way. Which tools an embodiment gets is each tool's :meth:`Tool.available`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any, Callable, ClassVar, Optional

import numpy as np
from pydantic import BaseModel, ValidationError

from unimanip.agent.brains.base import ToolSpec
from unimanip.embodiment import Embodiment, Observation
from unimanip.errors import UniManipError
from unimanip.memory.sosg import SOSG

log = logging.getLogger(__name__)


class ToolArgumentError(UniManipError):
    """A tool was called with arguments that do not fit its schema or the scene."""


@dataclass
class ToolResult:
    """What a tool did."""

    ok: bool
    message: str = ""
    failure: str = ""
    """Empty on success; else one of ``unreachable``, ``collision``, ``missed_grasp``,
    ``limit``, ``not_found`` or a tool's own word."""
    data: dict[str, Any] = field(default_factory=dict)
    """Measured values (gripper opening m, tcp position m, goal pose, ...), JSON-able."""
    moved: bool = False
    """Whether the robot moved at all (a refused call does not)."""

    def to_dict(self) -> dict[str, Any]:
        return {"ok": self.ok, "message": self.message, "failure": self.failure,
                "data": self.data, "moved": self.moved}


@dataclass
class ToolContext:
    """Everything a tool may use: the robot, its model, the planner, the world model."""

    body: Embodiment
    kinematics: Any
    """:class:`unimanip.motion.kinematics.RobotKinematics` of ``body.spec``."""
    planner: Any
    """:class:`unimanip.tools.motion_support.MotionService`: f_plan, configured for the
    variant (CFP on or off, relaxed or strict IK)."""
    sosg: SOSG
    frames: list[Observation] = field(default_factory=list)
    """The wrist frames of the latest perception (and the tools' own looks): a motion's
    occupancy is built from the one that sees its goal best."""
    refresh: Optional[Callable[[Observation], Any]] = None
    """Re-perceive one frame into ``sosg`` (the agent's perception), for a closer look."""
    holding: Optional[str] = None
    """Node id the gripper holds, as far as the agent knows."""
    held_hang_m: float = 0.0
    """How far the held object reaches below the tcp, metres."""
    held_in_tcp: Optional[tuple[str, np.ndarray]] = None
    """(node id, (4, 4) pose of that object in the tcp frame as it was grasped): where a
    held object is while the hand moves and turns. Stale once ``holding`` names another."""
    motions: list[dict[str, Any]] = field(default_factory=list)
    """One summary per executed trajectory (what, duration, waypoints, relaxed IK)."""
    speed_scale: float = 0.4
    """Fraction of joint speed limits for free motion."""
    carry_speed_scale: float = 0.12
    """Fraction of joint speed limits while carrying an object."""
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    events: list[str] = field(default_factory=list)
    """Human-readable lines of what the tools did (the trace keeps them)."""
    stop_requested: Optional[Callable[[], bool]] = None
    """Returns True when the user asked to stop (Ctrl-C); checked between motions."""
    workspace: Optional[Any] = None
    """:class:`unimanip.tools.regions.Workspace`: the table box the named regions of a
    release split (a task parameter); None: ``regions.default_workspace()``."""

    def should_stop(self) -> bool:
        return bool(self.stop_requested and self.stop_requested())

    def log(self, line: str) -> None:
        self.events.append(line)
        log.info(line)


class Tool:
    """Base class of tools. Subclasses set ``name``, ``description`` and ``Args``."""

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    Args: ClassVar[type[BaseModel]]

    def available(self, body: Embodiment) -> bool:
        """Whether this embodiment can use the tool (a fixed arm cannot navigate)."""
        return True

    def spec(self) -> ToolSpec:
        return ToolSpec(self.name, self.description, self.Args.model_json_schema())

    def parse(self, args: dict[str, Any]) -> BaseModel:
        """Arguments as the tool's model; ToolArgumentError says which field is wrong."""
        if not isinstance(args, dict):
            raise ToolArgumentError(f"{self.name}: arguments must be an object of named "
                                    f"values, got {type(args).__name__}")
        try:
            return self.Args.model_validate(args)
        except ValidationError as exc:
            problems = "; ".join(f"{'.'.join(str(p) for p in e['loc']) or 'arguments'}: {e['msg']}"
                                 for e in exc.errors())
            raise ToolArgumentError(f"{self.name}: invalid arguments ({problems}). "
                                    f"Schema: {self.Args.model_json_schema().get('properties')}"
                                    ) from None

    def check(self, args: BaseModel, ctx: ToolContext) -> None:
        """Check the arguments against the scene (nodes exist, ...) without moving."""

    def prepare(self, raw_args: dict[str, Any], ctx: ToolContext) -> BaseModel:
        """parse + check: raises ToolArgumentError, never moves the robot."""
        args = self.parse(raw_args)
        self.check(args, ctx)
        return args

    def run(self, args: BaseModel, ctx: ToolContext) -> ToolResult:  # pragma: no cover
        raise NotImplementedError


def node_or_error(ctx: ToolContext, node_id: str, tool: str):
    """The present SOSG node ``node_id``, or ToolArgumentError listing the known ones."""
    if node_id in ctx.sosg and ctx.sosg.get(node_id).present:
        return ctx.sosg.get(node_id)
    known = ", ".join(n.id for n in ctx.sosg.nodes()) or "(none)"
    raise ToolArgumentError(f"{tool}: there is no node {node_id!r} in the scene graph; "
                            f"known nodes: {known}")
