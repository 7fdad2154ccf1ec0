"""Label candidates: what the detector could not tell apart travels to grounding."""


import numpy as np
import pytest

from unimanip.memory.sosg import SOSG
from unimanip.perception import candidates as cands
from unimanip.perception.grounding import ground, seen_of
from unimanip.perception.lexicon import default_lexicon
from unimanip.perception.types import LabelCandidates


def test_runners_up_within_the_ratio_are_kept_best_first():
    c = cands.from_ranked([("apple", 0.9), ("tomato", 0.8), ("strawberry", 0.63),
                           ("orange", 0.2)], ratio=0.7)
    assert c.categories == ("apple", "tomato", "strawberry") and c.ambiguous
    assert c.ratio == 0.7 and "apple 0.90" in c.text()
    alone = cands.from_ranked([("orange", 1.0), ("mango", 0.5)], ratio=0.7)
    assert alone.categories == ("orange",) and not alone.ambiguous
    assert cands.from_ranked([]) is None and cands.from_ranked([("a", 0.0)]) is None


def test_the_ratio_lets_each_single_cue_separate():
    # A colour the category only sometimes has (0.6) separates on its own; a second
    # listed shape (0.85) does not.
    lex = default_lexicon()
    assert 0.6 < cands.AMBIGUITY_RATIO < 0.85
    assert lex.category_likelihood("banana", colour="green") < cands.AMBIGUITY_RATIO


def test_candidates_follow_the_node_and_fit_its_label():
    g = SOSG()
    node = g.add_node("apple", np.eye(4), (0.05, 0.05, 0.045))
    assert cands.of_node(node) is None
    red = LabelCandidates((("apple", 1.0), ("tomato", 1.0)), 0.7)
    cands.attach(node, red)
    assert cands.of_node(node) == red
    assert seen_of(node).candidates == ("apple", "tomato")
    other = g.add_node("apple", np.eye(4), (0.05, 0.05, 0.045))
    assert cands.of_node(other) is None            # per node, not per category
    node.semantic.category = "orange"             # relabelled by a view without scores
    assert cands.of_node(node) is None
    cands.attach(other, red)
    cands.attach(other, None)
    assert cands.of_node(other) is None


def test_candidates_survive_a_copy_and_the_json_form():
    g = SOSG()
    node = g.add_node("tomato", np.eye(4), (0.05, 0.05, 0.045))
    both = LabelCandidates((("tomato", 1.0), ("apple", 0.9)), cands.AMBIGUITY_RATIO)
    cands.attach(node, both)
    assert cands.of_node(g.copy().get(node.id)) == both
    assert cands.of_node(SOSG.from_dict(g.to_dict()).get(node.id)) == both


def test_grounding_a_look_alike_lists_the_candidates():
    g = SOSG()
    red = LabelCandidates((("apple", 1.0), ("tomato", 1.0), ("strawberry", 0.98)), 0.7)
    for y in (0.1, -0.1):
        T = np.eye(4)
        T[:3, 3] = (0.4, y, 0.025)
        n = g.add_node("apple", T, (0.05, 0.05, 0.045), confidence=0.5)
        n.physical.colour = "red"
        cands.attach(n, red)
    res = ground("the tomato", g)
    assert res.kind == "ambiguous" and len(res.candidates) == 2
    assert "apple or tomato or strawberry" in res.message


@pytest.mark.slow
def test_rendered_red_fruit_are_never_confidently_mislabelled():
    # clutter01: an apple, a tomato and a strawberry (all red), an orange, a bowl, two
    # plates. Each red fruit's phrase is right or hedged, never unique to another one.
    from unimanip.perception.grounding import verdict
    from unimanip.sim.config import SimConfig
    from unimanip.sim.perception_run import perceive_scene
    from unimanip.sim.scene import named_scenes

    run = perceive_scene(named_scenes()["clutter01_put_orange_in_blue_bowl"], seed=0,
                         config=SimConfig(wrist_width=320, wrist_height=240))
    sosg, truth = run.result.sosg, run.truth
    by_cat = {t.category: t for t in truth.values()}

    def nearest(node):
        return min(truth.values(), key=lambda t: np.linalg.norm(t.centre_m[:2] - node.position_m[:2]))

    red_nodes = [n for n in sosg.nodes() if nearest(n).category in ("apple", "tomato", "strawberry")]
    assert red_nodes and all(len(seen_of(n).candidates) >= 2 or n.category == nearest(n).category
                             for n in red_nodes)
    for cat in ("apple", "tomato", "strawberry", "orange"):
        g = ground(f"the {cat}", sosg)
        v = verdict(g, lambda n, c=cat: nearest(n) is by_cat[c]
                    and np.linalg.norm(n.position_m[:2] - by_cat[c].centre_m[:2]) < 0.05)
        assert v != "confident_wrong", (cat, g.text())
    assert ground("the orange", sosg).found


def test_views_of_one_object_keep_what_every_view_left_open():
    undecided = LabelCandidates((("apple", 1.0), ("strawberry", 1.0), ("tomato", 0.9)), 0.7)
    decided = LabelCandidates((("strawberry", 1.0),), 0.7)
    assert cands.merge(undecided, decided).categories == ("strawberry",)
    # a later undecided view does not undo a decided one
    assert cands.merge(decided, undecided, "strawberry").categories == ("strawberry",)
    # the node's label goes first even when this view's tie went the other way
    assert cands.merge(None, undecided, "strawberry").categories[0] == "strawberry"
    # an earlier view that did not keep the label was of something else
    other = LabelCandidates((("orange", 1.0), ("mango", 0.8)), 0.7)
    assert cands.merge(other, undecided).categories == undecided.categories
