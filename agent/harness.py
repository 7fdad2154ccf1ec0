"""The prompt harness: score any brain's plan step against a dataset, with no simulator.

A case is one line of ``plan_cases.jsonl`` (see ``prompts/harness/README.md``)::

    {"id": "place-001", "family": "place", "command": "put the orange in the plate",
     "sosg": <SOSG.to_dict()>, "expected": {"ops": [...]}}          # or
     ... "expected": {"refusal": true, "missing": ["mango"]}}

For each case the harness builds the :class:`PlanRequest` the agent would (the command,
the SOSG from its snapshot, the specs of the registered tools), asks the brain for a
plan and validates it as the agent does before anything moves: a pydantic
:class:`Plan`, every op's tool is known and its arguments parse (the tool's own
``parse``), every node it names exists and is present, and a grasp fits the gripper. An
answer that fails (a :class:`BrainOutputError`, a :class:`BrainError`, any exception, or
a plan that does not validate) is a wrong answer on every score, never a crash.

Three scores per case:

- **exact**: a plan whose ops match the expected ops one to one, in order (or as
  pick-and-place units in any order, for ``"any_order": true``), comparing the key
  arguments only: ``move_to``'s node, grasp, release and (when releasing) relation;
  ``operate``'s frame, gripper, and ``t`` / ``r`` within a tolerance. Defaults fill what
  an op leaves out, ``why`` and ``expect`` are ignored, an ``accept`` entry of the
  expected op lists other values that count as right (``"in"`` or ``"on"`` a plate).
  A refusal is exact when a refusal was expected and, for a missing object, the brain's
  ``missing`` names it.
- **grounding**: the right node ids in the right roles, whatever the other details: the
  sequence of ``(grasp | target, node)`` of the ``move_to`` ops equals the expected one
  (consecutive repeats merged). For an expected refusal, grounding is right when the
  brain refused (it grounded nothing wrongly).
- **refusal**: refused iff a refusal was expected (and, for a missing object, named it).
"""

from __future__ import annotations

import json
import re
import time
from collections import OrderedDict
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Iterable, Optional, Sequence

from pydantic import ValidationError

from unimanip.agent.brains.base import Brain, BrainError, BrainOutputError, PlanRequest, ToolSpec
from unimanip.agent.ops import Plan
from unimanip.errors import UniManipError
from unimanip.memory.sosg import ROBOT_ID, SOSG

CASES_FILE = "plan_cases.jsonl"

GRIPPER_MAX_WIDTH_M = 0.06
"""Widest grasp the validation allows (both built-in robots' gripper, metres)."""

T_TOL_M = 0.05
"""Per-axis tolerance of an ``operate`` translation: max(this, T_REL_TOL x |expected|), m."""
T_REL_TOL = 0.35
R_TOL_RAD = 0.3
"""Per-axis tolerance of an ``operate`` rotation: max(this, T_REL_TOL x |expected|), rad."""

_DETERMINERS = {"the", "a", "an", "that", "this", "some", "any", "please"}


class HarnessError(UniManipError):
    """The dataset could not be read (missing folder, malformed line)."""


# --------------------------------------------------------------------------- cases


@dataclass
class Case:
    id: str
    family: str
    command: str
    sosg: dict
    expected: dict
    note: str = ""
    scene: str = ""

    @property
    def expects_refusal(self) -> bool:
        return bool(self.expected.get("refusal"))

    @property
    def expected_ops(self) -> list[dict]:
        return list(self.expected.get("ops") or [])

    @property
    def expected_missing(self) -> list[str]:
        return list(self.expected.get("missing") or [])

    def graph(self) -> SOSG:
        return SOSG.from_dict(self.sosg)


def default_cases_dir() -> Path:
    """The packaged dataset folder (``unimanip/prompts/harness``), else the one next to
    this module in a source checkout."""
    try:
        d = Path(str(resources.files("unimanip.prompts").joinpath("harness")))
        if (d / CASES_FILE).is_file():
            return d
    except (ModuleNotFoundError, TypeError, OSError):
        pass
    return Path(__file__).resolve().parent.parent / "prompts" / "harness"


