"""move_to releases on the table: at a named region of the workspace, at a point, or on
one side of a node (pure geometry: SOSG nodes built by hand, no simulation, no planning)."""

import math
from itertools import product

import numpy as np
import pytest
from pydantic import ValidationError

from unimanip.geometry import pose_from_rpy
from unimanip.memory.sosg import SOSG, Physical, Role
from unimanip.tools.base import ToolArgumentError, ToolContext
from unimanip.tools.move_to import (SIDE_AXIS, TABLE_SPOT_MARGIN_M, MoveTo, MoveToArgs,
                                    _radius, side_spots, table_spots)
from unimanip.tools.regions import (REGIONS, Workspace, default_workspace, region_box,
                                    region_centre, workspace_of)


def at(x, y, z, yaw=0.0):
    return pose_from_rpy((x, y, z), (0.0, 0.0, yaw))


def cube(g, x, y, size=0.05, name="red cube"):
    return g.add_node(name, at(x, y, size / 2), (size, size, size), aperture_m=size,
                      physical=Physical("red", (220, 30, 30), "box"))


def bowl(g, x=0.38, y=0.0, d=0.16, h=0.06):
    return g.add_node("bowl", at(x, y, h / 2), (d, d, h), role=Role.CONTAINER,
                      physical=Physical("white", (240, 240, 240), "open_top_concave"))


def held_cube(g):
    return cube(g, 0.30, 0.20, name="blue cube")   # where it is does not matter: in the hand


def _ctx(body, g, held=None, workspace=None):
    return ToolContext(body=body, kinematics=body.kin, planner=None, sosg=g,
                       holding=held.id if held is not None else None, workspace=workspace)


def _tiers(body, g, held, node=None, workspace=None, **kw):
    args = MoveToArgs(node=node.id if node is not None else None, release=True, **kw)
    return MoveTo().release_tiers(args, node, held, _ctx(body, g, held, workspace), [])


# -- arguments ---------------------------------------------------------------------------


@pytest.mark.parametrize("kw", [dict(release=True, region="top_right"),
                                dict(release=True, point_m=(0.35, -0.1)),
                                dict(node="bowl_1", release=True, relation="left_of"),
                                dict(node="bowl_1", release=True, relation="behind",
                                     distance_m=0.10)])
def test_node_less_and_side_releases_parse(kw):
    args = MoveTo().parse(kw)
    assert args.release


@pytest.mark.parametrize("kw, words", [
    (dict(region="top_right"), "set release=true"),
    (dict(point_m=(0.3, 0.0), grasp=True), "set release=true"),
    (dict(release=True), "node is required"),
    (dict(), "node is required"),
    (dict(grasp=True), "node is required"),
    (dict(release=True, region="center", point_m=(0.3, 0.0)), "not both"),
    (dict(node="bowl_1", release=True, region="center"), "not next to a node"),
    (dict(release=True, region="center", relation="left_of"), "needs a node"),
    (dict(node="bowl_1", release=True, distance_m=0.1), "goes with a side relation"),
    (dict(node="bowl_1", release=True, relation="near", distance_m=0.1), "side relation"),
    (dict(node="bowl_1", release=True, relation="left_of", distance_m=0.0), "greater than"),
    (dict(node="bowl_1", release=True, relation="left_of", distance_m=0.31), "less than"),
    (dict(node="bowl_1", relation="left_of"), "set release=true"),
    (dict(release=True, region="upper_left"), "top_left"),
    (dict(release=True, point_m=(math.nan, 0.0)), "finite"),
])
def test_bad_release_arguments_say_what_is_wrong(kw, words):
    with pytest.raises(ToolArgumentError, match=words):
        MoveTo().parse(kw)


def test_the_schema_shows_the_new_arguments_to_a_brain():
    props = MoveTo().spec().parameters["properties"] if hasattr(MoveTo().spec(), "parameters") \
        else MoveToArgs.model_json_schema()["properties"]
    for name in ("region", "point_m", "distance_m"):
        assert name in props and props[name].get("description")
    schema = MoveToArgs.model_json_schema()
    assert "node" not in schema.get("required", [])
    assert "region" in MoveTo.description and "point_m" in MoveTo.description


