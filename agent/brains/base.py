"""The Brain interface: plan, verify, reflect, with typed requests and pydantic answers.

A brain sees what the agent shows it -- the command, the SOSG (as an object and as its
compact text summary), the tools' schemas, retrieved experience, the trace, and the
wrist image -- and answers with :class:`~unimanip.agent.ops.Plan`,
:class:`~unimanip.agent.ops.Verdict` or :class:`~unimanip.agent.ops.Reflection`.
A brain whose raw output does not parse raises :class:`BrainOutputError` with the raw
text; the agent then asks again with the error in ``feedback`` (a bounded number of
times) and finally fails the run with no motion. Brains are registered in the
``unimanip.brains`` entry-point group.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Optional, Protocol, runtime_checkable

import numpy as np

from unimanip.agent.ops import Op, Plan, Reflection, Verdict
from unimanip.errors import UniManipError
from unimanip.memory.sosg import SOSG

if TYPE_CHECKING:  # the skills import this module (ToolSpec): no import at run time
    from unimanip.tools.skills.limits import RobotLimits


class BrainError(UniManipError):
    """A brain could not be built or could not answer (model missing, server down)."""


class BrainOutputError(BrainError):
    """A brain's answer was not a valid plan/verdict/reflection; ``raw`` is what it said."""

    def __init__(self, message: str, raw: str = "") -> None:
        super().__init__(message)
        self.raw = raw


@dataclass(frozen=True)
class ToolSpec:
    """What a brain is told about one tool: its name, what it does, its argument schema."""

    name: str
    description: str
    parameters: dict[str, Any]
    """JSON schema of the arguments (pydantic's ``model_json_schema()``)."""

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "description": self.description,
                "parameters": self.parameters}


@dataclass
class PlanRequest:
    command: str
    sosg: SOSG
    tools: list[ToolSpec]
    experience: list[str] = field(default_factory=list)
    """Retrieved lessons M_ret, one line each."""
    image: Optional[np.ndarray] = None
    """(H, W, 3) uint8 wrist image of the latest perception, if any."""
    feedback: str = ""
    """Why the previous answer was refused (validation error), or why we replan."""
    gripper_max_width_m: float = 0.06
    """The robot's largest finger opening: wider objects cannot be grasped."""
    robot_limits: Optional["RobotLimits"] = None
    """The robot's limits the skills compile with
    (:class:`unimanip.tools.skills.limits.RobotLimits`); None: the A1's. A brain that
    builds skill ops itself (the ``rule`` brain) passes them on; skill calls in a plan
    are expanded by the agent with them anyway."""
    holding: Optional[str] = None
    """The node id the gripper holds as the command begins (a previous command picked it
    up), or None: "put the block in the drawer" then means that block."""
    workspace: Optional[Any] = None
    """The table box named regions split (:class:`unimanip.tools.regions.Workspace`, a
    task parameter); None: :func:`unimanip.tools.regions.default_workspace`."""


@dataclass
class VerifyRequest:
    command: str
    op: Op
    evidence: Verdict
    """The measured checks (geometric and re-perceived) for the op's post-conditions."""
    sosg: SOSG
    image: Optional[np.ndarray] = None
    feedback: str = ""


@dataclass
class ReflectRequest:
    command: str
    op: Op
    verdict: Verdict
    trace: list[dict[str, Any]]
    """H_t: the recent trace entries (op, tool input/output, verdicts, diagnoses)."""
    sosg: SOSG
    tools: list[ToolSpec]
    experience: list[str] = field(default_factory=list)
    attempts: int = 0
    """How many repairs of this op were already tried."""
    tool_output: dict[str, Any] = field(default_factory=dict)
    """What the tool reported for the failed op (failure kind, measured opening, ...)."""
    image: Optional[np.ndarray] = None
    feedback: str = ""


@runtime_checkable
class Brain(Protocol):
    """Plans, verifies and reflects. ``name`` is its registry name."""

    name: str

    def plan(self, request: PlanRequest) -> Plan: ...

    def verify(self, request: VerifyRequest) -> Verdict: ...

    def reflect(self, request: ReflectRequest) -> Reflection: ...

    # Optional: ``read_text(command) -> Optional[str]``, the refusal the text alone
    # decides; the agent then skips the scan (the rule brain has it; a model brain,
    # which reads the scene with the text, need not).
