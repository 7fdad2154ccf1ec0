"""The Agent Logic Graph: a LangGraph StateGraph with the five nodes of the paper.

::

    perceive -> plan -> act -> verify -> {act (next op) | reflect | END}
                  |                         reflect -> {act (repair) | plan (replan) | END}
                  +-> END (refusal, or no valid plan)

- **perceive** scans the table (:func:`unimanip.perception.scan.scan`) into the SOSG and
  keeps the frames the occupancy is built from.
- **plan** asks the brain for operations; skill calls (pour, insert, open, ...) are
  expanded into tool ops with this robot's limits, every op is validated against the
  tools' schemas and the SOSG before anything moves, a brain's invalid answer is
  re-asked with the validation error (bounded), a refusal naming an unseen object gets
  one more look.
- **act** runs the current op through its tool (move_to, operate, a plugin).
- **verify** builds the evidence (:class:`~unimanip.agent.verify.Verifier`) and lets the
  brain judge it: E_t. Without FDR (variants V1, V2) it is open loop: nothing is checked.
- **reflect** revises the SOSG to what is observed (a fresh scan), diagnoses D_err with
  the trace and retrieved experience, and repairs locally, replans, or gives up within
  the budgets. Every repair's outcome is written to the long-term memory.

The state (:mod:`unimanip.agent.state`) is checkpointed after every node (langgraph's
sqlite checkpointer when a path is given), so an interrupted episode can be inspected
and resumed with :meth:`Agent.resume`.
"""

from __future__ import annotations

import copy
import logging
import sqlite3
import time
import uuid
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np
from langgraph.graph import END, START, StateGraph
from pydantic import ValidationError
from unimanip.agent.brains.base import (
    Brain,
    BrainError,
    BrainOutputError,
    PlanRequest,
    ReflectRequest,
    ToolSpec,
    VerifyRequest,
)
from unimanip.agent.config import AgentConfig
from unimanip.agent.ops import Diagnosis, Op, Plan, Reflection, Verdict
from unimanip.agent.state import AgentState, initial_state
from unimanip.agent.verify import Verifier
from unimanip.memory.sosg import ROBOT_ID, SOSG, Node, Relation, Role
from unimanip.motion.ik import RelaxedIKConfig
from unimanip.motion.kinematics import RobotKinematics
from unimanip.motion.planner import PlannerConfig
from unimanip.perception.pipeline import Perception
from unimanip.perception.scan import scan
from unimanip.tools.base import Tool, ToolArgumentError, ToolContext, ToolResult
from unimanip.tools.motion_support import MotionService, box_corners, in_view, look_down_at
from unimanip.tools.move_to import rise
from unimanip.tools.regions import workspace_of
from unimanip.tools.registry import toolset
from unimanip.tools.skills import RobotLimits, Skill, SkillContext, SkillError, expand_indexed
from unimanip.tools.skills import skills as skill_library

from unimanip.embodiment import Embodiment, Observation
from unimanip.errors import UniManipError
from unimanip.serialise import jsonable

log = logging.getLogger(__name__)

NODES = ("perceive", "plan", "act", "verify", "reflect")

Event = Callable[[str, dict[str, Any]], None]
"""Progress callback: (node name, the trace entry it just added)."""


class AgentError(UniManipError):
    """The agent could not be set up (no tools for this robot, bad configuration)."""


