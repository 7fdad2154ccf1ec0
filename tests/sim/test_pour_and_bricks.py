"""Pouring water (lh09) and threading a ring on a pole (lh10): geometry, fills, judges.

The oracles of both tasks run in ``test_long_horizon.py`` (seeds 2 and 3) and in
``test_oracle_and_judges.py`` (seeds 0 and 1) with every other named scene; these are
the task-specific checks: the drops stay in the standing and the carried bottle, the
pour judge counts drops where they are, the ring judge wants the ring around the pole.
"""

import copy
import math

import numpy as np
import pybullet as p
import pytest

from unimanip.errors import SceneError
from unimanip.sim.embodiment import SimEmbodiment
from unimanip.sim.judge import POUR_MIN_FRACTION, judge
from unimanip.sim.objects import MAX_GRASP_WIDTH_M, fill_positions, load_object_library
from unimanip.sim.oracle_pour import CARRY_Z_M, PourOracle, tipped
from unimanip.sim.scene import Fill, TaskFamily, named_scenes, parse_scene
from unimanip.sim.world import SimWorld

LIB = load_object_library(extensions=True)
POUR = "lh09_pour_water"
BRICKS = "lh10_insert_bricks"


# --------------------------------------------------------------------------- geometry


def test_the_bottle_is_an_open_graspable_tube_with_a_floor():
    bottle = LIB["open_bottle"]
    geom = bottle.body_geometry()
    lo, hi = geom.collision_aabb()
    assert np.allclose(hi - lo, [0.047, 0.047, 0.13], atol=0.002)   # corners on the 48 mm circle
    assert bottle.is_graspable and bottle.grasp_width_m <= 0.05 <= MAX_GRASP_WIDTH_M
    inner = geom.interior_half_xy_m[0]
    assert 0.019 < inner < 0.022 and geom.floor_top_m == pytest.approx(0.006)
    assert geom.notes["rim_z_m"] == pytest.approx(hi[2])
    # The floor plus one slab per side; every slab stands on the floor.
    assert len(geom.collision) == 1 + 16
    assert min(part.aabb()[0][2] for part in geom.collision[1:]) == pytest.approx(lo[2] + 0.006)


def test_the_ring_has_a_hole_wider_than_the_pole():
    ring = LIB["green_ring"].body_geometry()
    hole = ring.notes["hole_radius_m"]
    board = LIB["peg_board"]
    (x, y, r, top), = board.body_geometry().notes["poles"]
    assert 2 * hole >= 0.035 and LIB["green_ring"].grasp_width_m <= 0.055
    assert 0.005 < hole - r / math.cos(math.pi / 12) < 0.01     # the play, corners included
    assert 0.06 <= top - board.floor_top_m <= 0.08 and 2 * r == pytest.approx(0.02)
    assert board.is_container and not board.is_graspable
    # The pole stands on the plate, clear of its edge.
    assert abs(x) + r < board.extents_m[0] / 2 and y == 0.0


def test_fill_positions_are_inside_the_bottle_and_apart():
    bottle = LIB["open_bottle"]
    geom = bottle.body_geometry()
    pts = fill_positions(30, 0.006, bottle)
    assert len(pts) == 30
    assert np.all(np.hypot(pts[:, 0], pts[:, 1]) + 0.006 < geom.interior_half_xy_m[0])
    assert pts[:, 2].min() - 0.006 > -0.065 + geom.floor_top_m
    assert pts[:, 2].max() + 0.006 < geom.notes["rim_z_m"]
    gaps = np.linalg.norm(pts[:, None] - pts[None], axis=2) + np.eye(30)
    assert gaps.min() >= 0.012
    with pytest.raises(ValueError, match="higher than the rim"):
        fill_positions(60, 0.008, bottle)


def _scene_data(name):
    return copy.deepcopy(named_scenes()[name].model_dump(mode="json", exclude_none=True))


def test_pour_scene_errors():
    data = _scene_data(POUR)
    data["objects"][1].pop("fill")
    with pytest.raises(SceneError, match="filled vessel"):
        parse_scene(data)
    data = _scene_data(POUR)
    data["objects"][0]["fill"] = {"count": 10}
    with pytest.raises(SceneError, match="only an open vessel"):
        parse_scene(data)
    data = _scene_data(POUR)
    data["objects"][1]["fill"] = {"count": 60, "radius_m": 0.01}
    with pytest.raises(SceneError, match="objects.1.fill"):
        parse_scene(data)
    scene = named_scenes()[POUR]
    assert scene.task.family is TaskFamily.POUR and scene.task.all_goals == ()
    assert {"pour", "bottle", "bowl"} <= set(scene.command.split())
    assert scene.placement_of("open_bottle").fill == Fill(count=30)


# --------------------------------------------------------------------------- pouring


def _drops(world):
    return [np.asarray(p.getBasePositionAndOrientation(b, physicsClientId=world.client)[0])
            for b in world.particles["open_bottle"]]


def _inside_bottle(world, q) -> bool:
    spec = world.objects["open_bottle"].spec
    geom = spec.body_geometry()
    local = (np.linalg.inv(world.object_pose("open_bottle")) @ np.append(q, 1.0))[:3]
    return bool(np.hypot(local[0], local[1]) < geom.interior_half_xy_m[0]
                and -spec.height_m / 2 + geom.floor_top_m < local[2] < geom.notes["rim_z_m"])


def test_drops_settle_and_stay_in_the_standing_bottle(small_config):
    with SimWorld(named_scenes()[POUR], seed=0, config=small_config) as world:
        world.settle(2.0)
        drops = world.particles["open_bottle"]
        assert len(drops) == 30
        assert all(_inside_bottle(world, q) for q in _drops(world))
        speeds = [np.linalg.norm(p.getBaseVelocity(b, physicsClientId=world.client)[0]) for b in drops]
        assert max(speeds) < 0.01
        verdict = judge(world)
        assert not verdict.success and verdict.measures["particles_in_vessel"] == 30


