"""f_plan on synthetic occupancy: clearance, limits, the V1 switch, and its refusals."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from unimanip.errors import (GoalBlockedError, OutsideWorkspaceError, PlanningError,
                             StartBlockedError, UnreachableError)
from unimanip.geometry import top_down
from unimanip.motion.esdf import compute_esdf, esdf_at
from unimanip.motion.kinematics import RobotKinematics
from unimanip.motion.occupancy import OccupancyConfig, build_occupancy, occupancy_from_points
from unimanip.motion.planner import MotionPlanner, PlannerConfig
from unimanip.motion.smoothing import resample_path
from unimanip.motion.trajectory import joint_accelerations, time_parameterise
from unimanip.robots import get_robot

SPEC = get_robot("a1")
KIN = RobotKinematics(SPEC)


def _table_and_wall(wall_height_m=0.15):
    """A table at z = 0 and a wall across y = 0 between x = 0.25 and 0.45 (points, metres)."""
    xs, ys = np.meshgrid(np.arange(0.05, 0.65, 0.005), np.arange(-0.45, 0.45, 0.005), indexing="ij")
    table = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, -0.005)])
    wx, wz = np.meshgrid(np.arange(0.25, 0.45, 0.005), np.arange(0.0, wall_height_m, 0.005),
                         indexing="ij")
    wall = np.column_stack([wx.ravel(), np.zeros(wx.size), wz.ravel()])
    return np.vstack([table, wall])


@pytest.fixture(scope="module")
def wall_map():
    return occupancy_from_points(_table_and_wall())


@pytest.fixture(scope="module")
def start_q():
    return KIN.solve_ik_multi(top_down((0.35, 0.15, 0.08), 0.0), SPEC.observe_q).q


def test_path_crosses_the_wall_with_clearance_and_reaches_the_goal(wall_map, start_q):
    planner = MotionPlanner(KIN)
    goal = top_down((0.35, -0.15, 0.08), 0.3)
    motion = planner.plan(start_q, goal, wall_map)
    phi = compute_esdf(wall_map)
    # The searched part keeps r_safe (less the voxel half-diagonal the discretisation
    # allows); the escape and dock are not needed here (both ends are clear).
    dense = resample_path(motion.path_m, 0.002)
    clearance = esdf_at(phi, wall_map.grid, dense)
    assert clearance.min() >= planner.config.r_safe_m - math.sqrt(3) / 2 * 0.01
    assert motion.path_m[:, 2].max() > 0.15 + 0.04  # over the wall
    T = KIN.fk(motion.trajectory.positions[-1])
    assert np.linalg.norm(T[:3, 3] - goal[:3, 3]) <= motion.ik[-1].tol_pos_m
    assert motion.escape_m == 0.0 and motion.dock_m == 0.0


def test_trajectory_respects_joint_velocity_and_acceleration_limits(wall_map, start_q):
    cfg = PlannerConfig()
    motion = MotionPlanner(KIN, cfg).plan(start_q, top_down((0.35, -0.15, 0.08), 0.0), wall_map)
    traj = motion.trajectory
    traj.validate(SPEC, velocity_margin=1.0)
    v = np.abs(np.diff(traj.positions, axis=0)) / np.diff(traj.times_s)[:, None]
    assert np.all(v <= np.asarray(SPEC.velocity_limits) * cfg.speed_scale + 1e-9)
    a = np.abs(joint_accelerations(traj))
    assert np.all(a <= cfg.acceleration_limit_radps2 * cfg.speed_scale * (1 + 1e-6))
    np.testing.assert_allclose(traj.positions[0], start_q)
    for q in traj.positions:
        assert SPEC.within_limits(q)


def test_goal_near_the_table_is_reached_by_a_straight_dock(wall_map, start_q):
    """A grasp pose 2 cm above the table fails r_safe; the dock comes in along the axis."""
    planner = MotionPlanner(KIN)
    goal = top_down((0.35, -0.15, 0.02), 0.0)
    motion = planner.plan(start_q, goal, wall_map)
    assert motion.dock_m > 0.02
    last = motion.waypoints[-3:, :2]
    np.testing.assert_allclose(last, np.tile(goal[:2, 3], (3, 1)), atol=1e-9)  # vertical


def test_straight_line_mode_ignores_the_occupancy(start_q):
    motion = MotionPlanner(KIN, PlannerConfig(collision_free=False)).plan(
        start_q, top_down((0.35, -0.15, 0.08), 0.0))
    assert motion.collision_free is False and motion.search is None
    # Every waypoint lies on the straight segment (z constant, x constant here).
    np.testing.assert_allclose(motion.waypoints[:, 2], 0.08, atol=1e-9)


def _stretched_and_marginal():
    """The arm stretched fully outwards, and a pose 3 cm beyond its tcp (see test_ik.py)."""
    home = np.asarray(SPEC.home_q)
    far = KIN.fk(home)
    far[:3, 3] = (1.5, 0.0, 0.3)
    q = KIN.solve_ik(far, home, weights=(1.0, 1e-4), max_iters=300).q
    T = KIN.fk(q)
    out = T[:3, 3] / np.linalg.norm(T[:3, 3])
    target = T.copy()
    target[:3, 3] += 0.03 * out
    return q, target


def test_strict_only_ik_refuses_what_relaxed_ik_accepts():
    from unimanip.motion.ik import RelaxedIKConfig

    q, target = _stretched_and_marginal()
    relaxed = MotionPlanner(KIN, PlannerConfig(collision_free=False))
    strict = MotionPlanner(KIN, PlannerConfig(collision_free=False,
                                              ik=RelaxedIKConfig(strict_only=True)))
    assert relaxed.plan(q, target).ik[-1].level >= 1
    with pytest.raises(UnreachableError, match="cannot reach the goal"):
        strict.plan(q, target)


# --- refusals ------------------------------------------------------------------------


def test_goal_inside_the_wall_is_blocked(wall_map, start_q):
    with pytest.raises(GoalBlockedError, match="goal pose is blocked"):
        MotionPlanner(KIN).plan(start_q, top_down((0.35, 0.0, 0.08), 0.0), wall_map)


def test_start_inside_an_obstacle_is_blocked(start_q):
    # An obstacle around the start tcp (0.35, 0.15, 0.08) up to well above it.
    g = np.mgrid[0.30:0.40:0.005, 0.10:0.20:0.005, 0.0:0.45:0.005].reshape(3, -1).T
    occ = occupancy_from_points(g)
    with pytest.raises(StartBlockedError, match="start pose is blocked"):
        MotionPlanner(KIN).plan(start_q, top_down((0.35, -0.15, 0.08), 0.0), occ)


def test_goal_outside_the_workspace_is_refused(wall_map, start_q):
    with pytest.raises(OutsideWorkspaceError, match="outside the planning workspace"):
        MotionPlanner(KIN).plan(start_q, top_down((0.90, 0.0, 0.10), 0.0), wall_map)


def test_unreachable_goal_inside_the_workspace_is_refused(wall_map, start_q):
    # 0.74 m out: inside the mapped box, beyond the arm's reach (and its relaxed budget).
    with pytest.raises(UnreachableError, match="cannot reach the goal"):
        MotionPlanner(KIN).plan(start_q, top_down((0.62, 0.40, 0.10), 0.0), wall_map)


@pytest.mark.parametrize("bad, match", [
    (np.full((4, 4), np.nan), "finite 4x4"),
    (np.eye(3), "finite 4x4"),
    (np.diag([2.0, 1.0, 1.0, 1.0]), "not a rotation"),
    (np.diag([1.0, 1.0, -1.0, 1.0]), "not a rotation"),
])
def test_malformed_goal_is_a_typed_error(wall_map, start_q, bad, match):
    with pytest.raises(PlanningError, match=match):
        MotionPlanner(KIN).plan(start_q, bad, wall_map)


def test_nan_start_joints_are_refused(wall_map):
    with pytest.raises(PlanningError, match="finite angles"):
        MotionPlanner(KIN).plan([np.nan] * 6, top_down((0.35, -0.15, 0.08), 0.0), wall_map)


def test_collision_free_planning_without_a_map_says_how_to_get_one(start_q):
    with pytest.raises(PlanningError, match="needs an occupancy map"):
        MotionPlanner(KIN).plan(start_q, top_down((0.35, -0.15, 0.08), 0.0))


def test_an_empty_depth_frame_is_a_typed_error():
    K = np.array([[150.0, 0, 80], [0, 150.0, 60], [0, 0, 1]])
    with pytest.raises(PlanningError, match="no valid pixels"):
        build_occupancy(np.zeros((120, 160), np.float32), K, np.eye(4), OccupancyConfig())


# --- time parameterisation -----------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 25), st.floats(0.1, 1.0), st.integers(0, 10_000))
def test_time_parameterise_keeps_both_limits(n, scale, seed):
    rng = np.random.default_rng(seed)
    path = np.cumsum(rng.normal(0.0, 0.1, (n, 6)), axis=0)
    vmax = rng.uniform(0.5, 3.0, 6)
    amax = rng.uniform(1.0, 8.0, 6)
    traj = time_parameterise(path, vmax, amax, scale)
    assert traj.times_s[0] == 0.0 and np.all(np.diff(traj.times_s) > 0)
    v = np.abs(np.diff(traj.positions, axis=0)) / np.diff(traj.times_s)[:, None]
    assert np.all(v <= vmax * scale * (1 + 1e-9))
    assert np.all(np.abs(joint_accelerations(traj)) <= amax * scale * (1 + 1e-5))
    np.testing.assert_allclose(traj.positions[[0, -1]], path[[0, -1]])


def test_time_parameterise_drops_repeated_points():
    traj = time_parameterise([[0.0] * 6, [0.0] * 6, [0.1] * 6], [1.0] * 6, [2.0] * 6)
    assert len(traj.times_s) == 2


def test_a_start_above_the_transit_ceiling_comes_straight_down_to_it(wall_map):
    cfg = PlannerConfig(transit_ceiling_m=0.25)
    q_high = np.asarray(SPEC.observe_q)  # tcp 0.36 m above the table
    motion = MotionPlanner(KIN, cfg).plan(q_high, top_down((0.35, -0.15, 0.08), 0.0), wall_map)
    p = motion.path_m
    assert p[0, 2] > 0.30
    np.testing.assert_allclose(p[1, :2], p[0, :2], atol=1e-9)  # vertical first segment
    assert p[1, 2] <= 0.25
    assert p[1:, 2].max() <= 0.25 + 1e-9  # the rest stays below the ceiling


def test_unsupported_depth_pixels_are_dropped():
    from unimanip.motion.occupancy import unsupported_pixels

    d = np.full((20, 20), 0.45, np.float32)
    d[10:, :] = 0.12           # a near surface (finger) below a far one (table)
    d[10, 7] = 0.2             # a flying pixel at the edge
    d[3, 3] = 0.30             # a speckle on the table
    bad = unsupported_pixels(d, d > 0, tol_m=0.01)
    assert bad[10, 7] and bad[3, 3]
    assert bad.sum() == 2      # both surfaces, edges included, are kept


def test_collision_points_span_the_urdf_collision_shapes():
    cam = KIN.collision_points("wrist_camera_link")
    assert len(cam) == 9   # the housing's centre and corners (a 2.5 x 9 x 2.5 cm box)
    np.testing.assert_allclose(cam.min(axis=0), [-0.0125, -0.045, -0.0125])
    np.testing.assert_allclose(cam.max(axis=0), [0.0125, 0.045, 0.0125])
    base = KIN.collision_points("gripper_base")
    assert np.hypot(base[:, 0], base[:, 1]).max() >= 0.032 - 1e-9   # the flange's rim
    assert KIN.collision_points("no_such_link").shape == (0, 3)


def test_the_final_check_sees_a_post_beside_the_camera_housing(start_q):
    # A thin post at a corner of the camera housing, 4.7 cm from its origin: the origin
    # keeps the check clearance, the housing runs into the post.
    planner = MotionPlanner(KIN)
    cam_T = KIN.frame_pose(start_q, "wrist_camera_link")
    corner = cam_T[:3, :3] @ [0.0125, 0.045, 0.0125] + cam_T[:3, 3]
    post_xy = corner[:2]
    zs = np.arange(0.0, 0.45, 0.005)
    pts = np.column_stack([np.full(zs.size, post_xy[0]), np.full(zs.size, post_xy[1]), zs])
    occ = occupancy_from_points(pts)
    phi = compute_esdf(occ)
    origin_clear = esdf_at(phi, occ.grid, cam_T[None, :3, 3])[0]
    assert origin_clear > planner.config.check_clearance_m
    traj = time_parameterise(np.vstack([start_q, start_q + 1e-3]), planner._vmax, planner._amax, 0.5)
    with pytest.raises(PlanningError, match="wrist_camera_link"):
        planner._check(traj, phi, occ.grid)


def _post_map(x=0.35, y=0.0, r=0.02, height=0.23):
    """A table and a post of radius ``r`` at (x, y), too tall to pass over below the
    transit ceiling with r_safe, lower than the gripper body at the transit height."""
    xs, ys = np.meshgrid(np.arange(0.05, 0.65, 0.005), np.arange(-0.45, 0.45, 0.005), indexing="ij")
    table = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, -0.005)])
    a, z = np.meshgrid(np.linspace(0, 2 * math.pi, 24, endpoint=False), np.arange(0, height, 0.005))
    post = np.column_stack([x + r * np.cos(a.ravel()), y + r * np.sin(a.ravel()), z.ravel()])
    return occupancy_from_points(np.vstack([table, post]))


def _held_clearance_along(motion, held_local, phi, grid):
    """Least Φ over a held object's points (tcp frame) along the planned waypoints."""
    from scipy.spatial.transform import Rotation

    worst = math.inf
    for wp in resample_path(motion.path_m, 0.005):
        i = np.argmin(np.linalg.norm(motion.waypoints[:, :3] - wp, axis=1))
        R = Rotation.from_quat(motion.waypoints[i, 3:]).as_matrix()
        pts = held_local @ R.T + wp
        worst = min(worst, float(esdf_at(phi, grid, pts, fill_value=math.inf).min()))
    return worst


