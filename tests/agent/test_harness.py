"""The prompt harness: its dataset, its scores, wrong brains low and `rule` high, the CLI."""

import importlib.util
import json
import os
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest

from unimanip.agent.brains.base import BrainError, BrainOutputError
from unimanip.agent.brains.rule import RuleBrain
from unimanip.agent.harness import (Case, _parse_args, default_cases_dir, evaluate,
                                    load_cases, registered_tools, score_case)
from unimanip.agent.ops import Op, Plan

FAMILIES = {"place", "place_near", "pick", "sequence", "sort", "insert", "pour", "press",
            "drawer", "recipe", "refuse_missing", "refuse_ambiguous", "refuse_too_big",
            "refuse_nonsense", "external_cliport", "external_cap", "external_vima",
            "external_calvin", "wrapper", "synonym", "word_order", "negation", "quantifier",
            "indefinite", "ordinal", "spatial_ref", "spatial_dest", "coreference", "typo",
            "correspondence", "stack", "category", "refuse_unknown_word"}


@pytest.fixture(autouse=True)
def _lexicon_only(monkeypatch):
    # The dataset's nouns are in the lexicon (its scores are the same with the sentence
    # embedder, which only costs time here).
    # The embedder's singleton state is restored afterwards too: a failure recorded
    # here must not switch the embedder off for the tests that run later.
    from unimanip.perception import embedding

    monkeypatch.setenv("UNIMANIP_NO_EMBEDDER", "1")
    monkeypatch.setattr(embedding, "_EMBEDDER", None)
    monkeypatch.setattr(embedding, "_FAILED", None)


@pytest.fixture(scope="module")
def cases():
    return load_cases()


@pytest.fixture(scope="module")
def tools():
    return registered_tools()


class Scripted:
    """A brain that answers with a fixed function of the request."""

    name = "scripted"

    def __init__(self, answer):
        self.answer = answer
        self.requests = []

    def plan(self, request):
        self.requests.append(request)
        return self.answer(request)

    def verify(self, request):  # pragma: no cover
        return request.evidence

    def reflect(self, request):  # pragma: no cover
        raise NotImplementedError


def _case(cases, case_id) -> Case:
    return next(c for c in cases if c.id == case_id)


def _ops(*specs) -> Plan:
    return Plan(ops=[Op(tool=t, args=a) for t, a in specs])


# --------------------------------------------------------------------------- dataset


def test_dataset_covers_every_family_with_enough_cases(cases, tools):
    assert len(cases) >= 600
    per_family = Counter(c.family for c in cases)
    assert set(per_family) == FAMILIES
    assert min(per_family.values()) >= 10, per_family
    assert len({c.id for c in cases}) == len(cases)
    assert len({c.command for c in cases}) >= 500  # phrasing variety
    for c in cases:
        g = c.graph()
        present = {n.id for n in g.nodes()}
        assert c.expects_refusal != bool(c.expected_ops), c.id
        for op in c.expected_ops:
            # the tool's schema, or the region / side-relation args the scorer tolerates
            args = _parse_args(op["tool"], op["args"], tools)
            if op["tool"] == "move_to":
                assert args["node"] in present or (args["node"] is None and args["region"]), c.id
                assert set(op.get("accept", {}).get("node", [])) <= present, c.id
        if c.expects_refusal:
            assert isinstance(c.expected["missing"], list)


