"""The rule brain: its grammar, grounding into ops, refusals, diagnosis and repair ladders."""

import pytest

from unimanip.agent.brains.base import PlanRequest, ReflectRequest
from unimanip.agent.language.parser import LanguageError, parse
from unimanip.agent.brains.rule import RuleBrain
from unimanip.agent.ops import Diagnosis, Expect, ExpectKind, Op, Verdict


@pytest.mark.parametrize("text, expected", [
    ("put the orange in the yellow plate", [("place", "the orange", "in", "the yellow plate")]),
    ("Place the apple into the bowl next to the banana.",
     [("place", "the apple", "in", "the bowl next to the banana")]),
    ("move the strawberry to the banana", [("place", "the strawberry", "to", "the banana")]),
    ("stack the red cube on top of the blue cube",
     [("place", "the red cube", "on", "the blue cube")]),
    ("pick up the pear", [("pick", "the pear", None, None)]),
    ("put the orange in the plate, then put the cube next to the bowl",
     [("place", "the orange", "in", "the plate"), ("place", "the cube", "near", "the bowl")]),
    ("put the orange in the plate and move the cube to the banana",
     [("place", "the orange", "in", "the plate"), ("place", "the cube", "to", "the banana")]),
])
def test_grammar_reads_the_command_families(text, expected):
    assert _read(text) == expected


def _read(text):
    """(action, objects, relation, destination) of each step, as said."""
    return [(s.action.value, s.objects.text, s.destination.relation if s.destination else None,
             s.destination.ref.text if s.destination and s.destination.ref else None)
            for s in parse(text).steps]


@pytest.mark.parametrize("text", ["", "dance a jig", "put the orange", "orange plate"])
def test_grammar_refuses_what_it_cannot_read(text):
    with pytest.raises(LanguageError, match="I understand|empty|where"):
        parse(text)


def _plan(command, sosg):
    return RuleBrain().plan(PlanRequest(command=command, sosg=sosg, tools=[]))


def test_plan_grounds_on_the_scene_graph(scene_graph):
    plan = _plan("put the orange in the yellow plate", scene_graph)
    assert plan.refusal is None
    assert [o.text() for o in plan.ops] == [
        "move_to(node='orange_1', grasp=True)",
        "move_to(node='plate_1', release=True, relation='in')"]
    assert plan.ops[0].expect[0].kind is ExpectKind.HOLDING
    assert plan.ops[1].expect[0] == Expect(kind="in", subject="orange_1", reference="plate_1")


def test_absent_object_is_a_refusal_naming_it(scene_graph):
    plan = _plan("put the pineapple in the plate", scene_graph)
    assert not plan.ops and plan.missing == ["the pineapple"]
    assert "pineapple" in plan.refusal


def test_to_means_in_for_a_container_and_near_otherwise(scene_graph):
    import numpy as np

    T = np.eye(4)
    T[:3, 3] = [0.42, -0.05, 0.02]
    scene_graph.add_node("cube", T, [0.04, 0.04, 0.04], aperture_m=0.04)
    assert _plan("move the orange to the plate", scene_graph).ops[1].args["relation"] == "in"
    assert _plan("move the cube to the orange", scene_graph).ops[1].args["relation"] == "near"


def test_grasping_something_wider_than_the_gripper_is_refused(scene_graph):
    plan = _plan("move the plate to the orange", scene_graph)
    assert not plan.ops and "gripper opens to 6 cm" in plan.refusal


def test_new_families_become_ops(scene_graph):
    import numpy as np

    from unimanip.memory.sosg import Part, Role

    T = np.eye(4)
    T[:3, 3] = [0.40, 0.15, 0.07]
    scene_graph.add_node("cabinet", T, [0.2, 0.26, 0.13], role=Role.ARTICULATED,
                         aperture_m=0.02, parts=[Part("drawer handle", state="closed")])
    plan = _plan("open the drawer of the cabinet", scene_graph)
    assert [o.tool for o in plan.ops] == ["move_to", "operate"]
    assert plan.ops[1].args["t"][0] < -0.1 and plan.ops[1].args["gripper"] == "open"
    assert plan.ops[1].expect[0].state == "open"
    seq = _plan("pick up the orange and put it in the plate", scene_graph)
    assert [o.text() for o in seq.ops] == ["move_to(node='orange_1', grasp=True)",
                                           "move_to(node='plate_1', release=True, relation='in')"]


def _reflect(op, failure, sosg, attempts=0, experience=()):
    verdict = Verdict(success=False, checks={"tool succeeded": False}, reason=failure)
    return RuleBrain().reflect(ReflectRequest(
        command="put the orange in the yellow plate", op=op, verdict=verdict, trace=[],
        sosg=sosg, tools=[], experience=list(experience), attempts=attempts,
        tool_output={"ok": False, "failure": failure, "message": failure,
                     "data": {"grasp_T": sosg.get("orange_1").kinematic.grasp_T.tolist()}}))


