"""The ``rule`` brain: the embedded, offline, deterministic default.

- **plan**: the command grammar (:mod:`unimanip.agent.brains.grammar`) gives clauses;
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
from unimanip.agent.brains.grammar import CommandParseError, parse_command
from unimanip.agent.ops import Diagnosis, Expect, ExpectKind, Op, Plan, Reflection, Verdict
from unimanip.memory.sosg import SOSG, Node, Role
from unimanip.perception.grounding import ground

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

    def plan(self, request: PlanRequest) -> Plan:
        try:
            clauses = parse_command(request.command)
        except CommandParseError as exc:
            return Plan(refusal=str(exc))
        sosg = request.sosg
        ops: list[Op] = []
        missing: list[str] = []
        problems: list[str] = []
        held: Optional[str] = None
        work = []
        for c in clauses:
            many = _plural_targets(c.target, sosg) if c.kind in ("place", "insert") else None
            work += [(c, n) for n in many] if many else [(c, None)]
        for c, x in work:
            if x is None:
                x = _ground(c.target, sosg, missing, problems)
            y = _ground(c.reference, sosg, missing, problems) if c.reference else None
            if x is None or (c.reference and y is None):
                continue
            if y is not None and x.id == y.id:
                problems.append(f"'{c.target}' and '{c.reference}' are the same object ({x.id})")
                continue
            if c.kind in ("press", "open", "close"):
                ops += _operate_ops(c, x)
                held = None
                continue
            if held != x.id:
                if x.kinematic.aperture_m > request.gripper_max_width_m:
                    problems.append(
                        f"'{c.target}' ({x.id}) is {x.kinematic.aperture_m * 100:.0f} cm across; "
                        f"the gripper opens to {request.gripper_max_width_m * 100:.0f} cm")
                    continue
                ops.append(_pour_grasp_op(x) if c.kind == "pour" else
                           grasp_op(x, why=f"pick up {c.target}"))
            held = x.id
            if c.kind == "place":
                rel = _relation(c.relation, y)
                ops.append(release_op(x, y, rel, why=f"put {c.target} {rel} {c.reference}"))
                held = None
            elif c.kind in ("insert", "pour"):
                ops += _insert_ops(x, y) if c.kind == "insert" else _pour_ops(x, y)
                held = None if c.kind == "insert" else x.id
        if missing or problems:
            return Plan(refusal="; ".join(problems + [f"nothing matches '{m}'" for m in missing
                                                      if not any(m in p for p in problems)]),
                        missing=missing)
        return Plan(ops=ops, rationale=f"{len(clauses)} clause(s): "
                    + "; ".join(c.text for c in clauses))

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


def grasp_op(node: Node, why: str = "", **extra) -> Op:
    return Op(tool="move_to", args={"node": node.id, "grasp": True, **extra},
              expect=[Expect(kind=ExpectKind.HOLDING, subject=node.id)], why=why)


def release_op(obj: Node, ref: Node, relation: str, why: str = "") -> Op:
    return Op(tool="move_to", args={"node": ref.id, "release": True, "relation": relation},
              expect=[Expect(kind=ExpectKind(relation), subject=obj.id, reference=ref.id),
                      Expect(kind=ExpectKind.RELEASED)], why=why)


def _carry_op(obj: Node, ref: Node) -> Op:
    """Over ``ref`` with ``obj`` in hand (still held on arrival: a slip shows here)."""
    return Op(tool="move_to", args={"node": ref.id},
              expect=[Expect(kind=ExpectKind.HOLDING, subject=obj.id)], why=f"above {ref.id}")


def _insert_ops(obj: Node, ref: Node) -> list[Op]:
    """Insert: above the opening, straight down 8 cm, let go (the slot guides it in)."""
    return [_carry_op(obj, ref),
            Op(tool="operate", args={"frame": "base", "t": [0.0, 0.0, -0.08], "gripper": "open"},
               expect=[Expect(kind=ExpectKind.IN, subject=obj.id, reference=ref.id)],
               why=f"lower {obj.id} into {ref.id} and let go")]


POUR_TILT_RAD = math.radians(108)
"""How far a vessel is tipped from upright to pour, radians: its axis 18 degrees below
horizontal (the contents run out only past horizontal)."""
POUR_LEAN_RAD = 0.5
"""The vessel is grasped with the gripper leaning this far off straight down, turned
about the fingers' closing axis (the tcp's y), radians. The tip about that same axis
adds to it, so the wrist turns only ``POUR_TILT_RAD - POUR_LEAN_RAD`` (80 degrees) from
straight down: the A1's wrist (J5 within +-95 degrees) tips a top-down gripper at most
about 95 degrees one way, 10-65 the other. Tipping about the tcp's x instead would pour
onto a finger."""
POUR_GRASP_RAISE_M = 0.025
"""The vessel is grasped this much higher than move_to's default for a tall object (the
tcp 4.5 cm below its top), metres: 2 cm below the rim, so the mouth, which the tip
swings about the tcp, stays over the receiver."""
POUR_GRASP_HEADING_RAD = math.pi / 2
"""Gripper heading at the grasp from the radial direction (base to object), radians:
across it, where the wrist leans furthest (either way: move_to tries a half turn too)."""
POUR_HEADING_RAD = -math.pi / 4
"""Gripper heading over the receiver from the radial direction, radians: there the A1's
wrist (in its usual J5 < 0 branch) tips the gripper furthest about its y axis."""
POUR_OFFSET_M = 0.05
"""The tcp is held this far from the receiver's centre along the gripper's x axis,
metres: tipped, the vessel's mouth is 2 cm the other way from the tcp and the drops run
on about 3 cm, towards the centre."""
POUR_SPEED = 0.15
"""Fraction of the joint speed limits for the tip and back: slow, so the contents run
out over the rim instead of being flung."""


def _radial(node: Node) -> float:
    """Direction from the base's axis to ``node`` in the horizontal plane, radians."""
    return math.atan2(float(node.position_m[1]), float(node.position_m[0]))


