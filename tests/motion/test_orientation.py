"""Orientation synthesis: Slerp with the shortest-arc rule, 7-D waypoints by arc length."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from unimanip.errors import KinematicsError
from unimanip.geometry import pose, rotation_angle
from unimanip.motion.orientation import (QuaternionError, arc_length_fractions,
                                         interpolate_orientations, normalise_quat,
                                         poses_from_waypoints, slerp, waypoints_7d)


def _angle(qa: np.ndarray, qb: np.ndarray) -> float:
    """Rotation angle between two unit quaternions, radians (sign-agnostic)."""
    return 2.0 * math.acos(min(1.0, abs(float(np.dot(qa, qb)))))


def _path_angle(qa: np.ndarray, qb: np.ndarray) -> float:
    """Angle travelled on S^3 between two quaternions, doubled (signed: no abs)."""
    return 2.0 * math.acos(float(np.clip(np.dot(qa, qb), -1.0, 1.0)))


def test_normalise_quat_scales_to_unit_length_keeping_sign():
    q = normalise_quat([0.0, 0.0, -2.0, 0.0])
    np.testing.assert_allclose(q, [0.0, 0.0, -1.0, 0.0])
    Q = normalise_quat(np.array([[1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.0, 3.0]]))
    np.testing.assert_allclose(np.linalg.norm(Q, axis=1), 1.0)


@pytest.mark.parametrize("bad, match", [
    ([0.0, 0.0, 0.0, 0.0], "zero length"),
    ([np.nan, 0.0, 0.0, 1.0], "NaN"),
    ([np.inf, 0.0, 0.0, 1.0], "NaN or inf"),
    ([0.0, 0.0, 1.0], "shape"),
])
def test_normalise_quat_rejects_malformed(bad, match):
    with pytest.raises(QuaternionError, match=match):
        normalise_quat(bad)
    assert issubclass(QuaternionError, KinematicsError)


def test_slerp_endpoints_and_unit_norm():
    rng = np.random.default_rng(0)
    for _ in range(20):
        qs, qg = Rotation.random(2, random_state=rng).as_quat()
        t = np.linspace(0.0, 1.0, 17)
        Q = slerp(qs, qg, t)
        assert Q.shape == (17, 4)
        np.testing.assert_allclose(np.linalg.norm(Q, axis=1), 1.0, atol=1e-12)
        assert _angle(Q[0], qs) < 1e-7 and _angle(Q[-1], qg) < 1e-7
    assert slerp(qs, qg, 0.5).shape == (4,)


def test_slerp_matches_the_paper_formula_when_the_dot_product_is_positive():
    qs = Rotation.from_rotvec([0.0, 0.0, 0.3]).as_quat()
    qg = Rotation.from_rotvec([0.0, 0.8, 0.1]).as_quat()
    assert qs @ qg > 0
    theta = math.acos(qs @ qg)
    for a in (0.1, 0.37, 0.9):
        expected = (math.sin((1 - a) * theta) * qs + math.sin(a * theta) * qg) / math.sin(theta)
        np.testing.assert_allclose(slerp(qs, qg, a), expected, atol=1e-12)


def test_slerp_takes_the_shortest_arc_when_the_dot_product_is_negative():
    qs = Rotation.from_rotvec([0.0, 0.0, 0.2]).as_quat()
    qg = -Rotation.from_rotvec([0.0, 0.0, 0.6]).as_quat()  # same rotation, far hemisphere
    assert qs @ qg < 0
    Q = slerp(qs, qg, np.linspace(0.0, 1.0, 11))
    # The whole path turns 0.4 rad about z (short way), not 2 pi - 0.4 rad.
    total = sum(_path_angle(Q[i], Q[i + 1]) for i in range(10))
    assert total == pytest.approx(0.4, abs=1e-9)
    assert total <= math.pi
    # Midpoint is the 0.4 rad rotation about z.
    mid = Rotation.from_quat(Q[5]).as_rotvec()
    np.testing.assert_allclose(mid, [0.0, 0.0, 0.4], atol=1e-9)
    # Without the rule, the naive formula would travel the long arc.
    theta_naive = math.acos(qs @ qg)
    assert 2 * theta_naive > math.pi


def test_slerp_never_exceeds_pi_for_random_pairs_of_either_sign():
    rng = np.random.default_rng(1)
    for _ in range(50):
        qs, qg = Rotation.random(2, random_state=rng).as_quat()
        for sign in (1.0, -1.0):
            Q = slerp(qs, sign * qg, np.linspace(0.0, 1.0, 9))
            total = sum(_path_angle(Q[i], Q[i + 1]) for i in range(8))
            assert total <= math.pi + 1e-9
            assert total == pytest.approx(_angle(qs, qg), abs=1e-7)


def test_slerp_has_constant_angular_speed():
    rng = np.random.default_rng(2)
    qs, qg = Rotation.random(2, random_state=rng).as_quat()
    Q = slerp(qs, qg, np.linspace(0.0, 1.0, 21))
    steps = [_angle(Q[i], Q[i + 1]) for i in range(20)]
    np.testing.assert_allclose(steps, steps[0], atol=1e-9)
    assert sum(steps) == pytest.approx(_angle(qs, qg), abs=1e-7)


def test_slerp_of_nearly_identical_quaternions_is_stable():
    qs = np.array([0.0, 0.0, 0.0, 1.0])
    qg = normalise_quat([1e-9, 0.0, 0.0, 1.0])
    Q = slerp(qs, qg, np.linspace(0.0, 1.0, 5))
    assert np.all(np.isfinite(Q))
    np.testing.assert_allclose(np.linalg.norm(Q, axis=1), 1.0)


def test_interpolate_orientations_returns_rotation_matrices():
    Ra = Rotation.from_euler("xyz", [0.1, 0.2, 0.3]).as_matrix()
    Rb = Rotation.from_euler("xyz", [-0.5, 0.4, 2.0]).as_matrix()
    Rs = interpolate_orientations(Ra, Rb, [0.0, 0.5, 1.0])
    assert Rs.shape == (3, 3, 3)
    np.testing.assert_allclose(Rs[0], Ra, atol=1e-9)
    np.testing.assert_allclose(Rs[-1], Rb, atol=1e-9)
    total = rotation_angle(Ra, Rb)
    assert rotation_angle(Ra, Rs[1]) == pytest.approx(total / 2, abs=1e-9)


def test_waypoints_7d_uses_arc_length_fractions():
    # Uneven spacing: 0.1 m, then 0.3 m, then 0.0 m (a repeated point), then 0.2 m.
    pts = np.array([[0.3, 0.0, 0.2], [0.4, 0.0, 0.2], [0.4, 0.3, 0.2], [0.4, 0.3, 0.2],
                    [0.4, 0.3, 0.0]])
    np.testing.assert_allclose(arc_length_fractions(pts), [0.0, 1 / 6, 4 / 6, 4 / 6, 1.0])
    start = pose(pts[0], Rotation.from_rotvec([0, 0, 0.0]).as_quat())
    goal = pose(pts[-1], Rotation.from_rotvec([0, 0, 1.2]).as_quat())
    W = waypoints_7d(pts, start, goal)
    assert W.shape == (5, 7)
    np.testing.assert_array_equal(W[:, :3], pts)
    yaw = Rotation.from_quat(W[:, 3:]).as_rotvec()[:, 2]
    np.testing.assert_allclose(yaw, [0.0, 0.2, 0.8, 0.8, 1.2], atol=1e-9)  # rad per metre const
    # Sign-continuous: neighbours on the same hemisphere.
    assert np.all(np.sum(W[1:, 3:] * W[:-1, 3:], axis=1) > 0)


def test_waypoints_7d_degenerate_paths():
    start = pose((0.3, 0, 0.2))
    goal = pose((0.3, 0, 0.2), Rotation.from_rotvec([0.5, 0, 0]).as_quat())
    # Rotation in place: positions equal, fraction falls back to i / (M - 1).
    W = waypoints_7d(np.tile([0.3, 0.0, 0.2], (3, 1)), start, goal)
    np.testing.assert_allclose(Rotation.from_quat(W[:, 3:]).as_rotvec()[:, 0], [0, 0.25, 0.5],
                               atol=1e-9)
    # A single point is the goal.
    W1 = waypoints_7d(np.array([[0.3, 0.0, 0.2]]), start, goal)
    assert _angle(W1[0, 3:], Rotation.from_matrix(goal[:3, :3]).as_quat()) < 1e-9


def test_poses_from_waypoints_round_trip_and_normalises():
    rng = np.random.default_rng(4)
    W = np.hstack([rng.uniform(-0.5, 0.5, (6, 3)), Rotation.random(6, random_state=rng).as_quat()])
    W[:, 3:] *= 3.0  # non-unit quaternions are normalised
    T = poses_from_waypoints(W)
    assert T.shape == (6, 4, 4)
    for Ti, w in zip(T, W):
        np.testing.assert_allclose(Ti[:3, :3] @ Ti[:3, :3].T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(Ti[:3, 3], w[:3])
        np.testing.assert_allclose(Ti[3], [0, 0, 0, 1])


@pytest.mark.parametrize("row, match", [
    ([0.3, 0.0, 0.2, 0.0, 0.0, 0.0, 0.0], "waypoint 1 has a zero-length quaternion"),
    ([0.3, 0.0, 0.2, np.nan, 0.0, 0.0, 1.0], "waypoint 1 has a non-finite"),
])
def test_poses_from_waypoints_rejects_bad_quaternions(row, match):
    W = np.array([[0.3, 0.0, 0.2, 0.0, 0.0, 0.0, 1.0], row])
    with pytest.raises(QuaternionError, match=match):
        poses_from_waypoints(W)


def test_malformed_paths_raise():
    with pytest.raises(KinematicsError, match=r"\(M, 3\)"):
        waypoints_7d(np.zeros((4, 2)), np.eye(4), np.eye(4))
    with pytest.raises(KinematicsError, match="NaN"):
        waypoints_7d(np.array([[0.0, 0.0, np.nan]]), np.eye(4), np.eye(4))
    with pytest.raises(KinematicsError, match=r"\(M, 7\)"):
        poses_from_waypoints(np.zeros((3, 6)))
    bad = np.eye(4)
    bad[0, 0] = np.nan
    with pytest.raises(QuaternionError):
        waypoints_7d(np.zeros((2, 3)), bad, np.eye(4))
