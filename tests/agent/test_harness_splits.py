"""The prompt harness's two splits (main, heldout), their generators, and the scoring of
what the grown dataset uses: regions, side relations, accepted nodes, same / distinct."""

import importlib.util
import json
import sys
from collections import Counter
from pathlib import Path

import pytest

from unimanip.agent.harness import (HELDOUT_FILE, CaseResult, HarnessError, Report,
                                    default_cases_dir, load_cases, registered_tools,
                                    score_case)
from unimanip.agent.ops import Op, Plan

HARNESS = Path(__file__).resolve().parents[2] / "prompts" / "harness"


@pytest.fixture(autouse=True)
def _lexicon_only(monkeypatch):
    from unimanip.perception import embedding

    monkeypatch.setenv("UNIMANIP_NO_EMBEDDER", "1")
    monkeypatch.setattr(embedding, "_EMBEDDER", None)
    monkeypatch.setattr(embedding, "_FAILED", None)


def _load(name: str, file: str):
    spec = importlib.util.spec_from_file_location(name, HARNESS / file)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def heldout_gen():
    return _load("_harness_make_heldout", "make_heldout.py")


@pytest.fixture(scope="module")
def main_cases():
    return load_cases(split="main")


@pytest.fixture(scope="module")
def heldout_cases():
    return load_cases(split="heldout")


@pytest.fixture(scope="module")
def tools():
    return registered_tools()


# --------------------------------------------------------------------------- the files


def test_both_committed_files_are_what_their_scripts_write(heldout_gen):
    main_rows = [json.dumps(r, separators=(",", ":")) for r in heldout_gen.mc.build().rows]
    assert (HARNESS / "plan_cases.jsonl").read_text().splitlines() == main_rows
    held_rows = [json.dumps(r, separators=(",", ":")) for r in heldout_gen.build().rows]
    assert (HARNESS / HELDOUT_FILE).read_text().splitlines() == held_rows
    assert default_cases_dir().resolve() == HARNESS


def test_split_sizes_families_and_no_shared_commands(main_cases, heldout_cases):
    assert len(main_cases) >= 600
    main_fam = Counter(c.family for c in main_cases)
    assert min(main_fam.values()) >= 10, main_fam
    assert len(heldout_cases) >= 150
    held_fam = Counter(c.family for c in heldout_cases)
    assert set(held_fam) == set(main_fam), set(main_fam) ^ set(held_fam)
    assert {c.split for c in main_cases} == {"main"}
    assert {c.split for c in heldout_cases} == {"heldout"}
    main_commands = {c.command for c in main_cases}
    shared = [c.command for c in heldout_cases if c.command in main_commands]
    assert not shared, shared
    both = load_cases(split="all")
    assert len(both) == len(main_cases) + len(heldout_cases)
    assert len({c.id for c in both}) == len(both)


def test_no_near_duplicate_padding(main_cases, heldout_cases):
    # the same command on the same snapshot never appears twice
    for cases in (main_cases, heldout_cases):
        keys = Counter((c.command, json.dumps(c.sosg, sort_keys=True)) for c in cases)
        assert max(keys.values()) == 1


def test_wrappers_never_change_the_ops(main_cases, heldout_cases):
    for cases in (main_cases, heldout_cases):
        groups: dict = {}
        for c in cases:
            if c.family == "wrapper":
                assert c.note.startswith("wraps: "), c.id
                groups.setdefault((c.scene, c.note), []).append(c)
        assert groups and all(len(g) >= 2 for g in groups.values())
        for g in groups.values():
            assert all(c.expected == g[0].expected for c in g), [c.id for c in g]
            assert len({c.command for c in g}) == len(g)


def test_external_suites_use_their_own_templates(main_cases):
    by = {f: [c.command for c in main_cases if c.family == f]
          for f in ("external_cliport", "external_cap", "external_vima", "external_calvin")}
    assert any(c.startswith("put the ") and " blocks in a " in c for c in by["external_cliport"])
    assert "Stack all the blocks" in by["external_cap"]
    assert "Put all the blocks in the bowls with matching colors" in by["external_cap"]
    assert any(c.startswith("First put ") for c in by["external_vima"])
    assert {"open the drawer", "stack the blocks", "turn on the led light",
            "slide the door to the left"} <= set(by["external_calvin"])


def test_load_cases_splits_and_errors(tmp_path):
    assert {c.split for c in load_cases(split="all", limit=66)} == {"main", "heldout"}
    with pytest.raises(HarnessError, match="unknown split"):
        load_cases(split="train")
    # a folder with only the main file: all = main; heldout is an error
    (tmp_path / "plan_cases.jsonl").write_text((HARNESS / "plan_cases.jsonl").read_text()
                                               .splitlines()[0] + "\n")
    assert len(load_cases(tmp_path, split="all")) == 1
    with pytest.raises(HarnessError, match="no prompt-harness dataset"):
        load_cases(tmp_path, split="heldout")
    # one .jsonl file: its rows' split (the held-out file's rows say heldout)
    held = load_cases(HARNESS / HELDOUT_FILE, split="all")
    assert held and {c.split for c in held} == {"heldout"}
    with pytest.raises(HarnessError, match="no cases of split"):
        load_cases(HARNESS / HELDOUT_FILE, split="main")


