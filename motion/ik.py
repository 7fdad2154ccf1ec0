"""Relaxed inverse kinematics for waypoint tracking (paper IV-C, "Relaxed IK").

Each waypoint pose is solved for the arm joints by minimising

    lambda_p ||p(q) - p_des||^2 + lambda_r ||xi(q) (-) xi_des||^2,   q_min <= q <= q_max,

(:meth:`RobotKinematics.solve_ik`, damped least squares with the geodesic rotation error,
projected into the joint limits) and accepting the answer under the tolerance ladder

    (eps_p, eps_r)^(0) = (0.01 m, 0.02 rad),  eps_p^(k+1) = 5 eps_p^(k),  eps_r^(k+1) = 2 eps_r^(k),

which stops once a level would exceed the safety budget. Order of work for one target:

1. strict tolerances, started from the current joint state (the warm start; along a
   path that is the previous waypoint's solution);
2. strict tolerances from the other starts: small Gaussian perturbations of the current
   state, then uniformly random configurations within the limits (deterministic RNG);
3. only when no start meets the strict tolerances, the relaxed levels k = 1, 2, ... in
   turn, each accepting the first start (in the order above, i.e. the one nearest the
   current state) whose errors meet (eps_p, eps_r)^(k).

Step 3 does not re-run the solver: its iterations do not depend on the acceptance
tolerance (it always iterates to 1e-5 m / 1e-4 rad or a stall and returns its best
iterate), so the runs of steps 1-2 already are the runs a relaxed round would make;
relaxing re-judges them. "Strict first, relaxed per round" therefore costs nothing
beyond the strict attempts.

Default safety budget: eps_p <= 0.05 m, eps_r <= 0.08 rad. With the paper's factors the
ladder is L0 = (0.01 m, 0.02 rad) and L1 = (0.05 m, 0.04 rad); L2 would allow 0.25 m,
which exceeds the budget, so it is never used. 0.05 m equals the planner's clearance
r_safe: a waypoint lies at least r_safe from every occupied voxel, so a tcp that misses
it by at most 0.05 m still does not enter an obstacle.

Failures are returned, not raised: :class:`IKResult` with ``success=False``, a
``reason`` and the best-effort ``q`` (never to be executed blindly). Malformed inputs
(NaN, wrong shapes, a 3x3 block that is not a scaled rotation) raise
:class:`~unimanip.errors.KinematicsError` (:class:`QuaternionError` for the rotation).

All poses are 4x4 base-frame (F_b) transforms of the tcp (or the frame given); joint
vectors are radians in ``RobotSpec.arm_joints`` order; errors are metres and radians.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, replace
from typing import Optional, Sequence

import numpy as np

from unimanip.errors import ConfigError, KinematicsError
from unimanip.motion.kinematics import IKSolution, RobotKinematics
from unimanip.motion.orientation import QuaternionError, poses_from_waypoints

log = logging.getLogger(__name__)

_MAX_LEVELS = 16
"""Hard cap on the ladder length, whatever the budget (guards factor-1 configs)."""
_SCALE_TOL = 1e-2
"""Largest relative spread of the target's singular values still taken as a scaled
rotation (a rotation built from a non-unit quaternion is |q|^2 R: equal values)."""


@dataclass(frozen=True)
class RelaxedIKConfig:
    """Tolerances, budget and multi-start settings of :class:`RelaxedIK` (metres, radians)."""

    strict_pos_m: float = 0.01
    """eps_p^(0): strict position tolerance, metres (paper: 0.01 m)."""
    strict_rot_rad: float = 0.02
    """eps_r^(0): strict orientation tolerance, radians (paper: 0.02 rad)."""
    pos_factor: float = 5.0
    """eps_p^(k+1) = pos_factor * eps_p^(k) (paper: 5)."""
    rot_factor: float = 2.0
    """eps_r^(k+1) = rot_factor * eps_r^(k) (paper: 2)."""
    budget_pos_m: float = 0.05
    """Safety budget on eps_p, metres: no level with a larger position tolerance is used.
    Default = the planner's clearance r_safe = 0.05 m."""
    budget_rot_rad: float = 0.08
    """Safety budget on eps_r, radians (about 4.6 deg)."""
    max_rounds: Optional[int] = None
    """Optional extra cap on the number of relaxation rounds (None: the budget decides)."""
    strict_only: bool = False
    """The paper's ablation: strict tolerances only, no relaxation."""
    n_seeds: int = 16
    """Starts per target, the warm start included."""
    n_perturbed: int = 3
    """Of those, starts drawn near the current state (after the warm start itself)."""
    perturb_std_rad: float = 0.2
    """Standard deviation of the per-joint Gaussian perturbation, radians."""
    lambda_p: float = 1.0
    """Weight of the squared position error (per m^2)."""
    lambda_r: float = 1.0
    """Weight of the squared rotation error (per rad^2)."""
    max_iters: int = 100
    """Solver iterations per start."""
    rng_seed: int = 0
    """Seed of the random starts; each solve uses a fresh generator, so a solve depends
    only on its inputs."""

    def __post_init__(self) -> None:
        positive = {"strict_pos_m": self.strict_pos_m, "strict_rot_rad": self.strict_rot_rad,
                    "lambda_p": self.lambda_p, "lambda_r": self.lambda_r,
                    "perturb_std_rad": self.perturb_std_rad}
        for name, v in positive.items():
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"RelaxedIKConfig.{name} must be a positive number; got {v}")
        if not (self.pos_factor >= 1.0 and self.rot_factor >= 1.0):
            raise ConfigError("RelaxedIKConfig factors must be >= 1 (relaxing loosens); got "
                              f"pos_factor={self.pos_factor}, rot_factor={self.rot_factor}")
        if self.budget_pos_m < self.strict_pos_m or self.budget_rot_rad < self.strict_rot_rad:
            raise ConfigError(f"safety budget ({self.budget_pos_m} m, {self.budget_rot_rad} rad) "
                              f"is tighter than the strict tolerances ({self.strict_pos_m} m, "
                              f"{self.strict_rot_rad} rad)")
        if self.n_seeds < 1 or not (0 <= self.n_perturbed) or self.max_iters < 1:
            raise ConfigError(f"need n_seeds >= 1, n_perturbed >= 0, max_iters >= 1; got "
                              f"{self.n_seeds}, {self.n_perturbed}, {self.max_iters}")
        if self.max_rounds is not None and self.max_rounds < 0:
            raise ConfigError(f"max_rounds must be >= 0 or None; got {self.max_rounds}")

    def levels(self) -> list[tuple[float, float]]:
        """The tolerance ladder [(eps_p, eps_r) of level 0, 1, ...] within the budget.

        Level 0 is strict. A level is included while both tolerances stay within the
        budget (and ``max_rounds``, if set); ``strict_only`` keeps level 0 alone.
        """
        out = [(self.strict_pos_m, self.strict_rot_rad)]
        if self.strict_only:
            return out
        rounds = _MAX_LEVELS if self.max_rounds is None else min(self.max_rounds, _MAX_LEVELS)
        ep, er = self.strict_pos_m, self.strict_rot_rad
        for _ in range(rounds):
            ep, er = ep * self.pos_factor, er * self.rot_factor
            # A relative slack so that 0.01 * 5 == 0.05 counts as within a 0.05 budget.
            if ep > self.budget_pos_m * (1 + 1e-9) or er > self.budget_rot_rad * (1 + 1e-9):
                break
            if (ep, er) == out[-1]:
                break  # factors of 1: nothing left to relax
            out.append((ep, er))
        return out


