"""Referring expressions: parsing into a typed Query, and resolving among seen objects.

Frame: robot base F_b, +x forward, +y to the robot's LEFT ("left" = larger y).
"""

from __future__ import annotations

import numpy as np
import pytest

from unimanip.errors import UniManipError
from unimanip.perception import embedding as emb
from unimanip.perception.lexicon import Lexicon
from unimanip.perception.query import (
    Ambiguous,
    Match,
    NotFound,
    Query,
    QueryError,
    Seen,
    Spatial,
    parse_query,
    resolve,
)


@pytest.fixture(scope="module")
def lex() -> Lexicon:
    return Lexicon.load()


# --------------------------------------------------------------------------- parsing

# text -> (noun, colour, size, relation, rank, anchor (noun, colour) or None)
PHRASES = {
    "the left plate": ("plate", None, None, "leftmost", 1, None),
    "red cube": ("cube", "red", None, None, 1, None),
    "the bowl next to the banana": ("bowl", None, None, "next_to", 1, ("banana", None)),
    "the orange in the yellow plate": ("orange", None, None, "in", 1, ("plate", "yellow")),
    "the second apple from the left": ("apple", None, None, "leftmost", 2, None),
    "the big bowl": ("bowl", None, "big", None, 1, None),
    "the plate closest to the robot": ("plate", None, None, "nearest", 1, None),
    "the blue cube on the green cube": ("cube", "blue", None, "on", 1, ("cube", "green")),
    "the cube on top of the red cube": ("cube", None, None, "on", 1, ("cube", "red")),
    "the apple to the left of the bowl": ("apple", None, None, "left_of", 1, ("bowl", None)),
    "the bowl on the left of the plate": ("bowl", None, None, "left_of", 1, ("plate", None)),
    "the cube right of the plate": ("cube", None, None, "right_of", 1, ("plate", None)),
    "the rightmost cube": ("cube", None, None, "rightmost", 1, None),
    "the plate on the right": ("plate", None, None, "rightmost", 1, None),
    "the third cube from the right": ("cube", None, None, "rightmost", 3, None),
    "the farthest plate": ("plate", None, None, "farthest", 1, None),
    "the apple furthest from the robot": ("apple", None, None, "farthest", 1, None),
    "the small red apple": ("apple", "red", "small", None, 1, None),
    "the largest bowl": ("bowl", None, "big", None, 1, None),
    "the tiny grape": ("grape", None, "small", None, 1, None),
    "the middle plate": ("plate", None, None, "middle", 1, None),
    "the plate in the middle": ("plate", None, None, "middle", 1, None),
    "the apple nearest to you": ("apple", None, None, "nearest", 1, None),
    "the closest plate": ("plate", None, None, "nearest", 1, None),
    "the nearest cube to the bowl": ("cube", None, None, "nearest", 1, ("bowl", None)),
    "the plate closest to the banana": ("plate", None, None, "nearest", 1, ("banana", None)),
    "the tomato beside the bowl": ("tomato", None, None, "next_to", 1, ("bowl", None)),
    "the carrot near the basket": ("carrot", None, None, "next_to", 1, ("basket", None)),
    "the mango behind the plate": ("mango", None, None, "behind", 1, ("plate", None)),
    "the pepper in front of the bowl": ("pepper", None, None, "in_front_of", 1, ("bowl", None)),
    "the grape inside the bowl": ("grape", None, None, "in", 1, ("bowl", None)),
    "the plate under the apple": ("plate", None, None, "under", 1, ("apple", None)),
    "the cube which is on the plate": ("cube", None, None, "on", 1, ("plate", None)),
    "a yellow banana": ("banana", "yellow", None, None, 1, None),
    "the light blue plate": ("plate", "azure", None, None, 1, None),
    "the gray bowl": ("bowl", "grey", None, None, 1, None),
    "the red one": ("", "red", None, None, 1, None),
    "the orange": ("orange", None, None, None, 1, None),
    "the orange orange": ("orange", "orange", None, None, 1, None),
    "the orange cube": ("cube", "orange", None, None, 1, None),
    "blue_cube": ("cube", "blue", None, None, 1, None),
    "The Cherry Tomato!": ("cherry tomato", None, None, None, 1, None),
    "the plate in front": ("plate", None, None, "nearest", 1, None),
    "the second apple": ("apple", None, None, "leftmost", 2, None),
}


