"""f_plan end to end in the simulator: depth frame -> trajectory -> executed without contact.

The test harness (not the planner) reads the scene's ground truth to decide where the
start and goal are and what to exclude; the planner sees only the observation.
"""

from pathlib import Path

import numpy as np
import pytest

from unimanip.embodiment import TrajectoryStatus
from unimanip.geometry import top_down
from unimanip.motion.kinematics import RobotKinematics
from unimanip.motion.occupancy import ExclusionBox, build_occupancy
from unimanip.motion.planner import MotionPlanner, PlannerConfig
from unimanip.motion.trajectory import smoothstep_move
from unimanip.sim.embodiment import SimEmbodiment
from unimanip.sim.scene import load_scene
from unimanip.sim.world import SimWorld

SCENE = Path(__file__).parents[1] / "data" / "obstacle_between.yaml"


class ContactLog:
    """Every body the robot touches while it moves, fingers included (the simulator's
    own stop-on-contact lets finger pads touch objects, since grasping needs that)."""

    def __init__(self, world, allowed=("orange",)):
        import pybullet as p

        self.touched: set[str] = set()
        allowed_ids = {world.objects[i].body_id for i in allowed}

        def record(w):
            for cp in p.getContactPoints(bodyA=w.robot_id, physicsClientId=w.client):
                if cp[2] != w.robot_id and cp[2] not in allowed_ids:
                    self.touched.add(w.body_name(cp[2]))

        world.add_step_callback(record)


def _box_of(world, instance_id, margin_m=0.01):
    lo, hi = world.object_aabb(instance_id)
    return ExclusionBox.axis_aligned((lo + hi) / 2, (hi - lo) / 2 + margin_m, label=instance_id)


@pytest.fixture
def setup(small_config):
    with SimWorld(load_scene(SCENE), seed=0, config=small_config) as world:
        body = SimEmbodiment(world)
        spec = body.spec
        kin = RobotKinematics(spec)
        body.follow_joint_trajectory(smoothstep_move(world.arm_q(), spec.observe_q,
                                                     spec.velocity_limits))
        obs = body.observe()
        # Start low over the orange, as just after a grasp and a short lift.
        orange = world.object_pose("orange")[:3, 3]
        start_T = top_down((orange[0], orange[1], 0.05), 0.0)
        q_start = kin.solve_ik_multi(start_T, spec.observe_q, n_seeds=8).q
        res = body.follow_joint_trajectory(smoothstep_move(world.arm_q(), q_start,
                                                           spec.velocity_limits, 0.3))
        assert res.status is TrajectoryStatus.REACHED, res.message
        plate = world.object_pose("blue_plate")[:3, 3]
        goal_T = top_down((plate[0], plate[1], 0.05), 0.0)
        yield world, body, kin, obs, goal_T


def _distance_to_box(points, lo, hi):
    return np.linalg.norm(np.maximum(0.0, np.maximum(lo - points, points - hi)), axis=1)


def test_planned_carry_passes_the_cube_without_touching_anything(setup):
    world, body, kin, obs, goal_T = setup
    planner = MotionPlanner(kin)
    occ = build_occupancy(obs.depth, obs.intrinsics.K, obs.base_T_camera,
                          planner.config.occupancy,
                          exclude_boxes=[_box_of(world, "orange"), _box_of(world, "blue_plate"),
                                         planner.gripper_box(obs.joint_positions)])
    motion = planner.plan(world.arm_q(), goal_T, occ)
    # Ground truth: the tcp path keeps its distance from the cube (r_safe less the
    # conservative margins of a single noisy view and 1 cm voxels).
    lo, hi = world.object_aabb("green_cube")
    from unimanip.motion.smoothing import resample_path
    assert _distance_to_box(resample_path(motion.path_m, 0.005), lo, hi).min() > 0.03
    contacts = ContactLog(world)
    res = body.follow_joint_trajectory(motion.trajectory, stop_on_contact=True)
    assert res.status is TrajectoryStatus.REACHED, res.message
    assert contacts.touched == set()
    reached = body.observe().base_T_tcp
    assert np.linalg.norm(reached[:3, 3] - goal_T[:3, 3]) < 0.01


def test_the_straight_line_of_v1_hits_the_cube(setup):
    """The control: without collision-free planning the same carry collides."""
    world, body, kin, obs, goal_T = setup
    planner = MotionPlanner(kin, PlannerConfig(collision_free=False))
    motion = planner.plan(world.arm_q(), goal_T)
    cube_before = world.object_pose("green_cube")[:3, 3]
    contacts = ContactLog(world)
    body.follow_joint_trajectory(motion.trajectory, stop_on_contact=True)
    assert "green_cube" in contacts.touched
    assert np.linalg.norm(world.object_pose("green_cube")[:3, 3] - cube_before) > 0.01


def test_plan_from_observation_is_the_whole_call(setup):
    world, body, kin, obs, goal_T = setup
    planner = MotionPlanner(kin)
    # From the observation pose, with the frame taken there (the fixture's ``obs``).
    body.follow_joint_trajectory(smoothstep_move(world.arm_q(), obs.joint_positions,
                                                 body.spec.velocity_limits, 0.3))
    motion = planner.plan_from_observation(
        obs, goal_T, exclude_boxes=[_box_of(world, "orange"),
                                               _box_of(world, "blue_plate")])
    for stage in ("occupancy", "esdf", "search", "smoothing", "ik", "timing", "check", "total"):
        assert stage in motion.timings_ms
    assert motion.min_clearance_m >= planner.config.check_clearance_m
    contacts = ContactLog(world)
    res = body.follow_joint_trajectory(motion.trajectory, stop_on_contact=True)
    assert res.status is TrajectoryStatus.REACHED, res.message
    assert contacts.touched == set()


def test_the_map_holds_nothing_taller_than_the_tallest_object(setup):
    """No phantom pillars: finger-edge speckles and flying pixels would each become a
    column of occupied voxels down to the table after the gravity fill."""
    world, body, kin, obs, goal_T = setup
    planner = MotionPlanner(kin)
    occ = build_occupancy(obs.depth, obs.intrinsics.K, obs.base_T_camera,
                          planner.config.occupancy,
                          exclude_boxes=[planner.gripper_box(obs.joint_positions)])
    tallest = max(world.object_aabb(i)[1][2] for i in world.objects)
    seen = occ.occupied & ~occ.unknown  # unknown space below the ceiling is occupied by policy
    z = occ.grid.centre_of(np.argwhere(seen))[:, 2]
    assert z.max() <= tallest + 0.02