@dataclass(frozen=True)
class IKResult:
    """One relaxed-IK solve. ``q`` is always within the joint limits."""

    q: np.ndarray
    """(n,) joint angles, radians, ``RobotSpec.arm_joints`` order. On failure: the
    best-effort start (smallest weighted error) -- do not execute it blindly."""
    success: bool
    """The errors meet the tolerances of some level within the safety budget."""
    level: Optional[int]
    """0 = strict, k = accepted at the k-th relaxation; None on failure."""
    pos_err_m: float
    """Position error of ``q`` (tcp origin to target origin), metres."""
    rot_err_rad: float
    """Geodesic orientation error of ``q``, radians."""
    tol_pos_m: float
    """eps_p of the accepting level (on failure: the loosest level tried), metres."""
    tol_rot_rad: float
    """eps_r of the accepting level (on failure: the loosest level tried), radians."""
    seeds_tried: int
    """Starts run (1 when the warm start met the strict tolerances)."""
    iterations: int
    """Solver iterations over all starts."""
    time_ms: float
    """Wall-clock time of the solve, milliseconds."""
    reason: str = ""
    """Why the solve failed (empty on success)."""
    waypoint: Optional[int] = None
    """Index of the pose in the path (set by :meth:`RelaxedIK.solve_path`)."""

    @property
    def relaxed(self) -> bool:
        """Accepted only after relaxing the tolerances (level >= 1)."""
        return self.success and bool(self.level)


