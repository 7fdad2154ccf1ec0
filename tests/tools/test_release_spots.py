"""Issue 13: several objects put in or on one container each get a free spot of their own
on its floor (pure geometry: SOSG nodes built by hand, no simulation, no planning)."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from unimanip.geometry import pose_from_rpy
from unimanip.memory.sosg import SOSG, Physical, Role
from unimanip.tools.base import ToolContext
from unimanip.tools.move_to import (NO_FREE_SPOT, REST_BAND_M, WALL_GUESS_M, MoveTo, MoveToArgs,
                                    floor_spots, plan_radius, round_footprint)
from unimanip.tools.motion_support import MotionService

BALL = 0.05   # a 5 cm orange: plan radius 2.5 cm


def at(x, y, z, yaw=0.0):
    return pose_from_rpy((x, y, z), (0.0, 0.0, yaw))


def orange(g, x, y, z=0.035, size=BALL):
    return g.add_node("orange", at(x, y, z), (size, size, size), aperture_m=size,
                      physical=Physical("orange", (240, 120, 20), "sphere", "fruit"))


def plate(g, x=0.40, y=0.0, d=0.20):
    return g.add_node("yellow plate", at(x, y, 0.01), (d, d, 0.02), role=Role.CONTAINER,
                      physical=Physical("yellow", (230, 210, 40), "flat_disc"))


def bowl(g, x=0.40, y=0.0, d=0.24, h=0.07):
    return g.add_node("bowl", at(x, y, h / 2), (d, d, h), role=Role.CONTAINER,
                      physical=Physical("white", (240, 240, 240), "open_top_concave"))


def held_orange(g):
    """The orange in the hand, high above the table."""
    return orange(g, 0.30, 0.20, z=0.25)


def _ctx(body, g, held):
    return ToolContext(body=body, kinematics=body.kin, planner=None, sosg=g, holding=held.id)


def _spots(body, g, target, held, relation="on", **kw):
    args = MoveToArgs(node=target.id, release=True, relation=relation, **kw)
    return MoveTo().place_spots(args, target, held, _ctx(body, g, held), [])


def _tiers(body, g, target, held, relation="on", **kw):
    args = MoveToArgs(node=target.id, release=True, relation=relation, **kw)
    return MoveTo().release_tiers(args, target, held, _ctx(body, g, held), [])


def _local(container, xy):
    yaw = container.kinematic.yaw_rad
    c, s = math.cos(yaw), math.sin(yaw)
    d = np.asarray(xy) - container.position_m[:2]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


def test_an_empty_plate_takes_the_first_object_at_its_centre(body):
    g = SOSG()
    p, held = plate(g), held_orange(g)
    for relation in ("on", "in"):
        spots, z = _spots(body, g, p, held, relation)
        assert len(spots) == 1 and np.allclose(spots[0], [0.40, 0.0])
        assert z == pytest.approx(0.02)   # the plate's top, as before
    spots, _ = _spots(body, g, p, held, "on", offset_m=(0.01, -0.02, 0.0))
    assert np.allclose(spots[0], [0.41, -0.02])   # the offset still shifts it


def test_a_second_object_on_a_plate_goes_beside_the_first_inside_the_plate(body):
    g = SOSG()
    p, held = plate(g), held_orange(g)
    first = orange(g, 0.40, 0.0, z=0.02 + BALL / 2)
    spots, z = _spots(body, g, p, held, "on")
    assert z == pytest.approx(0.02)   # down on the plate, not on top of the first orange
    assert spots
    for xy in spots:
        assert np.linalg.norm(xy - first.position_m[:2]) >= plan_radius(held) + plan_radius(first)
        assert np.linalg.norm(xy - first.position_m[:2]) >= BALL - 1e-9
        # Within the plate (a disc) shrunk by the rim guess and the orange's radius.
        assert np.linalg.norm(_local(p, xy)) <= 0.10 - WALL_GUESS_M - BALL / 2 + 1e-9
    tiers = _tiers(body, g, p, held, "on")
    assert tiers[0][2].startswith("a free spot") and first.id in tiers[0][2]
    assert tiers[-1][2].startswith(NO_FREE_SPOT)   # the fallback, if no spot plans
    assert np.allclose(tiers[-1][0][0], [0.40, 0.0])
    assert tiers[-1][1] == pytest.approx(first.position_m[2] + BALL / 2)


def test_three_objects_in_a_bowl_get_three_distinct_spots_that_do_not_overlap(body):
    g = SOSG()
    b, held = bowl(g), held_orange(g)
    placed = []
    for _ in range(3):
        spots, z = _spots(body, g, b, held, "in")
        assert z == pytest.approx(0.035)   # the floor height used before (mid depth)
        xy = spots[0]
        placed.append(xy)
        # Where move_to says it now rests (the verifier's look would confirm it).
        orange(g, xy[0], xy[1], z=z + BALL / 2)
    assert np.allclose(placed[0], [0.40, 0.0])   # the first at the centre, as before
    # Down in the bowl the fingertips open below its rim: off its wall by the open pads'
    # reach too (4.5 cm from the tcp, more than the orange's radius).
    pads = body.spec.gripper_max_width_m / 2 + 0.015
    for i in range(3):
        assert np.linalg.norm(_local(b, placed[i])) <= 0.12 - WALL_GUESS_M - pads + 1e-9
        for j in range(i):
            assert np.linalg.norm(placed[i] - placed[j]) >= BALL - 1e-9


def test_a_full_container_falls_back_to_letting_go_above_the_contents(body):
    g = SOSG()
    b, held = bowl(g, d=0.12, h=0.06), held_orange(g)
    inside = orange(g, 0.40, 0.0, z=0.006 + BALL / 2)
    tiers = _tiers(body, g, b, held, "in")
    assert len(tiers) == 1
    spots, z, placement = tiers[0]
    assert placement.startswith(NO_FREE_SPOT) and inside.id in placement
    assert len(spots) == 1 and np.allclose(spots[0], [0.40, 0.0])
    assert z == pytest.approx(inside.position_m[2] + BALL / 2)   # above the orange, as before


def test_a_full_release_reports_the_fallback(body):
    g = SOSG()
    b = bowl(g, d=0.12, h=0.06)
    orange(g, 0.40, 0.0, z=0.006 + BALL / 2)
    held = held_orange(g)
    ctx = ToolContext(body=body, kinematics=body.kin, planner=MotionService(body.kin), sosg=g,
                      holding=held.id)
    res = MoveTo().run(MoveToArgs(node=b.id, release=True, relation="in"), ctx)
    assert res.data.get("placement", "").startswith(NO_FREE_SPOT), (res.message, res.data)
    if res.ok:
        assert NO_FREE_SPOT in res.message
    assert any(NO_FREE_SPOT in e for e in ctx.events)


def test_on_a_cube_stays_centred_and_things_on_a_tray_top_count(body):
    g = SOSG()
    held = held_orange(g)
    cube = g.add_node("cube", at(0.40, 0.10, 0.02), (0.04, 0.04, 0.04),
                      physical=Physical("blue", (0, 0, 255), "box"))
    g.add_node("cube", at(0.40, 0.10, 0.06), (0.04, 0.04, 0.04),
               physical=Physical("red", (255, 0, 0), "box"))
    spots, z = _spots(body, g, cube, held, "on")   # stacking: onto its top, centred
    assert len(spots) == 1 and np.allclose(spots[0], [0.40, 0.10]) and z == pytest.approx(0.04)
    tray = g.add_node("tray", at(0.40, -0.15, 0.005), (0.30, 0.20, 0.01), role=Role.SUPPORT,
                      physical=Physical("brown", (120, 80, 40), "flat_disc"))
    assert not round_footprint(tray)   # 30 x 20 cm: its box, corners and all
    # Resting on its top face (bottom a few mm above it, within REST_BAND_M).
    thing = orange(g, 0.40, -0.15, z=0.01 + REST_BAND_M / 2 + BALL / 2)
    spots, z = _spots(body, g, tray, held, "on")
    assert z == pytest.approx(0.01)
    assert np.linalg.norm(spots[0] - thing.position_m[:2]) >= BALL


def test_spots_are_reachable_and_deterministic(body):
    g = SOSG()
    spec = body.spec
    # A wide plate whose far half lies beyond the arm's reach.
    p = plate(g, x=spec.reach_m - 0.06, y=0.0, d=0.30)
    held = held_orange(g)
    orange(g, p.position_m[0], 0.0, z=0.02 + BALL / 2)
    a, _ = _spots(body, g, p, held, "on")
    b, _ = _spots(body, g, p, held, "on")
    assert len(a) > 1 and all(np.array_equal(u, v) for u, v in zip(a, b))
    for xy in a:
        assert spec.min_reach_m + 0.02 <= math.hypot(*xy) <= spec.reach_m - 0.02
    for i in range(len(a)):   # spread out, not 1 cm steps of one spot
        for j in range(i):
            assert np.linalg.norm(a[i] - a[j]) >= BALL / 2 - 1e-9


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(
    width=st.floats(0.08, 0.30), depth=st.floats(0.08, 0.30), yaw=st.floats(-math.pi, math.pi),
    deep=st.booleans(), round_=st.booleans(), relation=st.sampled_from(["in", "on"]),
    r_held=st.floats(0.01, 0.04),
    others=st.lists(st.tuples(st.floats(-0.49, 0.49), st.floats(-0.49, 0.49),
                              st.floats(0.01, 0.04)), max_size=5),
)
def test_every_free_spot_lies_inside_the_shrunk_footprint_and_clear_of_the_contents(
        body, width, depth, yaw, deep, round_, relation, r_held, others):
    g = SOSG()
    h = 0.07 if deep else 0.02
    if round_:   # a disc
        c = g.add_node("bowl", at(0.40, 0.05, h / 2, yaw), (width, width, h),
                       role=Role.CONTAINER, physical=Physical(shape="open_top_concave"))
        depth = width
    else:
        c = g.add_node("bin", at(0.40, 0.05, h / 2, yaw), (width, depth, h),
                       role=Role.CONTAINER, physical=Physical(shape="box"))
    assert round_footprint(c) == round_
    held = g.add_node("ball", at(0.3, 0.2, 0.3), (2 * r_held,) * 3,
                      physical=Physical(shape="sphere"))
    co, so = math.cos(yaw), math.sin(yaw)
    contents = []
    for fu, fv, r in others:   # somewhere in the footprint, resting on the floor
        u, v = fu * width, fv * depth
        contents.append(g.add_node("ball", at(0.40 + co * u - so * v, 0.05 + so * u + co * v,
                                              0.005 + r, 0.3), (2 * r,) * 3,
                                   physical=Physical(shape="sphere")))
    tiers = _tiers(body, g, c, held, relation)
    again = _tiers(body, g, c, held, relation)
    assert [(np.round(s, 12).tolist(), z, t) for s, z, t in tiers] == \
        [(np.round(s, 12).tolist(), z, t) for s, z, t in again]
    spots, _, placement = tiers[0]
    if not contents:
        assert len(tiers) == 1 and np.allclose(spots[0], c.position_m[:2])
        return
    assert tiers[-1][2].startswith(NO_FREE_SPOT)
    if not placement.startswith("a free spot"):
        return
    assert 1 <= len(spots) <= 4
    a, b = width / 2 - r_held, depth / 2 - r_held
    for xy in spots:
        u, v = _local(c, xy)
        if round_:
            assert (u / a) ** 2 + (v / b) ** 2 <= 1.0 + 1e-6
        else:
            assert abs(u) <= a + 1e-9 and abs(v) <= b + 1e-9
        for n in contents:
            assert np.linalg.norm(xy - n.position_m[:2]) >= r_held + plan_radius(n) - 1e-9


def test_floor_spots_is_empty_when_the_margin_eats_the_floor():
    g = SOSG()
    p = plate(g, d=0.10)
    held = orange(g, 0.3, 0.2, z=0.3, size=0.12)
    assert floor_spots(p, held, [], margin_m=0.06) == []
