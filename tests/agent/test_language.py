"""The command language: parsing each construction to the typed form, compiling it over
an SOSG to ops, and refusing (naming the words or candidates) instead of guessing."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from unimanip.agent.brains.base import PlanRequest
from unimanip.agent.brains.rule import RuleBrain
from unimanip.agent.language.compiler import stack_order
from unimanip.agent.language.ir import Action, Correspondence, Quantifier
from unimanip.agent.language.normalise import edit1
from unimanip.agent.language.parser import LanguageError, parse
from unimanip.geometry import top_down
from unimanip.memory.sosg import SOSG, Physical, Role


def _scene(items) -> SOSG:
    """items: (category, colour, (x, y), size_m, role)."""
    g = SOSG()
    for cat, colour, (x, y), size, role in items:
        T = np.eye(4)
        h = 0.02 if role is Role.CONTAINER else size
        T[:3, 3] = [x, y, h / 2]
        g.add_node(cat, T, [size, size, h], role=role, aperture_m=min(size, 0.05),
                   grasp_T=top_down([x, y, h / 2]) if role is Role.MANIPULATABLE else None,
                   physical=Physical(colour=colour, shape="box" if cat == "cube" else "sphere"))
    return g


M, C = Role.MANIPULATABLE, Role.CONTAINER


@pytest.fixture
def blocks_and_bowls():
    return _scene([("cube", "red", (0.40, 0.20), 0.04, M), ("cube", "blue", (0.45, 0.0), 0.05, M),
                   ("cube", "green", (0.40, -0.20), 0.03, M),
                   ("bowl", "red", (0.55, 0.15), 0.14, C), ("bowl", "blue", (0.55, -0.15), 0.14, C),
                   ("bowl", "grey", (0.30, 0.30), 0.14, C), ("bowl", "grey", (0.28, -0.30), 0.14, C)])


@pytest.fixture
def fruit():
    return _scene([("apple", "red", (0.40, 0.20), 0.06, M),
                   ("strawberry", "red", (0.40, 0.0), 0.04, M),
                   ("tomato", "red", (0.40, -0.20), 0.06, M),
                   ("banana", "yellow", (0.50, 0.10), 0.05, M),
                   ("bowl", "blue", (0.55, -0.15), 0.14, C), ("plate", "green", (0.30, 0.30), 0.16, C)])


def _plan(cmd, g):
    return RuleBrain().plan(PlanRequest(command=cmd, sosg=g, tools=[]))


def _pairs(plan):
    """(grasped, released at) per pick-and-place unit."""
    out, held = [], None
    for op in plan.ops:
        if op.args.get("grasp"):
            held = op.args["node"]
        elif op.args.get("release"):
            out.append((held, op.args.get("node") or op.args.get("region")))
    return out


# ---------------------------------------------------------------- parsing


@pytest.mark.parametrize("text", ["", "   ", "...", " ?! "])
def test_empty_commands_are_refused(text):
    with pytest.raises(LanguageError) as e:
        parse(text)
    assert e.value.kind == "empty"


def test_unknown_verb_is_refused_with_the_forms_understood():
    with pytest.raises(LanguageError) as e:
        parse("paint the apple blue")
    assert e.value.kind == "unknown_verb" and e.value.words == ("paint",)
    assert "I understand" in str(e.value)


def test_an_unknown_modifier_is_named_not_dropped():
    with pytest.raises(LanguageError) as e:
        parse("put the striped block in the bowl")
    assert e.value.kind == "unknown_words" and e.value.words == ("striped",)


@pytest.mark.parametrize("verb, action", [("situate", Action.PLACE), ("displace", Action.PLACE),
                                          ("hoist", Action.PICK), ("yank", Action.PULL)])
def test_unlisted_verbs_map_through_wordnet(verb, action):
    pytest.importorskip("wn")
    rest = " the apple in the bowl" if action is Action.PLACE else " the apple"
    step = parse(verb + rest).steps[0]
    assert step.action is action and "WordNet" in step.verb_note


def test_quantifiers_and_articles():
    q = lambda t: parse(f"put {t} in the basket").steps[0].objects  # noqa: E731
    assert q("the apple").quantifier is Quantifier.THE
    assert q("an apple").quantifier is Quantifier.A
    assert q("all the apples").quantifier is Quantifier.ALL
    assert q("the apples").quantifier is Quantifier.ALL
    assert q("every cube").quantifier is Quantifier.ALL
    assert (q("both apples").quantifier, q("both apples").count) == (Quantifier.COUNT, 2)
    assert q("the three cubes").count == 3


def test_exclusions_correspondence_and_coreference():
    s = parse("put all the fruit except the apple in the basket").steps[0]
    assert s.objects.exclude[0].phrase == "apple"
    s = parse("put the strawberry on the green plate, not the apple").steps[0]
    assert s.objects.phrase == "strawberry" and s.objects.exclude[0].phrase == "apple"
    s = parse("put all the blocks in the bowls with matching colors").steps[0]
    assert s.destination.correspondence is Correspondence.SAME_COLOUR
    s = parse("put the blocks in the bowls with mismatched colours").steps[0]
    assert s.destination.correspondence is Correspondence.OTHER_COLOUR
    a, b = parse("pick up the banana and put it in the bowl").steps
    assert (a.action, b.action, b.objects.quantifier) == (Action.PICK, Action.PLACE, Quantifier.IT)


def test_regions_sides_and_means_purpose():
    d = parse("put the block in the top left corner").steps[0].destination
    assert (d.relation, d.region) == ("at", "top_left")
    d = parse("put all the blocks on the bottom side").steps[0].destination
    assert d.region == "bottom_center"
    d = parse("place the block 10 cm to the left of the bowl").steps[0].destination
    assert d.relation == "left_of" and d.distance_m == pytest.approx(0.10)
    assert parse("pull the handle to open the drawer").steps[0].action is Action.OPEN
    s = parse("press the button to turn on the led light").steps[0]
    assert s.action is Action.PRESS and s.objects.phrase == "button"


def test_typos_one_letter_off_are_corrected_and_noted():
    cmd = parse("put the aple in the bwol")
    assert cmd.steps[0].objects.phrase == "apple" and cmd.steps[0].destination.ref.phrase == "bowl"
    assert any("aple" in n for n in cmd.notes)


def test_edit1_against_brute_force():
    for a, b, want in [("bowl", "bwol", True), ("bowl", "bowls", True), ("bowl", "bol", True),
                       ("bowl", "bowl", False), ("bowl", "ball", False), ("apple", "aplpe", True)]:
        assert edit1(a, b) is want


WRAPPERS = ["{}", "please {}", "could you {} please", "Can you {}?", "I'd like you to {}",
            "I want you to {}.", "we need you to {}", "go ahead and {}", "make sure you {}",
            "{}, thanks", "Please, {}!"]


@settings(max_examples=25, deadline=None)
@given(wrapper=st.sampled_from(WRAPPERS), upper=st.booleans(),
       cmd=st.sampled_from(["put the banana in the blue bowl", "put all the red fruit on the plate",
                            "pick up the strawberry", "put the apple next to the banana"]))
def test_case_punctuation_and_politeness_never_change_the_ops(wrapper, upper, cmd):
    g = _fruit_graph()
    text = wrapper.format(cmd)
    text = text.upper() if upper else text
    a, b = _plan(cmd, g), _plan(text, g)
    assert [o.text() for o in a.ops] == [o.text() for o in b.ops]
    assert bool(a.refusal) == bool(b.refusal)


def _fruit_graph():
    return _scene([("apple", "red", (0.40, 0.20), 0.06, M),
                   ("strawberry", "red", (0.40, 0.0), 0.04, M),
                   ("banana", "yellow", (0.50, 0.10), 0.05, M),
                   ("bowl", "blue", (0.55, -0.15), 0.14, C), ("plate", "green", (0.30, 0.30), 0.16, C)])


# ---------------------------------------------------------------- compiling


def test_a_definite_reference_with_several_candidates_is_ambiguous(fruit):
    plan = _plan("put the red fruit in the bowl", fruit)
    assert not plan.ops and "ambiguous" in plan.refusal
    for n in ("apple_1", "strawberry_1"):
        assert n in plan.refusal


def test_an_indefinite_reference_chooses_one_and_says_which(blocks_and_bowls):
    plan = _plan("put the red block in a grey bowl", blocks_and_bowls)
    (held, at), = _pairs(plan)
    assert held == "cube_1" and at in ("bowl_3", "bowl_4")
    assert "chose" in plan.rationale


def test_plural_sets_and_exclusions(fruit):
    plan = _plan("put all the fruit except the apple in the bowl", fruit)
    moved = {h for h, _ in _pairs(plan)}
    # WordNet defines the tomato as a "fruit eaten as a vegetable": it is fruit too.
    assert moved == {"strawberry_1", "tomato_1", "banana_1"} and "apple_1" not in moved
    plan = _plan("put the strawberry on the green plate, not the apple", fruit)
    assert _pairs(plan) == [("strawberry_1", "plate_1")]


def test_counted_references_must_match_the_count(fruit):
    assert "asks for 2" in _plan("put the two fruits in the bowl", fruit).refusal
    plan = _plan("put the four fruits in the bowl", fruit)
    assert len(_pairs(plan)) == 4


def test_matching_colours_is_one_pick_and_place_per_block(blocks_and_bowls):
    plan = _plan("put all the blocks in the bowls with matching colors", blocks_and_bowls)
    assert sorted(_pairs(plan)) == [("cube_1", "bowl_1"), ("cube_2", "bowl_2")]


def test_stack_is_bottom_up_widest_first(blocks_and_bowls):
    plan = _plan("stack all the blocks", blocks_and_bowls)
    assert _pairs(plan) == [("cube_1", "cube_2"), ("cube_3", "cube_1")]
    assert all(op.args.get("relation") == "on" for op in plan.ops if op.args.get("release"))


def test_stack_order_is_widest_first_then_nearest():
    g = _scene([("cube", "red", (0.5, 0.0), 0.04, M), ("cube", "blue", (0.3, 0.0), 0.04, M),
                ("cube", "green", (0.4, 0.1), 0.05, M)])
    assert [n.id for n in stack_order(g.nodes())] == ["cube_3", "cube_2", "cube_1"]


def test_coreference_it_and_the_same(fruit):
    plan = _plan("pick up the banana and put it in the bowl", fruit)
    assert _pairs(plan) == [("banana_1", "bowl_1")]
    plan = _plan("put the apple in the bowl, then put the banana in the same bowl", fruit)
    assert _pairs(plan) == [("apple_1", "bowl_1"), ("banana_1", "bowl_1")]
    plan = _plan("put the apple on the plate and then put the banana on it", fruit)
    assert _pairs(plan) == [("apple_1", "plate_1"), ("banana_1", "plate_1")]


def test_everything_but_excludes_the_destination(fruit):
    plan = _plan("put everything but the banana in the bowl", fruit)
    moved = {h for h, _ in _pairs(plan)}
    assert moved == {"apple_1", "strawberry_1", "tomato_1"}


def test_category_words_above_categories(fruit):
    pytest.importorskip("wn")
    plan = _plan("put the yellow fruit in the bowl", fruit)
    assert _pairs(plan) == [("banana_1", "bowl_1")]


def test_a_light_is_switched_by_the_one_button():
    g = _scene([("button", "red", (0.45, 0.1), 0.04, Role.FIXTURE), ("cube", "red", (0.4, -0.1), 0.04, M)])
    plan = _plan("turn on the led light", g)
    assert plan.ops and plan.ops[0].args["node"] == "button_1" and "switched by" in plan.rationale
    g2 = _scene([("button", "red", (0.45, 0.1), 0.04, Role.FIXTURE),
                 ("button", "blue", (0.45, -0.1), 0.04, Role.FIXTURE)])
    assert "ambiguous" in _plan("turn the light off", g2).refusal


def test_missing_objects_are_all_named(fruit):
    plan = _plan("put the hammer in the bowl and the kiwi on the plate", fruit)
    assert not plan.ops and len(plan.missing) == 2


def test_what_the_hand_holds_is_the_one_meant(blocks_and_bowls):
    """CALVIN's chains: "pick up the red block", then (a new command) "put the block in
    the bowl" -- the block in the hand, not grasped again."""
    req = PlanRequest(command="put the block in the blue bowl", sosg=blocks_and_bowls, tools=[],
                      holding="cube_1")
    plan = RuleBrain().plan(req)
    assert [o.text() for o in plan.ops] == [
        "move_to(node='bowl_2', release=True, relation='in')"]
    assert "ambiguous" in _plan("put the block in the blue bowl", blocks_and_bowls).refusal


def test_a_colour_set_whose_members_differ_in_hue_is_asked_about():
    """Two blocks the namer calls "azure", one cyan and one blue: "the light blue blocks"
    must not take both -- the measured hues are 30+ degrees apart. ("cyan" is a colour
    name of its own now, not a near name of azure, so the command says "light blue".)"""
    g = _scene([("cube", "azure", (0.40, 0.20), 0.04, M), ("cube", "azure", (0.45, 0.0), 0.04, M),
                ("bowl", "green", (0.55, -0.15), 0.14, C)])
    cyan, blue = (118, 183, 178), (78, 121, 200)
    for node, rgb in zip(g.nodes(category="cube"), (cyan, blue)):
        node.physical.rgb = np.array(rgb, dtype=float)
    plan = _plan("put the light blue blocks in the green bowl", g)
    assert not plan.ops and "ambiguous" in plan.refusal and "hue" in plan.refusal
    for node in g.nodes(category="cube"):
        node.physical.rgb = np.array(cyan, dtype=float)
    assert len(_pairs(_plan("put the light blue blocks in the green bowl", g))) == 2
