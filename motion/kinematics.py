"""Forward kinematics, Jacobians and damped-least-squares inverse kinematics (pinocchio).

:class:`RobotKinematics` builds a pinocchio model from a robot's URDF and reduces it to
the arm joints (the finger joints are locked: no tool frame hangs off a finger), so a
configuration is a ``(6,)`` array in ``RobotSpec.arm_joints`` order, radians. Every pose
is a 4x4 SE(3) matrix in the robot base frame F_b (the URDF root link).

:meth:`RobotKinematics.solve_ik` is a single-start Levenberg-Marquardt solver
(damped least squares with error-dependent damping) on the world-frame position and
rotation errors, projected into the joint limits at every step;
:meth:`RobotKinematics.solve_ik_multi` restarts it from random configurations. The
paper's relaxed-IK ladder (strict tolerances, then x5 / x2) is built on top of these.
"""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Optional, Sequence, Union

import numpy as np
import pinocchio as pin

from unimanip.errors import KinematicsError
from unimanip.robots import RobotSpec

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

# Internal convergence: iterate well below the acceptance tolerances (convergence is
# quadratic near a solution, so the last digits are cheap) so that an accepted solution
# is not one that barely scraped in.
_CONVERGED_POS_M = 1e-5
_CONVERGED_ROT_RAD = 1e-4
_MAX_STEP_RAD = 0.5
"""Largest change of any joint in one iteration: keeps far-off starts from flailing."""
_DAMPING = 1e-6
"""Constant part of the Levenberg-Marquardt damping (the rest is half the squared error)."""
_STALL_STEP_RAD = 1e-7
"""A step shorter than this (joint-space 2-norm) means the start has stalled."""
_WINDOW, _PROGRESS = 10, 0.05
"""A start whose best cost fell by less than 5 % over 10 iterations has stalled too."""
_MAX_HOPS = 2
"""Times one start may move a limit-pinned joint the long way round (see _solve)."""
_I3 = np.eye(3)
_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])


@dataclass(frozen=True)
class IKSolution:
    """The outcome of an inverse-kinematics solve (the best iterate, within limits)."""

    q: np.ndarray
    """(n,) joint angles, radians, in ``RobotSpec.arm_joints`` order; always within limits."""
    success: bool
    """Both errors are within the requested tolerances."""
    pos_err_m: float
    """Distance between the reached and the target frame origins, metres."""
    rot_err_rad: float
    """Geodesic angle between the reached and the target orientations, radians."""
    iterations: int
    """Solver iterations spent (summed over all starts for ``solve_ik_multi``)."""