class Agent:
    """One robot, one brain, one perception pipeline, the tools, the memory."""

    def __init__(self, body: Embodiment, brain: Brain, perception: Perception,
                 config: Optional[AgentConfig] = None, tools: Optional[dict[str, Tool]] = None,
                 memory: Any = None, checkpoint_path: Optional[Path] = None,
                 on_event: Optional[Event] = None) -> None:
        self.body = body
        self.brain = brain
        self.perception = perception
        self.config = config or AgentConfig()
        self.tools = tools if tools is not None else toolset(body)
        if not self.tools:
            raise AgentError(f"no tool is available for {body.spec.title}; check the "
                             "unimanip.tools entry points (`unimanip tools list`)")
        # A tool of the same name wins over a skill: the robot's own primitive is meant.
        self.skills: dict[str, Skill] = {n: s for n, s in skill_library().items()
                                         if n not in self.tools}
        self.limits = RobotLimits.from_spec(body.spec)
        """What the skills compile with: this robot's gripper and wrist, not the A1's."""
        self.memory = memory
        self.on_event = on_event
        self.kin = RobotKinematics(body.spec)
        cfg = self.config
        planner_cfg = PlannerConfig(collision_free=cfg.cfp,
                                    ik=RelaxedIKConfig(strict_only=not cfg.rik))
        self.motion = MotionService(self.kin, planner_cfg)
        self.sosg = SOSG()
        self._stop = False
        self._ids_before_act: set[str] = set()
        self.ctx = ToolContext(body=body, kinematics=self.kin, planner=self.motion,
                               sosg=self.sosg, refresh=self._refresh,
                               speed_scale=cfg.speed_scale,
                               carry_speed_scale=cfg.carry_speed_scale,
                               rng=np.random.default_rng(cfg.seed),
                               stop_requested=lambda: self._stop)
        self.verifier = Verifier(body, self.sosg, look=self._look,
                                 reperceive=cfg.reperceive_after_release,
                                 rescan=self._rescan,
                                 workspace=lambda: workspace_of(self.ctx))
        self.timings_ms: dict[str, float] = {}
        """Wall time per category: perception, motion (tools), brain, memory, agent."""
        self._conn = None
        if checkpoint_path is not None:
            from langgraph.checkpoint.sqlite import SqliteSaver

            Path(checkpoint_path).parent.mkdir(parents=True, exist_ok=True)
            self._conn = sqlite3.connect(str(checkpoint_path), check_same_thread=False)
            saver = SqliteSaver(self._conn)
        else:
            from langgraph.checkpoint.memory import InMemorySaver

            saver = InMemorySaver()
        self.graph = build_graph(self).compile(checkpointer=saver)

    # -- running ----------------------------------------------------------------------------

    def run(self, command: str, thread_id: Optional[str] = None) -> AgentState:
        """One episode for ``command``; returns the final state (``status``, ``report``)."""
        self.thread_id = thread_id or uuid.uuid4().hex[:12]
        return self._invoke(initial_state(command))

    def resume(self, thread_id: str) -> AgentState:
        """Continue an interrupted episode from its last checkpoint."""
        self.thread_id = thread_id
        snap = self.graph.get_state(self._config())
        if not snap.values:
            raise AgentError(f"no checkpoint for run {thread_id!r}")
        if snap.values.get("sosg"):
            self._load_sosg(snap.values["sosg"])
        if not snap.next:
            return snap.values
        return self._invoke(None)

    def request_stop(self) -> None:
        """Stop before the next motion (the op in progress reports ``interrupted``)."""
        self._stop = True

    def last_state(self) -> AgentState:
        return self.graph.get_state(self._config()).values

    def close(self) -> None:
        if self._conn is not None:
            self._conn.close()
            self._conn = None

    def _config(self) -> dict:
        return {"configurable": {"thread_id": self.thread_id}, "recursion_limit": 400}

    def _invoke(self, state) -> AgentState:
        self._started = time.perf_counter()
        return self.graph.invoke(state, self._config())

    # -- the five nodes --------------------------------------------------------------------

    def perceive(self, state: AgentState) -> dict:
        t0 = time.perf_counter()
        read_text = getattr(self.brain, "read_text", None)
        refusal = read_text(state["command"]) if callable(read_text) else None
        if refusal:
            # The text alone decides it (empty, an unknown verb, words it cannot place):
            # no scan, no motion; plan then gives the brain's refusal.
            entry = {"node": "perceive", "objects": 0, "frames": 0, "skipped": refusal,
                     "backend": self.perception.detector.name,
                     "ground_truth": bool(self.perception.ground_truth), "summary": ""}
            return self._out(state, "perceive", entry, t0)
        n_frames = self._scan()
        entry = {"node": "perceive", "objects": len(self.sosg.nodes()), "frames": n_frames,
                 "backend": self.perception.detector.name,
                 "ground_truth": bool(self.perception.ground_truth),
                 "summary": self.sosg.summary_text()}
        return self._out(state, "perceive", entry, t0)

    def plan(self, state: AgentState) -> dict:
        t0 = time.perf_counter()
        budgets = dict(state["budgets"])
        feedback = state.get("feedback", "")
        plan, error = self._ask_plan(state["command"], feedback)
        if plan is not None and plan.refusal and plan.missing and \
                budgets["looks_for_missing"] < self.config.max_looks_for_missing:
            # Not seen is not absent: look once more (closer looks included) first.
            budgets["looks_for_missing"] += 1
            self._scan()
            plan, error = self._ask_plan(state["command"], feedback)
        entry: dict[str, Any] = {"node": "plan", "feedback": feedback}
        update: dict[str, Any] = {"budgets": budgets, "feedback": ""}
        if plan is None:
            entry.update(ok=False, error=error)
            update.update(status="failed", message=f"no valid plan: {error}")
        elif plan.refusal:
            entry.update(ok=False, refusal=plan.refusal, missing=plan.missing)
            update.update(status="refused", message=plan.refusal)
        else:
            ops = [dict(op.model_dump(mode="json"), step=i) for i, op in enumerate(plan.ops)]
            entry.update(ok=True, ops=[Op.model_validate(_op(o)).text() for o in ops],
                         rationale=plan.rationale)
            update.update(plan=ops, pointer=0)
        return self._out(state, "plan", entry, t0, **update)

    def act(self, state: AgentState) -> dict:
        t0 = time.perf_counter()
        raw = state["plan"][state["pointer"]]
        op = Op.model_validate(_op(raw))
        tool = self.tools.get(op.tool)
        self.ctx.events = []
        # What the graph held before this op: what the op's own looks add is new.
        self._ids_before_act = {n.id for n in self.sosg.nodes(present_only=False)}
        n_motions = len(self.ctx.motions)
        t_tool = time.perf_counter()
        perception_before = self.timings_ms.get("perception", 0.0)
        if tool is None:
            result = ToolResult(False, f"no tool {op.tool!r}; tools: {', '.join(self.tools)}",
                                "bad_arguments")
        else:
            try:
                args = tool.prepare(op.args, self.ctx)
                result = tool.run(args, self.ctx)
            except ToolArgumentError as exc:
                result = ToolResult(False, str(exc), "bad_arguments")
            except UniManipError as exc:
                result = ToolResult(False, f"{op.tool}: {exc}", "tool_error", moved=True)
            except (KeyboardInterrupt, SystemExit):
                raise
            except Exception as exc:  # a plugin's bug must not take the episode down
                log.exception("tool %s raised", op.tool)
                result = ToolResult(False, f"tool {op.tool!r} raised {type(exc).__name__}: {exc}",
                                    "tool_error", moved=True)
        # The tool's closer looks are perception time, already counted as such.
        looked = self.timings_ms.get("perception", 0.0) - perception_before
        self._add("motion", t_tool)
        self.timings_ms["motion"] -= looked
        entry = {"node": "act", "step": raw.get("step"), "op": op.text(), "tool": op.tool,
                 "args": op.args, "result": jsonable(result.to_dict()),
                 "events": list(self.ctx.events), "motions": self.ctx.motions[n_motions:]}
        return self._out(state, "act", entry, t0, last_result=entry["result"])

    def verify(self, state: AgentState) -> dict:
        t0 = time.perf_counter()
        raw = state["plan"][state["pointer"]]
        op = Op.model_validate(_op(raw))
        result = _result(state["last_result"])
        if not self.config.fdr:
            # Open loop: nothing is checked; a step that could not even start ends the run.
            verdict = Verdict(success=result.ok or result.moved,
                              checks={"open loop (no verification)": True},
                              reason="ok" if (result.ok or result.moved) else result.message)
        else:
            t = time.perf_counter()
            nested = self.timings_ms.get("perception", 0.0)
            evidence = self.verifier.evidence(op, result)
            nested = self.timings_ms.get("perception", 0.0) - nested  # its look, counted once
            self._add("perception", t)
            self.timings_ms["perception"] -= nested
            verdict = self._ask_verdict(state["command"], op, evidence)
        update: dict[str, Any] = {"last_verdict": verdict.model_dump()}
        pending = state.get("pending_repair")
        if pending and self.config.fdr:
            outcome = "success" if verdict.success else "failure"
            self._remember(state["command"], pending, outcome)
            refl = [dict(r) for r in state["reflections"]]
            refl[-1]["outcome"] = outcome
            update.update(reflections=refl, pending_repair=None)
        pointer = state["pointer"]
        if verdict.success:
            pointer += 1
            update["pointer"] = pointer
            if pointer >= len(state["plan"]):
                update.update(status="succeeded", message="every operation verified" if
                              self.config.fdr else "every operation executed (open loop)")
        elif not self.config.fdr:
            update.update(status="failed", message=f"step failed: {verdict.reason}")
        entry = {"node": "verify", "step": raw.get("step"), "op": op.text(),
                 "verdict": verdict.model_dump()}
        return self._out(state, "verify", entry, t0, **update)

    def reflect(self, state: AgentState) -> dict:
        t0 = time.perf_counter()
        cfg = self.config
        budgets = {**state["budgets"], "repairs": dict(state["budgets"]["repairs"])}
        raw = state["plan"][state["pointer"]]
        op = Op.model_validate(_op(raw))
        step = str(raw.get("step", state["pointer"]))
        result = state["last_result"] or {}
        verdict = Verdict.model_validate(state["last_verdict"])
        entry: dict[str, Any] = {"node": "reflect", "step": raw.get("step"), "op": op.text()}
        reflections = [dict(r) for r in state["reflections"]]
        pending = state.get("pending_repair")
        if pending:  # the repair itself failed: remember that before trying anything else
            self._remember(state["command"], pending, "failure")
            reflections[-1]["outcome"] = "failure"
        if budgets["reflections"] >= cfg.max_reflections:
            msg = f"gave up: {cfg.max_reflections} reflections used; last failure: {verdict.reason}"
            entry.update(action="give_up", explanation=msg)
            return self._out(state, "reflect", entry, t0, budgets=budgets, status="failed",
                             message=msg, reflections=reflections, pending_repair=None)
        budgets["reflections"] += 1
        # G_ref: revise the SOSG to what is observed before diagnosing.
        if result.get("moved") or result.get("failure") in ("not_found", "missed_grasp"):
            self._revise_after_failure(subject=_grasped(raw))
        attempts = budgets["repairs"].get(step, 0)
        remaining = [_op(o) for o in state["plan"][state["pointer"] + 1:]]
        experience = self._recall(state["command"], op, result, verdict)
        request = ReflectRequest(command=state["command"], op=op, verdict=verdict,
                                 trace=state["trace"][-8:], sosg=self.sosg,
                                 tools=self._specs(), experience=experience, attempts=attempts,
                                 tool_output={**result, "remaining_plan": remaining},
                                 image=self._image())
        reflection = self._ask_reflection(request)
        if reflection.action == "repair" and attempts >= cfg.max_repairs_per_op:
            reflection = Reflection(diagnosis=reflection.diagnosis, action="give_up",
                                    explanation=f"{reflection.explanation}; but this step was "
                                    f"already repaired {attempts} time(s)")
        if reflection.action == "replan" and budgets["replans"] >= cfg.max_replans:
            reflection = Reflection(diagnosis=reflection.diagnosis, action="give_up",
                                    explanation=f"{reflection.explanation}; but the replanning "
                                    f"budget ({cfg.max_replans}) is spent")
        record = {"step": raw.get("step"), "op": op.text(), "tool": op.tool,
                  "diagnosis": reflection.diagnosis.value, "action": reflection.action,
                  "repair": [o.text() for o in reflection.repair],
                  "explanation": reflection.explanation, "outcome": None}
        reflections.append(record)
        entry.update(diagnosis=reflection.diagnosis.value, action=reflection.action,
                     repair=record["repair"], explanation=reflection.explanation,
                     experience=experience)
        update: dict[str, Any] = {"budgets": budgets, "reflections": reflections,
                                  "pending_repair": None}
        if reflection.action == "repair":
            budgets["repairs"][step] = attempts + 1
            new = [dict(o.model_dump(mode="json"), step=raw.get("step")) for o in reflection.repair]
            rest = state["plan"][state["pointer"] + 1:]
            old_id, new_id = _grasped(raw), next(
                (g for g in (_grasped(o) for o in new) if g is not None), None)
            if old_id and new_id and old_id != new_id:
                # The repair picks the object up under its new id (re-perception found it
                # elsewhere): the rest of the plan is about that same object.
                rest = [_renamed(o, old_id, new_id) for o in rest]
            plan = state["plan"][:state["pointer"]] + new + rest
            update.update(plan=plan, pending_repair={**record, "scene": self._scene_line()})
        elif reflection.action == "replan":
            budgets["replans"] += 1
            update.update(feedback=f"replanning after {reflection.diagnosis.value}: "
                          f"{reflection.explanation}")
            # A replan's outcome is the new plan's: nothing to store for the step itself.
        else:
            self._remember(state["command"], {**record, "scene": self._scene_line()}, "failure")
            update.update(status="failed", message=f"gave up: {reflection.explanation}")
        return self._out(state, "reflect", entry, t0, **update)

    # -- routing ---------------------------------------------------------------------------

    @staticmethod
    def after_plan(state: AgentState) -> str:
        return "act" if state.get("status") == "running" and state.get("plan") else END

    @staticmethod
    def after_verify(state: AgentState) -> str:
        if state.get("status") != "running":
            return END
        verdict = state.get("last_verdict") or {}
        return "act" if verdict.get("success") else "reflect"

    @staticmethod
    def after_reflect(state: AgentState) -> str:
        if state.get("status") != "running":
            return END
        last = state["reflections"][-1] if state.get("reflections") else {}
        return {"repair": "act", "replan": "plan"}.get(last.get("action"), END)

    # -- brains, validated ---------------------------------------------------------------------

    def _specs(self) -> list[ToolSpec]:
        """What a brain is told it may call: the tools, then the skills."""
        return [t.spec() for t in self.tools.values()] + [s.spec() for s in self.skills.values()]

    def _ask_plan(self, command: str, feedback: str) -> tuple[Optional[Plan], str]:
        t = time.perf_counter()
        req = PlanRequest(command=command, sosg=self.sosg, tools=self._specs(),
                          experience=self._recall_task(command), image=self._image(),
                          feedback=feedback,
                          gripper_max_width_m=self.body.spec.gripper_max_width_m,
                          robot_limits=self.limits, workspace=workspace_of(self.ctx),
                          holding=self.ctx.holding)
        error = ""
        try:
            for _ in range(self.config.max_brain_retries + 1):
                try:
                    plan = _validated(self.brain.plan(req), Plan)
                except BrainOutputError as exc:
                    error = str(exc)
                else:
                    problems = self.validate_plan(plan)
                    if not problems:
                        return self.expand_skills(plan), ""
                    error = "; ".join(problems)
                log.info("brain %s gave an invalid plan: %s", self.brain.name, error)
                req.feedback = (f"{feedback}\n" if feedback else "") + \
                    f"Your previous answer was refused: {error}"
            return None, f"{self.brain.name} gave no valid plan after " \
                f"{self.config.max_brain_retries + 1} attempt(s); last problem: {error}"
        except BrainError as exc:
            return None, str(exc)
        finally:
            self._add("brain", t)

    def validate_plan(self, plan: Plan) -> list[str]:
        """Every skill call compiles for this robot; every op (skill calls as the ops they
        expand to) names a tool of this robot, its arguments fit the schema and name
        nodes that exist, and its post-conditions name nodes that exist. Problems name
        the brain's op index (and the step of a skill call)."""
        if plan.refusal:
            return []
        try:
            ops = self._expand(plan.ops)
        except SkillError as exc:
            return [str(exc)]
        if not ops:
            return ["the plan does nothing once its skill calls are expanded (picking up "
                    f"what the hand already holds: {self.ctx.holding})"]
        problems = []
        step: dict[int, int] = {}
        for i, op in ops:
            label = f"op {i}"
            if plan.ops[i].tool in self.skills:
                step[i] = step.get(i, 0) + 1
                label = f"op {i} ({plan.ops[i].tool} step {step[i]}: {op.tool})"
            tool = self.tools.get(op.tool)
            if tool is None:
                problems.append(f"{label}: unknown tool {op.tool!r} (tools: "
                                f"{', '.join(self.tools)}; skills: {', '.join(self.skills)})")
                continue
            try:
                tool.prepare(op.args, self.ctx)
            except ToolArgumentError as exc:
                problems.append(f"{label}: {exc}")
            for e in op.expect:
                for nid in (e.subject, e.reference):
                    if nid and nid != ROBOT_ID and nid not in self.sosg:
                        problems.append(f"{label}: post-condition names unknown node {nid!r}")
        return problems

    def _expand(self, ops: list[Op]) -> list[tuple[int, Op]]:
        """``ops`` with skill calls compiled for this robot, each with its plan index."""
        ctx = SkillContext(sosg=self.sosg, limits=self.limits, holding=self.ctx.holding)
        return expand_indexed(ops, ctx, self.skills)

    def expand_skills(self, plan: Plan) -> Plan:
        """``plan`` with its skill calls replaced by the tool ops they compile to (the
        plan itself when it calls none). Raises SkillError; validate first."""
        if plan.refusal or not any(op.tool in self.skills for op in plan.ops):
            return plan
        return plan.model_copy(update={"ops": [op for _, op in self._expand(plan.ops)]})

    def _ask_verdict(self, command: str, op: Op, evidence: Verdict) -> Verdict:
        t = time.perf_counter()
        req = VerifyRequest(command=command, op=op, evidence=evidence, sosg=self.sosg,
                            image=self._image())
        try:
            for _ in range(self.config.max_brain_retries + 1):
                try:
                    return _validated(self.brain.verify(req), Verdict)
                except BrainOutputError as exc:
                    req.feedback = f"Your previous answer was refused: {exc}"
        except BrainError as exc:
            log.warning("brain verify failed (%s); using the measured evidence", exc)
        finally:
            self._add("brain", t)
        return evidence

    def _ask_reflection(self, req: ReflectRequest) -> Reflection:
        t = time.perf_counter()
        error = ""
        try:
            for _ in range(self.config.max_brain_retries + 1):
                try:
                    refl = _validated(self.brain.reflect(req), Reflection)
                except BrainOutputError as exc:
                    error = str(exc)
                else:
                    problems = self.validate_plan(Plan(ops=refl.repair)) if refl.repair else []
                    if not problems:
                        return refl.model_copy(update={"repair": self.expand_skills(
                            Plan(ops=refl.repair)).ops}) if refl.repair else refl
                    error = "; ".join(problems)
                req.feedback = f"Your previous answer was refused: {error}"
        except BrainError as exc:
            error = str(exc)
        finally:
            self._add("brain", t)
        return Reflection(diagnosis=Diagnosis.UNKNOWN, action="give_up",
                          explanation=f"{self.brain.name} gave no valid reflection: {error}")

    # -- perception and the SOSG ------------------------------------------------------------

    def _scan(self) -> int:
        t = time.perf_counter()
        res = rise(self.ctx)
        if res is not None:
            log.info("could not rise before scanning: %s", res.message)
        out = scan(self.body, self.perception, sosg=self.sosg)
        self.ctx.frames = list(out.frames)
        self._add("perception", t)
        return len(out.frames)

    def _rescan(self, subject: Optional[str] = None) -> Optional[float]:
        """A scan for the verifier (what the op was about, re-identified if seen anew):
        the stamp its frames count from."""
        stamp = self.body.state().stamp_s
        self._scan_and_reidentify(stamp, subject, mark_gone=False)
        return stamp

    def _refresh(self, obs: Observation):
        t = time.perf_counter()
        res = self.perception.perceive(obs, sosg=self.sosg)
        self._add("perception", t)
        return res

    def _look(self, point_m: np.ndarray) -> Optional[float]:
        """Look down at ``point_m`` and fold the frame in; the frame's stamp, or None."""
        rise(self.ctx)
        obs = look_down_at(self.ctx, point_m, self.config.speed_scale)
        if obs is None:
            return None
        self._refresh(obs)
        self.sosg.relations_from_geometry(obs.stamp_s)
        return obs.stamp_s

    def _revise_after_failure(self, subject: Optional[str] = None) -> None:
        """G_ref: rescan; what should be in view but was not seen is marked gone, what was
        pushed or dropped keeps its id at the place it was found, and a gripper that reads
        empty holds nothing. ``subject`` is the object the failed operation was about."""
        obs = self.body.state()
        if obs.gripper_opening_m < 0.002 and self.ctx.holding:
            self.sosg.remove_edges(source=ROBOT_ID, relation=Relation.HOLDING)
            self.ctx.holding = None
        self._scan_and_reidentify(obs.stamp_s, subject, mark_gone=True)

    def _scan_and_reidentify(self, stamp: float, subject: Optional[str], mark_gone: bool) -> None:
        """Rescan; an object not seen again since ``stamp`` takes over a node the scan (or
        the last op's looks) created for it, and with ``mark_gone`` one whose place a
        frame saw whole and empty is marked gone."""
        known = self._ids_before_act or {n.id for n in self.sosg.nodes(present_only=False)}
        self._scan()
        newcomers = [n for n in self.sosg.nodes(role=Role.MANIPULATABLE) if n.id not in known]
        # The failed op's own object first: it is the one most likely to have moved.
        for node in sorted(self.sosg.nodes(role=Role.MANIPULATABLE, present_only=False),
                           key=lambda n: n.id != subject):
            # Only free objects vanish from where they were; a container or support that
            # was not re-detected (a fruit now lies in it) is still there. The subject
            # counts even if a tool already marked it gone (it fell from the fingers).
            if (node.id not in self.sosg or node.last_seen_s >= stamp
                    or node.id == self.ctx.holding or not (node.present or node.id == subject)):
                continue   # (not in it any more: a newcomer an earlier node took over)
            # An object of its colour and category that this rescan (or the failed op's
            # own looks) found new is where it went: its old place may lie where no frame
            # saw it whole. The op's own object may also come back under another label
            # (a fallen bread seen from the side as a bread roll): then any of its colour.
            # Only a node the plan knew takes over: a newcomer of the op's own looks that
            # the rescan did not see again is not where another newcomer went.
            looks = [n for n in newcomers if _same_colour(n, node) and n.id != node.id] \
                if node.id in known else []
            same = [n for n in looks if n.category == node.category]
            found = same or (looks if node.id == subject else [])
            if found:
                # A whole view before a cut-off fragment, then the nearest.
                new = min(found, key=lambda n: (n.history[-1].source.endswith(":truncated"),
                                                float(np.linalg.norm(n.position_m - node.position_m))))
                newcomers.remove(new)
                self._take_over(node, new)
                continue
            # Else gone if some frame saw all of where it was, clear of the image borders
            # and the fingers (an object at a frame's edge is often just not detected).
            corners = box_corners(node.position_m, node.kinematic.extents_m, node.pose[:3, :3])
            if mark_gone and any(all(in_view(f, c) for c in corners) for f in self.ctx.frames):
                self.sosg.mark_absent(node.id, self.body.state().stamp_s, source="reflect")
        self.sosg.relations_from_geometry(self.body.state().stamp_s)

    def _take_over(self, node: Node, new: Node) -> None:
        """``node`` moved to where the newly created ``new`` was seen: keep the id the plan
        uses (and its label, from the views it was planned with), drop the duplicate."""
        log.info("%s was found again at %s m (seen as new %s)", node.id,
                 np.round(new.position_m, 3), new.id)
        self.sosg.remove_node(new.id)
        # Its shape as seen now (a fallen object lies differently: extents, grasp pose).
        node.kinematic = copy.deepcopy(new.kinematic)
        self.sosg.update_pose(node.id, new.pose, new.last_seen_s, source="reflect")

    def _load_sosg(self, data: dict) -> None:
        fresh = SOSG.from_dict(data)
        self.sosg.__dict__.update(fresh.__dict__)

    def _image(self) -> Optional[np.ndarray]:
        return self.ctx.frames[-1].rgb if self.ctx.frames else None

    def _scene_line(self) -> str:
        return ", ".join(f"{n.id}" for n in self.sosg.nodes())[:400]

    # -- memory ------------------------------------------------------------------------------

    def _recall(self, command: str, op: Op, result: dict, verdict: Verdict) -> list[str]:
        if self.memory is None or not self.config.memory:
            return []
        t = time.perf_counter()
        try:
            failure = result.get("failure") or "verification"
            query = f"{command} | {op.text()} | {failure}"
            lines = [r.text() for r in self.memory.retrieve(query, k=4, tool=op.tool)]
            from unimanip.agent.brains.rule import diagnose  # the same rules name the class

            diag = diagnose(ReflectRequest(command, op, verdict, [], self.sosg, [],
                                           tool_output=result)).value
            best = self.memory.preferred_repair(diag, op.tool, query=query)
            if best:
                lines.insert(0, f"preferred: {best} (worked before for {diag})")
            return lines
        except UniManipError as exc:
            log.warning("memory recall failed: %s", exc)
            return []
        finally:
            self._add("memory", t)

    def _recall_task(self, command: str) -> list[str]:
        if self.memory is None or not self.config.memory:
            return []
        t = time.perf_counter()
        try:
            return [r.text() for r in self.memory.retrieve(command, k=3)]
        except UniManipError as exc:
            log.warning("memory recall failed: %s", exc)
            return []
        finally:
            self._add("memory", t)

    def _remember(self, command: str, record: dict, outcome: str) -> None:
        if self.memory is None or not self.config.memory or outcome not in ("success", "failure"):
            return
        t = time.perf_counter()
        try:
            from unimanip.memory.experience import Experience

            strategy = ""
            if "strategy=" in record.get("explanation", ""):
                strategy = record["explanation"].split("strategy=")[1].split()[0].strip(";,")
            repair = f"strategy={strategy}; " if strategy else ""
            repair += "; ".join(record.get("repair") or []) or record.get("action", "")
            self.memory.add(Experience(task=command, op=record["op"], tool=record["tool"],
                                       diagnosis=record["diagnosis"], repair=repair,
                                       outcome=outcome, scene=record.get("scene", ""),
                                       robot=self.body.spec.name))
        except (UniManipError, ValidationError) as exc:
            log.warning("could not store the experience: %s", exc)
        finally:
            self._add("memory", t)

    # -- bookkeeping -------------------------------------------------------------------------

    def overhead_ms_per_node(self) -> float:
        """Agent overhead per node visit: everything but perception (with the robot motion
        of its looks), tools (planning, robot motion), brain and memory, milliseconds."""
        t = self.timings_ms
        visits = max(1, int(t.get("visits", 0)))
        rest = t.get("node_total", 0.0) - sum(t.get(k, 0.0) for k in
                                               ("perception", "motion", "brain", "memory"))
        return max(0.0, rest) / visits

    def _add(self, key: str, t0: float) -> None:
        self.timings_ms[key] = self.timings_ms.get(key, 0.0) + (time.perf_counter() - t0) * 1e3

    def _out(self, state: AgentState, node: str, entry: dict, t0: float, **update) -> dict:
        entry = jsonable({**entry, "t_wall_s": round(time.perf_counter() - self._started, 3),
                           "t_robot_s": round(float(self.body.state().stamp_s), 3)})
        t = time.perf_counter()
        update.update(trace=[*state.get("trace", []), entry],
                      nodes_visited=[*state.get("nodes_visited", []), node],
                      sosg=self.sosg.to_dict(),
                      occupancy={"frames": len(self.ctx.frames),
                                 "collision_free": self.motion.collision_free})
        self._add("snapshot", t)
        self.timings_ms["visits"] = self.timings_ms.get("visits", 0) + 1
        self.timings_ms["node_total"] = self.timings_ms.get("node_total", 0.0) + \
            (time.perf_counter() - t0) * 1e3
        if self.on_event is not None:
            try:
                self.on_event(node, entry)
            except Exception:  # a progress display must never break the run
                log.exception("progress callback failed")
        return update