def test_report_per_split_and_family():
    def r(i, split, family, exact):
        return CaseResult(f"{split}-{i}", family, "cmd", exact, exact, exact, False,
                          split=split)
    rep = Report("x", [r(1, "main", "place", True), r(2, "main", "place", False),
                       r(3, "heldout", "place", False), r(4, "heldout", "stack", True)])
    s = rep.summary()
    assert s["cases"] == 4 and s["exact"] == 0.5
    assert list(s["splits"]) == ["main", "heldout"]
    assert s["splits"]["main"]["exact"] == 0.5 and s["splits"]["main"]["cases"] == 2
    assert s["splits"]["heldout"]["families"] == {
        "place": {"cases": 1, "exact": 0.0, "grounding": 0.0, "refusal": 0.0, "invalid": 0},
        "stack": {"cases": 1, "exact": 1.0, "grounding": 1.0, "refusal": 1.0, "invalid": 0}}
    assert s["families"]["place"]["cases"] == 3
    assert {f["split"] for f in s["failures"]} == {"main", "heldout"}


# --------------------------------------------------------------------------- scoring


class Fixed:
    name = "fixed"

    def __init__(self, plan):
        self._plan = plan

    def plan(self, request):
        return self._plan


def _score(case, *ops, tools):
    return score_case(Fixed(Plan(ops=[Op(tool=t, args=a) for t, a in ops])), case, tools)


def _first(cases, pred):
    return next(c for c in cases if pred(c))


def _region_op(case):
    return next(o for o in case.expected_ops if "region" in o["args"])


def test_region_is_a_key_argument(main_cases, tools):
    c = _first(main_cases, lambda c: c.family == "spatial_dest" and not c.expected.get(
        "any_order") and any("region" in o["args"] for o in c.expected_ops))
    g = c.expected_ops[0]["args"]["node"]
    region = _region_op(c)["args"]["region"]
    r = _score(c, ("move_to", {"node": g, "grasp": True}),
               ("move_to", {"release": True, "region": region}), tools=tools)
    assert r.valid and r.exact and r.grounding, r.reason
    other = "bottom_left" if region != "bottom_left" else "top_right"
    r = _score(c, ("move_to", {"node": g, "grasp": True}),
               ("move_to", {"release": True, "region": other}), tools=tools)
    assert r.valid and not r.exact and not r.grounding


def test_side_relations_are_compared(main_cases, tools):
    c = _first(main_cases, lambda c: c.family == "spatial_dest" and c.expected_ops[-1]["args"]
               .get("relation") == "left_of")
    g, dest = c.expected_ops[0]["args"]["node"], c.expected_ops[1]["args"]["node"]
    ok = _score(c, ("move_to", {"node": g, "grasp": True}),
                ("move_to", {"node": dest, "release": True, "relation": "left_of"}),
                tools=tools)
    assert ok.exact
    wrong = _score(c, ("move_to", {"node": g, "grasp": True}),
                   ("move_to", {"node": dest, "release": True, "relation": "right_of"}),
                   tools=tools)
    assert wrong.grounding and not wrong.exact


def test_indefinite_accepts_any_candidate_for_exact_and_grounding(main_cases, tools):
    c = _first(main_cases, lambda c: c.command == "put the orange in a bowl")
    grasp_op, release = c.expected_ops
    bowls = [release["args"]["node"]] + release["accept"]["node"]
    assert len(bowls) == 2
    for b in bowls:
        r = _score(c, ("move_to", grasp_op["args"]),
                   ("move_to", {"node": b, "release": True, "relation": "in"}), tools=tools)
        assert r.exact and r.grounding
    others = [n["id"] for n in c.sosg["nodes"] if n["id"] not in bowls
              and n["id"] != grasp_op["args"]["node"]]
    r = _score(c, ("move_to", grasp_op["args"]),
               ("move_to", {"node": others[0], "release": True, "relation": "in"}), tools=tools)
    assert not r.exact and not r.grounding


