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
  arguments only: ``move_to``'s node, grasp, release, region and (when releasing)
  relation; ``operate``'s frame, gripper, and ``t`` / ``r`` within a tolerance. Defaults
  fill what an op leaves out, ``why`` and ``expect`` are ignored, an ``accept`` entry of
  the expected op lists other values that count as right (``"in"`` or ``"on"`` a plate;
  any of the nodes an indefinite "a bowl" fits), and the ops an expected op tags
  ``"same": tag`` must all name one node, those tagged ``"distinct": tag`` different ones.
  A refusal is exact when a refusal was expected and, for a missing object, the brain's
  ``missing`` names it.
- **grounding**: the right node ids in the right roles, whatever the other details: the
  sequence of ``(grasp | target, node or region)`` of the ``move_to`` ops equals the
  expected one (consecutive repeats merged; ``accept`` and the tags apply). For an
  expected refusal, grounding is right when the brain refused (it grounded nothing
  wrongly).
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
HELDOUT_FILE = "heldout_cases.jsonl"
"""The held-out split: written by its own generator from its own templates, never used
to tune a brain (``prompts/harness/README.md``)."""
SPLITS = ("main", "heldout")
SPLIT_FILES = {"main": CASES_FILE, "heldout": HELDOUT_FILE}

MOVE_TO_NEW_RELATIONS = ("left_of", "right_of", "in_front_of", "behind")
"""Side relations of a release the dataset uses ahead of ``move_to``'s schema."""
REGIONS = ("top_left", "top_center", "top_right", "middle_left", "center", "middle_right",
           "bottom_left", "bottom_center", "bottom_right")
"""Workspace cells a ``move_to(release=true, region=...)`` names (no node): 3 x 3, top =
far from the robot, left = +y."""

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
    split: str = "main"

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
               limit: Optional[int] = None, split: str = "main") -> list[Case]:
    """Cases of ``path`` (a folder holding plan_cases.jsonl and, for the held-out split,
    heldout_cases.jsonl; or one .jsonl file; default the packaged dataset), of ``split``
    (``main``, ``heldout`` or ``all``), optionally only some families (exact names or
    prefixes such as ``refuse``), at most ``limit`` of them (taken evenly across splits and
    families)."""
    if split not in SPLITS + ("all",):
        raise HarnessError(f"unknown split {split!r}; splits: {', '.join(SPLITS)}, all")
    p = Path(path) if path is not None else default_cases_dir()
    if p.is_dir():
        # all: the main file, and the held-out one when the folder has it.
        need = SPLIT_FILES["main" if split == "all" else split]
        if not (p / need).is_file():
            raise HarnessError(f"no prompt-harness dataset at {p / need} (a folder with "
                               f"{need} or a .jsonl file)")
        files = [p / need]
        if split == "all" and (p / HELDOUT_FILE).is_file():
            files.append(p / HELDOUT_FILE)
    else:
        if not p.is_file():
            raise HarnessError(f"no prompt-harness dataset at {p} (a folder with {CASES_FILE} "
                               "or a .jsonl file)")
        files = [p]
    cases: list[Case] = []
    for f in files:
        cases += _read_cases(f)
    if split != "all":
        cases = [c for c in cases if c.split == split]
        if not cases:
            raise HarnessError(f"no cases of split {split} in {', '.join(map(str, files))}")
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


def _read_cases(f: Path) -> list[Case]:
    """The cases of one .jsonl file; a row's split is its ``split`` field, else the file's
    (``heldout_cases.jsonl``: heldout; any other: main)."""
    default_split = "heldout" if f.name == HELDOUT_FILE else "main"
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
            sp = str(d.get("split", default_split))
            if sp not in SPLITS:
                raise ValueError(f"unknown split {sp!r}")
            cases.append(Case(id=str(d["id"]), family=str(d["family"]),
                              command=str(d["command"]), sosg=d["sosg"], expected=exp,
                              note=str(d.get("note", "")), scene=str(d.get("scene", "")),
                              split=sp))
        except (ValueError, KeyError, TypeError) as exc:
            raise HarnessError(f"{f}:{i}: not a harness case ({exc})") from None
    return cases