def topology():
    """The compiled ALG without a robot (the edges do not depend on one): for pictures."""
    from types import SimpleNamespace

    stub = SimpleNamespace(**{n: (lambda state: {}) for n in NODES},
                           after_plan=Agent.after_plan, after_verify=Agent.after_verify,
                           after_reflect=Agent.after_reflect)
    return build_graph(stub).compile()


def build_graph(agent: Agent) -> StateGraph:
    """The five-node StateGraph over ``agent``'s node functions (not compiled)."""
    g = StateGraph(AgentState)
    for name in NODES:
        g.add_node(name, getattr(agent, name))
    g.add_edge(START, "perceive")
    g.add_edge("perceive", "plan")
    g.add_conditional_edges("plan", agent.after_plan, {"act": "act", END: END})
    g.add_edge("act", "verify")
    g.add_conditional_edges("verify", agent.after_verify,
                            {"act": "act", "reflect": "reflect", END: END})
    g.add_conditional_edges("reflect", agent.after_reflect,
                            {"act": "act", "plan": "plan", END: END})
    return g


# --------------------------------------------------------------------------- helpers


def _op(raw: dict) -> dict:
    return {k: v for k, v in raw.items() if k != "step"}


def _result(d: Optional[dict]) -> ToolResult:
    d = d or {}
    return ToolResult(ok=bool(d.get("ok")), message=d.get("message", ""),
                      failure=d.get("failure", ""), data=d.get("data", {}),
                      moved=bool(d.get("moved")))


