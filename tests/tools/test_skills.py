"""The skill library: each skill compiles to the ops the rule brain made before the op
builders moved (tests/tools/skill_snapshot.json, written from the old
agent/brains/rule.py on tests/tools/skill_scene.py), robot limits from each arm's own
description, specs a brain can read, expansion of mixed plans, typed errors naming the
op, and every registered skill's conformance."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import jsonschema
import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from skill_scene import skill_scene

from unimanip.agent.brains.base import ToolSpec
from unimanip.agent.ops import ExpectKind, Op, Plan
from unimanip.geometry import top_down
from unimanip.robots import get_robot
from unimanip.tools.registry import get_tool
from unimanip.tools.skills import (SKILLS, RobotLimits, Skill, SkillContext, SkillError, expand,
                                   get_skill, skill_specs)
from unimanip.tools.skills.limits import LEAN_MAX_RAD, WRIST_MARGIN_RAD
from unimanip.tools.skills.pour import POUR_HEADING_RAD, POUR_TILT_RAD, pour_lean_rad

SNAPSHOT = json.loads((Path(__file__).parent / "skill_snapshot.json").read_text())
NO_HANDLE = ("open cabinet_3", "close cabinet_3")
"""Snapshot entries the skills refuse on purpose (the rule brain pulled along -x)."""

SAMPLE_ARGS = {
    "pick": {"node": "orange_1"},
    "place": {"node": "orange_1", "reference": "plate_1", "relation": "in", "spot_m": [0.02, 0.0]},
    "stack": {"nodes": ["cube_1", "cube_2"]},
    "insert": {"node": "peg_1", "into": "box_1"},
    "pour": {"node": "bottle_1", "into": "bowl_1"},
    "press": {"node": "button_1"},
    "open": {"node": "cabinet_2"},
    "close": {"node": "cabinet_1"},
    "push": {"node": "cube_1", "direction": "left", "distance_m": 0.05},
    "pull": {"node": "orange_1", "distance_m": 0.04},
}
"""A call of each built-in skill that compiles on :func:`skill_scene`."""


@pytest.fixture
def scene():
    return skill_scene()


def _dump(ops: list[Op]) -> list[dict]:
    """The ops as the snapshot has them: expectation fields added since (``region``,
    ``point_m``) are left out when unset."""
    out = [o.model_dump(mode="json") for o in ops]
    for o in out:
        o["expect"] = [{k: v for k, v in e.items() if not (k in ("region", "point_m") and v is None)}
                       for e in o["expect"]]
    return out


def _limits(robot: str) -> RobotLimits:
    return RobotLimits.from_spec(get_robot(robot))


# --------------------------------------------------------------------------- behaviour kept


@pytest.mark.parametrize("key", [k for k, e in SNAPSHOT.items()
                                 if e["skill"] and k not in NO_HANDLE])
def test_skill_compiles_to_what_the_rule_brain_made(key, scene):
    e = SNAPSHOT[key]
    ctx = SkillContext(scene, RobotLimits(), holding=e["holding"])
    assert _dump(get_skill(e["skill"]).compile(e["args"], ctx)) == e["ops"]


@pytest.mark.parametrize("key", NO_HANDLE)
def test_a_drawer_without_a_handle_is_refused_by_the_skill(key, scene):
    e = SNAPSHOT[key]
    with pytest.raises(SkillError, match="cabinet_3 has no handle part"):
        get_skill(e["skill"]).compile(e["args"], SkillContext(scene))


def test_the_rule_brains_builders_still_make_the_same_ops(scene):
    """The old names, imported back into rule.py, give the snapshot (handle-less drawer
    included: the rule brain keeps its fallback)."""
    from unimanip.agent.brains import rule

    n = scene.get
    for key, e in SNAPSHOT.items():
        if e["skill"] in ("press", "open", "close"):
            node = n(e["args"]["node"])
            assert _dump(rule._operate_ops(SimpleNamespace(kind=e["skill"]), node)) == e["ops"], key
    pour = SNAPSHOT["pour bottle into bowl"]["ops"]
    assert _dump([rule._pour_grasp_op(n("bottle_1"))] + rule._pour_ops(n("bottle_1"), n("bowl_1"))) \
        == pour
    assert _dump(rule._insert_ops(n("peg_1"), n("box_1"))) == \
        SNAPSHOT["insert held peg into box"]["ops"]
    repair = SNAPSHOT["repair grasp with extras"]["ops"]
    extra = rule._extra({"node": "orange_1", "grasp": True, "lower_m": 0.01, "yaw_rad": 1.2})
    assert _dump([rule.grasp_op(n("orange_1"), why="repair", **extra)]) == repair
    assert rule._relation("to", n("plate_1")) == "in" and rule._relation("in", n("cube_1")) == "on"
    assert rule.POUR_LEAN_RAD == 0.5 and rule.POUR_TILT_RAD == POUR_TILT_RAD


# --------------------------------------------------------------------------- robot limits


def test_a1_limits_are_the_defaults_and_keep_todays_pour():
    a1 = _limits("a1")
    assert a1 == RobotLimits()
    assert a1.wrist_tilt_max_rad == pytest.approx(math.radians(95), abs=1e-4)
    assert pour_lean_rad(a1) == 0.5
    assert round(POUR_TILT_RAD - pour_lean_rad(a1), 4) == 1.385


def test_rm65_limits_come_from_its_own_wrist():
    a1, rm65 = _limits("a1"), _limits("rm65")
    assert rm65.robot == "rm65" and rm65.wrist_tilt_max_rad == pytest.approx(2.233)
    assert rm65.wrist_tilt_max_rad > a1.wrist_tilt_max_rad
    # The same gripper on both arms: the same width.
    assert rm65.gripper_max_width_m == a1.gripper_max_width_m == 0.06
    # The RM65's wrist tips 113 degrees with the margin: no lean needed for 108.
    assert pour_lean_rad(rm65) == 0.0


@pytest.mark.parametrize("robot", ["a1", "rm65"])
def test_pour_wrist_turn_is_within_the_robots_joint_limit(robot, scene):
    spec = get_robot(robot)
    limits = _limits(robot)
    ops = get_skill("pour").compile({"node": "bottle_1", "into": "bowl_1"},
                                    SkillContext(scene, limits))
    grasp, carry, tip, back = ops
    lean = -grasp.args.get("lean_rad", 0.0)
    turn = tip.args["r"][1]
    bend = min(-spec.joint_lower[4], spec.joint_upper[4])
    assert 0 <= lean <= LEAN_MAX_RAD
    assert turn + lean == pytest.approx(POUR_TILT_RAD, abs=1e-3)   # the vessel tips 108 deg
    assert turn <= bend - WRIST_MARGIN_RAD + 1e-9                   # the wrist stays inside
    assert back.args["r"] == [0.0, -turn, 0.0]
    # And the arm really turns that far: IK (joint limits only) follows a top-down tcp
    # over a receiver both arms reach, heading as the pour's, tipped about its y.
    from unimanip.motion.kinematics import RobotKinematics

    kin = RobotKinematics(spec)
    p = np.array([0.30, 0.05, 0.20])
    T0 = top_down(p, math.atan2(p[1], p[0]) + POUR_HEADING_RAD)
    sol = kin.solve_ik_multi(T0, spec.observe_q, n_seeds=16, rng=0, pos_tol_m=0.003)
    assert sol.success
    q = sol.q
    for a in np.linspace(0.0, turn, 40)[1:]:
        T = T0.copy()
        T[:3, :3] = T0[:3, :3] @ Rotation.from_euler("y", a).as_matrix()
        step = kin.solve_ik(T, q, pos_tol_m=0.003, rot_tol_rad=0.02)
        assert step.success and spec.within_limits(step.q), f"{robot}: stuck at {a:.2f} rad"
        q = step.q


def test_rm65_pours_from_a_top_down_grasp_and_the_a1_leans(scene):
    call = {"node": "bottle_1", "into": "bowl_1"}
    a1 = get_skill("pour").compile(call, SkillContext(scene, _limits("a1")))
    rm = get_skill("pour").compile(call, SkillContext(scene, _limits("rm65")))
    assert a1[0].args["lean_rad"] == -0.5 and "lean_rad" not in rm[0].args
    assert rm[2].args["r"][1] == pytest.approx(1.885, abs=1e-3)
    assert a1[1].args == rm[1].args   # the carry over the receiver does not depend on the arm


def test_a_narrower_gripper_refuses_what_the_wider_one_takes(scene):
    narrow = RobotLimits.from_spec(replace(get_robot("rm65"), gripper_max_width_m=0.04))
    assert get_skill("pick").compile({"node": "orange_1"}, SkillContext(scene))
    with pytest.raises(SkillError, match="orange_1 is 5 cm across.*opens to 4 cm"):
        get_skill("pick").compile({"node": "orange_1"}, SkillContext(scene, narrow))


def test_press_reaches_past_the_tcp_by_the_robots_fingertips(scene):
    base = get_skill("press").compile({"node": "button_1"}, SkillContext(scene))
    longer = get_skill("press").compile(
        {"node": "button_1"}, SkillContext(scene, replace(RobotLimits(), fingertip_past_tcp_m=0.035)))
    assert longer[2].args["t"][2] == pytest.approx(base[2].args["t"][2] + 0.01)


# --------------------------------------------------------------------------- push, pull, stack


def test_push_comes_down_behind_the_object_and_slides_it(scene):
    ops = get_skill("push").compile({"node": "cube_1", "direction": "left", "distance_m": 0.05},
                                    SkillContext(scene))
    above, close, down, push, up = ops
    assert above.tool == "move_to" and not above.args.get("grasp")
    assert above.args["offset_m"][1] < -0.02 and abs(above.args["offset_m"][0]) < 1e-9
    assert close.args == {"gripper": "close"}
    assert down.args["t"][2] < 0 and up.args["t"][2] == -down.args["t"][2]
    # 5 cm past the first touch (the pads start 2 cm clear), along +y only.
    assert push.args["t"] == [0.0, 0.07, 0.0] and push.expect[0].kind is ExpectKind.POSE_REACHED
    # The fingertips stay above the table: tcp at least 3.1 cm up.
    tcp_z = 0.20 + down.args["t"][2]
    assert tcp_z >= 0.031 - 1e-9
    for op in ops:
        get_tool(op.tool).parse(op.args)


def test_pull_is_a_push_towards_the_robot(scene):
    pull = get_skill("pull").compile({"node": "orange_1", "distance_m": 0.04}, SkillContext(scene))
    push = get_skill("push").compile({"node": "orange_1", "direction": "toward",
                                      "distance_m": 0.04}, SkillContext(scene))
    assert [o.args for o in pull] == [o.args for o in push]
    t = np.array(pull[3].args["t"][:2])
    assert float(t @ scene.get("orange_1").position_m[:2]) < 0   # towards the base


def test_fixtures_and_drawers_are_not_pushed(scene):
    with pytest.raises(SkillError, match="button_1 is a fixture node"):
        get_skill("push").compile({"node": "button_1", "direction": "left"}, SkillContext(scene))


def test_stack_puts_each_on_the_one_before(scene):
    ops = get_skill("stack").compile({"nodes": ["cube_1", "cube_2", "cube_3"]}, SkillContext(scene))
    assert [(o.args["node"], bool(o.args.get("grasp")), o.args.get("relation")) for o in ops] == [
        ("cube_2", True, None), ("cube_1", False, "on"), ("cube_3", True, None), ("cube_2", False, "on")]
    with pytest.raises(SkillError, match="named twice"):
        get_skill("stack").compile({"nodes": ["cube_1", "cube_1"]}, SkillContext(scene))


# --------------------------------------------------------------------------- expand


def test_expand_replaces_skill_calls_and_keeps_tool_ops(scene):
    plan = [
        Op(tool="move_to", args={"node": "orange_1", "grasp": True}),
        Op(tool="place", args={"node": "orange_1", "reference": "plate_1"}),
        Op(tool="pick", args={"node": "bottle_1"}),
        Op(tool="pour", args={"node": "bottle_1", "into": "bowl_1"},
           expect=[{"kind": "holding", "subject": "bottle_1"}, {"kind": "near", "subject":
                   "bottle_1", "reference": "bowl_1"}]),
        Op(tool="operate", args={"frame": "base", "t": [0.0, 0.0, 0.05], "gripper": "open"}),
        Op(tool="press", args={"node": "button_1"}),
    ]
    out = expand(plan, SkillContext(scene))
    texts = [o.text() for o in out]
    assert texts[0] == plan[0].text()
    # The orange is already in the hand: place only releases it.
    assert texts[1] == "move_to(node='plate_1', release=True, relation='in')"
    # pick, then pour: the pour does not grasp again (and so does not lean).
    assert texts[2] == "move_to(node='bottle_1', grasp=True)"
    assert [o.tool for o in out[3:6]] == ["move_to", "operate", "operate"]
    assert out[4].args["r"][1] == pytest.approx(1.385)
    # The call's own post-condition is added to its last op, not duplicated.
    assert [e.kind.value for e in out[5].expect] == ["holding", "near"]
    assert texts[6] == plan[4].text()
    assert [o.tool for o in out[7:]] == ["move_to", "operate", "operate", "operate"]


def test_expand_leaves_a_plan_without_skills_alone(scene):
    plan = [Op(tool="move_to", args={"node": "orange_1", "grasp": True})]
    assert expand(plan, SkillContext(scene)) == plan


HOLD_ORANGE = {"tool": "move_to", "args": {"node": "orange_1", "grasp": True}}
OPEN_HAND = {"tool": "operate", "args": {"gripper": "open"}}


@pytest.mark.parametrize("call, match", [
    ({"tool": "pour", "args": {"node": "cup_9", "into": "bowl_1"}}, "op 1: pour: there is no node 'cup_9'"),
    ({"tool": "pour", "args": {"node": "bottle_1"}}, r"op 1: pour: invalid arguments \(into"),
    ({"tool": "insert", "args": {"node": "peg_1", "into": "box_1", "depth": 3}},
     r"op 1: insert: invalid arguments \(depth: Extra inputs"),
    ({"tool": "pick", "args": {"node": "big_box_1"}}, "op 1: pick: big_box_1 is 20 cm across"),
    ({"tool": "open", "args": {"node": "cabinet_3"}}, "op 1: open: cabinet_3 has no handle part"),
    ({"tool": "place", "args": {"node": "plate_1", "reference": "plate_1"}}, "op 1: place: plate_1 is named twice"),
    ({"tool": "place", "args": {"node": "orange_1", "reference": "plate_1", "spot_m": [0.3, 0]}},
     "op 1: place: invalid arguments .*within"),
])
def test_bad_skill_calls_are_skill_errors_naming_the_op(call, match, scene):
    plan = [Op.model_validate(OPEN_HAND), Op.model_validate(call)]
    with pytest.raises(SkillError, match=match):
        expand(plan, SkillContext(scene))


@pytest.mark.parametrize("call", [{"tool": "pick", "args": {"node": "peg_1"}},
                                  {"tool": "press", "args": {"node": "button_1"}},
                                  {"tool": "push", "args": {"node": "cube_1", "direction": "back"}},
                                  {"tool": "close", "args": {"node": "cabinet_1"}}])
def test_a_skill_that_needs_the_hand_says_what_it_holds(call, scene):
    plan = [Op.model_validate(HOLD_ORANGE), Op.model_validate(call)]
    with pytest.raises(SkillError, match=f"op 1: {call['tool']}: the gripper holds orange_1"):
        expand(plan, SkillContext(scene))


def test_arguments_that_are_not_an_object_are_a_skill_error(scene):
    with pytest.raises(SkillError, match="pick: arguments must be an object"):
        get_skill("pick").compile("orange_1", SkillContext(scene))


def test_an_absent_node_is_named(scene):
    scene.mark_absent("orange_1", 1.0)
    with pytest.raises(SkillError, match="orange_1 is no longer in the scene"):
        expand([Op(tool="pick", args={"node": "orange_1"})], SkillContext(scene))


# --------------------------------------------------------------------------- conformance


@pytest.mark.parametrize("name", SKILLS.names())
def test_every_registered_skill_conforms(name, scene):
    skill = get_skill(name)
    assert isinstance(skill, Skill) and skill.name == name
    spec = skill.spec()
    assert isinstance(spec, ToolSpec) and spec.name == name
    assert len(spec.description) > 40 and "A skill: the agent expands this call into move_to/operate" in spec.description
    schema = spec.parameters
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["type"] == "object" and schema["properties"]
    assert schema.get("additionalProperties") is False   # extra="forbid": typos are errors
    assert ToolSpec(**json.loads(json.dumps(spec.to_dict()))) == spec
    if name not in SAMPLE_ARGS:
        pytest.skip(f"no sample call for the plugin skill {name!r}")
    jsonschema.validate(SAMPLE_ARGS[name], schema)
    for robot in ("a1", "rm65"):
        ops = skill.compile(SAMPLE_ARGS[name], SkillContext(scene, _limits(robot)))
        assert ops and all(isinstance(o, Op) for o in ops)
        for op in ops:
            get_tool(op.tool).parse(op.args)   # every compiled op is a valid tool call
    with pytest.raises(SkillError, match=name):
        skill.compile({"no_such_argument": 1}, SkillContext(scene))


def test_skill_specs_list_every_builtin():
    assert set(SAMPLE_ARGS) <= {s.name for s in skill_specs()}


def test_skill_names_do_not_shadow_tools():
    from unimanip.tools.registry import TOOLS

    assert not set(SKILLS.names()) & set(TOOLS.names())


# --------------------------------------------------------------------------- brains see them


def _root_conftest_doubles():
    """The test doubles of tests/conftest.py, loaded by path: under pytest-xdist the
    module name ``conftest`` may be another folder's."""
    import importlib.util
    import sys

    name = "unimanip_tests_root_conftest"
    mod = sys.modules.get(name)
    if mod is None:
        spec = importlib.util.spec_from_file_location(name, Path(__file__).resolve().parents[1]
                                                      / "conftest.py")
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
    return mod.NoPerception, mod.RecordingBody