@dataclass(frozen=True)
class _Candidate:
    sol: IKSolution
    cost: float
    """lambda_p e_p^2 + lambda_r e_r^2: what picks the best effort on failure."""


class RelaxedIK:
    """The paper's parameter-relaxed IK over one arm (see the module docstring).

    Not thread-safe (it shares the :class:`RobotKinematics` instance, which is not).
    """

    def __init__(self, kinematics: RobotKinematics,
                 config: Optional[RelaxedIKConfig] = None) -> None:
        self.kin = kinematics
        self.config = config or RelaxedIKConfig()
        self._levels = self.config.levels()
        self._weights = (self.config.lambda_p, self.config.lambda_r)

    @property
    def levels(self) -> list[tuple[float, float]]:
        """The tolerance ladder in use: [(eps_p m, eps_r rad), ...], level 0 first."""
        return list(self._levels)

    def solve(self, target_T: np.ndarray, q_current: Sequence[float],
              frame: Optional[str] = None) -> IKResult:
        """Joint angles putting ``frame`` (default tcp) at ``target_T`` (4x4, F_b).

        ``q_current`` (n,) radians is the warm start (clipped into the limits). The
        target rotation is normalised (projected onto SO(3); a uniformly scaled rotation,
        as a non-unit quaternion gives, is accepted). Raises KinematicsError /
        QuaternionError for malformed input; returns ``success=False`` when no start
        meets any level of the ladder.
        """
        t0 = time.perf_counter()
        cfg = self.config
        target = normalise_target(target_T)
        q0 = np.asarray(q_current, dtype=float)
        if q0.shape != (self.kin.dof,) or not np.all(np.isfinite(q0)):
            raise KinematicsError(f"current joint state must be {self.kin.dof} finite angles "
                                  f"(radians); got shape {q0.shape}: {q0!r}")
        q0 = np.clip(q0, self.kin.lower, self.kin.upper)
        strict_p, strict_r = self._levels[0]
        cands: list[_Candidate] = []
        iters = 0
        for start in self._starts(q0):
            sol = self.kin.solve_ik(target, start, frame=frame, pos_tol_m=strict_p,
                                    rot_tol_rad=strict_r, max_iters=cfg.max_iters,
                                    weights=self._weights)
            iters += sol.iterations
            cands.append(_Candidate(sol, cfg.lambda_p * sol.pos_err_m ** 2
                                    + cfg.lambda_r * sol.rot_err_rad ** 2))
            if _meets(sol, strict_p, strict_r):
                return self._result(sol, 0, len(cands), iters, t0)
        # No start meets the strict tolerances: re-judge the same runs level by level.
        for level, (ep, er) in enumerate(self._levels[1:], start=1):
            for c in cands:
                if _meets(c.sol, ep, er):
                    log.debug("relaxed IK accepted at level %d (%.4f m, %.4f rad)",
                              level, c.sol.pos_err_m, c.sol.rot_err_rad)
                    return self._result(c.sol, level, len(cands), iters, t0)
        best = min(cands, key=lambda c: c.cost).sol
        ep, er = self._levels[-1]
        what = "strict tolerances (strict_only)" if cfg.strict_only else \
            f"any of {len(self._levels)} tolerance levels up to the budget"
        reason = (f"no IK solution within {what}: best of {len(cands)} starts misses by "
                  f"{best.pos_err_m:.4f} m / {best.rot_err_rad:.4f} rad, allowed "
                  f"{ep:.4g} m / {er:.4g} rad")
        return IKResult(best.q, False, None, best.pos_err_m, best.rot_err_rad, ep, er,
                        len(cands), iters, (time.perf_counter() - t0) * 1e3, reason)

    def solve_path(self, poses: np.ndarray, q_start: Sequence[float],
                   frame: Optional[str] = None) -> list[IKResult]:
        """Solve a waypoint sequence in order, warm-starting each from the previous answer.

        ``poses`` is ``(M, 4, 4)`` base-frame poses or ``(M, 7)`` waypoints [x, y, z, qx,
        qy, qz, qw] (quaternions normalised). Returns one result per solved waypoint,
        each with ``waypoint`` set to its index. It stops at the first failure: then the
        last element has ``success=False`` and its ``reason`` names the waypoint; all
        earlier ones succeeded. Every waypoint is validated before any is solved, so
        malformed input raises before work is done.
        """
        P = np.asarray(poses, dtype=float)
        if P.ndim == 2 and P.shape[1] == 7:
            P = poses_from_waypoints(P)
        if P.ndim != 3 or P.shape[1:] != (4, 4):
            raise KinematicsError(f"poses must be (M, 4, 4) or (M, 7) waypoints; got {P.shape}")
        targets = []
        for i, T in enumerate(P):
            try:
                targets.append(normalise_target(T))
            except KinematicsError as exc:
                raise type(exc)(f"waypoint {i}: {exc}") from exc
        q = np.asarray(q_start, dtype=float)
        out: list[IKResult] = []
        for i, T in enumerate(targets):
            r = self.solve(T, q, frame=frame)
            if not r.success:
                r = replace(r, waypoint=i, reason=f"waypoint {i} of {len(targets)} "
                             f"(0-based): {r.reason}")
                log.info("relaxed IK path stopped: %s", r.reason)
                out.append(r)
                return out
            out.append(replace(r, waypoint=i))
            q = r.q
        return out

    # --- internals -----------------------------------------------------------------

    def _starts(self, q0: np.ndarray):
        """Warm start, then perturbations of it, then uniform random (lazily drawn)."""
        cfg = self.config
        yield q0
        if cfg.n_seeds == 1:
            return
        rng = np.random.default_rng(cfg.rng_seed)
        lower, upper = self.kin.lower, self.kin.upper
        for k in range(1, cfg.n_seeds):
            if k <= cfg.n_perturbed:
                yield np.clip(q0 + rng.normal(0.0, cfg.perturb_std_rad, q0.shape), lower, upper)
            else:
                yield rng.uniform(lower, upper)

    def _result(self, sol: IKSolution, level: int, seeds: int, iters: int,
                t0: float) -> IKResult:
        ep, er = self._levels[level]
        return IKResult(sol.q, True, level, sol.pos_err_m, sol.rot_err_rad, ep, er, seeds,
                        iters, (time.perf_counter() - t0) * 1e3)