def _spread(cases: list[Case], n: int) -> list[Case]:
    """``n`` cases taken round-robin over the (split, family) groups (file order within
    each)."""
    groups: "OrderedDict[tuple[str, str], list[Case]]" = OrderedDict()
    for c in cases:
        groups.setdefault((c.split, c.family), []).append(c)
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
    """The specs a brain is shown, as the agent shows them: the tools, then the skills
    (a skill named like one of the tools is left out: the tool wins)."""
    from unimanip.tools.skills import skill_specs

    tools = tools or registered_tools()
    return [t.spec() for t in tools.values()] + \
        [s for s in skill_specs() if s.name not in tools]


def build_request(case: Case, tools: Optional[dict[str, Any]] = None) -> PlanRequest:
    """The PlanRequest the agent's plan node would send for ``case`` (the robot's
    limits: the A1's, whose gripper :data:`GRIPPER_MAX_WIDTH_M` is)."""
    from unimanip.tools.skills import RobotLimits

    return PlanRequest(command=case.command, sosg=case.graph(), tools=tool_specs(tools),
                       gripper_max_width_m=GRIPPER_MAX_WIDTH_M,
                       robot_limits=RobotLimits(gripper_max_width_m=GRIPPER_MAX_WIDTH_M))


def validate_plan(plan: Plan, sosg: SOSG, tools: dict[str, Any],
                  gripper_max_width_m: float = GRIPPER_MAX_WIDTH_M) -> list[str]:
    """What the agent would refuse in ``plan`` before moving (empty: valid).

    Skill calls are expanded first, as the agent does (the A1's limits with this
    gripper), and their ops checked like the others, named by the call's index. A valid
    plan that called skills gets the expanded ops in place (``plan.ops``), so it is
    scored on the motion it stands for."""
    from unimanip.memory.sosg import Relation
    from unimanip.tools.skills import RobotLimits, SkillContext, SkillError, expand_indexed
    from unimanip.tools.skills import skills as skill_library

    if plan.refusal:
        return []
    library = {n: s for n, s in skill_library().items() if n not in tools}
    held = next((e.target_id for e in sosg.edges(source=ROBOT_ID, relation=Relation.HOLDING)),
                None)
    ctx = SkillContext(sosg, RobotLimits(gripper_max_width_m=gripper_max_width_m), held)
    try:
        indexed = expand_indexed(plan.ops, ctx, library)
    except SkillError as exc:
        return [str(exc)]
    problems = []
    for i, op in indexed:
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
    if not indexed:
        problems.append("the plan does nothing once its skill calls are expanded")
    if not problems and any(op.tool in library for op in plan.ops):
        plan.ops = [op for _, op in indexed]
    return problems


# --------------------------------------------------------------------------- comparing


@dataclass(frozen=True)
class _Norm:
    """One op reduced to what the scores compare."""

    tool: str
    key: tuple
    """move_to: (node, grasp, release, relation or None, region or None); operate: (frame,
    gripper); others: the parsed arguments as sorted items."""
    t: tuple = ()
    r: tuple = ()
    accept: tuple = ()
    """Expected ops only: ((arg, (value, ...)), ...) of other values counted right."""
    same: str = ""
    """Expected ops only: every op with this tag must name one and the same node (or
    region) in the brain's plan ("the green blocks in a gray bowl": one bowl for all)."""
    distinct: str = ""
    """Expected ops only: the ops with this tag must name pairwise different nodes or
    regions ("the blocks in different corners")."""

    @property
    def role(self) -> Optional[tuple[str, str]]:
        if self.tool != "move_to":
            return None
        return ("grasp" if self.key[1] else "target", self.value)

    @property
    def value(self) -> Optional[str]:
        """What a move_to goes to: its node id, else ``region:<name>``."""
        if self.tool != "move_to":
            return None
        node, region = self.key[0], self.key[4]
        return node if node is not None or region is None else f"region:{region}"

    def values(self) -> tuple:
        """Every value of :attr:`value` counted right (``accept`` of node / region)."""
        acc = dict(self.accept)
        return ((self.value,) + tuple(acc.get("node", ()))
                + tuple(f"region:{r}" for r in acc.get("region", ())))