def test_the_agent_shows_skills_and_expands_them_with_its_robots_limits(monkeypatch):
    NoPerception, RecordingBody = _root_conftest_doubles()

    from unimanip.agent.brains.chat import tools_json
    from unimanip.agent.config import AgentConfig
    from unimanip.agent.graph import Agent

    class PourBrain:
        name = "pour-once"

        def __init__(self):
            self.requests = []

        def plan(self, request):
            self.requests.append(request)
            return Plan(ops=[{"tool": "pour", "args": {"node": "bottle_1", "into": "bowl_1"}}])

        def verify(self, request):
            return request.evidence

        def reflect(self, request):  # pragma: no cover - not reached
            raise AssertionError

    plans = {}
    for robot in ("a1", "rm65"):
        brain = PourBrain()
        agent = Agent(RecordingBody(robot), brain, NoPerception(), AgentConfig(memory=False))
        agent.sosg.__dict__.update(skill_scene().__dict__)
        monkeypatch.setattr(agent, "_scan", lambda: 0)
        plan, error = agent._ask_plan("pour the bottle into the bowl", "")
        assert error == "" and plan is not None
        req = brain.requests[0]
        names = [t.name for t in req.tools]
        assert {"move_to", "operate", "pour", "insert", "open"} <= set(names)
        assert '"name": "pour"' in tools_json(req.tools)   # what the chat brains render
        assert req.robot_limits == agent.limits == _limits(robot)
        plans[robot] = plan
    a1, rm = plans["a1"].ops, plans["rm65"].ops
    assert [o.tool for o in a1] == ["move_to", "move_to", "operate", "operate"]
    assert a1[0].args["lean_rad"] == -0.5 and "lean_rad" not in rm[0].args
    assert a1[2].args["r"][1] == pytest.approx(1.385) and rm[2].args["r"][1] == pytest.approx(1.885)


