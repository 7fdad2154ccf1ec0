"""RobotKinematics: FK, Jacobian and damped-least-squares IK, over every registered robot."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from unimanip.errors import KinematicsError
from unimanip.geometry import rotation_angle, top_down
from unimanip.motion.kinematics import IKSolution, RobotKinematics
from unimanip.robots import ROBOTS, get_robot


@pytest.fixture(scope="module", params=ROBOTS.names())
def kin(request) -> RobotKinematics:
    return RobotKinematics(get_robot(request.param))


def _random_q(kin: RobotKinematics, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(kin.lower, kin.upper)


def _errors(kin: RobotKinematics, q: np.ndarray, target: np.ndarray) -> tuple[float, float]:
    T = kin.fk(q)
    return (float(np.linalg.norm(T[:3, 3] - target[:3, 3])),
            rotation_angle(T[:3, :3], target[:3, :3]))


def test_model_is_reduced_to_the_arm(kin: RobotKinematics):
    assert kin.dof == kin.spec.dof == 6
    assert kin.model.nq == kin.model.nv == 6


def test_fk_is_the_tcp_pose(kin: RobotKinematics):
    q = np.asarray(kin.spec.home_q)
    np.testing.assert_array_equal(kin.fk(q), kin.frame_pose(q))
    np.testing.assert_array_equal(kin.fk(q), kin.frame_pose(q, kin.spec.tcp_frame))
    T = kin.fk(q)
    assert T.shape == (4, 4)
    np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-12)


def test_base_frame_is_the_identity(kin: RobotKinematics):
    np.testing.assert_allclose(kin.frame_pose(kin.spec.home_q, kin.spec.base_link), np.eye(4))


@pytest.mark.parametrize("frame", ["tcp", "wrist_camera_optical", "link6"])
def test_jacobian_matches_finite_differences(kin: RobotKinematics, frame: str):
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(10):
        q = _random_q(kin, rng)
        J = kin.jacobian(q, frame)
        assert J.shape == (6, kin.dof)
        J_fd = np.zeros_like(J)
        for i in range(kin.dof):
            dq = np.zeros(kin.dof)
            dq[i] = h
            Tp, Tm = kin.frame_pose(q + dq, frame), kin.frame_pose(q - dq, frame)
            J_fd[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            J_fd[3:, i] = pin.log3(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)  # base-frame axes
        np.testing.assert_allclose(J, J_fd, atol=1e-6)


def test_ik_solves_random_reachable_targets(kin: RobotKinematics):
    # Targets from uniformly random q are harder than task poses (folded arms, joints at
    # limits). Measured on 1000 such targets with the default 8 starts: A1 99.2 %,
    # RM65 99.9 %.
    rng = np.random.default_rng(11)
    home = np.asarray(kin.spec.home_q)
    solved = 0
    for i in range(100):
        target = kin.fk(_random_q(kin, rng))
        sol = kin.solve_ik_multi(target, home, rng=i)
        assert isinstance(sol, IKSolution) and sol.q.shape == (kin.dof,)
        assert kin.spec.within_limits(sol.q, tol=0.0)
        # The reported errors are the true errors of the returned q.
        pos_err, rot_err = _errors(kin, sol.q, target)
        assert sol.pos_err_m == pytest.approx(pos_err, abs=1e-9)
        assert sol.rot_err_rad == pytest.approx(rot_err, abs=1e-6)
        assert sol.success == (pos_err <= 0.01 and rot_err <= 0.02)
        solved += sol.success
    assert solved >= 97


def test_warm_started_ik_is_accurate_and_quick(kin: RobotKinematics):
    rng = np.random.default_rng(5)
    iterations = []
    for _ in range(100):
        q = _random_q(kin, rng)
        seed = np.clip(q + rng.normal(0.0, 0.05, kin.dof), kin.lower, kin.upper)
        sol = kin.solve_ik(kin.fk(q), seed)
        assert sol.success and sol.pos_err_m < 1e-4 and sol.rot_err_rad < 1e-3
        iterations.append(sol.iterations)
    # A handful of Gauss-Newton steps (each ~30-70 us), i.e. well under 1 ms a solve.
    assert np.mean(iterations) < 8


def test_ik_targets_other_frames(kin: RobotKinematics):
    rng = np.random.default_rng(2)
    q = _random_q(kin, rng)
    frame = kin.spec.camera_frame
    target = kin.frame_pose(q, frame)
    seed = np.clip(q + 0.1, kin.lower, kin.upper)
    sol = kin.solve_ik(target, seed, frame=frame)
    assert sol.success
    np.testing.assert_allclose(kin.frame_pose(sol.q, frame)[:3, 3], target[:3, 3], atol=1e-4)


def test_unreachable_target_is_a_failed_solution_within_limits(kin: RobotKinematics):
    target = top_down((2.0, 0.0, 0.1))
    sol = kin.solve_ik_multi(target, kin.spec.home_q, n_seeds=3)
    assert not sol.success and sol.pos_err_m > 1.0
    assert kin.spec.within_limits(sol.q, tol=0.0)


def test_seed_outside_limits_is_clipped(kin: RobotKinematics):
    q = np.asarray(kin.spec.home_q)
    seed = np.asarray(kin.upper) + 1.0
    sol = kin.solve_ik(kin.fk(q), seed, max_iters=5)
    assert kin.spec.within_limits(sol.q, tol=0.0)


def test_weights_and_tolerances_decide_success(kin: RobotKinematics):
    q = np.asarray(kin.spec.home_q)
    target = kin.fk(q)
    target[:3, 3] += (3.0, 0.0, 0.0)  # far out of reach: best effort only
    loose = kin.solve_ik(target, q, pos_tol_m=10.0, rot_tol_rad=math.pi)
    assert loose.success
    strict = kin.solve_ik(target, q)
    assert not strict.success


def test_multi_seed_is_reproducible(kin: RobotKinematics):
    target = kin.fk(_random_q(kin, np.random.default_rng(9)))
    a = kin.solve_ik_multi(target, kin.spec.home_q)
    b = kin.solve_ik_multi(target, kin.spec.home_q)
    np.testing.assert_array_equal(a.q, b.q)
    c = kin.solve_ik_multi(target, kin.spec.home_q, rng=np.random.default_rng(1))
    assert c.q.shape == (kin.dof,)


def test_top_down_grasps_across_the_reach_band(kin: RobotKinematics):
    """The spec's [min_reach_m, reach_m] band: top-down tcp poses at 1-20 cm, any yaw (mod pi).

    Grasps happen at 1-12 cm; 20 cm is a transit height above the objects.
    """
    spec = kin.spec
    home = np.asarray(spec.home_q)
    radii = (spec.min_reach_m, 0.5 * (spec.min_reach_m + spec.reach_m), spec.reach_m)
    failures = []
    for azimuth in np.radians((-90.0, 0.0, 60.0)):
        for r in radii:
            for h in (0.01, 0.06, 0.12, 0.20):
                pos = (r * math.cos(azimuth), r * math.sin(azimuth), h)
                for yaw in np.radians(np.arange(0.0, 180.0, 30.0)):
                    # A two-finger grasp is the same grasp turned by pi.
                    if not any(kin.solve_ik_multi(top_down(pos, azimuth + y), home,
                                                  n_seeds=16).success
                               for y in (yaw, yaw + math.pi)):
                        failures.append((round(math.degrees(azimuth)), r, h,
                                         round(math.degrees(yaw))))
    assert not failures


@pytest.mark.parametrize("bad", [
    np.full((4, 4), np.nan),
    np.eye(3),
    np.eye(4)[:3],
    np.diag([2.0, 1.0, 1.0, 1.0]),            # not a rotation
    np.diag([-1.0, 1.0, 1.0, 1.0]),           # a reflection
    np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1.0]]),  # bad last row
])
def test_malformed_targets_raise(kin: RobotKinematics, bad: np.ndarray):
    with pytest.raises(KinematicsError):
        kin.solve_ik(bad, kin.spec.home_q)
    with pytest.raises(KinematicsError):
        kin.solve_ik_multi(bad, kin.spec.home_q)


def test_nan_target_position_raises(kin: RobotKinematics):
    target = kin.fk(kin.spec.home_q)
    target[0, 3] = np.nan
    with pytest.raises(KinematicsError):
        kin.solve_ik(target, kin.spec.home_q)


def test_slightly_non_orthonormal_target_is_projected(kin: RobotKinematics):
    q = np.asarray(kin.spec.home_q)
    target = kin.fk(q)
    target[:3, :3] *= 1.001  # a quaternion that was not quite normalised
    assert kin.solve_ik(target, q).success


@pytest.mark.parametrize("bad_q", [np.zeros(5), np.zeros(7), np.full(6, np.nan), np.zeros((6, 1))])
def test_malformed_joint_vectors_raise(kin: RobotKinematics, bad_q):
    with pytest.raises(KinematicsError):
        kin.fk(bad_q)
    with pytest.raises(KinematicsError):
        kin.jacobian(bad_q, "tcp")
    with pytest.raises(KinematicsError):
        kin.solve_ik(np.eye(4), bad_q)


def test_unknown_frame_raises(kin: RobotKinematics):
    with pytest.raises(KinematicsError, match="no frame"):
        kin.frame_pose(kin.spec.home_q, "no_such_link")


def test_bad_weights_raise(kin: RobotKinematics):
    with pytest.raises(KinematicsError):
        kin.solve_ik(kin.fk(kin.spec.home_q), kin.spec.home_q, weights=(0.0, 1.0))