def _parse_args(tool_name: str, args: dict, tools: dict[str, Any]) -> dict:
    """The tool's parsed arguments with defaults filled. A ``move_to`` that uses what the
    dataset has ahead of the tool's schema (``region`` without a node, the side relations
    :data:`MOVE_TO_NEW_RELATIONS`) is parsed without them and they are put back; anything
    else the tool rejects raises as before."""
    tool = tools.get(tool_name)
    if tool is None:
        return dict(args)
    try:
        return tool.parse(args).model_dump()
    except UniManipError:
        if tool_name != "move_to" or not isinstance(args, dict):
            raise
        region, rel = args.get("region"), args.get("relation")
        if region is None and rel not in MOVE_TO_NEW_RELATIONS:
            raise
        if region is not None and region not in REGIONS:
            raise
        core = {k: v for k, v in args.items() if k != "region"}
        if rel in MOVE_TO_NEW_RELATIONS:
            core["relation"] = "near"
        if "node" not in core:
            core["node"] = "_region"
        parsed = tool.parse(core).model_dump()
        parsed["node"] = args.get("node")
        parsed["relation"] = rel if rel is not None else parsed.get("relation")
        parsed["region"] = region
        return parsed


def _normalise(tool_name: str, args: dict, tools: dict[str, Any],
               accept: Optional[dict] = None, same: str = "", distinct: str = "") -> _Norm:
    parsed = _parse_args(tool_name, args, tools)
    acc = tuple(sorted((k, tuple(_freeze(v) for v in vs)) for k, vs in (accept or {}).items()))
    if tool_name == "move_to":
        rel = parsed.get("relation") if parsed.get("release") else None
        return _Norm("move_to", (parsed.get("node"), bool(parsed.get("grasp")),
                                 bool(parsed.get("release")), rel, parsed.get("region")),
                     accept=acc, same=same, distinct=distinct)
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
        _, grasp, release, rel, _ = got.key
        _, wgrasp, wrelease, wrel, _ = want.key
        if (grasp, release) != (wgrasp, wrelease) or got.value not in want.values():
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


def _units(ops: list) -> list[list]:
    """Ops (or roles) cut before each grasp: one pick-and-whatever unit each."""
    units: list[list] = []
    for op in ops:
        if not units or _is_grasp(op):
            units.append([])
        units[-1].append(op)
    return units


def _is_grasp(op) -> bool:
    if isinstance(op, _Role):
        return op.kind == "grasp"
    return op.tool == "move_to" and op.key[1]


def _groups_hold(pairs: Iterable[tuple[Any, Any]]) -> bool:
    """The ``same`` / ``distinct`` tags of the expected side hold for the values the
    brain's side gave them (pairs of (got, want) ops or roles)."""
    same: dict[str, set] = {}
    distinct: dict[str, list] = {}
    for g, w in pairs:
        if w.same:
            same.setdefault(w.same, set()).add(g.value)
        if w.distinct:
            distinct.setdefault(w.distinct, []).append(g.value)
    return (all(len(v) == 1 for v in same.values())
            and all(len(v) == len(set(v)) for v in distinct.values()))


def _seq_pairs(got: list, want: list, same) -> Optional[list[tuple]]:
    if len(got) != len(want) or not all(same(g, w) for g, w in zip(got, want)):
        return None
    return list(zip(got, want))


def _unordered(got: list[list], want: list[list], same) -> bool:
    """A one-to-one pairing of the units ``got`` with ``want`` (each pair matching in
    order under ``same``) for which the group tags hold (a small backtracking search:
    units are few and mostly differ in their grasped node)."""
    if len(got) != len(want):
        return False
    used = [False] * len(got)

    def search(i: int, pairs: list) -> bool:
        if i == len(want):
            return _groups_hold(pairs)
        for j, g in enumerate(got):
            if used[j]:
                continue
            p = _seq_pairs(g, want[i], same)
            if p is None:
                continue
            used[j] = True
            if search(i + 1, pairs + p):
                return True
            used[j] = False
        return False

    return search(0, [])