def normalise_target(target_T: np.ndarray) -> np.ndarray:
    """A validated copy of a 4x4 base-frame target with its rotation projected onto SO(3).

    This is the paper's target-quaternion normalisation in matrix form: a rotation
    matrix built from a non-unit quaternion q is |q|^2 R, so the nearest rotation
    (polar decomposition via SVD) recovers R. Raises :class:`QuaternionError` when the
    3x3 block has NaN/inf, is (near) singular, is a reflection, or is not a uniformly
    scaled rotation (singular values spread by more than 1 %); KinematicsError for a bad
    shape, a non-finite position or a last row other than [0, 0, 0, 1].
    """
    T = np.array(target_T, dtype=float)
    if T.shape != (4, 4):
        raise KinematicsError(f"IK target must be a 4x4 pose in the base frame; "
                              f"got shape {T.shape}")
    R = T[:3, :3]
    if not np.all(np.isfinite(R)):
        raise QuaternionError("IK target rotation contains NaN or inf; cannot normalise its "
                              "orientation")
    if not np.all(np.isfinite(T)):
        raise KinematicsError(f"IK target position contains NaN or inf: {T[:3, 3]!r}")
    if np.abs(T[3] - (0.0, 0.0, 0.0, 1.0)).max() > 1e-9:
        raise KinematicsError(f"IK target's last row must be [0 0 0 1]; got {T[3]}")
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-9 or np.linalg.det(R) <= 0:
        U, s, Vt = np.linalg.svd(R)
        if s[-1] < 1e-9:
            raise QuaternionError(f"IK target rotation is singular (singular values {s}); "
                                  "it represents no orientation")
        if np.linalg.det(U @ Vt) < 0:
            raise QuaternionError("IK target 3x3 block is a reflection (det < 0), not a rotation")
        if s[0] / s[-1] - 1.0 > _SCALE_TOL:
            raise QuaternionError(f"IK target 3x3 block is not a (scaled) rotation: singular "
                                  f"values {np.round(s, 4)} differ by more than 1 %")
        T[:3, :3] = U @ Vt
    return T


def _meets(sol: IKSolution, pos_tol: float, rot_tol: float) -> bool:
    return sol.pos_err_m <= pos_tol and sol.rot_err_rad <= rot_tol
