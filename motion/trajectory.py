"""Time parameterisation of joint-space paths within velocity limits."""

from __future__ import annotations

import numpy as np

from unimanip.embodiment import JointTrajectory


def smoothstep_move(q_start, q_goal, velocity_limits, speed_scale: float = 0.5,
                    n_points: int = 25, min_duration_s: float = 0.2) -> JointTrajectory:
    """A rest-to-rest joint move along a straight line in joint space.

    The profile s(τ) = 3τ² − 2τ³ starts and ends at zero velocity; its peak speed is
    1.5× the average, so the duration is chosen to keep every joint's peak at or
    below ``speed_scale`` × its limit (rad/s).
    """
    q0 = np.asarray(q_start, dtype=float)
    q1 = np.asarray(q_goal, dtype=float)
    vmax = np.asarray(velocity_limits, dtype=float) * speed_scale
    duration = max(min_duration_s, float(np.max(1.5 * np.abs(q1 - q0) / vmax)))
    tau = np.linspace(0.0, 1.0, n_points)
    s = 3 * tau**2 - 2 * tau**3
    return JointTrajectory(tau * duration, q0 + s[:, None] * (q1 - q0))


def retime_path(path_q, velocity_limits, speed_scale: float = 0.5,
                min_segment_s: float = 0.02) -> JointTrajectory:
    """Time stamps for a dense joint path so no segment exceeds ``speed_scale`` × limits.

    Each segment takes the time its slowest joint needs; the first and last segments
    are stretched (×2) so the motion starts and stops gently.
    """
    q = np.atleast_2d(np.asarray(path_q, dtype=float))
    if len(q) == 1:
        return JointTrajectory(np.zeros(1), q)
    vmax = np.asarray(velocity_limits, dtype=float) * speed_scale
    dt = np.maximum(np.max(np.abs(np.diff(q, axis=0)) / vmax, axis=1), min_segment_s)
    dt[0] *= 2.0
    dt[-1] *= 2.0
    return JointTrajectory(np.concatenate([[0.0], np.cumsum(dt)]), q)


def time_parameterise(path_q, velocity_limits, acceleration_limits, speed_scale: float = 0.5,
                      max_rounds: int = 200) -> JointTrajectory:
    """Rest-to-rest time stamps for a joint path within velocity and acceleration limits.

    The trajectory is the piecewise-linear interpolation of ``path_q`` (N, n) radians, the
    way :meth:`Embodiment.follow_joint_trajectory` plays it: joint velocity is constant on
    each segment, ``v_i = (q_{i+1} - q_i) / T_i``, and changes at the waypoints. The
    acceleration at waypoint ``i`` is taken as ``(v_i - v_{i-1}) / ((T_{i-1} + T_i) / 2)``,
    with zero velocity before the first and after the last point (rest to rest).

    Every segment starts at the shortest time its velocity limit allows; then each
    waypoint whose acceleration is over ``speed_scale`` x the limit stretches its two
    neighbouring segments by the square root of the excess (accelerations fall with the
    square of the time scale), until none is. Stretching only ever lowers velocities, so
    both limits hold at the end. This is the simple, monotone cousin of time-optimal
    path parameterisation (TOPP-RA): not time-optimal at sharp corners, but a dense,
    smoothed Cartesian path has few of those, and it costs well under a millisecond.

    ``velocity_limits`` rad/s and ``acceleration_limits`` rad/s² are per joint (n,);
    ``speed_scale`` in (0, 1] scales both.
    """
    q = np.atleast_2d(np.asarray(path_q, dtype=float))
    vmax = np.asarray(velocity_limits, dtype=float) * speed_scale
    amax = np.asarray(acceleration_limits, dtype=float) * speed_scale
    if q.ndim != 2 or q.shape[1] != vmax.shape[0] or amax.shape != vmax.shape:
        raise ValueError(f"path of shape {q.shape} does not match {vmax.shape[0]} joint limits")
    if not (np.all(vmax > 0) and np.all(amax > 0)):
        raise ValueError("velocity and acceleration limits must be positive")
    # Drop repeated points: a zero-length segment has no direction and no time.
    keep = np.concatenate([[True], np.max(np.abs(np.diff(q, axis=0)), axis=1) > 1e-9])
    q = q[keep]
    if len(q) == 1:
        return JointTrajectory(np.zeros(1), q)
    dq = np.diff(q, axis=0)                                  # (S, n)
    T = np.max(np.abs(dq) / vmax, axis=1)                    # (S,) velocity-limited
    T = np.maximum(T, 1e-3)
    for _ in range(max_rounds):
        v = dq / T[:, None]
        v_ext = np.vstack([np.zeros((1, v.shape[1])), v, np.zeros((1, v.shape[1]))])
        T_ext = np.concatenate([[0.0], T, [0.0]])
        half = 0.5 * (T_ext[:-1] + T_ext[1:])                # (S+1,) around each waypoint
        acc = np.abs(np.diff(v_ext, axis=0)) / half[:, None]  # (S+1, n)
        excess = np.max(acc / amax, axis=1)                  # (S+1,)
        if np.all(excess <= 1.0 + 1e-9):
            break
        scale = np.sqrt(np.maximum(excess, 1.0))
        # Waypoint i touches segments i-1 and i; each segment takes the larger stretch
        # of its two ends.
        T = T * np.maximum(scale[:-1], scale[1:]) * (1.0 + 1e-6)
    return JointTrajectory(np.concatenate([[0.0], np.cumsum(T)]), q)


def joint_accelerations(trajectory: JointTrajectory) -> np.ndarray:
    """(N, n) accelerations at the waypoints of a piecewise-linear trajectory, rad/s².

    The same finite differences :func:`time_parameterise` bounds, rest to rest.
    """
    t, q = trajectory.times_s, trajectory.positions
    if len(t) < 2:
        return np.zeros_like(q)
    T = np.diff(t)
    v = np.diff(q, axis=0) / T[:, None]
    v_ext = np.vstack([np.zeros((1, v.shape[1])), v, np.zeros((1, v.shape[1]))])
    T_ext = np.concatenate([[0.0], T, [0.0]])
    half = 0.5 * (T_ext[:-1] + T_ext[1:])
    return np.diff(v_ext, axis=0) / half[:, None]