def load_cases(path: Optional[Path | str] = None, family: Optional[Sequence[str] | str] = None,
               limit: Optional[int] = None) -> list[Case]:
    """Cases of ``path`` (a folder holding plan_cases.jsonl, or a .jsonl file; default the
    packaged dataset), optionally only some families (exact names or prefixes such as
    ``refuse``), at most ``limit`` of them (taken evenly across families)."""
    p = Path(path) if path is not None else default_cases_dir()
    f = p / CASES_FILE if p.is_dir() else p
    if not f.is_file():
        raise HarnessError(f"no prompt-harness dataset at {f} (a folder with {CASES_FILE} "
                           "or a .jsonl file)")
    cases: list[Case] = []
    for i, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        try:
            d = json.loads(line)
            exp = d["expected"]
            if not isinstance(exp, dict) or not (exp.get("refusal") or exp.get("ops")):
                raise ValueError("'expected' needs 'ops' or 'refusal': true")
            cases.append(Case(id=str(d["id"]), family=str(d["family"]),
                              command=str(d["command"]), sosg=d["sosg"], expected=exp,
                              note=str(d.get("note", "")), scene=str(d.get("scene", ""))))
        except (ValueError, KeyError, TypeError) as exc:
            raise HarnessError(f"{f}:{i}: not a harness case ({exc})") from None
    if family:
        wanted = [family] if isinstance(family, str) else list(family)
        known = sorted({c.family for c in cases})
        cases = [c for c in cases if any(c.family == w or c.family.startswith(w)
                                         for w in wanted)]
        if not cases:
            raise HarnessError(f"no cases of family {', '.join(wanted)}; families: "
                               f"{', '.join(known)}")
    if limit is not None and limit < len(cases):
        cases = _spread(cases, max(0, int(limit)))
    return cases


def _spread(cases: list[Case], n: int) -> list[Case]:
    """``n`` cases taken round-robin over the families (file order within each)."""
    groups: "OrderedDict[str, list[Case]]" = OrderedDict()
    for c in cases:
        groups.setdefault(c.family, []).append(c)
    out: list[Case] = []
    while len(out) < n:
        for g in groups.values():
            if g and len(out) < n:
                out.append(g.pop(0))
    return out


# --------------------------------------------------------------------------- tools


def registered_tools(names: Optional[Iterable[str]] = None) -> dict[str, Any]:
    """The registered tools by name (no embodiment needed: the plan step only reads
    their specs and parses arguments). A plugin that fails to load is skipped."""
    from unimanip.errors import PluginError
    from unimanip.tools.registry import TOOLS, get_tool

    out = {}
    for name in names or TOOLS.names():
        try:
            out[name] = get_tool(name)
        except PluginError:
            continue
    return out


def tool_specs(tools: Optional[dict[str, Any]] = None) -> list[ToolSpec]:
    return [t.spec() for t in (tools or registered_tools()).values()]


def build_request(case: Case, tools: Optional[dict[str, Any]] = None) -> PlanRequest:
    """The PlanRequest the agent's plan node would send for ``case``."""
    return PlanRequest(command=case.command, sosg=case.graph(), tools=tool_specs(tools))


def validate_plan(plan: Plan, sosg: SOSG, tools: dict[str, Any],
                  gripper_max_width_m: float = GRIPPER_MAX_WIDTH_M) -> list[str]:
    """What the agent would refuse in ``plan`` before moving (empty: valid)."""
    if plan.refusal:
        return []
    problems = []
    for i, op in enumerate(plan.ops):
        tool = tools.get(op.tool)
        if tool is None:
            problems.append(f"op {i}: unknown tool {op.tool!r} (tools: {', '.join(tools)})")
            continue
        try:
            args = tool.parse(op.args)
        except UniManipError as exc:
            problems.append(f"op {i}: {exc}")
            continue
        node_id = getattr(args, "node", None)
        if isinstance(node_id, str):
            if node_id not in sosg or not sosg.get(node_id).present:
                problems.append(f"op {i}: {op.tool}: there is no node {node_id!r} in the "
                                "scene graph")
            elif getattr(args, "grasp", False):
                node = sosg.get(node_id)
                width = getattr(args, "aperture_m", None) or node.kinematic.aperture_m
                if width <= 0 or width > gripper_max_width_m:
                    problems.append(f"op {i}: {op.tool}: {node_id} is {width * 100:.1f} cm "
                                    f"across; the gripper opens to "
                                    f"{gripper_max_width_m * 100:.0f} cm")
        for e in op.expect:
            for nid in (e.subject, e.reference):
                if nid and nid != ROBOT_ID and nid not in sosg:
                    problems.append(f"op {i}: post-condition names unknown node {nid!r}")
    return problems