def test_missed_grasp_climbs_the_repair_ladder(scene_graph):
    op = _plan("put the orange in the yellow plate", scene_graph).ops[0]
    first = _reflect(op, "missed_grasp", scene_graph, attempts=0)
    second = _reflect(op, "missed_grasp", scene_graph, attempts=1)
    assert first.diagnosis is Diagnosis.MISSED_GRASP and first.action == "repair"
    assert "lower_m" not in first.repair[0].args
    assert second.repair[0].args["lower_m"] == pytest.approx(0.01)
    assert _reflect(op, "missed_grasp", scene_graph, attempts=3).action == "give_up"


def test_a_repair_that_worked_before_is_tried_first(scene_graph):
    op = _plan("put the orange in the yellow plate", scene_graph).ops[0]
    refl = _reflect(op, "missed_grasp", scene_graph,
                    experience=["preferred: strategy=wider (worked before for missed_grasp)"])
    assert "aperture_m" in refl.repair[0].args and "strategy=wider" in refl.explanation


def test_slip_during_the_carry_regrasps_and_places_again(scene_graph):
    release = _plan("put the orange in the yellow plate", scene_graph).ops[1]
    refl = _reflect(release, "grasp_slip", scene_graph)
    assert refl.diagnosis is Diagnosis.GRASP_SLIP and refl.action == "repair"
    assert [o.args.get("grasp") or o.args.get("release") for o in refl.repair] == [True, True]
    assert refl.repair[0].args["node"] == "orange_1"


def test_a_moved_target_is_a_replan(scene_graph):
    op = Op(tool="move_to", args={"node": "orange_1", "grasp": True},
            expect=[Expect(kind="holding", subject="orange_1")])
    node = scene_graph.get("orange_1")
    node.kinematic.pose[0, 3] += 0.06  # perception found it 6 cm from where the grasp aimed
    refl = _reflect(op, "missed_grasp", scene_graph)
    assert refl.diagnosis is Diagnosis.TARGET_MOVED and refl.action == "replan"


@pytest.mark.parametrize("text, expected", [
    ("pour the water from the bottle into the blue bowl",
     [("pour", "the bottle", "in", "the blue bowl")]),
    ("pour water from the red cup into the bowl", [("pour", "the red cup", "in", "the bowl")]),
    ("pour the juice out of the bottle into the cup", [("pour", "the bottle", "in", "the cup")]),
    ("pour the red cup into the bowl", [("pour", "the red cup", "in", "the bowl")]),
    ("empty the blue cup into the bowl", [("pour", "the blue cup", "in", "the bowl")]),
    ("tip the green cup into the yellow plate",
     [("pour", "the green cup", "in", "the yellow plate")]),
    ("pour the cup on the left into the plate",
     [("pour", "the cup on the left", "in", "the plate")]),
    ("pour the water from the bottle into the bowl, then put the bottle on the plate",
     [("pour", "the bottle", "in", "the bowl"), ("place", "the bottle", "on", "the plate")]),
])
def test_grammar_reads_pour_commands_with_the_vessel_as_the_target(text, expected):
    assert _read(text) == expected


def test_pour_grasps_the_vessel_leaning_and_tips_it_about_the_closing_axis(scene_graph):
    import numpy as np

    from unimanip.memory.sosg import Physical, Role

    T = np.eye(4)
    T[:3, 3] = [0.30, -0.15, 0.065]
    scene_graph.add_node("bottle", T, [0.046, 0.046, 0.13], aperture_m=0.046,
                         physical=Physical(colour="azure", shape="elongated"))
    B = np.eye(4)
    B[:3, 3] = [0.40, 0.12, 0.03]
    scene_graph.add_node("bowl", B, [0.16, 0.16, 0.06], role=Role.CONTAINER,
                         physical=Physical(colour="blue", shape="open_top_concave"))
    plan = _plan("pour the water from the bottle into the blue bowl", scene_graph)
    assert plan.refusal is None, plan.refusal
    grasp, carry, tip, back = plan.ops
    assert grasp.args["node"] == "bottle_1" and grasp.args["grasp"]
    assert grasp.args["lean_rad"] < 0 and grasp.args["lower_m"] < 0   # leaning, high
    assert carry.args["node"] == "bowl_1" and not carry.args.get("release")
    assert [o.tool for o in (tip, back)] == ["operate", "operate"]
    # About the fingers' closing axis (y), by the tilt less the grasp's lean, and back.
    assert tip.args["frame"] == "ee" and tip.args["r"][0] == tip.args["r"][2] == 0.0
    assert tip.args["r"][1] - grasp.args["lean_rad"] == pytest.approx(1.885, abs=0.01)
    assert back.args["r"] == [0.0, -tip.args["r"][1], 0.0]
    # What the robot can check: the bottle is still in the hand after each step.
    for op in (carry, tip, back):
        assert [(e.kind, e.subject) for e in op.expect] == [(ExpectKind.HOLDING, "bottle_1")]
