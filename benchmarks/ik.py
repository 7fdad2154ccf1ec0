"""IK benchmark: relaxed IK (ours) vs strict-only (ours) vs pybullet, per arm.

    python benchmarks/ik.py [--arm a1|rm65|all] [--targets 500] [--seed 0] [--json]

Targets are reachable by construction: q is drawn uniformly within the joint limits and
kept when its tcp lies in a tabletop region (height 0-0.4 m above the base, horizontal
distance from the base axis within [min_reach_m, reach_m] of the robot spec); the target
is fk(q), orientation as it comes (not only top-down). Each target is solved from two
start states:

* warm: q + N(0, 0.05 rad) per joint, clipped -- the previous waypoint's solution when
  tracking a path whose waypoints are a voxel or two apart;
* cold: the robot's home_q -- a distant start, where multi-start matters.

Every answer is checked by our forward kinematics (pinocchio) against the same pose and
the joint limits (no tolerance): "strict" means within 0.01 m and 0.02 rad; the relaxed
solver's "claimed" success means within the tolerances of the level it reports (and that
level within the safety budget). pybullet runs ``calculateInverseKinematics`` in DIRECT
mode on the same URDF (fixed base), with the null-space limits/ranges/rest pose (rest =
start state), 200 iterations, residual threshold 1e-6, seeded by resetting the joints to
the start state; its answer is clipped into the limits. Times are wall-clock per solve.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
import time
from typing import Optional

import numpy as np

log = logging.getLogger("benchmarks.ik")

_Z_RANGE_M = (0.0, 0.4)
_WARM_STD_RAD = 0.05
_MARGINAL_SHIFT_M = (0.0, 0.045)
_PYBULLET_ITERS = 200
_PYBULLET_RESIDUAL = 1e-6


def sample_targets(kin, n: int, rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` (q, fk(q)) pairs with the tcp in the tabletop region (see the module doc)."""
    spec = kin.spec
    out = []
    while len(out) < n:
        q = rng.uniform(kin.lower, kin.upper)
        T = kin.fk(q)
        r = math.hypot(T[0, 3], T[1, 3])
        if _Z_RANGE_M[0] <= T[2, 3] <= _Z_RANGE_M[1] and spec.min_reach_m <= r <= spec.reach_m:
            out.append((q, T))
    return out


def sample_marginal_targets(kin, n: int, rng: np.random.Generator,
                            shift_m: tuple[float, float] = _MARGINAL_SHIFT_M
                            ) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """``n`` (q_boundary, target, shift) triples just beyond the reachable workspace.

    For a random far point (2 m from the base, azimuth within +-90 deg, elevation 0-35
    deg) the arm is stretched towards it (position-dominated IK); the target is that
    boundary tcp pose moved ``shift`` (uniform in ``shift_m``) further along the
    boundary-to-far-point direction, with the boundary orientation. The best reachable
    error is therefore about ``shift``: strict IK can only meet it below 0.01 m.
    """
    out = []
    home = np.asarray(kin.spec.home_q, dtype=float)
    while len(out) < n:
        az, el = rng.uniform(-math.pi / 2, math.pi / 2), rng.uniform(0.0, 0.6)
        far = np.eye(4)
        far[:3, 3] = 2.0 * np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az),
                                     math.sin(el)])
        sol = kin.solve_ik(far, home, weights=(1.0, 1e-4), max_iters=300)
        T = kin.fk(sol.q)
        d = far[:3, 3] - T[:3, 3]
        shift = float(rng.uniform(*shift_m))
        target = T.copy()
        target[:3, 3] += shift * d / np.linalg.norm(d)
        out.append((sol.q, target, shift))
    return out