# --------------------------------------------------------------------------- comparing


@dataclass(frozen=True)
class _Norm:
    """One op reduced to what the scores compare."""

    tool: str
    key: tuple
    """move_to: (node, grasp, release, relation or None); operate: (frame, gripper);
    others: the parsed arguments as sorted items."""
    t: tuple = ()
    r: tuple = ()
    accept: tuple = ()
    """Expected ops only: ((arg, (value, ...)), ...) of other values counted right."""

    @property
    def role(self) -> Optional[tuple[str, str]]:
        if self.tool != "move_to":
            return None
        return ("grasp" if self.key[1] else "target", self.key[0])


def _normalise(tool_name: str, args: dict, tools: dict[str, Any],
               accept: Optional[dict] = None) -> _Norm:
    tool = tools.get(tool_name)
    parsed = tool.parse(args).model_dump() if tool is not None else dict(args)
    acc = tuple(sorted((k, tuple(_freeze(v) for v in vs)) for k, vs in (accept or {}).items()))
    if tool_name == "move_to":
        rel = parsed.get("relation") if parsed.get("release") else None
        return _Norm("move_to", (parsed.get("node"), bool(parsed.get("grasp")),
                                 bool(parsed.get("release")), rel), accept=acc)
    if tool_name == "operate":
        return _Norm("operate", (parsed.get("frame", "base"), parsed.get("gripper")),
                     t=tuple(float(v) for v in parsed.get("t", (0, 0, 0))),
                     r=tuple(float(v) for v in parsed.get("r", (0, 0, 0))), accept=acc)
    return _Norm(tool_name, tuple(sorted((k, _freeze(v)) for k, v in parsed.items())),
                 accept=acc)


def _freeze(v):
    if isinstance(v, (list, tuple)):
        return tuple(_freeze(x) for x in v)
    if isinstance(v, dict):
        return tuple(sorted((k, _freeze(x)) for k, x in v.items()))
    return v


def _merge_operates(ops: list[_Norm]) -> list[_Norm]:
    """Drop ``operate`` no-ops; fold a gripper-only operate into the motion before it."""
    out: list[_Norm] = []
    for op in ops:
        if op.tool == "operate":
            still = not any(abs(v) > 1e-6 for v in op.t + op.r)
            frame, gripper = op.key
            if still and gripper is None:
                continue
            if still and out and out[-1].tool == "move_to":
                continue   # closing the fingers before a press: part of getting there
            if still and out and out[-1].tool == "operate" and out[-1].key[1] is None:
                prev = out.pop()
                op = _Norm("operate", (prev.key[0], gripper), prev.t, prev.r, prev.accept)
        out.append(op)
    return out


def _close(got: tuple, want: tuple, abs_tol: float) -> bool:
    return len(got) == len(want) and all(
        abs(g - w) <= max(abs_tol, T_REL_TOL * abs(w)) for g, w in zip(got, want))


def _op_matches(got: _Norm, want: _Norm) -> bool:
    if got.tool != want.tool:
        return False
    accept = dict(want.accept)
    if want.tool == "move_to":
        node, grasp, release, rel = got.key
        wnode, wgrasp, wrelease, wrel = want.key
        if (node, grasp, release) != (wnode, wgrasp, wrelease):
            return False
        return rel == wrel or rel in accept.get("relation", ())
    if want.tool == "operate":
        if got.key[0] != want.key[0]:
            return False
        if want.key[1] is not None and got.key[1] != want.key[1]:
            return False
        ts = (want.t,) + tuple(accept.get("t", ()))
        rs = (want.r,) + tuple(accept.get("r", ()))
        return (any(_close(got.t, t, T_TOL_M) for t in ts)
                and any(_close(got.r, r, R_TOL_RAD) for r in rs))
    return got.key == want.key


def _units(ops: list[_Norm]) -> list[list[_Norm]]:
    """Ops cut before each grasp: one pick-and-whatever unit each."""
    units: list[list[_Norm]] = []
    for op in ops:
        if not units or (op.tool == "move_to" and op.key[1]):
            units.append([])
        units[-1].append(op)
    return units


def _seq_matches(got: list[_Norm], want: list[_Norm]) -> bool:
    return len(got) == len(want) and all(_op_matches(g, w) for g, w in zip(got, want))