@pytest.mark.parametrize("text", list(PHRASES))
def test_phrasings_parse_into_typed_queries(lex, text):
    noun, colour, size, relation, rank, anchor = PHRASES[text]
    q = parse_query(text, lex)
    assert (q.noun, q.colour, q.size) == (noun, colour, size)
    assert q.text == text
    if relation is None:
        assert q.spatial is None
        return
    assert isinstance(q.spatial, Spatial)
    assert (q.spatial.relation, q.spatial.rank) == (relation, rank)
    if anchor is None:
        assert q.spatial.anchor is None
    else:
        assert isinstance(q.spatial.anchor, Query)
        assert (q.spatial.anchor.noun, q.spatial.anchor.colour) == anchor


def test_anchors_nest(lex):
    q = parse_query("the orange in the plate next to the bowl", lex)
    assert q.spatial.relation == "in"
    plate = q.spatial.anchor
    assert plate.noun == "plate" and plate.spatial.relation == "next_to"
    assert plate.spatial.anchor.noun == "bowl"
    assert q.describe() == "orange in the plate next to the bowl"


def test_described_queries_parse_back_to_themselves(lex):
    for text in PHRASES:
        q = parse_query(text, lex)
        if q.noun:
            again = parse_query(q.describe(), lex)
            assert again == q, (text, q.describe())


@pytest.mark.parametrize("text", ["", "   ", "the", "!!", "the apple next to", "next to the bowl"])
def test_unparseable_text_raises_query_error(lex, text):
    with pytest.raises(QueryError) as info:
        parse_query(text, lex)
    assert isinstance(info.value, UniManipError)
    assert "parse" in str(info.value) or "empty" in str(info.value)


# --------------------------------------------------------------------------- resolving


def _seen(id_, category, colour, x, y, z=0.03, ext=(0.05, 0.05, 0.05), conf=0.9):
    return Seen(id_, category, conf, colour, np.array([x, y, z]), np.array(ext))


PLATE = (0.18, 0.18, 0.02)
BOWL = (0.16, 0.16, 0.06)


@pytest.fixture
def scene():
    """A table seen from the robot: +x away from it, +y to its left."""
    return [
        _seen("yellow_plate", "plate", "yellow", 0.40, 0.12, 0.01, PLATE),
        _seen("green_plate", "plate", "green", 0.35, -0.10, 0.01, PLATE),
        _seen("orange", "orange", "orange", 0.41, 0.13, 0.035),      # in the yellow plate
        _seen("banana", "banana", "yellow", 0.30, 0.30, 0.02, (0.17, 0.05, 0.035)),
        _seen("blue_bowl", "bowl", "blue", 0.30, 0.45, 0.03, BOWL),  # next to the banana
        _seen("pink_bowl", "bowl", "pink", 0.55, -0.30, 0.03, (0.12, 0.12, 0.05)),
        _seen("red_cube", "cube", "red", 0.55, 0.05, 0.02, (0.04, 0.04, 0.04)),
        _seen("blue_cube", "cube", "blue", 0.55, 0.05, 0.06, (0.04, 0.04, 0.04)),  # stacked
        _seen("apple_l", "apple", "red", 0.45, 0.25, 0.03),
        _seen("apple_m", "apple", "red", 0.45, 0.00, 0.03),
        _seen("apple_r", "apple", "red", 0.45, -0.25, 0.03),
    ]


def _match(text, scene, lex):
    r = resolve(text, scene, lex, use_embedder=False)
    assert isinstance(r, Match), r.message
    assert r.ok and 0 < r.score <= 1
    return r


