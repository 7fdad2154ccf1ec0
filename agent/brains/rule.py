"""The ``rule`` brain: the embedded, offline, deterministic default.

- **plan**: the command language (:mod:`unimanip.agent.language`) gives typed steps;
  each noun phrase is grounded on the SOSG (:func:`unimanip.perception.grounding.ground`);
  a ``place`` clause becomes ``move_to(X, grasp)`` then ``move_to(Y, release, relation)``,
  each with its expected post-condition. A phrase that matches nothing, an ambiguous
  phrase, or a sentence outside the grammar is a refusal that says why (never a guess).
- **verify**: the measured evidence is the verdict (the rule brain has no eyes of its
  own beyond the re-perception the verifier already did).
- **reflect**: diagnosis rules over the failed op, the tool's report and the verdict;
  then a repair from a fixed ladder of strategies per diagnosis (re-approach, grasp
  lower, open wider, turn the grasp, re-grasp where the object now lies), or a replan
  for divergences that invalidate the plan (target moved, object not found). A
  strategy that worked before for the same failure (retrieved experience, "preferred:
  strategy=...") is tried first.
"""

from __future__ import annotations

import math
import re
from typing import Optional

import numpy as np

from unimanip.agent.brains.base import PlanRequest, ReflectRequest, VerifyRequest
from unimanip.agent.language.compiler import Refusal, compile_command
from unimanip.agent.language.parser import LanguageError, parse
from unimanip.agent.ops import Diagnosis, Op, Plan, Reflection, Verdict
from unimanip.memory.sosg import SOSG, Node
from unimanip.tools.skills.drawer import DRAWER_PLAY_M, DRAWER_STROKE_M, drawer_ops  # noqa: F401
from unimanip.tools.skills.insert import insert_ops as _insert_ops  # noqa: F401
from unimanip.tools.skills.limits import RobotLimits
from unimanip.tools.skills.ops import carry_op as _carry_op  # noqa: F401
from unimanip.tools.skills.ops import extra_args as _extra
from unimanip.tools.skills.ops import grasp_op, release_op  # noqa: F401
from unimanip.tools.skills.ops import radial_rad as _radial  # noqa: F401
from unimanip.tools.skills.ops import resolve_relation as _relation  # noqa: F401
from unimanip.tools.skills.pour import (POUR_GRASP_HEADING_RAD, POUR_GRASP_RAISE_M,  # noqa: F401
                                        POUR_HEADING_RAD, POUR_OFFSET_M, POUR_SPEED,
                                        POUR_TILT_RAD, pour_lean_rad)
from unimanip.tools.skills.pour import pour_grasp_op as _pour_grasp_op  # noqa: F401
from unimanip.tools.skills.pour import pour_ops as _pour_ops  # noqa: F401
from unimanip.tools.skills.press import PRESS_DEPTH_M, press_ops  # noqa: F401

MOVED_M = 0.03
"""A re-observed object this far from where the plan assumed has moved, metres."""

STRATEGIES: dict[Diagnosis, tuple[str, ...]] = {
    Diagnosis.MISSED_GRASP: ("reapproach", "lower", "wider"),
    Diagnosis.GRASP_SLIP: ("regrasp_lower", "regrasp_wider", "regrasp"),
    Diagnosis.PLACEMENT_ERROR: ("regrasp_replace",),
    Diagnosis.COLLISION: ("reapproach", "turn"),
    Diagnosis.UNREACHABLE: ("turn",),
}
"""Repair ladders, tried in order (attempt k uses entry k), most likely first."""