def _pour_grasp_op(obj: Node) -> Op:
    """Grasp a vessel to pour from: high, across its radial direction, leaning (see
    :data:`POUR_LEAN_RAD`)."""
    yaw = math.remainder(_radial(obj) + POUR_GRASP_HEADING_RAD, 2 * math.pi)
    return grasp_op(obj, why=f"pick up {obj.id} near its rim, leaning, to pour it",
                    yaw_rad=round(yaw, 4), lean_rad=-POUR_LEAN_RAD,
                    lower_m=-POUR_GRASP_RAISE_M)


def _pour_ops(obj: Node, ref: Node) -> list[Op]:
    """Pour: over the receiver (upright gripper: the vessel leans by the grasp's lean), tip
    it further about the gripper's y axis to ``POUR_TILT_RAD`` from upright, tip back.
    Each step expects the vessel still held (what the robot can check; whether the
    contents went in is not something it sees)."""
    yaw = math.remainder(_radial(ref) + POUR_HEADING_RAD, 2 * math.pi)
    off = POUR_OFFSET_M * np.array([math.cos(yaw), math.sin(yaw), 0.0])
    tip = round(POUR_TILT_RAD - POUR_LEAN_RAD, 4)
    held = [Expect(kind=ExpectKind.HOLDING, subject=obj.id)]
    carry = _carry_op(obj, ref)
    carry.args.update(yaw_rad=round(yaw, 4), offset_m=[round(float(v), 4) for v in off])
    return [carry,
            Op(tool="operate", args={"frame": "ee", "r": [0.0, tip, 0.0], "speed": POUR_SPEED},
               expect=held, why=f"tip {obj.id} over {ref.id} to pour"),
            Op(tool="operate", args={"frame": "ee", "r": [0.0, -tip, 0.0], "speed": POUR_SPEED},
               expect=[e.model_copy() for e in held], why=f"tip {obj.id} back upright")]


PRESS_DEPTH_M = 0.014
"""How far below a button's seen top the fingertips press, metres: a push button's
travel is about a centimetre, and 4 mm more still reaches the end of it when the
camera's calibration puts the top a few millimetres high (the cap stops at its
housing; 9.5 mm missed 3 of 8 presses under a 5 mm hand-eye error)."""
DRAWER_PLAY_M = 0.006
"""Extra push when closing a drawer, metres (see _operate_ops)."""
DRAWER_STROKE_M = 0.12
"""How far a drawer's handle is pulled to open it (pushed to close it when perception
did not measure how far it is out), metres."""