def ops_match(got: list[_Norm], want: list[_Norm], any_order: bool = False) -> bool:
    got, want = _merge_operates(got), _merge_operates(want)
    if not any_order:
        pairs = _seq_pairs(got, want, _op_matches)
        return pairs is not None and _groups_hold(pairs)
    return _unordered(_units(got), _units(want), _op_matches)


@dataclass(frozen=True)
class _Role:
    """A move_to's role and what it goes to, for the grounding score."""

    kind: str
    value: Optional[str]
    values: tuple = ()
    same: str = ""
    distinct: str = ""


def _roles(ops: list[_Norm]) -> list[_Role]:
    out: list[_Role] = []
    for op in ops:
        role = op.role
        if role is not None and (not out or (out[-1].kind, out[-1].value) != role):
            out.append(_Role(role[0], role[1], op.values(), op.same, op.distinct))
    return out


def _role_matches(got: _Role, want: _Role) -> bool:
    return got.kind == want.kind and got.value in want.values


def grounding_matches(got: list[_Norm], want: list[_Norm], any_order: bool = False) -> bool:
    gr, wr = _roles(got), _roles(want)
    if not any_order:
        pairs = _seq_pairs(gr, wr, _role_matches)
        return pairs is not None and _groups_hold(pairs)
    return _unordered(_units(gr), _units(wr), _role_matches)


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
    split: str = "main"

    def to_dict(self) -> dict:
        return asdict(self)


def _expected_norm(case: Case, tools: dict[str, Any]) -> list[_Norm]:
    return [_normalise(o["tool"], o.get("args", {}), tools, o.get("accept"),
                       str(o.get("same", "")), str(o.get("distinct", "")))
            for o in case.expected_ops]


def _text(n: _Norm) -> str:
    if n.tool == "move_to":
        node, grasp, release, rel, region = n.key
        flag = ", grasp" if grasp else (f", release {rel}" if release else "")
        where = node if region is None else (f"{node}, region {region}" if node
                                             else f"region {region}")
        return f"move_to({where}{flag})"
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
                     refusal=False, expected_refusal=case.expects_refusal, split=case.split)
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
            said = [w for w in case.expected.get("names") or []
                    if w.lower().replace("-", " ") not in plan.refusal.lower().replace("-", " ")]
            res.exact = res.grounding = res.refusal = named and not said
            if not named:
                res.reason = (f"refused, but 'missing' {plan.missing} does not name "
                              f"{case.expected_missing}")
            elif said:
                res.reason = f"refused, but the refusal does not name {said}: {plan.refusal}"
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

    def families(self, split: Optional[str] = None) -> dict[str, dict]:
        """Rates per family (of one split, or of every case)."""
        fams: "OrderedDict[str, list[CaseResult]]" = OrderedDict()
        for r in sorted(self.results, key=lambda r: r.family):
            if split is None or r.split == split:
                fams.setdefault(r.family, []).append(r)
        return {f: self._rates(rs) for f, rs in fams.items()}

    def splits(self) -> dict[str, dict]:
        """Rates per split present (main first), each with its rates per family."""
        names = [s for s in SPLITS if any(r.split == s for r in self.results)]
        names += sorted({r.split for r in self.results} - set(names))
        return {s: {**self._rates([r for r in self.results if r.split == s]),
                    "families": self.families(s)} for s in names}

    def summary(self) -> dict:
        """One JSON-able object: overall rates, rates per family, per split (each with
        its families), the failed cases."""
        d = {"brain": self.brain, "dataset": self.dataset, **self._rates(self.results)}
        d["families"] = self.families()
        d["splits"] = self.splits()
        d["failures"] = [{"id": r.id, "split": r.split, "family": r.family,
                          "command": r.command, "reason": r.reason}
                         for r in self.results if not r.exact]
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


__all__ = ["CASES_FILE", "HELDOUT_FILE", "REGIONS", "SPLITS", "Case", "CaseResult",
           "HarnessError", "Report", "build_request",
           "default_cases_dir", "evaluate", "grounding_matches", "load_cases",
           "missing_matches", "ops_match", "registered_tools", "score_case", "tool_specs",
           "validate_plan"]