def test_drops_stay_in_the_bottle_while_it_is_carried(small_config):
    with SimWorld(named_scenes()[POUR], seed=1, config=small_config) as world:
        oracle = PourOracle(world, SimEmbodiment(world))
        oracle._move_joints(world.spec.observe_q, "to the observation pose")
        heading, lean, q_pre, xy = oracle._plan("open_bottle", "blue_bowl")
        oracle._pick_leaning("open_bottle", heading, lean, q_pre)
        assert world.objects["open_bottle"].grasped
        oracle._line(tipped((xy[0], xy[1], CARRY_Z_M), heading, -lean), "carry", carrying=True)
        world.settle(0.5)
        assert all(_inside_bottle(world, q) for q in _drops(world))


def test_a_displaced_bottle_keeps_its_water(small_config):
    from unimanip.sim.faults import parse_faults

    cfg = small_config.model_copy(update={"faults": parse_faults("target_displaced")})
    with SimWorld(named_scenes()[POUR], seed=4, config=cfg) as world:
        world.faults._displace()
        (entry,) = world.fault_log
        assert entry["in_range"] and entry["shift_m"] >= 0.04
        world.settle(1.0)
        assert all(_inside_bottle(world, q) for q in _drops(world))
        assert judge(world).measures["particles_in_vessel"] == 30


def test_pour_judge_counts_the_drops_in_the_bowl(small_config):
    with SimWorld(named_scenes()[POUR], seed=0, config=small_config) as world:
        bowl = world.objects["blue_bowl"]
        centre = world.object_pose("blue_bowl")[:3, 3]
        floor = centre[2] + bowl.spec.floor_top_m + 0.0065
        # A grid on the bowl's flat floor, 13 mm apart, and a row on the table on the
        # far side of the bowl from the bottle.
        grid = [(dx, dy) for dx in np.arange(-3, 4) * 0.013 for dy in np.arange(-3, 4) * 0.013
                if math.hypot(dx, dy) < 0.04]
        drops = world.particles["open_bottle"]
        n_in = 20
        away = centre[:2] - world.object_pose("open_bottle")[:2, 3]
        away /= np.linalg.norm(away)
        side = centre[:2] + 0.12 * away
        along = np.array([-away[1], away[0]])
        for i, b in enumerate(drops):
            if i < n_in:
                xyz = [centre[0] + grid[i][0], centre[1] + grid[i][1], floor]
            else:
                xyz = [*(side + 0.015 * (i - n_in) * along), 0.0065]
            p.resetBasePositionAndOrientation(b, xyz, [0, 0, 0, 1], physicsClientId=world.client)
            p.resetBaseVelocity(b, [0, 0, 0], [0, 0, 0], physicsClientId=world.client)
        world.step(24)
        verdict = judge(world)
        m = verdict.measures
        assert m["particles_in_container"] == n_in and m["particles_spilled"] == 30 - n_in
        assert m["pour_fraction"] == pytest.approx(n_in / 30) and n_in / 30 >= POUR_MIN_FRACTION
        assert verdict.success, verdict.checks
        assert not verdict.target_grasped       # nobody held the bottle
        # Three drops fewer in the bowl (moved to the table): short of 60 %.
        for k, b in enumerate(drops[:3]):
            xy = side + 0.03 * away + 0.015 * k * along
            p.resetBasePositionAndOrientation(b, [xy[0], xy[1], 0.0065], [0, 0, 0, 1],
                                              physicsClientId=world.client)
        verdict = judge(world)
        assert verdict.measures["particles_in_container"] == n_in - 3
        assert not verdict.success and verdict.reason == "not water in container"


# --------------------------------------------------------------------------- rings on poles


def _place(world, instance_id, xyz):
    body = world.objects[instance_id].body_id
    p.resetBasePositionAndOrientation(body, xyz, [0, 0, 0, 1], physicsClientId=world.client)
    p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=world.client)


def test_ring_judge_wants_the_ring_around_the_pole(small_config):
    with SimWorld(named_scenes()[BRICKS], seed=0, config=small_config) as world:
        board_T = world.object_pose("peg_board")
        board = world.objects["peg_board"].spec
        (x, y, _, _), = board.body_geometry().notes["poles"]
        pole = (board_T @ [x, y, 0, 1])[:3]
        free = (board_T @ [-0.06, 0, 0, 1])[:3]
        ring_h = world.objects["green_ring"].spec.height_m
        plate_top = board_T[2, 3] + board.floor_top_m
        # On the plate but off the pole: not threaded.
        _place(world, "green_ring", [free[0], free[1], plate_top + ring_h / 2 + 0.002])
        world.settle(0.5)
        verdict = judge(world)
        assert not verdict.checks["green_ring_on_peg_board"]
        assert verdict.measures["green_ring_offset_from_pole_axis_m"] > 0.05
        # Around the pole, resting on the plate, and the cube on the plate's free part.
        _place(world, "green_ring", [pole[0] + 0.004, pole[1], plate_top + ring_h / 2 + 0.002])
        _place(world, "blue_cube", [free[0], free[1], plate_top + 0.02 + 0.002])
        world.settle(1.0)
        verdict = judge(world)
        assert verdict.checks["green_ring_on_peg_board"], verdict.measures
        assert verdict.checks["blue_cube_on_peg_board"]
        assert verdict.success, verdict.checks
        assert verdict.measures["green_ring_offset_from_pole_axis_m"] < 0.01