def _operate_ops(c, node: Node) -> list[Op]:
    """Press a button; open or close a drawer by its handle (the node's grasp pose)."""
    if c.kind == "press":
        top = float(node.position_m[2] + node.kinematic.extents_m[2] / 2)
        # move_to without grasp stops with the tcp 0.2 m up (or 0.1 m over the top); the
        # closed fingers (one flat pad, 2.5 cm past the tcp) then go PRESS_DEPTH_M below
        # the cap's top.
        above = max(0.20, top + 0.10)
        dz = round(above - (top - PRESS_DEPTH_M + 0.025), 3)
        return [Op(tool="move_to", args={"node": node.id}, why=f"above {node.id}"),
                Op(tool="operate", args={"gripper": "close"}, why="close the fingers into a pad"),
                Op(tool="operate", args={"frame": "base", "t": [0.0, 0.0, -dz]},
                   why="press down"),
                Op(tool="operate", args={"frame": "base", "t": [0.0, 0.0, dz]}, why="let it spring back")]
    state = "open" if c.kind == "open" else "closed"
    handle = next((p for p in node.parts if "handle" in p.name.lower()), None)
    # Pull along the handle's opening direction when perception measured it (its grasp
    # frame's y), else along -x: a cabinet facing the robot.
    opening = np.array([-1.0, 0.0, 0.0]) if handle is None or handle.pose is None else \
        np.asarray(handle.pose[:3, 1], dtype=float)
    if c.kind == "open":
        stroke = DRAWER_STROKE_M
    elif handle is not None and handle.travel_m is not None:
        # Push back as far as perception measured it out, and a little more for the
        # bar's play between the force-limited pads; much more drives the hand into
        # the cabinet's front.
        stroke = -(handle.travel_m + DRAWER_PLAY_M)
    else:
        stroke = -DRAWER_STROKE_M
    t = stroke * opening
    expect = [Expect(kind=ExpectKind.PART_STATE, subject=node.id, part=handle.name, state=state)] \
        if handle else [Expect(kind=ExpectKind.POSE_REACHED)]
    return [Op(tool="move_to", args={"node": node.id, "grasp": True},
               why=f"grasp the handle of {node.id}"),
            Op(tool="operate", args={"frame": "base", "t": [round(float(v), 3) for v in t],
                                     "gripper": "open"},
               expect=expect, why=f"{c.kind} {node.id}")]


def _extra(args: dict) -> dict:
    return {k: v for k, v in args.items() if k not in ("node", "grasp", "release")}


def _relation(word: str, ref: Node) -> str:
    if word == "to":
        return "in" if ref.role is Role.CONTAINER else "near"
    if word == "in" and ref.role is not Role.CONTAINER:
        return "on"
    return word


def _plural_targets(phrase: str, sosg: SOSG) -> Optional[list[Node]]:
    """Every object a plural phrase names ("the apples", "all the red cubes"), or None
    for a singular phrase (which must then name exactly one)."""
    words = phrase.split()
    plural = bool(words) and (words[0] == "all" or
                              (words[-1].endswith("s") and not words[-1].endswith("ss")))
    if not plural:
        return None
    singular = " ".join(w for w in words if w not in ("all", "of")).strip()
    singular = re.sub(r"(ies)$", "y", singular)
    singular = re.sub(r"(?<!s)s$", "", singular)
    g = ground(singular, sosg)
    if g.kind == "ambiguous":
        return sorted(g.candidates, key=lambda n: -float(n.position_m[1]))
    return [g.node] if g.found else None


def _ground(phrase: str, sosg: SOSG, missing: list[str], problems: list[str]) -> Optional[Node]:
    g = ground(phrase, sosg)
    if not g.found and " of " in phrase:
        # "the slot of the pink box", "the top of the cabinet": the part's owner.
        owner = ground(phrase.split(" of ", 1)[1], sosg)
        if owner.found:
            return owner.node
    if g.found:
        return g.node
    if g.kind == "not_found":
        missing.append(phrase)
        problems.append(f"'{phrase}': {g.message}")
    else:
        problems.append(f"'{phrase}' is {g.kind.replace('_', ' ')}: {g.message}")
    return None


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
