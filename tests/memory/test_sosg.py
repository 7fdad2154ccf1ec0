"""The SOSG: ids, matching, episodic history, parts, edges, geometric relations, JSON, text."""

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from unimanip.errors import UniManipError
from unimanip.geometry import pose_from_rpy
from unimanip.memory.sosg import (
    ROBOT_ID,
    SOSG,
    Part,
    Physical,
    Relation,
    Role,
    SOSGError,
    footprint_xy,
    polygon_gap_m,
    polygons_overlap_xy,
)
from unimanip.memory.sosg_render import render_sosg

PNG = b"\x89PNG\r\n\x1a\n"


def at(x, y, z, yaw=0.0):
    return pose_from_rpy((x, y, z), (0.0, 0.0, yaw))


def orange(g, x=0.41, y=0.12, z=0.025, **kw):
    return g.add_node("orange", at(x, y, z), (0.051, 0.050, 0.049), backend="classic",
                      confidence=0.93,
                      physical=Physical("red-orange", (240, 120, 20), "sphere", "fruit"),
                      **kw)


def plate(g, x=0.40, y=0.10, **kw):
    return g.add_node("yellow plate", at(x, y, 0.01), (0.20, 0.20, 0.02),
                      role=Role.CONTAINER, backend="classic", confidence=0.9,
                      physical=Physical("yellow", (230, 210, 40), "flat_disc"), **kw)


def cube(g, x, y, z, size=0.04, **kw):
    return g.add_node("cube", at(x, y, z), (size, size, size), backend="classic", **kw)


# ------------------------------------------------------------------ nodes and matching


def test_ids_count_per_category_and_are_never_reused():
    g = SOSG()
    a, b, p = orange(g), orange(g, y=-0.2), plate(g)
    assert (a.id, b.id, p.id) == ("orange_1", "orange_2", "yellow_plate_1")
    g.remove_node("orange_2")
    assert orange(g, y=0.3).id == "orange_3"
    assert [n.id for n in g.nodes(category="Orange")] == ["orange_1", "orange_3"]
    assert [n.id for n in g.nodes(role="container")] == ["yellow_plate_1"]
    assert np.allclose(a.position_m, [0.41, 0.12, 0.025])
    assert a.kinematic.aperture_m == pytest.approx(0.050)  # the narrow horizontal side


def test_get_unknown_id_lists_known_ids():
    g = SOSG()
    orange(g)
    with pytest.raises(SOSGError, match="orange_1") as err:
        g.get("banana_1")
    assert isinstance(err.value, UniManipError)


def test_bad_values_are_refused_with_reasons():
    g = SOSG()
    with pytest.raises(SOSGError, match="4x4"):
        g.add_node("cube", np.eye(3), (0.04, 0.04, 0.04))
    with pytest.raises(SOSGError, match="role"):
        g.add_node("cube", np.eye(4), (0.04, 0.04, 0.04), role="shelf")
    with pytest.raises(SOSGError, match="shape"):
        Physical(shape="cylinderish")


def test_match_within_and_outside_radius_and_by_category_only():
    g = SOSG()
    o = orange(g)
    assert g.match("orange", [0.43, 0.13, 0.03]) is o  # 2.2 cm < default 5 cm
    assert g.match("orange", [0.50, 0.12, 0.03]) is None  # 9 cm away
    assert g.match("orange", [0.43, 0.12, 0.03], radius_m=0.01) is None
    assert g.match("cube", o.position_m) is None  # same place, other category
    p = plate(g)
    # A big object gets a bigger radius: half its 20 cm footprint.
    assert g.match("yellow plate", [0.48, 0.10, 0.01]) is p
    g.mark_absent(o.id, 1.0)
    assert g.match("orange", o.position_m) is None
    assert g.match("orange", o.position_m, present_only=False) is o


def test_upsert_updates_appends_history_and_bounds_it():
    g = SOSG(history_limit=5)
    grasp = at(0.41, 0.12, 0.025) @ pose_from_rpy((0, 0, 0), (np.pi, 0, 0))
    node, created = g.upsert("orange", at(0.41, 0.12, 0.025), (0.05, 0.05, 0.05), 0.0,
                             "classic", confidence=0.8, grasp_T=grasp)
    assert created and node.id == "orange_1" and len(node.history) == 1
    again, created = g.upsert("orange", at(0.42, 0.12, 0.025), (0.05, 0.05, 0.05), 1.5,
                              "oracle", confidence=1.0, ground_truth=True)
    assert again is node and not created and len(g) == 1
    assert [r.stamp_s for r in node.history] == [0.0, 1.5]
    assert [r.source for r in node.history] == ["classic", "oracle"]
    assert node.position_m[0] == pytest.approx(0.42) and node.last_seen_s == 1.5
    assert node.ground_truth and node.backend == "oracle"
    # The grasp pose moved with the object rather than staying where it was.
    assert node.kinematic.grasp_T[0, 3] == pytest.approx(0.42)
    for t in range(2, 12):
        g.upsert("orange", at(0.42, 0.12, 0.025), (0.05, 0.05, 0.05), float(t), "classic")
    assert len(node.history) == 5
    assert [r.stamp_s for r in node.history] == [7.0, 8.0, 9.0, 10.0, 11.0]
    _, created = g.upsert("orange", at(0.70, 0.12, 0.025), (0.05, 0.05, 0.05), 12.0, "classic")
    assert created and len(g) == 2