def _unordered(got: list, want: list, same) -> bool:
    """A one-to-one pairing of ``got`` with ``want`` under ``same`` (greedy: enough for
    units that differ in their node ids)."""
    if len(got) != len(want):
        return False
    left = list(got)
    for w in want:
        for j, g in enumerate(left):
            if same(g, w):
                del left[j]
                break
        else:
            return False
    return True


def ops_match(got: list[_Norm], want: list[_Norm], any_order: bool = False) -> bool:
    got, want = _merge_operates(got), _merge_operates(want)
    if not any_order:
        return _seq_matches(got, want)
    return _unordered(_units(got), _units(want), _seq_matches)


def _roles(ops: list[_Norm]) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    for op in ops:
        role = op.role
        if role is not None and (not out or out[-1] != role):
            out.append(role)
    return out


def grounding_matches(got: list[_Norm], want: list[_Norm], any_order: bool = False) -> bool:
    if not any_order:
        return _roles(got) == _roles(want)
    gu = [_roles(u) for u in _units(got)]
    wu = [_roles(u) for u in _units(want)]
    return _unordered(gu, wu, lambda a, b: a == b)


def _words(phrase: str) -> list[str]:
    return [w for w in re.sub(r"[^a-z0-9 ]", " ", str(phrase).lower()).split()
            if w not in _DETERMINERS]


def missing_matches(got: Sequence[str], want: Sequence[str]) -> bool:
    """Every expected missing phrase's words appear in one of the brain's phrases."""
    said = [set(_words(g)) for g in got]
    return all(any(set(_words(w)) <= s for s in said) for w in want if _words(w))


# --------------------------------------------------------------------------- scoring


@dataclass
class CaseResult:
    id: str
    family: str
    command: str
    exact: bool
    grounding: bool
    refusal: bool
    expected_refusal: bool
    refused: bool = False
    valid: bool = True
    """False when the brain failed or its plan did not validate."""
    reason: str = ""
    """Why the case is not exact, in words ("" when it is)."""
    ops: list[str] = field(default_factory=list)
    """The brain's ops as text (``move_to(node='orange_1', grasp=True)``)."""
    refusal_text: str = ""
    missing: list[str] = field(default_factory=list)
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return asdict(self)


def _expected_norm(case: Case, tools: dict[str, Any]) -> list[_Norm]:
    return [_normalise(o["tool"], o.get("args", {}), tools, o.get("accept"))
            for o in case.expected_ops]


def _text(n: _Norm) -> str:
    if n.tool == "move_to":
        node, grasp, release, rel = n.key
        flag = ", grasp" if grasp else (f", release {rel}" if release else "")
        return f"move_to({node}{flag})"
    if n.tool == "operate":
        return f"operate({n.key[0]}, t={list(n.t)}, r={list(n.r)}, gripper={n.key[1]})"
    return f"{n.tool}{n.key}"