def test_same_tag_needs_one_container_for_all(main_cases, tools):
    c = _first(main_cases, lambda c: c.command == "put the green blocks in a gray bowl")
    ops = c.expected_ops
    g1, g2 = ops[0]["args"]["node"], ops[2]["args"]["node"]
    w1 = ops[1]["args"]["node"]
    w2 = ops[1]["accept"]["node"][0]

    def plan(a, b):
        return _score(c, ("move_to", {"node": g1, "grasp": True}),
                      ("move_to", {"node": a, "release": True}),
                      ("move_to", {"node": g2, "grasp": True}),
                      ("move_to", {"node": b, "release": True}), tools=tools)
    assert plan(w2, w2).exact and plan(w1, w1).exact
    split = plan(w1, w2)
    assert not split.exact and not split.grounding
    # any order of the units, still one bowl
    r = _score(c, ("move_to", {"node": g2, "grasp": True}),
               ("move_to", {"node": w2, "release": True}),
               ("move_to", {"node": g1, "grasp": True}),
               ("move_to", {"node": w2, "release": True}), tools=tools)
    assert r.exact


def test_distinct_tag_needs_different_regions(main_cases, tools):
    c = _first(main_cases, lambda c: c.command == "Put all the blocks in different corners")
    blocks = [o["args"]["node"] for o in c.expected_ops if o["args"].get("grasp")]
    corners = ["bottom_right", "top_left", "bottom_left", "top_right"]

    def plan(cells):
        ops = []
        for b, cell in zip(blocks, cells):
            ops += [("move_to", {"node": b, "grasp": True}),
                    ("move_to", {"release": True, "region": cell})]
        return _score(c, *ops, tools=tools)
    assert plan(corners).exact
    assert not plan(["top_left"] * 4).exact
    assert not plan(["top_left", "top_right", "bottom_left", "center"]).exact


def test_stack_and_correspondence_are_ordered_units(main_cases, tools):
    c = _first(main_cases, lambda c: c.command == "stack all the cubes")
    ops = [(o["tool"], o["args"]) for o in c.expected_ops]
    assert _score(c, *ops, tools=tools).exact
    # the same tower built from another base is not the convention's
    swapped = [ops[0], ops[1], ops[4], ops[5], ops[2], ops[3]]
    assert not _score(c, *swapped, tools=tools).exact
    m = _first(main_cases, lambda c: c.family == "correspondence" and c.expected.get("any_order")
               and len(c.expected_ops) >= 4)
    units = [m.expected_ops[i:i + 2] for i in range(0, len(m.expected_ops), 2)]
    rev = [(o["tool"], o["args"]) for u in reversed(units) for o in u]
    assert _score(m, *rev, tools=tools).exact


# --------------------------------------------------------------------------- CLI


def test_cli_split_option():
    import os
    import subprocess

    exe = Path(sys.executable).parent / "unimanip"
    env = dict(os.environ, UNIMANIP_NO_EMBEDDER="1")
    p = subprocess.run([str(exe), "eval-prompts", "--split", "heldout", "--family", "stack",
                        "--json"], capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert list(s["splits"]) == ["heldout"] and set(s["families"]) == {"stack"}
    assert s["cases"] == s["splits"]["heldout"]["cases"] >= 5
    p = subprocess.run([str(exe), "eval-prompts", "--split", "train"], capture_output=True,
                       text=True, env=env, timeout=300)
    assert p.returncode == 2 and "split" in p.stderr
    p = subprocess.run([str(exe), "eval-prompts", "--family", "wrapper"], capture_output=True,
                       text=True, env=env, timeout=300)
    assert p.returncode == 0 and "split main" in p.stdout and "split heldout" in p.stdout


def test_scorer_tolerates_region_and_sides_ahead_of_the_schema():
    """With a move_to whose schema has no region and no side relations (the tool before
    they were added), the expected ops still normalise; nothing else is let through."""
    from typing import Literal

    from pydantic import BaseModel, ConfigDict

    from unimanip.agent.harness import _parse_args
    from unimanip.tools.base import ToolArgumentError

    class OldArgs(BaseModel):
        model_config = ConfigDict(extra="forbid")
        node: str
        grasp: bool = False
        release: bool = False
        relation: Literal["in", "on", "near"] = "in"

    class OldMoveTo:
        def parse(self, args):
            try:
                return OldArgs.model_validate(args)
            except Exception as exc:  # noqa: BLE001
                raise ToolArgumentError(str(exc)) from None

    tools = {"move_to": OldMoveTo()}
    a = _parse_args("move_to", {"release": True, "region": "top_right"}, tools)
    assert a["node"] is None and a["region"] == "top_right" and a["release"]
    a = _parse_args("move_to", {"node": "bowl_1", "release": True, "relation": "behind"}, tools)
    assert a["node"] == "bowl_1" and a["relation"] == "behind" and a["region"] is None
    for bad in ({"release": True, "region": "the moon"}, {"node": "bowl_1", "speed": 3},
                {"node": "bowl_1", "release": True, "relation": "under"}):
        with pytest.raises(ToolArgumentError):
            _parse_args("move_to", bad, tools)
