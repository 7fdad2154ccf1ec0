"""The long-horizon suite: drawers, a button, sorting, breakfast, pouring, a ring on a
pole (paper Table VI).

Every task's scripted oracle solves it through the Embodiment, doing nothing fails
every judge, and the judges read the fixtures' joints and each goal separately.
(``test_oracle_and_judges.py`` runs every named scene on seeds 0 and 1; these run two
more seeds with the family-specific checks.)
"""

import copy
import zlib

import numpy as np
import pybullet as p
import pytest

from unimanip.errors import SceneError
from unimanip.robots import get_robot
from unimanip.sim.episode import judge_idle_episode, run_oracle_episode
from unimanip.sim.judge import CLOSED_MAX_M, OPEN_MIN_M, judge
from unimanip.sim.objects import load_object_library, set_fixture_drive
from unimanip.sim.placement import place_objects
from unimanip.sim.scene import TaskFamily, named_scenes, parse_scene
from unimanip.sim.shapes import CABINET_HANDLE_BAR_M, CABINET_HANDLE_STANDOFF_M
from unimanip.sim.world import SimWorld

LONG_HORIZON = sorted(n for n, s in named_scenes().items() if s.suite == "long-horizon")


def test_the_suite_has_every_task():
    families = {named_scenes()[n].task.family for n in LONG_HORIZON}
    assert families == {TaskFamily.OPEN_DRAWER, TaskFamily.CLOSE_DRAWER,
                        TaskFamily.PRESS_BUTTON, TaskFamily.MULTI_PLACE, TaskFamily.POUR}
    assert {"lh04_sort_trash", "lh05_prepare_breakfast", "lh06_sort_breads",
            "lh09_pour_water", "lh10_insert_bricks"} <= set(LONG_HORIZON)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3])
@pytest.mark.parametrize("name", LONG_HORIZON)
def test_oracle_solves_every_long_horizon_task(name, seed, small_config):
    scene = named_scenes()[name]
    result = run_oracle_episode(scene, seed=seed, config=small_config)
    assert result.success, f"{result.judge.reason}; {result.failure}; {result.judge.checks}"
    assert result.judge.target_grasped
    assert not result.judge.distractors_grasped
    m = result.judge.measures
    if scene.task.family is TaskFamily.MULTI_PLACE:
        assert m["goals_met"] == m["goals_total"] == len(scene.task.goals)
    elif scene.task.family is TaskFamily.PRESS_BUTTON:
        assert m["joint_max_m"] >= m["press_needed_m"] and m["joint_m"] < 0.002  # sprang back
    elif scene.task.family is TaskFamily.POUR:
        assert m["pour_fraction"] >= m["pour_min_fraction"] and m["particles_in_vessel"] <= 3


@pytest.mark.parametrize("name", LONG_HORIZON)
def test_doing_nothing_fails_every_long_horizon_judge(name, small_config):
    verdict = judge_idle_episode(named_scenes()[name], seed=0, seconds=1.0, config=small_config)
    assert not verdict.success
    assert not verdict.target_grasped


def _set_joint(world, instance_id, q):
    obj = world.objects[instance_id]
    p.resetJointState(obj.body_id, obj.joint, q, physicsClientId=world.client)


def test_drawer_judges_read_the_drawer_joint(small_config):
    with SimWorld(named_scenes()["lh01_open_drawer"], seed=0, config=small_config) as world:
        assert world.joint_position("cabinet") == pytest.approx(0.0, abs=1e-3)
        _set_joint(world, "cabinet", OPEN_MIN_M - 0.01)
        world.settle(0.5)
        assert not judge(world).checks["drawer_open"]
        _set_joint(world, "cabinet", OPEN_MIN_M + 0.01)
        world.settle(0.5)   # the slide's friction keeps the drawer where it was left
        assert world.joint_position("cabinet") == pytest.approx(OPEN_MIN_M + 0.01, abs=1e-3)
        verdict = judge(world)
        assert verdict.success, verdict.checks
        assert not verdict.target_grasped   # nobody touched the handle
    with SimWorld(named_scenes()["lh02_close_drawer"], seed=0, config=small_config) as world:
        assert world.joint_position("cabinet") == pytest.approx(0.12, abs=1e-3)
        _set_joint(world, "cabinet", CLOSED_MAX_M / 2)
        world.settle(0.3)
        assert judge(world).success