class _PyBulletIK:
    """pybullet's own IK on the same URDF, for comparison (benchmark only; not in motion/)."""

    def __init__(self, spec) -> None:
        import pybullet as p  # prints a "build time" banner on stderr (stdout stays clean)

        self.p = p
        self.cid = p.connect(p.DIRECT)
        self.body = p.loadURDF(str(spec.urdf_path), useFixedBase=True, physicsClientId=self.cid)
        names = {p.getJointInfo(self.body, i, physicsClientId=self.cid)[1].decode(): i
                 for i in range(p.getNumJoints(self.body, physicsClientId=self.cid))}
        movable = [i for i in range(p.getNumJoints(self.body, physicsClientId=self.cid))
                   if p.getJointInfo(self.body, i, physicsClientId=self.cid)[2] != p.JOINT_FIXED]
        self.arm_idx = [names[j] for j in spec.arm_joints]
        # calculateInverseKinematics returns one value per movable joint, in index order.
        self.arm_pos = [movable.index(i) for i in self.arm_idx]
        # A pybullet link index is the index of the joint whose child it is.
        children = {p.getJointInfo(self.body, i, physicsClientId=self.cid)[12].decode(): i
                    for i in range(p.getNumJoints(self.body, physicsClientId=self.cid))}
        self.tcp_link = children[spec.tcp_frame]
        lower, upper = [], []
        for i in movable:
            info = p.getJointInfo(self.body, i, physicsClientId=self.cid)
            lower.append(info[8])
            upper.append(info[9])
        self.lower, self.upper = lower, upper
        self.ranges = [u - l for l, u in zip(lower, upper)]
        self.movable = movable
        self.q_lower, self.q_upper = np.asarray(spec.joint_lower), np.asarray(spec.joint_upper)

    def solve(self, target_T: np.ndarray, q_start: np.ndarray) -> np.ndarray:
        from scipy.spatial.transform import Rotation

        p = self.p
        for i, v in zip(self.arm_idx, q_start):
            p.resetJointState(self.body, i, float(v), physicsClientId=self.cid)
        rest = [0.0] * len(self.movable)
        for k, v in zip(self.arm_pos, q_start):
            rest[k] = float(v)
        sol = p.calculateInverseKinematics(
            self.body, self.tcp_link, target_T[:3, 3].tolist(),
            Rotation.from_matrix(target_T[:3, :3]).as_quat().tolist(),
            lowerLimits=self.lower, upperLimits=self.upper, jointRanges=self.ranges,
            restPoses=rest, maxNumIterations=_PYBULLET_ITERS,
            residualThreshold=_PYBULLET_RESIDUAL, physicsClientId=self.cid)
        q = np.asarray([sol[k] for k in self.arm_pos])
        return np.clip(q, self.q_lower, self.q_upper)

    def close(self) -> None:
        self.p.disconnect(self.cid)


def _errors(kin, q: np.ndarray, T: np.ndarray) -> tuple[float, float]:
    from unimanip.geometry import rotation_angle

    F = kin.fk(q)
    return float(np.linalg.norm(F[:3, 3] - T[:3, 3])), rotation_angle(F[:3, :3], T[:3, :3])


def _summary(times_ms: list[float], ok: list[bool], strict: list[bool], limits_ok: list[bool],
             levels: Optional[list[Optional[int]]] = None) -> dict:
    n = len(ok)
    out = {"success": sum(ok) / n, "within_strict": sum(strict) / n,
           "limit_violations": n - sum(limits_ok),
           "median_ms": float(np.median(times_ms)), "p95_ms": float(np.percentile(times_ms, 95))}
    if levels is not None:
        hist: dict[str, int] = {}
        for lv in levels:
            key = "fail" if lv is None else str(lv)
            hist[key] = hist.get(key, 0) + 1
        out["levels"] = dict(sorted(hist.items()))
    return out


def _run_mode(kin, relaxed, strict, pyb, targets: list[np.ndarray],
              starts: list[np.ndarray]) -> dict:
    """Summaries of the three solvers on one list of targets and start states."""
    spec = kin.spec
    sp, sr = relaxed.levels[0]
    rows: dict[str, dict] = {}
    for name, solver in (("relaxed", relaxed), ("strict", strict)):
        times, ok, within, lim, levels = [], [], [], [], []
        for T, q0 in zip(targets, starts):
            r = solver.solve(T, q0)
            times.append(r.time_ms)
            e_p, e_r = _errors(kin, r.q, T)  # re-checked, not taken from the solver
            ok.append(r.success and e_p <= r.tol_pos_m + 1e-12 and e_r <= r.tol_rot_rad + 1e-12)
            within.append(e_p <= sp and e_r <= sr)
            lim.append(spec.within_limits(r.q, tol=0.0))
            levels.append(r.level)
        rows[name] = _summary(times, ok, within, lim, levels if name == "relaxed" else None)
    times, ok, lim = [], [], []
    for T, q0 in zip(targets, starts):
        t0 = time.perf_counter()
        q = pyb.solve(T, q0)
        times.append((time.perf_counter() - t0) * 1e3)
        e_p, e_r = _errors(kin, q, T)
        ok.append(e_p <= sp and e_r <= sr)
        lim.append(spec.within_limits(q, tol=0.0))
    rows["pybullet"] = _summary(times, ok, ok, lim)
    return rows