def test_update_pose_and_part_states_are_recorded_in_history():
    g = SOSG()
    handle = Part("upper drawer handle", "pull along -x to open the upper drawer", "closed",
                  at(0.50, 0.0, 0.20))
    d = g.add_node("cabinet", at(0.6, 0.0, 0.15), (0.3, 0.4, 0.3), role="articulated",
                   articulated=True, parts=[handle], stamp_s=0.0)
    g.set_part_state(d.id, "Upper Drawer Handle", "open", 2.0, source="operate")
    assert d.part("upper drawer handle").state == "open"
    assert [r.part_states for r in d.history] == [{"upper drawer handle": "closed"},
                                                  {"upper drawer handle": "open"}]
    assert d.history[-1].stamp_s == 2.0 and d.history[-1].source == "operate"
    with pytest.raises(SOSGError, match="upper drawer handle"):
        g.set_part_state(d.id, "lower drawer handle", "open", 3.0)
    g.update_pose(d.id, at(0.7, 0.0, 0.15), 4.0, "verify")
    assert d.part("upper drawer handle").pose[0, 3] == pytest.approx(0.60)  # carried along
    assert d.history[-1].pose[0, 3] == pytest.approx(0.7) and d.last_seen_s == 4.0


def test_mark_absent_hides_node_and_drops_its_edges():
    g = SOSG()
    o, p = orange(g), plate(g)
    g.add_edge(o.id, "in", p.id, 1.0, by="verify")
    g.mark_absent(o.id, 5.0, source="verify")
    assert not o.present and g.nodes() == [p] and len(g.nodes(present_only=False)) == 2
    assert g.edges() == [] and o.history[-1].present is False and o.last_seen_s == 0.0
    # Seen again: the same id comes back.
    node, created = g.upsert("orange", o.pose, o.kinematic.extents_m, 6.0, "classic")
    assert node is o and not created and o.present


# ------------------------------------------------------------------ edges


def test_exclusive_edges_replace_and_others_accumulate():
    g = SOSG()
    o, p, c = orange(g), plate(g), cube(g, 0.3, -0.2, 0.02)
    g.add_edge(o.id, Relation.ON, c.id, 0.0, by="geometry")
    g.add_edge(o.id, Relation.IN, p.id, 1.0, by="move_to")  # in replaces on
    assert [e.text() for e in g.edges(source=o.id)] == ["orange_1 in yellow_plate_1"]
    g.add_edge(ROBOT_ID, "holding", o.id, 2.0, by="move_to")
    g.add_edge(ROBOT_ID, "holding", c.id, 3.0, by="move_to")
    assert [e.target_id for e in g.edges(relation="holding")] == [c.id]
    g.add_edge(o.id, "near", c.id, 4.0)
    g.add_edge(c.id, "near", o.id, 5.0)  # symmetric: the same edge, not a second one
    g.add_edge(p.id, "near", c.id, 5.0)
    assert len(g.edges(relation="near")) == 2
    assert [e.stamp_s for e in g.edges(relation="near", involving=o.id)] == [5.0]
    with pytest.raises(SOSGError, match="banana_1"):
        g.add_edge(o.id, "in", "banana_1")
    with pytest.raises(SOSGError, match="relation"):
        g.add_edge(o.id, "inside", p.id)
    with pytest.raises(SOSGError):
        g.add_edge(o.id, "near", o.id)


def test_remove_and_filter_edges():
    g = SOSG()
    o, p, c = orange(g), plate(g), cube(g, 0.3, -0.2, 0.02)
    g.add_edge(o.id, "in", p.id)
    g.add_edge(o.id, "near", c.id)
    g.add_edge(c.id, "near", p.id)
    assert len(g.edges(target=p.id)) == 2 and len(g.edges(source=o.id)) == 2
    assert len(g.edges(involving=c.id)) == 2
    assert g.remove_edges(relation="near", target=c.id) == 1
    assert [e.text() for e in g.edges()] == ["orange_1 in yellow_plate_1",
                                             "cube_1 near yellow_plate_1"]
    assert g.remove_edges() == 2 and g.edges() == []