@pytest.mark.parametrize("text, expected", [
    ("the yellow plate", "yellow_plate"),
    ("the left plate", "yellow_plate"),         # larger y = the robot's left
    ("the plate on the right", "green_plate"),
    ("the plate closest to the robot", "green_plate"),
    ("the farthest plate", "yellow_plate"),
    ("the orange in the yellow plate", "orange"),
    ("the orange in the plate", "orange"),
    ("the plate under the orange", "yellow_plate"),
    ("the bowl next to the banana", "blue_bowl"),
    ("the big bowl", "blue_bowl"),
    ("the small bowl", "pink_bowl"),
    ("the blue cube on the red cube", "blue_cube"),
    ("the cube on the red cube", "blue_cube"),
    ("the cube under the blue cube", "red_cube"),
    ("the second apple from the left", "apple_m"),
    ("the first apple from the right", "apple_r"),
    ("the middle apple", "apple_m"),
    ("the leftmost apple", "apple_l"),
    ("the apple left of the red cube", "apple_l"),
    ("the plate in front of the pink bowl", "green_plate"),
    ("the bowl behind the green plate", "pink_bowl"),
    ("the banana", "banana"),
    ("the apple closest to the banana", "apple_l"),
])
def test_unique_matches(scene, lex, text, expected):
    r = _match(text, scene, lex)
    assert r.seen.id == expected, r.message


def test_match_reasons_say_why(scene, lex):
    assert _match("the left plate", scene, lex).reason.startswith("the leftmost of two plates")
    assert "y = +0.12 m" in _match("the left plate", scene, lex).reason
    assert _match("the banana", scene, lex).reason == "the only banana"
    assert _match("the big bowl", scene, lex).reason == "the biggest of two bowls"
    assert _match("the orange in the yellow plate", scene, lex).reason == \
        "the orange in the yellow plate"
    near = _match("the plate closest to the robot", scene, lex)
    assert "nearest of two plates to the robot (0.36 m)" in near.reason


def test_score_combines_label_and_colour_confidence(scene, lex):
    r = _match("the yellow plate", scene, lex)
    assert r.score == pytest.approx(0.9)
    scene.append(_seen("azure_plate", "plate", "azure", 0.6, 0.3, 0.01, PLATE))
    r = _match("the light blue plate", scene, lex)
    assert r.seen.id == "azure_plate"
    near = _match("the blue plate", scene, lex)  # no blue plate: azure is the close colour
    assert near.seen.id == "azure_plate" and near.score < 0.9
    assert "closest colour" in near.reason


def test_two_equal_plates_are_ambiguous_with_a_question(scene, lex):
    r = resolve("the plate", scene, lex, use_embedder=False)
    assert isinstance(r, Ambiguous) and not r.ok
    assert [c.id for c in r.candidates] == ["yellow_plate", "green_plate"]  # left to right
    assert r.why == ("two plates: yellow_plate at (0.40, 0.12) and green_plate at "
                     "(0.35, -0.10); say which colour or side")


def test_other_ties_are_ambiguous(scene, lex):
    r = resolve("the apple right of the red cube", scene, lex, use_embedder=False)
    assert isinstance(r, Ambiguous)  # apple_m just right of it, apple_r further: both fit
    assert r.why.startswith("two apples right of the red cube: apple_m")
    r = resolve("the red apple", scene, lex, use_embedder=False)
    assert isinstance(r, Ambiguous) and len(r.candidates) == 3
    assert r.why.startswith("three red apples: apple_l at (0.45, 0.25), apple_m")
    even = [c for c in scene if c.category != "apple"] + [
        _seen("a1", "apple", "red", 0.4, 0.2), _seen("a2", "apple", "red", 0.4, 0.1)]
    r = resolve("the middle apple", even, lex, use_embedder=False)
    assert isinstance(r, Ambiguous) and "no single middle one" in r.why
    r = resolve("the leftmost cube", scene, lex, use_embedder=False)  # stacked, same y
    assert isinstance(r, Ambiguous) and {c.id for c in r.candidates} == {"red_cube", "blue_cube"}
    twins = [_seen("p1", "plate", "green", 0.4, 0.1, 0.01, PLATE),
             _seen("p2", "plate", "green", 0.4, -0.1, 0.01, PLATE)]
    r = resolve("the green plate", twins, lex, use_embedder=False)
    assert isinstance(r, Ambiguous) and r.why.endswith("say side")