def run_ik_benchmark(arm: str, n_targets: int = 500, seed: int = 0,
                     n_marginal: int = 100) -> dict:
    """Success rates and solve times of the three solvers on ``n_targets`` random targets.

    Returns a dict with ``ik_success_relaxed`` / ``ik_success_strict`` /
    ``ik_success_pybullet`` (fractions on the reachable targets, cold start from
    home_q; relaxed at its claimed level), ``ik_success_*_warm`` (warm start),
    ``ik_median_ms`` / ``ik_p95_ms`` (relaxed, warm-started), ``ik_success_*_marginal``
    (``n_marginal`` targets 0-4.5 cm beyond the workspace boundary, warm start), and the
    full summaries under ``"warm"``, ``"cold"`` and ``"marginal"`` (success,
    within_strict, limit_violations, median_ms, p95_ms, and for the relaxed solver the
    histogram of levels used).
    """
    from unimanip.motion.ik import RelaxedIK, RelaxedIKConfig
    from unimanip.motion.kinematics import RobotKinematics
    from unimanip.robots import get_robot

    spec = get_robot(arm)
    kin = RobotKinematics(spec)
    rng = np.random.default_rng(seed)
    reachable = sample_targets(kin, n_targets, rng)
    marginal = sample_marginal_targets(kin, n_marginal, rng) if n_marginal > 0 else []
    relaxed = RelaxedIK(kin, RelaxedIKConfig())
    strict = RelaxedIK(kin, RelaxedIKConfig(strict_only=True))

    def near(q: np.ndarray) -> np.ndarray:
        return np.clip(q + rng.normal(0.0, _WARM_STD_RAD, q.shape), kin.lower, kin.upper)

    home = np.asarray(spec.home_q, dtype=float)
    modes = {"warm": ([T for _, T in reachable], [near(q) for q, _ in reachable]),
             "cold": ([T for _, T in reachable], [home] * len(reachable))}
    if marginal:
        modes["marginal"] = ([T for _, T, _ in marginal], [near(q) for q, _, _ in marginal])
    result: dict = {"arm": arm, "n_targets": len(reachable), "n_marginal": len(marginal),
                    "seed": seed, "levels": [list(lv) for lv in relaxed.levels],
                    "n_seeds": relaxed.config.n_seeds}
    pyb = _PyBulletIK(spec)
    try:
        for mode, (targets, starts) in modes.items():
            result[mode] = _run_mode(kin, relaxed, strict, pyb, targets, starts)
    finally:
        pyb.close()
    for name in ("relaxed", "strict", "pybullet"):
        result[f"ik_success_{name}"] = result["cold"][name]["success"]
        result[f"ik_success_{name}_warm"] = result["warm"][name]["success"]
        if marginal:
            result[f"ik_success_{name}_marginal"] = result["marginal"][name]["success"]
    result["ik_success_relaxed_within_strict"] = result["cold"]["relaxed"]["within_strict"]
    result["ik_median_ms"] = result["warm"]["relaxed"]["median_ms"]
    result["ik_p95_ms"] = result["warm"]["relaxed"]["p95_ms"]
    result["ik_median_ms_cold"] = result["cold"]["relaxed"]["median_ms"]
    return result


def format_table(results: list[dict]) -> str:
    """A plain-text table: one row per arm, start mode and solver."""
    head = (f"{'arm':5s} {'start':8s} {'solver':9s} {'success':>8s} {'strict':>8s} "
            f"{'median ms':>10s} {'p95 ms':>8s} {'lim viol':>8s}  levels")
    lines = [head, "-" * len(head)]
    for res in results:
        for mode in ("warm", "cold", "marginal"):
            if mode not in res:
                continue
            for name in ("relaxed", "strict", "pybullet"):
                row = res[mode][name]
                levels = " ".join(f"{k}:{v}" for k, v in row.get("levels", {}).items())
                lines.append(f"{res['arm']:5s} {mode:8s} {name:9s} {100 * row['success']:7.1f}% "
                             f"{100 * row['within_strict']:7.1f}% {row['median_ms']:10.3f} "
                             f"{row['p95_ms']:8.3f} {row['limit_violations']:8d}  {levels}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arm", default="all", choices=("a1", "rm65", "all"))
    ap.add_argument("--targets", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--marginal", type=int, default=100,
                    help="targets just beyond the workspace boundary (0 to skip)")
    ap.add_argument("--json", action="store_true", help="print one JSON object keyed by arm")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    arms = ("a1", "rm65") if args.arm == "all" else (args.arm,)
    results = [run_ik_benchmark(a, args.targets, args.seed, args.marginal) for a in arms]
    if args.json:
        print(json.dumps({r["arm"]: r for r in results}))
    else:
        print(f"{args.targets} reachable and {args.marginal} marginal targets per arm; "
              "success = within the claimed level's tolerance, strict = within 0.01 m / "
              "0.02 rad (checked by our FK)")
        print(format_table(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
