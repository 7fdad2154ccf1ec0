"""Relaxed IK: strict first, then the x5 / x2 ladder up to the safety budget."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from unimanip.errors import ConfigError, KinematicsError
from unimanip.geometry import rotation_angle, top_down
from unimanip.motion.ik import IKResult, RelaxedIK, RelaxedIKConfig, normalise_target
from unimanip.motion.kinematics import IKSolution, RobotKinematics
from unimanip.motion.orientation import QuaternionError
from unimanip.robots import ROBOTS, get_robot


@pytest.fixture(scope="module", params=ROBOTS.names())
def kin(request) -> RobotKinematics:
    return RobotKinematics(get_robot(request.param))


@pytest.fixture(scope="module")
def ik(kin) -> RelaxedIK:
    return RelaxedIK(kin)


def _true_errors(kin: RobotKinematics, q: np.ndarray, target: np.ndarray) -> tuple[float, float]:
    T = kin.fk(q)
    return (float(np.linalg.norm(T[:3, 3] - target[:3, 3])),
            rotation_angle(T[:3, :3], target[:3, :3]))


@pytest.fixture(scope="module")
def marginal(kin) -> tuple[np.ndarray, np.ndarray]:
    """(q_stretched, target): the arm fully stretched outwards, target 3 cm beyond its tcp.

    A position-dominated solve towards a point 1.5 m away stretches the arm as far as it
    goes in that direction; moving its tcp pose 0.03 m further along the same direction
    gives a pose whose best reachable position error is 0.03 m: above the strict 0.01 m,
    within the first relaxation's 0.05 m.
    """
    home = np.asarray(kin.spec.home_q)
    far = kin.fk(home)
    far[:3, 3] = (1.5, 0.0, 0.3)
    q = kin.solve_ik(far, home, weights=(1.0, 1e-4), max_iters=300).q
    T = kin.fk(q)
    d = far[:3, 3] - T[:3, 3]
    target = T.copy()
    target[:3, 3] += 0.03 * d / np.linalg.norm(d)
    return q, target


# --- configuration ----------------------------------------------------------------------

def test_default_ladder_is_strict_then_one_relaxation_within_the_budget():
    cfg = RelaxedIKConfig()
    assert (cfg.strict_pos_m, cfg.strict_rot_rad, cfg.pos_factor, cfg.rot_factor) == \
        (0.01, 0.02, 5.0, 2.0)
    # L2 would be (0.25 m, 0.08 rad): beyond the 0.05 m position budget.
    np.testing.assert_allclose(cfg.levels(), [(0.01, 0.02), (0.05, 0.04)])
    assert RelaxedIKConfig(strict_only=True).levels() == [(0.01, 0.02)]
    wide = RelaxedIKConfig(budget_pos_m=0.25, budget_rot_rad=0.08)
    np.testing.assert_allclose(wide.levels(), [(0.01, 0.02), (0.05, 0.04), (0.25, 0.08)])
    assert len(RelaxedIKConfig(budget_pos_m=0.25, budget_rot_rad=0.08, max_rounds=1).levels()) == 2


@pytest.mark.parametrize("bad", [dict(strict_pos_m=0.0), dict(pos_factor=0.5),
                                 dict(budget_pos_m=0.001), dict(n_seeds=0),
                                 dict(lambda_r=-1.0), dict(max_rounds=-1)])
def test_bad_config_raises(bad):
    with pytest.raises(ConfigError):
        RelaxedIKConfig(**bad)


# --- solving ----------------------------------------------------------------------------

def test_easy_target_is_solved_strictly_from_the_warm_start(kin, ik):
    home = np.asarray(kin.spec.home_q)
    target = kin.fk(home)
    target[:3, 3] += (0.02, -0.01, 0.015)
    r = ik.solve(target, home)
    assert isinstance(r, IKResult)
    assert r.success and r.level == 0 and not r.relaxed and r.reason == ""
    assert r.seeds_tried == 1 and (r.tol_pos_m, r.tol_rot_rad) == (0.01, 0.02)
    e_p, e_r = _true_errors(kin, r.q, target)
    assert e_p == pytest.approx(r.pos_err_m, abs=1e-9)
    assert e_r == pytest.approx(r.rot_err_rad, abs=1e-6)
    assert e_p < 1e-4 and e_r < 1e-3
    assert kin.spec.within_limits(r.q, tol=0.0)
    assert r.time_ms > 0


def test_marginal_target_is_accepted_at_a_relaxed_level(kin, ik, marginal):
    q_stretched, target = marginal
    r = ik.solve(target, q_stretched)
    assert r.success and r.level is not None and r.level >= 1 and r.relaxed
    assert r.seeds_tried == ik.config.n_seeds  # every start was tried strictly first
    assert (r.tol_pos_m, r.tol_rot_rad) == pytest.approx(ik.levels[r.level])
    e_p, e_r = _true_errors(kin, r.q, target)
    assert e_p <= r.tol_pos_m and e_r <= r.tol_rot_rad
    assert e_p == pytest.approx(r.pos_err_m, abs=1e-9)
    assert e_p > ik.config.strict_pos_m  # genuinely beyond strict
    assert kin.spec.within_limits(r.q, tol=0.0)


def test_strict_only_fails_on_the_marginal_target(kin, marginal):
    q_stretched, target = marginal
    r = RelaxedIK(kin, RelaxedIKConfig(strict_only=True)).solve(target, q_stretched)
    assert not r.success and r.level is None
    assert "strict" in r.reason and "0.03" in r.reason
    assert r.pos_err_m == pytest.approx(0.03, abs=2e-3)  # best effort: as close as it gets
    assert kin.spec.within_limits(r.q, tol=0.0)


def test_far_target_fails_beyond_the_budget(kin, ik):
    r = ik.solve(top_down((2.0, 0.0, 0.1)), kin.spec.home_q)
    assert not r.success and r.level is None and r.pos_err_m > 1.0
    assert (r.tol_pos_m, r.tol_rot_rad) == pytest.approx(ik.levels[-1])
    assert "2 tolerance levels" in r.reason
    assert kin.spec.within_limits(r.q, tol=0.0)


def test_joint_limits_are_never_violated(kin, ik):
    rng = np.random.default_rng(7)
    home = np.asarray(kin.spec.home_q)
    for i in range(200):
        q = rng.uniform(kin.lower, kin.upper)
        target = kin.fk(q)
        if i % 4 == 0:  # some unreachable or marginal ones as well
            target[:3, 3] += rng.normal(0.0, 0.3, 3)
        start = home if i % 2 else np.clip(q + rng.normal(0, 0.3, 6), kin.lower, kin.upper)
        r = ik.solve(target, start)
        assert np.all(r.q >= kin.lower) and np.all(r.q <= kin.upper), (i, r.q)
        if r.success:
            e_p, e_r = _true_errors(kin, r.q, target)
            assert e_p <= r.tol_pos_m and e_r <= r.tol_rot_rad


def test_start_outside_limits_is_clipped(kin, ik):
    home = np.asarray(kin.spec.home_q)
    r = ik.solve(kin.fk(home), kin.upper + 0.5)
    assert np.all(r.q >= kin.lower) and np.all(r.q <= kin.upper)


def test_warm_started_median_is_under_a_millisecond(kin, ik):
    rng = np.random.default_rng(5)
    times = []
    for _ in range(60):
        q = rng.uniform(kin.lower, kin.upper)
        start = np.clip(q + rng.normal(0.0, 0.05, 6), kin.lower, kin.upper)
        r = ik.solve(kin.fk(q), start)
        assert r.success and r.level == 0
        times.append(r.time_ms)
    assert float(np.median(times)) <= 1.0  # measured ~0.12 ms


def test_solve_is_deterministic(kin, ik):
    target = top_down((0.3, 0.1, 0.05), 0.4)
    a = ik.solve(target, kin.spec.observe_q)
    b = ik.solve(target, kin.spec.observe_q)
    np.testing.assert_array_equal(a.q, b.q)
    assert (a.level, a.seeds_tried) == (b.level, b.seeds_tried)


# --- the order of work (scripted kinematics) ----------------------------------------------

@dataclass
class _ScriptedKinematics:
    """Stands in for RobotKinematics: each solve_ik returns the next scripted (e_p, e_r)."""

    errors: list[tuple[float, float]]
    dof: int = 6

    def __post_init__(self):
        self.lower, self.upper = -np.ones(6), np.ones(6)
        self.starts: list[np.ndarray] = []

    def solve_ik(self, target, q_seed, frame=None, pos_tol_m=0.01, rot_tol_rad=0.02,
                 max_iters=100, weights=(1.0, 1.0)):
        e_p, e_r = self.errors[len(self.starts)]
        self.starts.append(np.asarray(q_seed))
        return IKSolution(np.full(6, 0.1 * len(self.starts)),
                          e_p <= pos_tol_m and e_r <= rot_tol_rad, e_p, e_r, 3)


def test_other_seeds_are_tried_strictly_before_relaxing():
    # The warm start would pass the first relaxation, but the second start is strict.
    kin = _ScriptedKinematics([(0.03, 0.0), (0.005, 0.001), (0.0, 0.0)])
    r = RelaxedIK(kin, RelaxedIKConfig(n_seeds=3)).solve(np.eye(4), np.zeros(6))
    assert r.success and r.level == 0 and r.seeds_tried == 2 and r.iterations == 6
    np.testing.assert_array_equal(kin.starts[0], np.zeros(6))  # the current state first


def test_relaxed_level_prefers_the_start_nearest_the_current_state():
    kin = _ScriptedKinematics([(0.04, 0.01), (0.02, 0.001), (0.3, 0.3)])
    r = RelaxedIK(kin, RelaxedIKConfig(n_seeds=3, n_perturbed=1)).solve(np.eye(4), np.zeros(6))
    assert r.success and r.level == 1 and r.seeds_tried == 3
    assert r.pos_err_m == 0.04  # the warm start's answer, not the smaller-error second one
    # Start 2 is a small perturbation of the current state, start 3 uniform in limits.
    assert np.abs(kin.starts[1]).max() < 1.0


def test_failure_reports_the_best_effort():
    kin = _ScriptedKinematics([(0.3, 0.5), (0.08, 0.01), (0.2, 0.0)])
    r = RelaxedIK(kin, RelaxedIKConfig(n_seeds=3)).solve(np.eye(4), np.zeros(6))
    assert not r.success and r.level is None and r.pos_err_m == 0.08
    assert "0.0800 m" in r.reason and "0.05 m" in r.reason


# --- malformed input ----------------------------------------------------------------------

def test_nan_rotation_raises_a_quaternion_error(kin, ik):
    T = kin.fk(kin.spec.home_q)
    T[1, 1] = np.nan
    with pytest.raises(QuaternionError, match="NaN"):
        ik.solve(T, kin.spec.home_q)


def test_nan_position_and_bad_shapes_raise(kin, ik):
    T = kin.fk(kin.spec.home_q)
    T[2, 3] = np.nan
    with pytest.raises(KinematicsError, match="position contains NaN"):
        ik.solve(T, kin.spec.home_q)
    with pytest.raises(KinematicsError, match="4x4"):
        ik.solve(np.eye(3), kin.spec.home_q)
    with pytest.raises(KinematicsError, match="finite angles"):
        ik.solve(kin.fk(kin.spec.home_q), np.full(6, np.nan))
    with pytest.raises(KinematicsError, match="finite angles"):
        ik.solve(kin.fk(kin.spec.home_q), np.zeros(5))


def test_non_unit_quaternion_target_is_normalised(kin, ik):
    home = np.asarray(kin.spec.home_q)
    T = kin.fk(home)
    scaled = T.copy()
    scaled[:3, :3] *= 1.1 ** 2  # the matrix of a quaternion of norm 1.1
    np.testing.assert_allclose(normalise_target(scaled), T, atol=1e-12)
    r = ik.solve(scaled, home)
    assert r.success and r.level == 0 and r.rot_err_rad < 1e-3


@pytest.mark.parametrize("block, match", [
    (np.diag([2.0, 1.0, 1.0]), "not a \\(scaled\\) rotation"),
    (np.diag([-1.0, 1.0, 1.0]), "reflection"),
    (np.zeros((3, 3)), "singular"),
])
def test_non_rotation_targets_are_rejected(kin, ik, block, match):
    T = np.eye(4)
    T[:3, :3] = block
    T[:3, 3] = (0.3, 0.0, 0.2)
    with pytest.raises(QuaternionError, match=match):
        ik.solve(T, kin.spec.home_q)


# --- paths ------------------------------------------------------------------------------

def test_solve_path_warm_starts_and_stops_at_the_failing_waypoint(kin, ik):
    home = np.asarray(kin.spec.home_q)
    T0 = kin.fk(home)
    poses = []
    for k in range(4):
        T = T0.copy()
        T[:3, 3] += (0.01 * k, 0.0, -0.01 * k)
        poses.append(T)
    poses.append(top_down((2.0, 0.0, 0.1)))  # waypoint 4 is out of reach
    poses.append(T0)                          # never attempted
    results = ik.solve_path(np.stack(poses), home)
    assert len(results) == 5
    assert all(r.success and r.level == 0 and r.seeds_tried == 1 for r in results[:4])
    assert [r.waypoint for r in results] == [0, 1, 2, 3, 4]
    last = results[-1]
    assert not last.success and last.waypoint == 4 and last.reason.startswith("waypoint 4 of 6")
    # Joint-space continuity: neighbouring waypoints 1-1.4 cm apart, small joint steps.
    qs = np.stack([r.q for r in results[:4]])
    assert np.abs(np.diff(qs, axis=0)).max() < 0.2


def test_solve_path_accepts_7d_waypoints(kin, ik):
    from unimanip.motion.orientation import waypoints_7d

    home = np.asarray(kin.spec.home_q)
    start = kin.fk(home)
    goal = start.copy()
    goal[:3, 3] += (0.04, 0.02, -0.03)
    goal[:3, :3] = goal[:3, :3] @ np.array([[math.cos(0.3), -math.sin(0.3), 0],
                                            [math.sin(0.3), math.cos(0.3), 0], [0, 0, 1]])
    pts = np.linspace(start[:3, 3], goal[:3, 3], 8)
    results = ik.solve_path(waypoints_7d(pts, start, goal), home)
    assert len(results) == 8 and all(r.success and r.level == 0 for r in results)
    e_p, e_r = _true_errors(kin, results[-1].q, goal)
    assert e_p < 1e-3 and e_r < 1e-2


def test_solve_path_rejects_a_malformed_waypoint_before_solving(kin, ik):
    poses = np.tile(kin.fk(kin.spec.home_q), (3, 1, 1))
    poses[2, 0, 0] = np.nan
    with pytest.raises(QuaternionError, match="waypoint 2"):
        ik.solve_path(poses, kin.spec.home_q)
    with pytest.raises(KinematicsError, match=r"\(M, 4, 4\)"):
        ik.solve_path(np.zeros((3, 5)), kin.spec.home_q)