@pytest.mark.parametrize("text, why", [
    ("the cucumber", "no cucumber among: yellow_plate, green_plate, orange, banana"),
    ("the red plate", "no red plate; plates seen: yellow_plate (yellow), green_plate (green)"),
    ("the fourth apple from the left", "only three apples, so there is no fourth from the left"),
    ("the apple in the pink bowl",
     "no apple in the pink bowl; apples seen: apple_l at (0.45, 0.25)"),
    ("the bowl next to the carrot", "no carrot to relate the bowl to"),
    ("the helicopter", "'helicopter' is not a kind of object I know; seen: yellow_plate"),
])
def test_not_found_says_what_was_seen(scene, lex, text, why):
    r = resolve(text, scene, lex, use_embedder=False)
    assert isinstance(r, NotFound) and not r.ok
    assert r.why.startswith(why), r.why
    assert r.seen == scene


def test_the_example_of_the_brief(lex):
    seen = [_seen("orange", "orange", "orange", 0.4, 0.1),
            _seen("apple", "apple", "red", 0.4, -0.1),
            _seen("basket", "basket", "brown", 0.5, 0.3, 0.04, (0.24, 0.18, 0.09))]
    r = resolve("the plate", seen, lex, use_embedder=False)
    assert isinstance(r, NotFound) and r.why == "no plate among: orange, apple, basket"


def test_wildcard_and_doubtful_labels(scene, lex):
    r = _match("the pink one", scene, lex)
    assert r.seen.id == "pink_bowl"
    doubtful = [_seen("p1", "plate", "yellow", 0.4, 0.1, 0.01, PLATE, conf=0.9),
                _seen("p2", "plate", "yellow", 0.4, -0.1, 0.01, PLATE, conf=0.3)]
    r = _match("the yellow plate", doubtful, lex)  # a clearly better label wins
    assert r.seen.id == "p1"


def test_left_means_positive_y_in_the_base_frame(lex):
    a = _seen("a", "cube", "red", 0.4, +0.2)
    b = _seen("b", "cube", "red", 0.4, -0.2)
    assert _match("the left cube", [a, b], lex).seen.id == "a"
    assert _match("the right cube", [a, b], lex).seen.id == "b"
    anchor = _seen("bowl", "bowl", "blue", 0.4, 0.0, 0.03, BOWL)
    assert _match("the cube to the left of the bowl", [a, b, anchor], lex).seen.id == "a"
    assert _match("the cube to the right of the bowl", [a, b, anchor], lex).seen.id == "b"
    near = _seen("n", "cube", "red", 0.25, 0.0)
    far = _seen("f", "cube", "red", 0.60, 0.0)
    assert _match("the cube in front of the bowl", [near, far, anchor], lex).seen.id == "n"
    assert _match("the cube behind the bowl", [near, far, anchor], lex).seen.id == "f"


@pytest.mark.skipif(not emb.available(), reason="sentence embedder unavailable here; "
                    "install unimanip[embed]")
def test_unseen_nouns_resolve_through_the_embedder(scene, lex):
    r = resolve("the platter on the left", scene, lex)
    assert isinstance(r, Match) and r.seen.id == "yellow_plate"
    assert "'platter' read as plate" in r.reason
    r = resolve("the tangerine", scene, lex)  # the embedder's guess is not acted on blindly
    assert not isinstance(r, Match) or r.seen.category == "orange"
    r = resolve("the laptop", scene, lex)
    assert isinstance(r, NotFound) and "not a kind of object I know" in r.why