def _validated(value, model):
    """A brain's answer as ``model``; BrainOutputError for anything else."""
    if isinstance(value, model):
        return value
    try:
        return model.model_validate(value)
    except ValidationError as exc:
        raise BrainOutputError(f"not a valid {model.__name__}: {exc.errors()[0]['msg']}",
                               raw=str(value)[:2000]) from None


def _same_colour(a: Node, b: Node) -> bool:
    """Whether two nodes may show the same object by colour (unknown matches anything)."""
    ca, cb = a.physical.colour, b.physical.colour
    return not ca or not cb or ca == cb


def _grasped(op: dict) -> Optional[str]:
    """The object an op (a plan dict) is about: its first expectation's subject, or the
    node of a grasp."""
    for e in op.get("expect") or []:
        if e.get("subject"):
            return e["subject"]
    args = op.get("args") or {}
    return args.get("node") if args.get("grasp") else None


def _renamed(op: dict, old: str, new: str) -> dict:
    """A copy of plan op ``op`` with node id ``old`` replaced by ``new`` in its node
    argument and its expectations."""
    out = dict(op, args=dict(op.get("args") or {}))
    if out["args"].get("node") == old:
        out["args"]["node"] = new
    out["expect"] = [{**e, **{k: new for k in ("subject", "reference") if e.get(k) == old}}
                     for e in op.get("expect") or []]
    return out