# ------------------------------------------------------------------ geometry


def test_footprint_helpers_against_hand_values():
    a = footprint_xy(at(0, 0, 0, yaw=np.pi / 4), (0.1, 0.1, 0.1))
    assert np.max(np.abs(a)) == pytest.approx(0.05 * np.sqrt(2))
    b = footprint_xy(at(0.2, 0, 0), (0.1, 0.1, 0.1))
    assert not polygons_overlap_xy(a, b)
    assert polygon_gap_m(a, b) == pytest.approx(0.15 - 0.05 * np.sqrt(2))
    assert polygon_gap_m(a, footprint_xy(at(0.05, 0, 0), (0.1, 0.1, 0.1))) == 0.0


def test_relations_from_geometry_in_on_near_none():
    g = SOSG()
    p = plate(g, x=0.40, y=0.10)
    o = orange(g, x=0.43, y=0.08, z=0.02 + 0.0245)  # resting in the plate, off centre
    low = cube(g, 0.40, -0.20, 0.02)
    top = cube(g, 0.405, -0.195, 0.06)  # on the lower cube, a little offset
    a = cube(g, 0.60, -0.10, 0.02)
    b = cube(g, 0.67, -0.10, 0.02)  # 3 cm gap to a
    far = cube(g, 0.20, 0.35, 0.02)
    g.add_edge(far.id, "in", p.id, by="move_to")  # stale tool edge: geometry replaces it
    made = g.relations_from_geometry(3.0)
    texts = {e.text() for e in g.edges()}
    assert {f"{o.id} in {p.id}", f"{top.id} on {low.id}", f"{a.id} near {b.id}"} == texts
    assert all(e.by == "geometry" and e.stamp_s == 3.0 for e in made)
    assert g.edges(involving=far.id) == []
    # Moved 10 cm apart: no longer near.
    g.update_pose(b.id, at(0.74, -0.10, 0.02), 4.0, "verify")
    g.relations_from_geometry(4.0)
    assert g.edges(relation="near") == []


def test_held_object_rests_nowhere_and_table_carries():
    g = SOSG()
    t = g.add_node("table", at(0.5, 0.0, -0.01), (1.0, 1.2, 0.02), role="support")
    c = cube(g, 0.4, 0.0, 0.02)
    o = orange(g, x=0.55, y=0.0, z=0.025)
    g.relations_from_geometry(0.0)
    assert {e.text() for e in g.edges(relation="on")} == {f"{c.id} on {t.id}",
                                                          f"{o.id} on {t.id}"}
    assert g.edges(relation="near") == []  # 10 cm apart, and never near their table
    g.add_edge(ROBOT_ID, "holding", c.id)
    g.relations_from_geometry(1.0)
    assert g.edges(source=c.id, relation="on") == []
    assert len(g.edges(relation="holding")) == 1


def test_relation_between_directions_from_the_robot_view():
    g = SOSG()
    left = cube(g, 0.40, 0.15, 0.02)
    right = cube(g, 0.50, -0.15, 0.02)
    rel = g.relation_between(left.id, right.id)
    assert Relation.LEFT_OF in rel and Relation.IN_FRONT_OF in rel
    assert Relation.RIGHT_OF not in rel
    back = g.relation_between(right.id, left.id)
    assert Relation.RIGHT_OF in back and Relation.BEHIND in back
    beside = cube(g, 0.40, 0.08, 0.02)  # 3 cm gap on the same level
    g.relations_from_geometry(0.0)
    rel = g.relation_between(beside.id, left.id)
    assert {Relation.NEAR, Relation.NEXT_TO, Relation.RIGHT_OF} == set(rel)


# ------------------------------------------------------------------ JSON, copies, text


def _rich_graph():
    g = SOSG(history_limit=7)
    p = plate(g, ground_truth=True, context="the yellow plate")
    o = orange(g)
    g.add_node("drawer", at(0.6, 0.3, 0.2, yaw=0.3), (0.3, 0.4, 0.2), role="articulated",
               articulated=True, grasp_T=at(0.45, 0.3, 0.2),
               parts=[Part("upper drawer handle", "pull to open", "closed", at(0.45, 0.3, 0.25)),
                      Part("lower drawer handle", "pull to open")])
    g.upsert("orange", at(0.1 + 0.2, 0.12, 0.025), (0.05, 0.05, 0.05), 0.1 + 0.2, "classic")
    g.set_part_state("drawer_1", "upper drawer handle", "open", 2.0, "operate")
    g.add_edge(o.id, "in", p.id, 1.0 / 3.0, by="verify", confidence=0.7)
    g.add_edge(ROBOT_ID, "holding", "drawer_1", 4.0, by="move_to")
    g.mark_absent("orange_2", 5.0)
    return g