def test_check_of_a_node_less_release_needs_no_node_but_a_reachable_point(body):
    g = SOSG()
    ctx = _ctx(body, g)
    MoveTo().prepare({"release": True, "region": "center"}, ctx)
    with pytest.raises(ToolArgumentError, match="reach"):
        MoveTo().prepare({"release": True, "point_m": (1.5, 0.0)}, ctx)
    with pytest.raises(ToolArgumentError, match="no node"):
        MoveTo().prepare({"node": "bowl_9", "release": True, "relation": "left_of"}, ctx)


def test_a_node_less_release_without_a_held_object_refuses_without_moving(body):
    res = MoveTo().run(MoveToArgs(release=True, region="center"), _ctx(body, SOSG()))
    assert not res.ok and res.failure == "not_holding" and not body.moved


# -- regions -----------------------------------------------------------------------------


@pytest.mark.parametrize("ws", [default_workspace(), Workspace((0.2, 0.5), (-0.3, 0.15)),
                                Workspace((-0.1, 0.7), (0.05, 0.95))])
def test_region_centres_match_a_brute_force_3x3_grid(ws):
    (x0, x1), (y0, y1) = ws.x_m, ws.y_m
    # Brute force: sample the workspace densely and average the samples of each cell, the
    # cell named by which third along x (top = far, +x) and y (left = +y) a sample is in.
    xs, ys = np.linspace(x0, x1, 301)[:-1] + (x1 - x0) / 600, \
        np.linspace(y0, y1, 301)[:-1] + (y1 - y0) / 600
    rows = {0: "bottom", 1: "middle", 2: "top"}
    cols = {0: "right", 1: "center", 2: "left"}
    cells = {}
    for x, y in product(xs, ys):
        i = min(int((x - x0) / (x1 - x0) * 3), 2)
        j = min(int((y - y0) / (y1 - y0) * 3), 2)
        name = "center" if (i, j) == (1, 1) else f"{rows[i]}_{cols[j]}"
        cells.setdefault(name, []).append((x, y))
    assert set(cells) == set(REGIONS)
    for name, pts in cells.items():
        assert np.allclose(region_centre(name, ws), np.mean(pts, axis=0), atol=1e-9), name
        (bx0, bx1), (by0, by1) = region_box(name, ws)
        pts = np.array(pts)
        assert pts[:, 0].min() >= bx0 and pts[:, 0].max() <= bx1
        assert pts[:, 1].min() >= by0 and pts[:, 1].max() <= by1
    assert region_centre("top_right", ws)[0] > region_centre("bottom_right", ws)[0]
    assert region_centre("top_left", ws)[1] > region_centre("top_right", ws)[1]


def test_region_names_and_workspace_checks():
    with pytest.raises(ValueError, match="unknown region"):
        region_centre("upper_left")
    with pytest.raises(ValueError, match="low < high"):
        Workspace((0.5, 0.2), (-0.1, 0.1))
    assert workspace_of(object()) == default_workspace()
    ws = Workspace((0.2, 0.5), (-0.3, 0.15))
    assert workspace_of(ToolContext(body=None, kinematics=None, planner=None, sosg=SOSG(),
                                    workspace=ws)) is ws


# -- a release at a region or a point ----------------------------------------------------


def test_a_free_point_is_the_release_spot(body):
    g = SOSG()
    held = held_cube(g)
    cube(g, 0.30, -0.15)   # far from the point
    (spots, z, placement), = _tiers(body, g, held, point_m=(0.40, 0.05))
    assert z == 0.0
    assert np.allclose(spots[0], (0.40, 0.05))
    assert "nearest free" not in placement