def test_the_handle_stands_off_the_drawer_front_towards_the_robot(small_config):
    with SimWorld(named_scenes()["lh01_open_drawer"], seed=0, config=small_config) as world:
        spec = world.objects["cabinet"].spec
        link = spec.fixture().link("handle")
        lo, hi = (np.min([fp.part.aabb()[0] for fp in link.parts], axis=0),
                  np.max([fp.part.aabb()[1] for fp in link.parts], axis=0))
        assert hi[0] - lo[0] == pytest.approx(CABINET_HANDLE_STANDOFF_M + CABINET_HANDLE_BAR_M[0])
        front = world.fixture_link_pose("cabinet", "drawer")[:3, 3]
        bar_T = world.fixture_link_pose("cabinet", "handle")
        bar = (bar_T @ [lo[0] + CABINET_HANDLE_BAR_M[0] / 2, 0, 0, 1])[:3]
        assert bar[0] == pytest.approx(front[0] - 0.06, abs=1e-3)   # towards the robot (x = 0)
        assert 0.04 < bar[2] < 0.12   # reachable top-down with the fingertips off the table
        assert 0.15 < np.hypot(*bar[:2]) < 0.45
        _set_joint(world, "cabinet", 0.1)
        world.step()
        moved = (world.fixture_link_pose("cabinet", "handle") @ [lo[0] + 0.01, 0, 0, 1])[:3]
        assert moved[0] == pytest.approx(bar[0] - 0.1, abs=1e-3)


def test_button_records_its_deepest_press_and_springs_back(small_config):
    with SimWorld(named_scenes()["lh03_press_button"], seed=0, config=small_config) as world:
        btn = world.objects["button"]
        travel = btn.spec.fixture().travel_m
        _set_joint(world, "button", travel * 0.5)
        world.step()
        assert not judge(world).checks["button_pressed_fully"]
        # A firm press held for a moment (a strong motor in place of a finger), let go.
        p.setJointMotorControl2(btn.body_id, btn.joint, p.POSITION_CONTROL, targetPosition=travel,
                                force=50.0, physicsClientId=world.client)
        world.settle(0.2)
        set_fixture_drive(world.client, btn.body_id, btn.joint, btn.spec)
        world.settle(1.0)
        assert world.joint_position("button") < 0.001       # the spring pushed it back up
        assert btn.joint_max_m >= travel - 1e-4
        assert judge(world).success


def test_multi_place_judge_names_each_goal(small_config):
    scene = named_scenes()["lh06_sort_breads"]
    with SimWorld(scene, seed=0, config=small_config) as world:
        plate = world.object_pose("yellow_plate")[:3, 3]
        spec = world.objects["bread_roll"].spec
        body = world.objects["bread_roll"].body_id
        z = plate[2] + world.objects["yellow_plate"].spec.floor_top_m + spec.extents_m[2] / 2 + 0.003
        p.resetBasePositionAndOrientation(body, [plate[0], plate[1], z], [0, 0, 0, 1],
                                          physicsClientId=world.client)
        world.settle(1.0)
        verdict = judge(world)
        assert verdict.checks["bread_roll_on_yellow_plate"]
        assert not verdict.checks["loaf_on_green_plate"]
        assert verdict.measures["goals_met"] == 1 and not verdict.success


def test_fixtures_are_in_the_object_library():
    lib = load_object_library(extensions=True)
    assert "cabinet" not in load_object_library()   # the paper tables I-IV stay as they were
    assert lib["cabinet"].is_fixture and not lib["cabinet"].is_graspable
    assert lib["button"].fixture().grip_link == "cap"
    assert lib["cabinet"].fixture().grip_link == "handle"
    for name in ("plastic_bottle", "battery", "bread", "bread_roll", "loaf"):
        assert lib[name].is_graspable
    assert lib["blue_bin"].category == lib["red_bin"].category == "bin"