class RuleBrain:
    name = "rule"

    # -- plan ----------------------------------------------------------------------------

    def read_text(self, command: str) -> Optional[str]:
        """The refusal the text alone decides (before any scan), or None."""
        try:
            parse(command)
        except LanguageError as exc:
            return str(exc)
        return None

    def plan(self, request: PlanRequest) -> Plan:
        """The command language (:mod:`unimanip.agent.language`): the text to a typed
        command, then its references resolved on the SOSG and compiled into skill ops
        with the robot's limits. Anything it cannot read or resolve is a refusal that
        says why; an ambiguous reference is never guessed."""
        try:
            cmd = parse(request.command)
        except LanguageError as exc:
            return Plan(refusal=str(exc))
        try:
            out = compile_command(cmd, request.sosg, request.gripper_max_width_m,
                                  request.robot_limits, request.workspace, request.holding)
        except Refusal as exc:
            return Plan(refusal=str(exc), missing=exc.missing)
        steps = "; ".join(f"{s.action.value} {s.objects.text or s.objects.phrase}" for s in cmd.steps)
        return Plan(ops=out.ops, rationale="; ".join([f"{len(cmd.steps)} step(s): {steps}",
                                                      *cmd.notes, *out.notes]))

    # -- verify --------------------------------------------------------------------------

    def verify(self, request: VerifyRequest) -> Verdict:
        return request.evidence

    # -- reflect -------------------------------------------------------------------------

    def reflect(self, request: ReflectRequest) -> Reflection:
        op, sosg = request.op, request.sosg
        diag = diagnose(request)
        subject_id = _subject(op)
        if diag in (Diagnosis.TARGET_MOVED, Diagnosis.NOT_FOUND, Diagnosis.UNKNOWN):
            return Reflection(diagnosis=diag, action="replan",
                              explanation=_why(diag, request) + "; replanning from the revised "
                              "scene graph")
        ladder = list(STRATEGIES.get(diag, ()))
        preferred = _preferred(request.experience, ladder)
        if preferred:
            ladder.remove(preferred)
            ladder.insert(0, preferred)
        if request.attempts >= len(ladder):
            return Reflection(diagnosis=diag, action="give_up",
                              explanation=f"{_why(diag, request)}; tried {request.attempts} "
                              f"repair(s) ({', '.join(ladder[:request.attempts])})")
        strategy = ladder[request.attempts]
        obj = _find(sosg, subject_id, request) if subject_id else None
        repair = self._repair(strategy, diag, op, obj, request)
        if repair is None:
            return Reflection(diagnosis=diag, action="replan" if obj is None else "give_up",
                              explanation=f"{_why(diag, request)}; no way to apply "
                              f"strategy={strategy}")
        return Reflection(diagnosis=diag, action="repair", repair=repair,
                          explanation=f"{_why(diag, request)}; strategy={strategy}")

    def _repair(self, strategy: str, diag: Diagnosis, op: Op, obj: Optional[Node],
                request: ReflectRequest) -> Optional[list[Op]]:
        args = dict(op.args)
        is_grasp = bool(args.get("grasp"))
        if strategy in ("reapproach", "lower", "wider", "turn") and is_grasp:
            if obj is None:
                return None
            args["node"] = obj.id
            if strategy == "lower":
                args["lower_m"] = round(min(0.05, float(args.get("lower_m", 0.0)) + 0.01), 4)
            elif strategy == "wider":
                args["aperture_m"] = round(min(0.06, obj.kinematic.aperture_m + 0.015), 4)
            elif strategy == "turn":
                g = obj.kinematic.grasp_T
                yaw = math.atan2(g[1, 0], g[0, 0]) if g is not None else obj.kinematic.yaw_rad
                args["yaw_rad"] = round(math.remainder(yaw + math.pi / 2, 2 * math.pi), 4)
            return [grasp_op(obj, why=f"repair ({strategy}): grasp {obj.id} again", **_extra(args))]
        if strategy in ("reapproach", "turn") and not is_grasp:
            return [op.model_copy(deep=True)]
        if strategy.startswith("regrasp"):
            if obj is None:
                return None
            # The grasp the plan shaped for what comes next (a leaning grasp to pour) is
            # taken again, only lower or wider.
            extra = _shaping_of_last_grasp(request, _subject(op))
            if strategy == "regrasp_lower":
                extra["lower_m"] = round(float(extra.get("lower_m", 0.0)) + 0.008, 4)
            elif strategy == "regrasp_wider":
                extra["aperture_m"] = round(min(0.06, obj.kinematic.aperture_m + 0.015), 4)
            ops = [grasp_op(obj, why=f"repair ({strategy}): grasp {obj.id} where it lies", **extra)]
            release = op if args.get("release") else _next_release(request)
            let_go = op.tool == "operate" and args.get("gripper") == "open"
            ref = next((e.reference for e in op.expect if e.reference), None)
            if release is None and let_go and ref is not None:
                # An insert that missed: above the opening again, then the same way down.
                ops.append(Op(tool="move_to", args={"node": ref}, why=f"above {ref} again"))
                release = op
            elif release is None and op.tool == "move_to" and not is_grasp:
                release = op   # dropped on the way: carry it there again
            if release is not None:
                r = release.model_copy(deep=True)
                r.expect = [e.model_copy(update={"subject": obj.id}) if e.subject == _subject(op)
                            else e for e in r.expect]
                ops.append(r)
            return ops
        return None


# --------------------------------------------------------------------------- ops
# The op builders are the skill library's (unimanip.tools.skills), shared with every
# brain; their old names stay importable from here. A builder's ``limits`` is the
# robot's (RobotLimits.from_spec of its spec); left out, the A1's, as before.