def score_case(brain: Brain, case: Case, tools: Optional[dict[str, Any]] = None,
               retries: int = 0,
               gripper_max_width_m: float = GRIPPER_MAX_WIDTH_M) -> CaseResult:
    """Ask ``brain`` to plan ``case`` and score the answer (never raises for the brain's
    failures: they are wrong answers with the reason)."""
    tools = tools if tools is not None else registered_tools()
    t0 = time.perf_counter()
    res = CaseResult(case.id, case.family, case.command, exact=False, grounding=False,
                     refusal=False, expected_refusal=case.expects_refusal)
    try:
        sosg = case.graph()
    except UniManipError as exc:
        raise HarnessError(f"case {case.id}: bad SOSG snapshot: {exc}") from None
    req = PlanRequest(command=case.command, sosg=sosg, tools=tool_specs(tools))
    plan: Optional[Plan] = None
    error = ""
    for _ in range(max(0, retries) + 1):
        try:
            raw = brain.plan(req)
            plan = raw if isinstance(raw, Plan) else Plan.model_validate(raw)
        except BrainOutputError as exc:
            error = f"invalid output: {exc}"
        except BrainError as exc:
            error = f"brain error: {exc}"
            break
        except ValidationError as exc:
            error = f"invalid output: not a valid Plan: {exc.errors()[0]['msg']}"
        except ValueError as exc:  # a Plan's own consistency check (ops and a refusal)
            error = f"invalid output: not a valid Plan: {exc}"
        except Exception as exc:  # noqa: BLE001  (a brain's bug is a wrong answer here)
            error = f"brain raised {type(exc).__name__}: {exc}"
            break
        else:
            problems = validate_plan(plan, sosg, tools, gripper_max_width_m)
            if not problems:
                error = ""
                break
            error = "invalid plan: " + "; ".join(problems)
            plan = None
        req.feedback = f"Your previous answer was refused: {error}"
    res.seconds = round(time.perf_counter() - t0, 4)
    if plan is None:
        res.valid, res.reason = False, error or "no plan"
        return res
    res.refused = bool(plan.refusal)
    res.refusal_text = plan.refusal or ""
    res.missing = list(plan.missing)
    if plan.refusal:
        if case.expects_refusal:
            named = missing_matches(plan.missing, case.expected_missing)
            res.exact = res.grounding = res.refusal = named
            if not named:
                res.reason = (f"refused, but 'missing' {plan.missing} does not name "
                              f"{case.expected_missing}")
        else:
            res.reason = f"refused ({plan.refusal}); expected a plan"
        return res
    got = [_normalise(o.tool, o.args, tools) for o in plan.ops]
    res.ops = [_text(n) for n in got]
    if case.expects_refusal:
        res.reason = "planned; expected a refusal"
        return res
    want = _expected_norm(case, tools)
    any_order = bool(case.expected.get("any_order"))
    res.refusal = True
    res.grounding = grounding_matches(got, want, any_order)
    res.exact = ops_match(got, want, any_order)
    if not res.exact:
        res.reason = ("ops differ" if res.grounding else "wrong objects") + ": expected " + \
            "; ".join(_text(n) for n in want) + " | got " + "; ".join(res.ops)
    return res


@dataclass
class Report:
    brain: str
    results: list[CaseResult]
    dataset: str = ""

    @staticmethod
    def _rates(rs: list[CaseResult]) -> dict:
        n = len(rs)
        def rate(k: str) -> float:
            return round(sum(bool(getattr(r, k)) for r in rs) / n, 4) if n else 0.0
        return {"cases": n, "exact": rate("exact"), "grounding": rate("grounding"),
                "refusal": rate("refusal"), "invalid": sum(not r.valid for r in rs)}

    def families(self) -> dict[str, dict]:
        fams: "OrderedDict[str, list[CaseResult]]" = OrderedDict()
        for r in sorted(self.results, key=lambda r: r.family):
            fams.setdefault(r.family, []).append(r)
        return {f: self._rates(rs) for f, rs in fams.items()}

    def summary(self) -> dict:
        """One JSON-able object: overall rates, rates per family, the failed cases."""
        d = {"brain": self.brain, "dataset": self.dataset, **self._rates(self.results)}
        d["families"] = self.families()
        d["failures"] = [{"id": r.id, "family": r.family, "command": r.command,
                          "reason": r.reason} for r in self.results if not r.exact]
        d["seconds"] = round(sum(r.seconds for r in self.results), 3)
        return d


def evaluate(brain: Brain, cases: Sequence[Case], retries: int = 0,
             gripper_max_width_m: float = GRIPPER_MAX_WIDTH_M, on_case=None,
             dataset: str = "", give_up_after: Optional[int] = None) -> Report:
    """Score ``brain`` on every case (``on_case(result)`` after each one).

    ``give_up_after=N``: raise HarnessError when the first N cases all end in a
    :class:`BrainError` (a server that is down, a model that is missing), instead of
    scoring every case as wrong."""
    tools = registered_tools()
    results = []
    for case in cases:
        r = score_case(brain, case, tools, retries=retries,
                       gripper_max_width_m=gripper_max_width_m)
        results.append(r)
        if on_case is not None:
            on_case(r)
        if (give_up_after and len(results) == give_up_after
                and all(x.reason.startswith("brain error") for x in results)):
            raise HarnessError(f"brain {getattr(brain, 'name', '?')} failed on the first "
                               f"{give_up_after} cases: {results[-1].reason}")
    return Report(getattr(brain, "name", type(brain).__name__), results, dataset)


__all__ = ["CASES_FILE", "Case", "CaseResult", "HarnessError", "Report", "build_request",
           "default_cases_dir", "evaluate", "grounding_matches", "load_cases",
           "missing_matches", "ops_match", "registered_tools", "score_case", "tool_specs",
           "validate_plan"]