class RobotKinematics:
    """Kinematics of one arm, from its :class:`RobotSpec` (URDF plus joint names/limits).

    Not thread-safe: it reuses one pinocchio ``Data`` object between calls, which is what
    keeps a warm-started solve well under a millisecond. Use one instance per thread.
    """

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        full = pin.buildModelFromUrdf(str(spec.urdf_path))
        missing = [n for n in (*spec.arm_joints, *spec.finger_joints)
                   if not full.existJointName(n)]
        if missing:
            raise KinematicsError(f"{spec.urdf_path} has no joint(s) {missing} named in the "
                                  f"{spec.name} robot spec; fix the spec or the URDF")
        # The fingers carry no frame we need (tcp and camera hang off gripper_base), so
        # any locked opening gives the same arm kinematics; 0 is the URDF's neutral.
        lock = [full.getJointId(n) for n in spec.finger_joints]
        self.model: pin.Model = pin.buildReducedModel(full, lock, pin.neutral(full))
        self.data: pin.Data = self.model.createData()
        names = tuple(self.model.names[i] for i in range(1, self.model.njoints))
        if names != tuple(spec.arm_joints) or self.model.nq != len(spec.arm_joints):
            raise KinematicsError(f"{spec.name}: URDF joints {names} (nq={self.model.nq}) do not "
                                  f"match arm_joints {spec.arm_joints}; only serial arms with "
                                  "one-degree-of-freedom joints are supported")
        self.lower = np.asarray(spec.joint_lower, dtype=float)
        """(n,) lower joint limits, radians."""
        self.upper = np.asarray(spec.joint_upper, dtype=float)
        """(n,) upper joint limits, radians."""
        self._frame_ids: dict[str, int] = {}
        # Revolute joints with more than half a turn of travel: a target angle may lie
        # "the long way round" from where the solver got pinned (see _solve).
        revolute = np.array([not self.model.joints[i].shortname().startswith("JointModelP")
                             for i in range(1, self.model.njoints)])
        self._wraps = revolute & ((self.upper - self.lower) > math.pi)

    @property
    def dof(self) -> int:
        return self.model.nq

    @property
    def frame_names(self) -> list[str]:
        """Every frame of the (reduced) model: links and joints of the URDF."""
        return [f.name for f in self.model.frames]

    # --- forward kinematics --------------------------------------------------------

    def frame_pose(self, q: Sequence[float], frame: Optional[str] = None) -> np.ndarray:
        """(4, 4) pose ``base_T_frame`` of a URDF link frame at ``q`` (default: the tcp)."""
        fid = self._frame_id(frame)
        qv = self._check_q(q)
        pin.forwardKinematics(self.model, self.data, qv)
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous

    def fk(self, q: Sequence[float]) -> np.ndarray:
        """(4, 4) pose ``base_T_tcp`` at ``q``."""
        return self.frame_pose(q, self.spec.tcp_frame)

    def collision_points(self, link: str) -> np.ndarray:
        """(K, 3) points in ``link``'s frame, metres, spanning its URDF collision shapes:
        each shape's centre and the corners of a box, the rims of a cylinder (eight
        points round each end) and the six poles of a sphere. (0, 3) when it has none."""
        return collision_points(self.spec.urdf_path, link)

    def jacobian(self, q: Sequence[float], frame: Optional[str] = None) -> np.ndarray:
        """(6, n) Jacobian of ``frame`` (default tcp) at ``q``, LOCAL_WORLD_ALIGNED.

        Rows are (vx, vy, vz, wx, wy, wz): the velocity of the frame origin and the
        angular velocity, both in base-frame axes, per unit joint velocity (m/rad, 1).
        """
        fid = self._frame_id(frame)
        return pin.computeFrameJacobian(self.model, self.data, self._check_q(q), fid, _LWA).copy()

    # --- inverse kinematics --------------------------------------------------------

    def solve_ik(self, target_T: np.ndarray, q_seed: Sequence[float], frame: Optional[str] = None,
                 pos_tol_m: float = 0.01, rot_tol_rad: float = 0.02, max_iters: int = 100,
                 weights: tuple[float, float] = (1.0, 1.0)) -> IKSolution:
        """Joint angles putting ``frame`` (default tcp) at ``target_T`` (base frame); one start.

        Levenberg-Marquardt with damping ``E + 1e-6`` (E half the weighted squared error),
        which is plain Gauss-Newton near a solution and gradient-like far from it or near
        a singularity. Each step is projected into the joint limits; a joint pressed
        against a limit is frozen for that step so the others keep making progress. When
        the start stalls with a joint of more than pi travel pinned at a limit, that joint
        continues one turn round (at most twice): the short-way rotation error had sent
        it into the limit. The answer may then lie far from ``q_seed``; compare with the
        seed if joint-space continuity matters.

        ``weights`` = (lambda_p, lambda_r) weight the position error (metres) against the
        rotation error (radians). Iteration stops at convergence (0.01 mm, 1e-4 rad), when
        the start stalls, or after ``max_iters``; the best iterate is returned and
        ``success`` says whether it is within ``pos_tol_m`` and ``rot_tol_rad``.

        Raises KinematicsError for a malformed target or seed (shape, NaN, not a rigid
        transform); an unreachable target is a normal, unsuccessful solution.
        """
        fid = self._frame_id(frame)
        p_des, R_des = self._check_target(target_T)
        q = np.clip(self._check_q(q_seed), self.lower, self.upper)
        w = self._check_weights(weights)
        return self._solve(fid, p_des, R_des, q, pos_tol_m, rot_tol_rad, max_iters, w)

    def solve_ik_multi(self, target_T: np.ndarray, q_seed: Sequence[float], n_seeds: int = 8,
                       rng: Union[np.random.Generator, int, None] = None,
                       frame: Optional[str] = None, pos_tol_m: float = 0.01,
                       rot_tol_rad: float = 0.02, max_iters: int = 100,
                       weights: tuple[float, float] = (1.0, 1.0)) -> IKSolution:
        """:meth:`solve_ik` from ``q_seed``, then from random configurations within limits.

        ``n_seeds`` counts every start, ``q_seed`` included. The first successful start
        is returned (so a solution near ``q_seed`` is preferred when there is one);
        otherwise the start with the smallest weighted error. ``rng`` is a generator or
        an integer seed; None means a fixed seed, so results are reproducible.
        """
        fid = self._frame_id(frame)
        p_des, R_des = self._check_target(target_T)
        q0 = np.clip(self._check_q(q_seed), self.lower, self.upper)
        w = self._check_weights(weights)
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(
            0 if rng is None else rng)
        best: Optional[IKSolution] = None
        best_cost = np.inf
        total_iters = 0
        for k in range(max(1, int(n_seeds))):
            start = q0 if k == 0 else gen.uniform(self.lower, self.upper)
            sol = self._solve(fid, p_des, R_des, start, pos_tol_m, rot_tol_rad, max_iters, w)
            total_iters += sol.iterations
            cost = w[0] * sol.pos_err_m ** 2 + w[3] * sol.rot_err_rad ** 2
            if sol.success or cost < best_cost:
                best, best_cost = sol, cost
            if sol.success:
                break
        assert best is not None
        return IKSolution(best.q, best.success, best.pos_err_m, best.rot_err_rad, total_iters)

    # --- internals -----------------------------------------------------------------

    def _solve(self, fid: int, p_des: np.ndarray, R_des: np.ndarray, q: np.ndarray,
               pos_tol: float, rot_tol: float, max_iters: int, w: np.ndarray) -> IKSolution:
        # Written for low per-iteration overhead: numpy's call cost, not the arithmetic,
        # dominates on 6-vectors, so each step uses as few array operations as it can.
        model, data = self.model, self.data
        lower, upper, wraps = self.lower, self.upper, self._wraps
        conv_p2 = min(pos_tol, _CONVERGED_POS_M) ** 2
        conv_r2 = min(rot_tol, _CONVERGED_ROT_RAD) ** 2
        eye = np.eye(self.dof)
        e = np.empty(6)
        best_q, best_cost, best_p2, best_r2 = q, math.inf, math.inf, math.inf
        at_limit = bool(np.any((q <= lower) | (q >= upper)))
        hops = 0
        window_cost, window_start = math.inf, 0
        it = 0
        for it in range(1, max_iters + 1):
            # computeFrameJacobian runs forward kinematics and updates data.oMf[fid].
            J = pin.computeFrameJacobian(model, data, q, fid, _LWA)
            M = data.oMf[fid]
            e[:3] = p_des - M.translation
            e[3:] = pin.log3(R_des @ M.rotation.T)  # rotation error in base-frame axes
            p2, r2 = float(e[:3] @ e[:3]), float(e[3:] @ e[3:])
            cost = float(e @ (w * e))
            if cost < best_cost:
                best_q, best_cost, best_p2, best_r2 = q, cost, p2, r2
            if p2 < conv_p2 and r2 < conv_r2:
                break
            JtW = J.T * w
            H = JtW @ J + (0.5 * cost + _DAMPING) * eye
            g = JtW @ e
            dq = np.linalg.solve(H, g)
            blocked = None
            if at_limit:
                # Freeze joints that the step would push further past a limit, then
                # re-solve for the rest: plain clipping alone stalls against a limit.
                blocked = ((q <= lower) & (dq < 0)) | ((q >= upper) & (dq > 0))
                if blocked.any():
                    free = ~blocked
                    dq = np.zeros_like(dq)
                    if free.any():
                        dq[free] = np.linalg.solve(H[np.ix_(free, free)], g[free])
            step = max(float(dq.max()), -float(dq.min()))
            if step > _MAX_STEP_RAD:
                dq *= _MAX_STEP_RAD / step
            q_new = np.minimum(np.maximum(q + dq, lower), upper)
            at_limit = bool(np.any((q_new <= lower) | (q_new >= upper)))
            moved = q_new - q
            # Stalled: no step left, or the best cost fell by less than _PROGRESS over the
            # last _WINDOW iterations (creeping along a limit in a local minimum).
            if it - window_start >= _WINDOW:
                creeping = best_cost > (1.0 - _PROGRESS) * window_cost
                window_cost, window_start = best_cost, it
            else:
                creeping = False
            if creeping or float(moved @ moved) < _STALL_STEP_RAD ** 2:
                # Stalled. The rotation error takes the short way round; when that runs a
                # joint with more than pi of travel into a limit, the target angle lies
                # the long way round: continue from the same angle minus one turn,
                # clipped (the opposite limit if the range is shorter than a turn).
                if blocked is None or hops >= _MAX_HOPS or not (hop := blocked & wraps).any():
                    break
                turn = np.where(q[hop] >= upper[hop], -2.0 * math.pi, 2.0 * math.pi)
                q_new = q.copy()
                q_new[hop] = np.clip(q[hop] + turn, lower[hop], upper[hop])
                hops += 1
                at_limit = True
                window_cost, window_start = math.inf, it
            q = q_new
        success = best_p2 <= pos_tol ** 2 and best_r2 <= rot_tol ** 2
        return IKSolution(best_q.copy(), bool(success), math.sqrt(best_p2), math.sqrt(best_r2), it)

    def _frame_id(self, frame: Optional[str]) -> int:
        name = self.spec.tcp_frame if frame is None else frame
        fid = self._frame_ids.get(name)
        if fid is None:
            if not isinstance(name, str) or not self.model.existFrame(name):
                raise KinematicsError(f"{self.spec.name} has no frame {name!r}; known frames: "
                                      f"{', '.join(sorted(set(self.frame_names)))}")
            fid = self.model.getFrameId(name)
            self._frame_ids[name] = fid
        return fid

    def _check_q(self, q: Sequence[float]) -> np.ndarray:
        qv = np.asarray(q, dtype=float)
        if qv.shape != (self.dof,) or not np.all(np.isfinite(qv)):
            raise KinematicsError(f"joint vector must be {self.dof} finite angles (radians) in the "
                                  f"order {self.spec.arm_joints}; got shape {qv.shape}: {qv!r}")
        return qv

    @staticmethod
    def _check_target(target_T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        T = np.asarray(target_T, dtype=float)
        if T.shape != (4, 4) or not np.isfinite(T).all():
            raise KinematicsError(f"IK target must be a finite 4x4 pose; got shape {T.shape}")
        if float(np.abs(T[3] - _LAST_ROW).max()) > 1e-6:
            raise KinematicsError(f"IK target's last row must be [0 0 0 1]; got {T[3]}")
        R = T[:3, :3]
        if float(np.abs(R.T @ R - _I3).max()) > 1e-9 or np.linalg.det(R) <= 0:
            # Project onto SO(3) (the paper normalises the target quaternion), but
            # refuse what is not close to a rotation at all.
            U, s, Vt = np.linalg.svd(R)
            if np.linalg.det(U @ Vt) < 0 or float(np.abs(s - 1.0).max()) > 1e-2:
                raise KinematicsError("IK target's 3x3 block is not a rotation matrix "
                                      f"(singular values {np.round(s, 4)})")
            R = U @ Vt
        return T[:3, 3].copy(), R.copy()

    @staticmethod
    def _check_weights(weights: tuple[float, float]) -> np.ndarray:
        wp, wr = (float(v) for v in weights)
        if not (wp > 0 and wr > 0 and np.isfinite(wp) and np.isfinite(wr)):
            raise KinematicsError("IK weights (lambda_p, lambda_r) must be positive; "
                                  f"got {weights}")
        return np.array([wp, wp, wp, wr, wr, wr])


def _rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw: R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _shape_points(geometry) -> np.ndarray:
    box, cyl, sph = (geometry.find(t) for t in ("box", "cylinder", "sphere"))
    if box is not None:
        half = np.array([float(v) for v in box.get("size").split()]) / 2
        corners = [[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
        return np.vstack([[0.0, 0.0, 0.0], np.array(corners) * half])
    if cyl is not None:
        r, h = float(cyl.get("radius")), float(cyl.get("length"))
        a = np.linspace(0, 2 * math.pi, 8, endpoint=False)
        rim = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
        return np.vstack([[0.0, 0.0, 0.0]] + [np.column_stack([rim, np.full(8, z)])
                                                for z in (-h / 2, h / 2)])
    if sph is not None:
        r = float(sph.get("radius"))
        return np.vstack([np.zeros(3), np.eye(3) * r, -np.eye(3) * r])
    return np.zeros((0, 3))


@functools.lru_cache(maxsize=64)
def _collision_points_cached(urdf_path: str, link: str) -> tuple[tuple[float, float, float], ...]:
    root = ET.parse(urdf_path).getroot()
    out = []
    for el in root.findall("link"):
        if el.get("name") != link:
            continue
        for col in el.findall("collision"):
            geom = col.find("geometry")
            if geom is None:
                continue
            origin = col.find("origin")
            xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
            pts = _shape_points(geom) @ _rpy_matrix(*rpy).T + np.asarray(xyz)
            out.extend(tuple(map(float, p)) for p in pts)
    return tuple(out)


def collision_points(urdf_path, link: str) -> np.ndarray:
    """(K, 3) points on ``link``'s collision shapes in the URDF at ``urdf_path`` (see
    :meth:`RobotKinematics.collision_points`)."""
    pts = _collision_points_cached(str(urdf_path), link)
    return np.asarray(pts, dtype=float).reshape(-1, 3)