POUR_LEAN_RAD = pour_lean_rad(RobotLimits())
"""The A1's pour lean, radians (0.5): see :meth:`RobotLimits.lean_for_tilt
<unimanip.tools.skills.limits.RobotLimits.lean_for_tilt>` for any arm's."""


def _operate_ops(c, node: Node, limits: Optional[RobotLimits] = None) -> list[Op]:
    """Press a button; open or close a drawer by its handle: the ``press`` / ``open`` /
    ``close`` skills' ops. A node without a handle part still gets the pull along -x
    with only its pose checked (the skills themselves refuse it)."""
    if c.kind == "press":
        return press_ops(node, limits or RobotLimits())
    return drawer_ops(node, c.kind)


# --------------------------------------------------------------------------- reflection


def diagnose(request: ReflectRequest) -> Diagnosis:
    """D_err from the tool's report, the verdict and the revised SOSG."""
    failure = str(request.tool_output.get("failure", ""))
    op, sosg = request.op, request.sosg
    subject = _subject(op)
    if failure in ("unreachable", "no_path", "limit"):
        return Diagnosis.UNREACHABLE
    if failure in ("collision", "blocked"):
        return Diagnosis.COLLISION
    if failure == "not_found":
        return Diagnosis.NOT_FOUND
    if failure in ("bad_arguments", "not_holding", "holding_other", "bad_target"):
        return Diagnosis.UNKNOWN
    if failure == "grasp_slip":
        return Diagnosis.GRASP_SLIP
    if failure == "missed_grasp":
        return Diagnosis.TARGET_MOVED if _moved(sosg, subject, request) else Diagnosis.MISSED_GRASP
    failed = [k for k, ok in request.verdict.checks.items() if not ok]
    if any(k.startswith("holding") for k in failed):
        return Diagnosis.GRASP_SLIP
    if any(k.split(" ")[1:2] and k.split(" ")[1] in ("in", "on", "near") for k in failed):
        return Diagnosis.PLACEMENT_ERROR
    return Diagnosis.UNKNOWN


def _subject(op: Op) -> Optional[str]:
    for e in op.expect:
        if e.subject:
            return e.subject
    return op.args.get("node") if op.args.get("grasp") else None


def _moved(sosg: SOSG, node_id: Optional[str], request: ReflectRequest) -> bool:
    """Whether re-perception put the object somewhere else than the grasp aimed at."""
    if node_id is None:
        return False
    aimed = request.tool_output.get("data", {}).get("grasp_T")
    obj = _find(sosg, node_id, request)
    if obj is None:
        return True
    if aimed is None:
        return False
    return float(np.linalg.norm(np.asarray(aimed)[:2, 3] - obj.position_m[:2])) > MOVED_M


def _find(sosg: SOSG, node_id: str, request: ReflectRequest) -> Optional[Node]:
    """The object ``node_id`` as the revised SOSG has it: itself if still present, else the
    nearest present node of its category that is not where it was meant to go."""
    if node_id in sosg and sosg.get(node_id).present:
        return sosg.get(node_id)
    if node_id not in sosg:
        return None
    lost = sosg.get(node_id)
    refs = {e.reference for e in request.op.expect if e.reference}
    same = [n for n in sosg.nodes(category=lost.category) if n.id not in refs]
    if not same:
        return None
    return min(same, key=lambda n: float(np.linalg.norm(n.position_m - lost.position_m)))


GRASP_SHAPING_ARGS = ("lean_rad", "yaw_rad", "lower_m")
"""move_to arguments that shape a grasp for the operation that follows it."""


def _shaping_of_last_grasp(request: ReflectRequest, node_id: Optional[str]) -> dict:
    """The shaping arguments (:data:`GRASP_SHAPING_ARGS`) of the latest grasp of
    ``node_id`` in the trace, or {}."""
    for entry in reversed(request.trace):
        args = entry.get("args") or {}
        if entry.get("node") == "act" and args.get("grasp") and args.get("node") == node_id:
            return {k: args[k] for k in GRASP_SHAPING_ARGS if args.get(k) is not None}
    return {}


def _next_release(request: ReflectRequest) -> Optional[Op]:
    plan = request.tool_output.get("remaining_plan") or []
    for raw in plan:
        op = Op.model_validate(raw)
        if op.args.get("release"):
            return op
    return None


def _preferred(experience: list[str], ladder: list[str]) -> Optional[str]:
    for line in experience:
        m = re.search(r"preferred:.*?strategy=(\w+)", line)
        if m and m.group(1) in ladder:
            return m.group(1)
    return None


def _why(diag: Diagnosis, request: ReflectRequest) -> str:
    msg = request.tool_output.get("message") or request.verdict.reason
    return f"{diag.value}: {msg}"
