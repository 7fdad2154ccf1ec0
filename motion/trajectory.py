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