# --------------------------------------------------------------------------- look-alikes

RED_FRUIT = ("apple", "tomato", "strawberry")


def _alike(id_, label, x, y, candidates=RED_FRUIT, colour="red", conf=0.5):
    """An object the detector could not tell from its look-alikes (``candidates``)."""
    return Seen(id_, label, conf, colour, np.array([x, y, 0.025]),
                np.array([0.05, 0.05, 0.045]), candidates=candidates)


def test_look_alikes_the_detector_cannot_separate_are_ambiguous(lex):
    # Two red spheres, both "apple, tomato or strawberry": "the tomato" is a question,
    # not the one whose label the tie favoured -- even with a position word.
    a = _alike("apple_1", "apple", 0.40, 0.10)
    b = _alike("apple_2", "apple", 0.40, -0.10)
    orange = _seen("orange_1", "orange", "orange", 0.5, 0.0)
    for text in ("the tomato", "the apple", "the left tomato", "the strawberry on the right"):
        r = resolve(text, [a, b, orange], lex, use_embedder=False)
        assert isinstance(r, Ambiguous), (text, r.message)
        assert {c.id for c in r.candidates} == {"apple_1", "apple_2"}
        assert "apple or tomato or strawberry" in r.why
    assert _match("the orange", [a, b, orange], lex).seen.id == "orange_1"


def test_the_tomato_resolves_to_the_tomato_when_the_cues_separate_them(lex):
    tomato = _seen("tomato_1", "tomato", "red", 0.40, 0.10)
    apple = _seen("apple_1", "apple", "red", 0.40, -0.10)
    assert _match("the tomato", [tomato, apple], lex).seen.id == "tomato_1"
    assert _match("the apple", [tomato, apple], lex).seen.id == "apple_1"
    # One object it is sure of beats one that only may be a tomato.
    maybe = _alike("apple_2", "apple", 0.40, -0.10)
    assert _match("the tomato", [tomato, maybe], lex).seen.id == "tomato_1"


def test_the_only_object_that_may_be_it_is_the_one_and_says_so(lex):
    a = _alike("apple_1", "apple", 0.40, 0.10)
    plate = _seen("plate_1", "plate", "yellow", 0.4, -0.1, 0.01, PLATE)
    r = _match("the strawberry", [a, plate], lex)
    assert r.seen.id == "apple_1" and "may be the strawberry" in r.reason
    # ... but not one that cannot be: a purple grape is no strawberry.
    grape = _seen("grape_1", "grape", "purple", 0.4, 0.1, ext=(0.025, 0.024, 0.024))
    assert isinstance(resolve("the strawberry", [grape, plate], lex, use_embedder=False),
                      NotFound)


def test_a_sure_label_of_another_colour_does_not_hide_a_look_alike(lex):
    # "the green plate": the green plate could also be a tray, the blue one is sure.
    sure_blue = _seen("plate_1", "plate", "blue", 0.4, 0.1, 0.01, PLATE)
    maybe_green = Seen("plate_2", "plate", 0.4, "green", np.array([0.4, -0.1, 0.01]),
                       np.array(PLATE), candidates=("plate", "serving tray"))
    assert _match("the green plate", [sure_blue, maybe_green], lex).seen.id == "plate_2"


def test_a_group_word_counts_what_may_be_in_the_group(lex):
    from unimanip.perception.query import select

    a = _alike("cube_1", "cube", 0.40, 0.10, candidates=("cube", "button"), colour="red")
    s = select("the fruit", [a, _alike("apple_1", "apple", 0.4, -0.1)], lex)
    if isinstance(s, NotFound) and "not a kind" in s.why:
        pytest.skip("no category groups without WordNet")
    assert [c.id for c in s.items] == ["apple_1"]