def _lh(name):
    return copy.deepcopy(named_scenes()[name].model_dump(mode="json", exclude_none=True))


@pytest.mark.parametrize("mutate, needle", [
    (lambda d: d["task"].update(goals=[]), "at least one goal"),
    (lambda d: d["task"]["goals"].append({"target": "kiwi", "container": "blue_bin"}), "task.goals.3.target"),
    (lambda d: d["task"]["goals"].append(dict(d["task"]["goals"][0])), "only one goal"),
])
def test_multi_place_scene_errors(mutate, needle):
    data = _lh("lh04_sort_trash")
    data["task"].pop("target")
    data["task"].pop("container")
    mutate(data)
    with pytest.raises(SceneError, match=needle):
        parse_scene(data)


def test_fixture_scene_errors():
    data = _lh("lh01_open_drawer")
    data["objects"].append({"object": "button", "xy": [0.3, 0.25]})
    data["task"]["target"] = "button"
    with pytest.raises(SceneError, match="operates a cabinet"):
        parse_scene(data)
    data = _lh("lh01_open_drawer")
    data["objects"][0]["joint_m"] = 0.5
    with pytest.raises(SceneError, match="joint_m"):
        parse_scene(data)
    data = _lh("lh01_open_drawer")
    data["task"]["container"] = "cabinet"
    with pytest.raises(SceneError, match="target only"):
        parse_scene(data)
    put = {"name": "x", "command": "put the cabinet in the bin",
           "task": {"family": "put_in", "target": "cabinet", "container": "blue_bin"},
           "objects": [{"object": "cabinet", "xy": [0.45, 0.0]}, {"object": "blue_bin", "xy": [0.3, 0.3]}]}
    with pytest.raises(SceneError, match="fixture"):
        parse_scene(put)


def test_single_target_scenes_keep_their_fields():
    s = named_scenes()["vla10_put_orange_in_green_plate"]
    assert (s.task.target, s.task.container, s.task.goals) == ("orange", "green_plate", ())
    assert [(g.target, g.relation, g.container) for g in s.task.all_goals] == [
        ("orange", "in", "green_plate")]
    trash = named_scenes()["lh04_sort_trash"]
    assert (trash.task.target, trash.task.container) == ("plastic_bottle", "blue_bin")
    assert trash.distractors == []
    assert np.isclose(named_scenes()["lh02_close_drawer"].placement_of("cabinet").joint_m, 0.12)


@pytest.mark.parametrize("name", LONG_HORIZON)
def test_every_long_horizon_scene_lays_out_on_twenty_seeds(name):
    """Placement alone (no physics): every goal's objects within reach, none overlapping."""
    scene = named_scenes()[name]
    lib = load_object_library(extensions=True)
    robot = get_robot(scene.robot)
    for seed in range(20):
        rng = np.random.default_rng([seed, zlib.crc32(scene.name.encode())])
        placed = {o.instance_id: o for o in place_objects(scene, lib, robot, rng)}
        for iid in scene.task.objects:
            r = np.hypot(placed[iid].x_m, placed[iid].y_m)
            assert robot.min_reach_m <= r <= robot.reach_m, (seed, iid)


def test_a_bent_banana_is_held_at_the_middle_of_its_centreline():
    banana = load_object_library(extensions=True)["banana"]
    geom = banana.body_geometry()
    x, y, z = geom.notes["grasp_point_m"]
    assert x == 0.0 and z == 0.0
    # Off the bounding-box centre into the bend, by half the bend (the sagitta).
    assert y == pytest.approx(banana.geometry.bend_m / 2, abs=1e-6)
    half_thick = banana.extents_m[2] / 2
    lo, hi = geom.collision_aabb()
    assert lo[1] < y - half_thick + 1e-6 and y + half_thick <= hi[1] + 1e-6