def test_json_round_trip_is_exact_and_copy_is_deep():
    g = _rich_graph()
    text = g.to_json()
    back = SOSG.from_json(text)
    assert back == g and back.to_json() == text
    assert back.get("drawer_1").history[-1].part_states["upper drawer handle"] == "open"
    assert json.loads(text)["nodes"][0]["semantic"]["role"] == "container"
    c = g.copy()
    c.get("orange_1").kinematic.pose[0, 3] = 9.0
    c.add_edge("orange_1", "near", "drawer_1")
    assert g.get("orange_1").position_m[0] == pytest.approx(0.41) and c != g
    with pytest.raises(SOSGError, match="version"):
        SOSG.from_json(json.dumps({**json.loads(text), "version": 99}))
    with pytest.raises(SOSGError):
        SOSG.from_json("{not json")


coords = st.floats(-1.0, 1.0, allow_nan=False, width=64)
angles = st.floats(-np.pi, np.pi, allow_nan=False)
sizes = st.floats(0.0, 0.5, allow_nan=False)
words = st.text(st.characters(codec="utf-8", categories=("L", "N", "Zs", "P")), max_size=12)


@st.composite
def graphs(draw):
    g = SOSG(history_limit=draw(st.integers(1, 6)))
    cats = draw(st.lists(st.sampled_from(["orange", "cube", "yellow plate", "Mug"]),
                         min_size=1, max_size=6))
    for i, cat in enumerate(cats):
        T = pose_from_rpy((draw(coords), draw(coords), draw(coords)),
                          (draw(angles), draw(angles), draw(angles)))
        parts = [Part(f"part {k}", draw(words), draw(st.none() | words),
                      draw(st.none() | st.just(T))) for k in range(draw(st.integers(0, 2)))]
        g.upsert(cat, T, (draw(sizes), draw(sizes), draw(sizes)), draw(coords), draw(words),
                 confidence=draw(st.floats(0, 1)), role=draw(st.sampled_from(list(Role))),
                 context=draw(words), ground_truth=draw(st.booleans()), parts=parts,
                 physical=Physical(draw(words), (draw(st.floats(0, 255)),) * 3,
                                   draw(st.sampled_from(["sphere", "box", "unknown"]))))
    ids = [n.id for n in g.nodes(present_only=False)]
    for _ in range(draw(st.integers(0, 4))):
        a, b = draw(st.sampled_from(ids)), draw(st.sampled_from(ids + [ROBOT_ID]))
        if a != b:
            g.add_edge(a, draw(st.sampled_from(list(Relation))), b, draw(coords), draw(words),
                       draw(st.floats(0, 1)))
    if draw(st.booleans()):
        g.mark_absent(ids[0], draw(coords))
    return g


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(graphs())
def test_json_round_trip_property(g):
    back = SOSG.from_json(g.to_json())
    assert back == g
    assert back.to_json() == g.to_json()


def test_summary_text_lists_nodes_positions_edges_and_oracle():
    g = SOSG()
    o = orange(g)
    p = plate(g, ground_truth=True)
    g.add_edge(o.id, "in", p.id)
    g.add_node("mug", at(0.3, -0.3, 0.05), (0.08, 0.08, 0.1)).present = False
    text = g.summary_text()
    line = next(s for s in text.splitlines() if s.startswith("orange_1:"))
    assert line == ("orange_1: orange (manipulatable) red-orange sphere fruit at "
                    "(0.41, 0.12, 0.03) m, 5.1x5.0x4.9 cm, grasp 5.0 cm [classic 0.93]")
    plate_line = next(s for s in text.splitlines() if s.startswith("yellow_plate_1:"))
    assert "yellow plate (container)" in plate_line
    assert plate_line.endswith("[oracle: ground truth]")
    assert "orange_1 in yellow_plate_1" in text and "gone: mug_1" in text
    short = g.summary_text(max_nodes=1)
    assert "yellow_plate_1:" not in short and "1 more" in short


def test_render_writes_a_png(tmp_path):
    g = _rich_graph()
    g.relations_from_geometry(6.0)
    out = render_sosg(g, tmp_path / "sub" / "sosg.png", title="test scene")
    assert out.read_bytes()[:8] == PNG and out.stat().st_size > 5_000
    empty = render_sosg(SOSG(), tmp_path / "empty.png")
    assert empty.read_bytes()[:8] == PNG