def test_an_occupied_point_moves_to_the_nearest_free_spot(body):
    g = SOSG()
    held = held_cube(g)
    other = cube(g, 0.40, 0.05)   # right where it was asked to go
    spots, z, placement = _tiers(body, g, held, point_m=(0.40, 0.05))[0]
    assert "nearest free" in placement
    spec = body.spec
    need = _radius(other) + _radius(held) + TABLE_SPOT_MARGIN_M
    for xy in spots:
        assert np.linalg.norm(xy - other.position_m[:2]) >= need - 1e-9
        assert spec.min_reach_m < np.hypot(*xy) < spec.reach_m
    # The best one is about as near as a free spot can be (one ring step of slack).
    assert np.linalg.norm(spots[0] - (0.40, 0.05)) <= need + 0.02 + 1e-9
    assert len({tuple(np.round(s, 6)) for s in spots}) == len(spots)


def test_a_region_release_goes_to_the_region_centre_of_the_contexts_workspace(body):
    g = SOSG()
    held = held_cube(g)
    spots, _, placement = _tiers(body, g, held, region="center")[0]
    assert np.allclose(spots[0], region_centre("center", default_workspace()))
    assert "center" in placement and "nearest" not in placement
    # The default workspace's far corners lie at the A1's reach (0.50 m): the spot is then
    # the nearest reachable one, a ring step in.
    spots, _, placement = _tiers(body, g, held, region="top_right")[0]
    centre = region_centre("top_right", default_workspace())
    assert "nearest free reachable" in placement
    assert 0.0 < np.linalg.norm(spots[0] - centre) <= 0.04 + 1e-9
    assert np.hypot(*spots[0]) <= body.spec.reach_m - 0.02
    ws = Workspace((0.20, 0.44), (-0.12, 0.24))
    spots, _, _ = _tiers(body, g, held, region="middle_left", workspace=ws)[0]
    assert np.allclose(spots[0], (0.32, 0.18))   # x thirds 0.28-0.36, y 0.12-0.24


def test_an_unreachable_point_is_refused_with_the_reach(body):
    with pytest.raises(ToolArgumentError, match="reach"):
        table_spots((0.0, 1.2), None, [], body.spec)


# -- beside a node -----------------------------------------------------------------------


@pytest.mark.parametrize("relation", ["left_of", "right_of", "in_front_of", "behind"])
@pytest.mark.parametrize("distance", [None, 0.10, 0.14])
def test_side_spots_lie_on_the_asked_side_at_the_asked_distance(body, relation, distance):
    g = SOSG()
    held = held_cube(g)
    ref = bowl(g, 0.32, 0.0, d=0.12)   # room on every side within the A1's reach
    spots, z, _ = _tiers(body, g, held, node=ref, relation=relation, distance_m=distance)[0]
    assert z == 0.0 and spots
    axis = np.asarray(SIDE_AXIS[relation])
    for xy in spots:
        d = xy - ref.position_m[:2]
        along = float(d @ axis)
        across = abs(float(d[0] * axis[1] - d[1] * axis[0]))
        assert along > 0 and across <= along * math.tan(math.radians(45)), (relation, xy)
        if distance is not None:
            assert np.linalg.norm(d) == pytest.approx(distance, abs=1e-9)
        else:   # just clear of the bowl's footprint, with the held cube
            assert np.linalg.norm(d) >= 0.06 + _radius(held)
            assert np.linalg.norm(d) <= 0.06 + 0.2
    if distance is not None:
        assert np.allclose(spots[0], ref.position_m[:2] + distance * axis)


def test_a_side_spot_taken_by_another_object_is_passed_over(body):
    g = SOSG()
    held = held_cube(g)
    ref = bowl(g, 0.32, 0.0, d=0.12)
    straight = side_spots(ref, "left_of", held, [], body.spec, distance_m=0.15)[0]
    assert np.allclose(straight, (0.32, 0.15))
    blocker = cube(g, *straight, size=0.03)
    spots = side_spots(ref, "left_of", held, [blocker], body.spec, distance_m=0.15)
    assert np.linalg.norm(spots[0] - ref.position_m[:2]) == pytest.approx(0.15)
    need = _radius(blocker) + _radius(held) + TABLE_SPOT_MARGIN_M
    assert np.linalg.norm(spots[0] - blocker.position_m[:2]) >= need
    assert spots[0][1] > ref.position_m[1]   # still on the left