def test_confident_wrong_is_a_unique_answer_naming_another_object():
    from unimanip.memory.sosg import SOSG
    from unimanip.perception.grounding import Grounding, verdict

    g = SOSG()
    apple = g.add_node("apple", np.eye(4), (0.05, 0.05, 0.05))
    tomato = g.add_node("tomato", np.eye(4), (0.05, 0.05, 0.05))
    is_tomato = lambda n: n.id == tomato.id   # noqa: E731
    assert verdict(Grounding("the tomato", "unique", tomato), is_tomato) == "right"
    assert verdict(Grounding("the tomato", "unique", apple), is_tomato) == "confident_wrong"
    assert verdict(Grounding("the tomato", "ambiguous", candidates=[apple, tomato]),
                   is_tomato) == "hedged"
    assert verdict(Grounding("the tomatoes", "ambiguous"), is_tomato, referents=2) == "right"
    assert verdict(Grounding("the tomato", "unique", tomato), is_tomato,
                   referents=2) == "confident_wrong"


def test_which_look_alike_is_meant_is_decided_by_the_same_ratio(lex):
    # A red sphere with a calyx (tomato 1.0, could be a bell pepper 0.85) and a yellow
    # carambola that might be a yellow tomato (0.6): "the tomato" is the red one.
    tomato = Seen("tomato_1", "tomato", 0.5, "red", np.array([0.35, -0.06, 0.02]),
                  np.array([0.045, 0.045, 0.04]), candidates=("tomato", "pepper"),
                  candidate_scores=(1.0, 0.85))
    star = Seen("mango_1", "mango", 0.3, "yellow", np.array([0.38, -0.18, 0.025]),
                np.array([0.086, 0.051, 0.049]),
                candidates=("mango", "carambola", "pepper", "tomato"),
                candidate_scores=(0.85, 0.85, 0.85, 0.6))
    r = _match("the tomato", [tomato, star], lex)
    assert r.seen.id == "tomato_1" and "may be the tomato" in r.reason
    # ... and between equally likely ones it stays a question.
    r = resolve("the pepper", [tomato, star], lex, use_embedder=False)
    assert isinstance(r, Ambiguous) and len(r.candidates) == 2


# --------------------------------------------------------------------------- shape nouns

def test_a_shape_noun_takes_objects_of_that_shape_when_its_category_is_not_seen(lex):
    # A closed packing box looks like a block from outside: "the blue box" is the blue
    # box-shaped object when no bin (the category "box" names) is seen, and the bin
    # when one is; never an object of another shape.
    blue_cube = Seen("cube_1", "cube", 0.9, "blue", np.array([0.4, 0.1, 0.02]),
                     np.array([0.05, 0.045, 0.04]), shape="box")
    red_cube = Seen("cube_2", "cube", 0.9, "red", np.array([0.4, -0.1, 0.02]),
                    np.array([0.05, 0.045, 0.04]), shape="box")
    blue_ball = Seen("orange_1", "orange", 0.9, "blue", np.array([0.3, 0.0, 0.025]),
                     np.array([0.05, 0.05, 0.05]), shape="sphere")
    res = resolve("the blue box", [blue_cube, red_cube, blue_ball], lexicon=lex)
    assert isinstance(res, Match) and res.seen.id == "cube_1"
    assert "shape" in res.reason
    bin_ = Seen("bin_1", "bin", 0.9, "blue", np.array([0.5, 0.0, 0.05]),
                np.array([0.2, 0.15, 0.1]), shape="open_top_concave")
    res = resolve("the blue box", [blue_cube, bin_], lexicon=lex)
    assert isinstance(res, Match) and res.seen.id == "bin_1"
    brown_bin = Seen("bin_2", "bin", 0.9, "brown", np.array([0.3, -0.2, 0.05]),
                     np.array([0.2, 0.15, 0.1]), shape="open_top_concave")
    res = resolve("the blue box", [blue_cube, brown_bin], lexicon=lex)   # a bin, not blue
    assert isinstance(res, Match) and res.seen.id == "cube_1"
    res = resolve("the box", [blue_ball], lexicon=lex)
    assert isinstance(res, NotFound)