def test_the_agent_refuses_a_bad_skill_call_before_anything_moves(monkeypatch):
    NoPerception, RecordingBody = _root_conftest_doubles()

    from unimanip.agent.config import AgentConfig
    from unimanip.agent.graph import Agent

    body = RecordingBody()
    agent = Agent(body, _idle_brain(), NoPerception(), AgentConfig(memory=False))
    agent.sosg.__dict__.update(skill_scene().__dict__)
    problems = agent.validate_plan(Plan(ops=[
        {"tool": "move_to", "args": {"node": "orange_1", "grasp": True}},
        {"tool": "open", "args": {"node": "cabinet_3"}}]))
    assert len(problems) == 1 and problems[0].startswith("op 1: open: cabinet_3 has no")
    assert not body.moved


def _idle_brain():
    class Idle:
        name = "idle"

        def plan(self, request):  # pragma: no cover - not asked
            raise AssertionError

        verify = reflect = plan

    return Idle()


@pytest.mark.parametrize("family, skill", [("pour", "pour"), ("insert", "insert"),
                                           ("drawer", "open"), ("press", "press")])
def test_a_skill_call_scores_in_the_harness_as_the_spelled_out_ops(family, skill):
    """A model brain answering with one skill call is validated and scored on the
    motion it stands for: the dataset's spelled-out ops."""
    from unimanip.agent.harness import load_cases, registered_tools, score_case, tool_specs

    tools = registered_tools()
    assert skill in {s.name for s in tool_specs(tools)}
    case = next((c for c in load_cases() if c.family == family and
                 (skill != "open" or "open" in c.command) and len(c.expected_ops) <= 4), None)
    if case is None:
        pytest.skip(f"no {family} case in the harness dataset")
    want = case.expected_ops
    if skill in ("pour", "insert"):
        args = {"node": want[0]["args"]["node"], "into": want[1]["args"]["node"]}
    else:
        args = {"node": want[0]["args"]["node"]}

    class SkillBrain:
        name = "skill"

        def plan(self, request):
            return Plan(ops=[{"tool": skill, "args": args}])

    got = score_case(SkillBrain(), case, tools)
    assert got.valid and got.grounding and got.exact, got.reason
