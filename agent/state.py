"""The Agent Logic Graph's state: typed, JSON-able, checkpointed after every node.

Live objects (the robot, the perception backend, the SOSG instance, the frames behind
the occupancy) stay in the :class:`~unimanip.agent.graph.Agent`; the state holds what
must survive an interruption and what a user inspects afterwards: the SOSG as JSON, the
plan and its pointer, the short-term trace H_t, the budgets and the final report.
"""

from __future__ import annotations

from typing import Any, Optional, TypedDict


class Budgets(TypedDict):
    reflections: int
    """Reflections so far this episode."""
    replans: int
    repairs: dict[str, int]
    """Repairs so far per plan step (key: the step's index in the original plan, as str)."""
    looks_for_missing: int


class AgentState(TypedDict, total=False):
    command: str
    status: str
    """``running``, ``succeeded`` (as far as the agent can tell), ``failed``, ``refused``."""
    message: str
    """Why the run ended (or ``""`` while running)."""
    plan: list[dict[str, Any]]
    """The current plan's ops (``Op.model_dump()``), with ``step`` = original index."""
    pointer: int
    """Index into ``plan`` of the op to act on next."""
    sosg: dict[str, Any]
    """Snapshot of the SOSG (``SOSG.to_dict()``) after the node."""
    occupancy: dict[str, Any]
    """Handle of the occupancy source: frames held by the agent and which one the last
    motion used (the maps themselves are rebuilt from frames, never stored)."""
    trace: list[dict[str, Any]]
    """H_t: one entry per node visit: op, tool input/output, verdicts, diagnoses."""
    nodes_visited: list[str]
    budgets: Budgets
    last_result: Optional[dict[str, Any]]
    last_verdict: Optional[dict[str, Any]]
    reflections: list[dict[str, Any]]
    """Each reflection: diagnosis, action, repair ops, explanation, outcome."""
    feedback: str
    """Why we replan (given to the brain)."""
    pending_repair: Optional[dict[str, Any]]
    """The reflection whose repair is running; its outcome goes to memory at verify."""
    report: dict[str, Any]


def initial_state(command: str) -> AgentState:
    return AgentState(command=command, status="running", message="", plan=[], pointer=0,
                      sosg={}, occupancy={}, trace=[], nodes_visited=[],
                      budgets=Budgets(reflections=0, replans=0, repairs={}, looks_for_missing=0),
                      last_result=None, last_verdict=None, reflections=[], feedback="",
                      pending_repair=None, report={})