def test_committed_dataset_is_what_the_generator_writes():
    path = Path(__file__).resolve().parents[2] / "prompts" / "harness" / "make_cases.py"
    spec = importlib.util.spec_from_file_location("_harness_make_cases", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    rows = [json.dumps(r, separators=(",", ":")) for r in mod.build().rows]
    assert (path.parent / "plan_cases.jsonl").read_text().splitlines() == rows
    assert default_cases_dir().resolve() == path.parent


def test_load_filters_and_spreads(cases):
    refusals = load_cases(family="refuse")
    assert {c.family for c in refusals} == {f for f in FAMILIES if f.startswith("refuse")}
    few = load_cases(limit=len(FAMILIES))
    assert {c.family for c in few} == FAMILIES
    with pytest.raises(Exception, match="no cases of family"):
        load_cases(family="juggle")


# --------------------------------------------------------------------------- brains


def test_rule_brain_scores_high_on_the_families_it_supports(cases):
    report = evaluate(RuleBrain(), cases)
    fam = report.families()
    print("\nrule brain:", {k: v for k, v in report.summary().items()
                            if k in ("cases", "exact", "grounding", "refusal")})
    for name, s in fam.items():
        print(f"  {name:17s} {s['cases']:3d} cases  exact {s['exact']:.0%}  "
              f"grounding {s['grounding']:.0%}  refusal {s['refusal']:.0%}")
    for name in ("place", "place_near", "pick"):
        assert fam[name]["exact"] >= 0.9, (name, fam[name])
    for name in ("refuse_ambiguous", "refuse_nonsense"):
        assert fam[name]["exact"] >= 0.9, (name, fam[name])
    assert fam["sequence"]["exact"] >= 0.6
    assert fam["refuse_missing"]["exact"] >= 0.7
    assert report.summary()["exact"] >= 0.5


def _first_node(request):
    first = request.sosg.nodes()[0]
    return _ops(("move_to", {"node": first.id, "grasp": True}))


def _always_refuse(request):
    return Plan(refusal="I would rather not")


def _swapped(request):
    """The rule brain's plan with the object and the destination swapped."""
    plan = RuleBrain().plan(request)
    if plan.refusal or len(plan.ops) < 2:
        return _first_node(request)
    a, b = plan.ops[0].args["node"], plan.ops[1].args["node"]
    return _ops(("move_to", {"node": b, "grasp": True}),
                ("move_to", {"node": a, "release": True, "relation": "in"}))


@pytest.mark.parametrize("answer", [_first_node, _always_refuse, _swapped])
def test_deliberately_wrong_brains_score_low(cases, answer):
    s = evaluate(Scripted(answer), cases).summary()
    assert s["exact"] < 0.3, s["exact"]
    assert s["grounding"] < 0.3
    place = s["families"]["place"]
    assert place["exact"] < 0.1 and place["grounding"] < 0.1


@pytest.mark.parametrize("exc", [BrainOutputError("not JSON", raw="hello"),
                                 BrainError("server down"), RuntimeError("bug")])
def test_a_failing_brain_is_wrong_never_a_crash(cases, exc):
    def fail(request):
        raise exc

    subset = load_cases(limit=28)
    report = evaluate(Scripted(fail), subset)
    s = report.summary()
    assert s["cases"] == 28 and s["exact"] == 0 and s["refusal"] == 0 and s["invalid"] == 28
    assert all(not r.valid and r.reason for r in report.results)


def test_output_that_is_not_a_valid_plan_is_invalid(cases, tools):
    c = _case(cases, "place-001")
    for answer in ({"ops": [], "refusal": None}, {"steps": 3}, "put it there",
                   _ops(("move_to", {"node": "ghost_9", "grasp": True}),
                        ("move_to", {"node": "plate_1", "release": True})),
                   _ops(("teleport", {"node": "orange_1"})),
                   _ops(("move_to", {"node": "orange_1", "grasp": True, "speed": 9}))):
        r = score_case(Scripted(lambda req, a=answer: a), c, tools)
        assert not r.valid and not r.exact and not r.refusal, (answer, r)


def test_retries_feed_the_validation_error_back(cases, tools):
    c = _case(cases, "place-001")
    answers = iter([_ops(("move_to", {"node": "orange", "grasp": True})),
                    _ops(("move_to", {"node": "orange_1", "grasp": True}),
                         ("move_to", {"node": "plate_1", "release": True}))])
    brain = Scripted(lambda req: next(answers))
    r = score_case(brain, c, tools, retries=1)
    assert r.exact
    assert "no node 'orange'" in brain.requests[-1].feedback


# --------------------------------------------------------------------------- scoring


def test_refusals_are_scored(cases, tools):
    missing = _case(cases, "refuse_missing-001")   # the mango
    named = Plan(refusal="no mango here", missing=["the ripe mango"])
    r = score_case(Scripted(lambda req: named), missing, tools)
    assert r.exact and r.refusal and r.grounding
    unnamed = Plan(refusal="cannot", missing=["the plate"])
    r = score_case(Scripted(lambda req: unnamed), missing, tools)
    assert r.refused and not r.exact and not r.refusal and "does not name" in r.reason
    ambiguous = _case(cases, "refuse_ambiguous-001")
    r = score_case(Scripted(lambda req: Plan(refusal="two red cubes")), ambiguous, tools)
    assert r.exact and r.refusal
    r = score_case(Scripted(lambda req: RuleBrain().plan(req)), ambiguous, tools)
    assert r.exact
    # Refusing a doable command, and planning a refused one, are both wrong.
    r = score_case(Scripted(_always_refuse), _case(cases, "place-001"), tools)
    assert r.valid and not r.exact and not r.refusal and not r.grounding
    first = _case(cases, "refuse_nonsense-001")
    r = score_case(Scripted(_first_node), first, tools)
    assert not r.exact and not r.refusal and "expected a refusal" in r.reason


def test_exact_match_uses_key_arguments_and_defaults(cases, tools):
    c = _case(cases, "place-003")   # the banana to the bowl: in
    assert [o["args"]["node"] for o in c.expected_ops] == ["banana_1", "bowl_1"]

    def score(plan):
        return score_case(Scripted(lambda req: plan), c, tools)

    plain = Plan(ops=[Op(tool="move_to", args={"node": "banana_1", "grasp": True, "lower_m": 0.01},
                         why="anything", expect=[{"kind": "holding", "subject": "banana_1"}]),
                      Op(tool="move_to", args={"node": "bowl_1", "release": True})])
    r = score(plain)                  # relation defaults to "in"; lower_m, why, expect ignored
    assert r.exact and r.grounding and r.refusal
    r = score(_ops(("move_to", {"node": "banana_1", "grasp": True}),
                   ("move_to", {"node": "bowl_1", "release": True, "relation": "near"})))
    assert r.grounding and not r.exact and "ops differ" in r.reason
    r = score(_ops(("move_to", {"node": "apple_1", "grasp": True}),
                   ("move_to", {"node": "bowl_1", "release": True})))
    assert not r.grounding and not r.exact and "wrong objects" in r.reason
    on_plate = _case(cases, "place-001")   # a plate: in or on
    for rel in ("in", "on"):
        r = score_case(Scripted(lambda req, rel=rel: _ops(
            ("move_to", {"node": "orange_1", "grasp": True}),
            ("move_to", {"node": "plate_1", "release": True, "relation": rel}))), on_plate, tools)
        assert r.exact


def test_operate_tolerances_and_split_gripper(cases, tools):
    c = next(c for c in cases if c.family == "drawer" and c.command == "open the drawer")
    d = c.expected_ops[0]["args"]["node"]

    def score(*ops):
        return score_case(Scripted(lambda req: _ops(*ops)), c, tools)

    grasp = ("move_to", {"node": d, "grasp": True})
    assert score(grasp, ("operate", {"t": [-0.15, 0, 0], "gripper": "open"})).exact
    assert score(grasp, ("operate", {"t": [-0.12, 0.01, 0]}),
                 ("operate", {"gripper": "open"})).exact
    r = score(grasp, ("operate", {"t": [0.15, 0, 0], "gripper": "open"}))   # pushes instead
    assert r.grounding and not r.exact
    assert not score(grasp, ("operate", {"t": [-0.15, 0, 0]})).exact        # never lets go
    assert not score(grasp, ("operate", {"frame": "ee", "t": [-0.15, 0, 0],
                                         "gripper": "open"})).exact


def test_any_order_units_for_sorting(cases, tools):
    c = next(c for c in cases if c.family == "sort" and len(c.expected_ops) == 8)
    ops = c.expected_ops
    units = [ops[i:i + 2] for i in range(0, len(ops), 2)]
    shuffled = [o for u in reversed(units) for o in u]
    r = score_case(Scripted(lambda req: _ops(*[(o["tool"], o["args"]) for o in shuffled])),
                   c, tools)
    assert r.exact and r.grounding
    assert ops[1]["args"]["node"] != ops[-1]["args"]["node"]
    broken = [ops[0], ops[-1]] + ops[2:-1] + [ops[1]]   # two destinations swapped
    r = score_case(Scripted(lambda req: _ops(*[(o["tool"], o["args"]) for o in broken])),
                   c, tools)
    assert not r.exact and not r.grounding


# --------------------------------------------------------------------------- CLI


def _cli(*args):
    exe = Path(sys.executable).parent / "unimanip"
    env = dict(os.environ, UNIMANIP_NO_EMBEDDER="1")
    return subprocess.run([str(exe), *args], capture_output=True, text=True, env=env,
                          timeout=300)


def test_cli_eval_prompts_json_summary():
    p = _cli("eval-prompts", "--brain", "rule", "--json")
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert s["brain"] == "rule" and s["cases"] >= 750
    assert set(s["families"]) == FAMILIES
    # both splits by default, each with its own rates per family
    assert list(s["splits"]) == ["main", "heldout"]
    main, held = s["splits"]["main"], s["splits"]["heldout"]
    assert main["cases"] >= 600 and held["cases"] >= 150
    assert main["cases"] + held["cases"] == s["cases"]
    assert set(main["families"]) == FAMILIES and set(held["families"]) == FAMILIES
    assert main["families"]["place"]["exact"] >= 0.9
    assert 0.0 <= s["exact"] <= 1.0 and isinstance(s["failures"], list)
    assert {f["split"] for f in s["failures"]} <= {"main", "heldout"}


def test_cli_bad_input_and_threshold(tmp_path):
    p = _cli("eval-prompts", "--family", "juggle")
    assert p.returncode == 2 and "no cases of family" in p.stderr
    p = _cli("eval-prompts", "--prompts", str(tmp_path))
    assert p.returncode == 2 and "no prompt-harness dataset" in p.stderr
    # A dataset whose one case expects a node the command does not name: the brain
    # cannot reach the threshold, so the command fails.
    from unimanip.agent.harness import CASES_FILE, load_cases
    case = next(c for c in load_cases() if c.family == "place" and c.expected_ops)
    wrong = dict(case.expected)
    wrong["ops"] = [dict(op, args=dict(op["args"], node="no_such_node")) for op in case.expected_ops]
    d = tmp_path / "unreachable"
    d.mkdir()
    (d / CASES_FILE).write_text(json.dumps({"id": "x-001", "family": "place",
                                            "command": case.command, "sosg": case.sosg,
                                            "expected": wrong}) + "\n")
    p = _cli("eval-prompts", "--prompts", str(d), "--min-exact", "0.9")
    assert p.returncode == 1 and "place" in p.stdout