def test_a_carry_keeps_the_held_object_clear_of_a_post_not_only_the_tcp():
    from unimanip.motion.held import box_sample_points, carry_phi, headings_between

    occ = _post_map()
    phi = compute_esdf(occ)
    planner = MotionPlanner(KIN)
    start_T = top_down((0.35, 0.16, 0.2), 0.0)
    goal = top_down((0.35, -0.16, 0.2), 0.0)
    q0 = KIN.solve_ik_multi(start_T, SPEC.observe_q).q
    start_T = KIN.fk(q0)
    # A 14 cm object held across its middle, long axis along the tcp's x, hanging 2 cm.
    obj_T = start_T.copy()
    obj_T[:3, 3] -= [0.0, 0.0, 0.02]
    held_world = box_sample_points(obj_T, (0.14, 0.04, 0.04))
    held_local = (held_world - start_T[:3, 3]) @ start_T[:3, :3]
    bare = planner.plan(q0, goal, occ)
    assert _held_clearance_along(bare, held_local, phi, occ.grid) < 0.01   # its end grazes
    carried = carry_phi(phi, occ.grid, held_world - start_T[:3, 3],
                        headings_between(0.0, 0.0), planner.config.r_safe_m,
                        planner.config.held_clearance_m)
    around = planner.plan(q0, goal, occ, phi_m=carried)
    voxel_slack = math.sqrt(3) * 0.01
    assert _held_clearance_along(around, held_local, phi, occ.grid) >= \
        planner.config.held_clearance_m - voxel_slack
