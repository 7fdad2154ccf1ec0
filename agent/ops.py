"""The plan's vocabulary: operations over SOSG nodes, their post-conditions, verdicts and
reflections -- the typed values every brain produces and the agent validates.

Section IV-A.1 of the paper: a plan P_ops = (o_1, ..., o_N) is an ordered list of
operations, each a transit edge e_ij (``move_to``) or a self-loop e_ii (``operate``)
with its continuous parameters, and each carrying the post-condition that the verifier
checks afterwards. A brain's raw output (a rule grammar's, or a VLM's JSON) becomes
these pydantic models; anything that does not validate never reaches the robot.
"""

from __future__ import annotations

from enum import Enum
from typing import Any, Literal, Optional

from pydantic import BaseModel, ConfigDict, Field, field_validator


class ExpectKind(str, Enum):
    """What an operation should have made true."""

    HOLDING = "holding"
    """The gripper holds ``subject`` (lifted off its support)."""
    RELEASED = "released"
    """The gripper holds nothing."""
    IN = "in"
    """``subject`` lies in the container ``reference``."""
    ON = "on"
    """``subject`` rests on ``reference``."""
    NEAR = "near"
    """``subject`` rests next to ``reference``."""
    POSE_REACHED = "pose_reached"
    """The tool centre point reached the operation's goal pose (within tolerance)."""
    PART_STATE = "part_state"
    """Part ``part`` of ``subject`` is in state ``state`` (a drawer "open")."""
    LEFT_OF = "left_of"
    """``subject`` rests on the table on ``reference``'s left (+y, the robot's left)."""
    RIGHT_OF = "right_of"
    IN_FRONT_OF = "in_front_of"
    """... between the robot and ``reference`` (-x)."""
    BEHIND = "behind"
    AT = "at"
    """``subject`` rests in the workspace cell ``region`` or near the table point
    ``point_m``."""


SIDE_KINDS = (ExpectKind.LEFT_OF, ExpectKind.RIGHT_OF, ExpectKind.IN_FRONT_OF, ExpectKind.BEHIND)


class Expect(BaseModel):
    """One post-condition of an operation."""

    model_config = ConfigDict(extra="forbid")

    kind: ExpectKind
    subject: Optional[str] = None
    """SOSG node id the condition is about (``"orange_1"``)."""
    reference: Optional[str] = None
    """Second node id of a relation (the container of ``in``)."""
    part: Optional[str] = None
    state: Optional[str] = None
    region: Optional[str] = None
    """With ``at``: the workspace cell (``top_left`` ... ``bottom_right``, ``center``)."""
    point_m: Optional[tuple[float, float]] = None
    """With ``at``: the table point (x, y), base frame, metres."""

    def text(self) -> str:
        if self.kind in (ExpectKind.IN, ExpectKind.ON, ExpectKind.NEAR) or self.kind in SIDE_KINDS:
            return f"{self.subject} {self.kind.value} {self.reference}"
        if self.kind is ExpectKind.AT:
            where = self.region or (f"({self.point_m[0]:.2f}, {self.point_m[1]:.2f})"
                                    if self.point_m else "?")
            return f"{self.subject} at {where}"
        if self.kind is ExpectKind.HOLDING:
            return f"holding {self.subject}"
        if self.kind is ExpectKind.PART_STATE:
            return f"{self.subject}.{self.part} {self.state}"
        return self.kind.value.replace("_", " ")


class Op(BaseModel):
    """One operation o_k: a tool call with its arguments and expected post-conditions."""

    model_config = ConfigDict(extra="forbid")

    tool: str = Field(description="Name of a tool from the tool list, e.g. 'move_to'.")
    args: dict[str, Any] = Field(default_factory=dict,
                                 description="Arguments, checked against the tool's schema.")
    expect: list[Expect] = Field(default_factory=list,
                                 description="Post-conditions the verifier checks.")
    why: str = Field("", description="One line: what this step is for.")

    @field_validator("tool")
    @classmethod
    def _tool_name(cls, v: str) -> str:
        v = v.strip()
        if not v:
            raise ValueError("an operation needs a tool name such as 'move_to'")
        return v

    def text(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.args.items())
        return f"{self.tool}({args})"


class Plan(BaseModel):
    """The brain's answer to a command: operations, or a refusal that says why."""

    model_config = ConfigDict(extra="forbid")

    ops: list[Op] = Field(default_factory=list)
    refusal: Optional[str] = Field(
        None, description="Set (and ops empty) when the command cannot be done here: why.")
    missing: list[str] = Field(
        default_factory=list, description="With a refusal: the phrases that matched no object "
        "in the scene graph (the agent may look again before giving up).")
    rationale: str = ""

    @field_validator("refusal")
    @classmethod
    def _strip(cls, v: Optional[str]) -> Optional[str]:
        return v.strip() or None if isinstance(v, str) else v

    def model_post_init(self, __context: Any) -> None:
        if self.refusal and self.ops:
            raise ValueError("a plan either has operations or a refusal, not both")
        if not self.refusal and not self.ops:
            raise ValueError("a plan needs at least one operation, or a refusal saying why not")


class Verdict(BaseModel):
    """E_t: did the operation's post-conditions hold, and the evidence."""

    model_config = ConfigDict(extra="forbid")

    success: bool
    checks: dict[str, bool] = Field(default_factory=dict)
    """Each checked condition by name (geometric and visual-semantic)."""
    reason: str = "ok"
    """The first failed condition in words, or ``"ok"``."""
    measures: dict[str, float] = Field(default_factory=dict)
    """Numbers behind the checks (metres, radians)."""


class Diagnosis(str, Enum):
    """D_err: the failure classes reflection distinguishes (section IV-D)."""

    GRASP_SLIP = "grasp_slip"
    """The object was held, then lost during transport."""
    MISSED_GRASP = "missed_grasp"
    """The gripper closed on nothing (or on too little) at the grasp."""
    TARGET_MOVED = "target_moved"
    """The object is no longer where the plan assumed."""
    UNREACHABLE = "unreachable"
    """Planning or inverse kinematics found no motion to the goal."""
    COLLISION = "collision"
    """An unexpected contact stopped the motion."""
    NOT_FOUND = "not_found"
    """Perception no longer finds an object the plan needs."""
    PLACEMENT_ERROR = "placement_error"
    """Released, but the object is not where it should be."""
    UNKNOWN = "unknown"


class Reflection(BaseModel):
    """The output of Psi: a diagnosis and the recovery it calls for."""

    model_config = ConfigDict(extra="forbid")

    diagnosis: Diagnosis
    action: Literal["repair", "replan", "give_up"]
    repair: list[Op] = Field(default_factory=list,
                             description="With action 'repair': the repaired operations o'_k.")
    explanation: str = ""

    def model_post_init(self, __context: Any) -> None:
        if self.action == "repair" and not self.repair:
            raise ValueError("a 'repair' reflection needs the repaired operation(s)")
