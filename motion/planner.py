"""f_plan: from the start state and a goal pose, through the occupancy, to a joint trajectory.

This is the one motion function the tools call (section IV-C of the paper)::

    depth frame --build_occupancy--> M_final --compute_esdf--> Φ
    q_start, goal pose --[escape]--> A* over {Φ >= r_safe} --shortcut--> [dock] --> polyline
    polyline --Slerp orientations--> 7-D waypoints --relaxed IK--> joint path
    joint path --time_parameterise--> JointTrajectory --check against Φ--> PlannedMotion

*Escape and dock.* The search plans for a ball of radius r_safe around the tool centre
point, but a grasp or a place pose is by nature close to things: the table is under a
grasped object, the container's floor under a placed one. So the first and the last
part of a motion are straight lines along the tool's approach axis (+z of the tcp
frame): the *escape* backs the tcp away from the start along -z until the clearance
Φ >= r_safe holds, the *dock* comes in to the goal along +z from the nearest point
back along the axis where it holds. Those two segments need only
``dock_clearance_m`` (1 cm by default): they run where the exclusions of the target,
held object or container have already cleared the map. This is the pre-grasp /
approach pattern every pick-and-place stack uses, made explicit.

*Orientation.* The escape keeps the start orientation, the dock the goal orientation,
and the searched part between them slerps from one to the other by arc length
(shortest arc, :mod:`unimanip.motion.orientation`).

*The check.* Before it is returned, the trajectory is played through forward
kinematics at dense joint-space samples and every sample of the tcp, the gripper body
and the wrist camera is looked up in Φ: each must be at least ``check_clearance_m``
from the nearest occupied voxel (points outside the workspace box count as free, the
ESDF's convention). This is what catches an IK solution that met its tolerance but
swung the wrist through an obstacle.

``collision_free=False`` is the paper's V1 variant: a straight Cartesian line from
start to goal, no occupancy, no check.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

from unimanip.embodiment import JointTrajectory, Observation
from unimanip.errors import (ConfigError, GoalBlockedError, OutsideWorkspaceError, PlanningError,
                             StartBlockedError, TrajectoryCheckError, UnreachableError)
from unimanip.motion.esdf import compute_esdf, esdf_at, free_space
from unimanip.motion.grid import VoxelGrid
from unimanip.motion.ik import IKResult, RelaxedIK, RelaxedIKConfig
from unimanip.motion.kinematics import RobotKinematics
from unimanip.motion.occupancy import ExclusionBox, OccupancyConfig, OccupancyMap, build_occupancy
from unimanip.motion.orientation import poses_from_waypoints, waypoints_7d
from unimanip.motion.search import SearchResult, plan_voxel_path
from unimanip.motion.smoothing import path_length, resample_path, shortcut_path
from unimanip.motion.trajectory import time_parameterise

log = logging.getLogger(__name__)

_CHECK_FRAMES = ("gripper_base", "wrist_camera_link")
"""Robot frames besides the tcp whose positions the final check looks up in Φ."""
HOUSING_CLEARANCE_M = 0.001
"""The points of the checked frames' collision shapes must be out of every voxel seen
occupied (Φ there counts as 0, elsewhere as free); check_clearance_m is for the frames'
origins."""


@dataclass(frozen=True)
class PlannerConfig:
    """Switches and numbers of f_plan (defaults are the paper's where it gives them)."""

    collision_free: bool = True
    """CFP: plan around the occupancy. False = V1's straight line, unchecked."""
    r_safe_m: float = 0.05
    """Clearance the searched part keeps from every occupied voxel, Φ(u) >= r_safe, metres."""
    held_clearance_m: float = 0.02
    """Clearance the searched part of a carry keeps around the held object's points
    (:mod:`unimanip.motion.held`), metres; at most r_safe."""
    dock_clearance_m: float = 0.01
    """Clearance the straight escape and dock segments keep, metres."""
    max_dock_m: float = 0.25
    """Longest escape or dock segment along the approach axis, metres."""
    check_clearance_m: float = 0.005
    """Clearance every checked robot point keeps along the final trajectory, metres."""
    waypoint_step_m: float = 0.02
    """Largest Cartesian distance between IK waypoints, metres."""
    max_joint_step_rad: float = 0.35
    """Largest change of any joint between neighbouring waypoints; more means the IK
    switched arm configuration, which a straight joint interpolation would sweep."""
    speed_scale: float = 0.5
    """Fraction of the joint velocity and acceleration limits the trajectory uses."""
    acceleration_limit_radps2: float = 4.0
    """Joint acceleration limit (all joints), rad/s^2, before ``speed_scale``."""
    check_step_rad: float = 0.02
    """Joint-space spacing of the final check's samples, radians."""
    transit_ceiling_m: float = 0.30
    """Highest tcp height (F_b z) the searched part may use, metres. The arm's reach
    shrinks with height (the A1 reaches only about 0.3 m out at a 0.35 m tcp height), so
    a path searched higher can fail IK; a start or goal above it (an observation pose)
    is joined to it by a vertical segment."""
    search_backend: str = "c"
    """A* implementation: ``"c"`` (compiled) or ``"python"`` (the heapq reference)."""
    occupancy: OccupancyConfig = field(default_factory=OccupancyConfig)
    ik: RelaxedIKConfig = field(default_factory=RelaxedIKConfig)

    def __post_init__(self) -> None:
        for name in ("r_safe_m", "dock_clearance_m", "max_dock_m", "waypoint_step_m",
                     "transit_ceiling_m",
                     "max_joint_step_rad", "speed_scale", "acceleration_limit_radps2",
                     "check_step_rad"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"PlannerConfig.{name} must be a positive number; got {v!r}")
        if not (isinstance(self.held_clearance_m, (int, float))
                and 0 <= self.held_clearance_m <= self.r_safe_m):
            raise ConfigError(f"PlannerConfig.held_clearance_m must be in [0, r_safe_m]; got "
                              f"{self.held_clearance_m!r}")
        if self.check_clearance_m < 0:
            raise ConfigError("PlannerConfig.check_clearance_m must be >= 0")
        if self.speed_scale > 1:
            raise ConfigError(f"PlannerConfig.speed_scale is a fraction of the limits (0, 1]; "
                              f"got {self.speed_scale}")


@dataclass
class PlannedMotion:
    """What f_plan returns: the trajectory and everything that led to it."""

    trajectory: JointTrajectory
    """Time-stamped joint path from ``q_start``, within velocity/acceleration limits."""
    path_m: np.ndarray
    """(M, 3) tcp polyline in F_b, metres: escape, searched part, dock."""
    waypoints: np.ndarray
    """(L, 7) [x, y, z, qx, qy, qz, qw] IK targets in F_b (the polyline resampled)."""
    ik: list[IKResult]
    """One relaxed-IK result per waypoint."""
    collision_free: bool
    """Whether the path was planned around the occupancy (False: V1's straight line)."""
    search: Optional[SearchResult] = None
    """The voxel search (None for a straight line or when start and goal coincide)."""
    escape_m: float = 0.0
    """Length of the straight escape from the start along -approach, metres."""
    dock_m: float = 0.0
    """Length of the straight dock into the goal along +approach, metres."""
    min_clearance_m: float = math.inf
    """Smallest Φ over the checked robot points along the trajectory, metres."""
    timings_ms: dict[str, float] = field(default_factory=dict)
    """Wall time per stage, milliseconds."""

    @property
    def relaxed_waypoints(self) -> int:
        """How many waypoints the IK accepted only at a relaxed tolerance."""
        return sum(1 for r in self.ik if r.relaxed)

    @property
    def goal_error(self) -> tuple[float, float]:
        """(position m, rotation rad) error of the last waypoint's IK solution."""
        return self.ik[-1].pos_err_m, self.ik[-1].rot_err_rad


class MotionPlanner:
    """f_plan for one arm. Not thread-safe (pinocchio data is shared)."""

    def __init__(self, kinematics: RobotKinematics, config: Optional[PlannerConfig] = None):
        self.kin = kinematics
        self.spec = kinematics.spec
        self.config = config or PlannerConfig()
        self.ik = RelaxedIK(kinematics, self.config.ik)
        self._vmax = np.asarray(self.spec.velocity_limits, dtype=float)
        self._amax = np.full(self.spec.dof, self.config.acceleration_limit_radps2)
        self._check_frames = tuple(f for f in _CHECK_FRAMES if f in kinematics.frame_names)
        # Each checked frame is looked up at its origin and over its collision shapes (a
        # camera housing 9 cm long clears an obstacle by less than its origin does).
        self._check_points = {f: np.vstack([np.zeros((1, 3)), kinematics.collision_points(f)])
                              for f in self._check_frames}

    # --- the whole call ----------------------------------------------------------------

    def plan_from_observation(self, obs: Observation, goal_T: np.ndarray,
                              exclude_pixel_masks: Sequence[np.ndarray] = (),
                              exclude_boxes: Sequence[ExclusionBox] = ()) -> PlannedMotion:
        """Depth frame to trajectory: occupancy and ESDF of ``obs``, then :meth:`plan`.

        The gripper's own fingers, which the wrist camera sees at the bottom of its
        image, are dropped from the cloud (a box around them at the observed joints).
        """
        t0 = time.perf_counter()
        q = np.asarray(obs.joint_positions, dtype=float)
        if not self.config.collision_free:
            return self.plan(q, goal_T)
        boxes = [*exclude_boxes, self.gripper_box(q)]
        occ = build_occupancy(obs.depth, obs.intrinsics.K, obs.base_T_camera,
                              self.config.occupancy, exclude_pixel_masks, boxes)
        motion = self.plan(q, goal_T, occ)
        for k in ("depth_filter", "backproject", "voxelise", "closing", "gravity", "unknown",
                  "exclusions"):
            if k in occ.timings_ms:
                motion.timings_ms[f"occupancy.{k}"] = occ.timings_ms[k]
        motion.timings_ms["occupancy"] = occ.timings_ms.get("total", float("nan"))
        motion.timings_ms["total"] = (time.perf_counter() - t0) * 1e3
        return motion

    def gripper_box(self, q: Sequence[float], margin_m: float = 0.03) -> ExclusionBox:
        """The gripper's fingers and housing as an oriented box in F_b at joints ``q``.

        It spans the tcp frame from the fingertips back to the flange, as wide as the
        fully open fingers, plus ``margin_m``; its points are dropped before voxelising.
        The wrist camera sees the finger pads' edges obliquely and noisily; a point kept
        there would, after the gravity fill, stand as a pillar under each finger, so the
        margin ahead of the fingertips is generous (3 cm).
        """
        T_tcp = self.kin.fk(q)
        flange = self.kin.frame_pose(q, self.spec.flange_link)[:3, 3]
        back = float(np.linalg.norm(flange - T_tcp[:3, 3]))
        half_width = self.spec.gripper_max_width_m / 2 + 0.02 + margin_m
        # The pads reach 2.5 cm past the tcp; the box runs from there to the flange.
        front, rear = 0.025 + margin_m, back
        centre = T_tcp.copy()
        centre[:3, 3] = T_tcp[:3, 3] + T_tcp[:3, 2] * (front - rear) / 2
        return ExclusionBox(centre, (0.02 + margin_m, half_width, (front + rear) / 2),
                            drop_points=True, label="gripper")

    # --- f_plan ------------------------------------------------------------------------

    def plan(self, q_start: Sequence[float], goal_T: np.ndarray,
             occupancy: Optional[OccupancyMap] = None,
             phi_m: Optional[np.ndarray] = None) -> PlannedMotion:
        """f_plan(p_s, p_t, M_occ): a checked joint trajectory from ``q_start`` to ``goal_T``.

        ``goal_T`` is the tcp goal (4x4, F_b). With ``collision_free`` (the default) an
        ``occupancy`` is required; its ESDF is computed unless ``phi_m`` is given.
        Raises StartBlockedError / GoalBlockedError / NoPathError / OutsideWorkspaceError
        (search), UnreachableError (IK), TrajectoryCheckError (final check) and
        PlanningError for malformed input, each saying what to change.
        """
        t_all = time.perf_counter()
        cfg = self.config
        timings: dict[str, float] = {}
        q0 = self._check_q(q_start)
        goal = self._check_goal(goal_T)
        start_T = self.kin.fk(q0)
        phi = None
        grid: Optional[VoxelGrid] = None
        if cfg.collision_free:
            if occupancy is None:
                raise PlanningError("collision-free planning needs an occupancy map: build one "
                                    "with build_occupancy() or plan_from_observation(), or set "
                                    "collision_free=False for a straight line")
            grid = occupancy.grid
            for which, T in (("start", start_T), ("goal", goal)):
                if not grid.contains(T[:3, 3])[0]:
                    raise OutsideWorkspaceError(
                        f"the {which} tcp position {np.round(T[:3, 3], 3).tolist()} m is outside "
                        f"the planning workspace {np.round(grid.lower_m, 3).tolist()}.."
                        f"{np.round(grid.upper_m, 3).tolist()} m; choose a goal inside it or "
                        "enlarge OccupancyConfig's workspace")
        # The goal first: an unreachable goal is the commonest refusal and the cheapest to
        # find, and it deserves its own message rather than "waypoint 13 of 19".
        t = time.perf_counter()
        goal_ik = self.ik.solve(goal, q0)
        timings["goal_ik"] = (time.perf_counter() - t) * 1e3
        if not goal_ik.success:
            raise UnreachableError(
                f"the arm cannot reach the goal at {np.round(goal[:3, 3], 3).tolist()} m with "
                f"that orientation: {goal_ik.reason}. Choose a pose within reach "
                f"({self.spec.min_reach_m}-{self.spec.reach_m} m from the base axis for top-down "
                "grasps)")
        search: Optional[SearchResult] = None
        escape_len = dock_len = 0.0
        if cfg.collision_free:
            t = time.perf_counter()
            phi = compute_esdf(occupancy) if phi_m is None else np.asarray(phi_m)
            timings["esdf"] = (time.perf_counter() - t) * 1e3
            escape = self._straight_clear(phi, grid, start_T, "start")
            dock = self._straight_clear(phi, grid, goal, "goal")
            escape_len = float(np.linalg.norm(escape - start_T[:3, 3]))
            dock_len = float(np.linalg.norm(dock - goal[:3, 3]))
            # Above the transit ceiling, straight down (up) to it, then search below it.
            phi_search, ceiling = self._below_ceiling(phi, grid)
            head = [start_T[:3, 3], escape, *self._drop_to(escape, ceiling, phi, grid, "start")]
            tail = [*self._drop_to(dock, ceiling, phi, grid, "goal")[::-1], dock, goal[:3, 3]]
            t = time.perf_counter()
            mid, search = plan_voxel_path(phi_search, grid, head[-1], tail[0], cfg.r_safe_m,
                                          backend=cfg.search_backend)
            timings["search"] = (time.perf_counter() - t) * 1e3
            t = time.perf_counter()
            mid = shortcut_path(mid, free_space(phi_search, cfg.r_safe_m), grid)
            timings["smoothing"] = (time.perf_counter() - t) * 1e3
            path = _join(np.vstack(head[:-1]), mid, np.vstack(tail[1:]))
            t = time.perf_counter()
            waypoints = self._waypoints(start_T, goal, np.vstack(head), mid, np.vstack(tail))
            timings["orientation"] = (time.perf_counter() - t) * 1e3
        else:
            path = np.vstack([start_T[:3, 3], goal[:3, 3]])
            t = time.perf_counter()
            waypoints = waypoints_7d(resample_path(path, cfg.waypoint_step_m), start_T, goal)
            timings["orientation"] = (time.perf_counter() - t) * 1e3
        t = time.perf_counter()
        ik = self._solve_ik(waypoints, q0)
        timings["ik"] = (time.perf_counter() - t) * 1e3
        t = time.perf_counter()
        qs = np.vstack([q0, *[r.q for r in ik]])
        traj = time_parameterise(qs, self._vmax, self._amax, cfg.speed_scale)
        timings["timing"] = (time.perf_counter() - t) * 1e3
        min_clear = math.inf
        if cfg.collision_free:
            t = time.perf_counter()
            min_clear = self._check(traj, phi, grid, occupancy.occupied & ~occupancy.unknown)
            timings["check"] = (time.perf_counter() - t) * 1e3
        timings["plan"] = (time.perf_counter() - t_all) * 1e3
        timings["total"] = timings["plan"]
        motion = PlannedMotion(traj, path, waypoints, ik, cfg.collision_free, search,
                               escape_len, dock_len, min_clear, timings)
        log.debug("planned %d waypoints (%.3f m, %d relaxed) in %.1f ms", len(waypoints),
                  path_length(path), motion.relaxed_waypoints, timings["plan"])
        return motion

    # --- stages ------------------------------------------------------------------------

    def _straight_clear(self, phi: np.ndarray, grid: VoxelGrid, T: np.ndarray,
                        which: str) -> np.ndarray:
        """The nearest point back along the approach axis from ``T`` with Φ >= r_safe.

        Every sample between it and ``T`` must keep ``dock_clearance_m``. Raises
        Start/GoalBlockedError naming what blocks it.
        """
        cfg = self.config
        p0, back = T[:3, 3], -T[:3, 2]
        step = grid.resolution_m / 2
        n = int(math.ceil(cfg.max_dock_m / step))
        pts = p0 + np.outer(np.arange(n + 1) * step, back)
        inside = grid.contains(pts)
        vals = np.full(len(pts), np.inf)
        if inside.any():
            vals[inside] = esdf_at(phi, grid, pts[inside], method="nearest")
        err = StartBlockedError if which == "start" else GoalBlockedError
        for i, v in enumerate(vals):
            if v >= cfg.r_safe_m and inside[i]:
                return pts[i]
            if v < cfg.dock_clearance_m - 1e-6:  # a voxel-face neighbour is exactly r away
                where = "at" if i == 0 else f"{i * step:.3f} m back along the approach axis from"
                raise err(f"the {which} pose is blocked: an occupied voxel is {v:.3f} m from the "
                          f"tcp {where} {np.round(p0, 3).tolist()} m (needs "
                          f"{cfg.dock_clearance_m} m); exclude the target / held object / "
                          "container from the occupancy, or move the pose away from obstacles")
            if not inside[i]:
                break
        raise err(f"no clear point within {cfg.max_dock_m} m back along the approach axis from "
                  f"the {which} {np.round(p0, 3).tolist()} m has the clearance r_safe = "
                  f"{cfg.r_safe_m} m inside the workspace; lower r_safe or enlarge max_dock_m")

    def _below_ceiling(self, phi: np.ndarray, grid: VoxelGrid) -> tuple[np.ndarray, float]:
        """Φ with every voxel above the transit ceiling blocked, and the ceiling height."""
        cfg = self.config
        k = int(math.floor((cfg.transit_ceiling_m - grid.origin_m[2]) / grid.resolution_m))
        if k >= grid.shape[2]:
            return phi, float(grid.upper_m[2])
        k = max(k, 0)
        out = np.array(phi, dtype=np.float32, copy=True)
        out[:, :, k:] = 0.0
        return out, grid.origin_m[2] + (k - 0.5) * grid.resolution_m

    def _drop_to(self, p: np.ndarray, ceiling_m: float, phi: np.ndarray, grid: VoxelGrid,
                 which: str) -> list[np.ndarray]:
        """[p straight below ``p`` at the ceiling] if ``p`` is above it, else []; checked."""
        if p[2] <= ceiling_m:
            return []
        low = np.array([p[0], p[1], ceiling_m])
        n = int(math.ceil((p[2] - ceiling_m) / (grid.resolution_m / 2))) + 1
        pts = np.linspace(p, low, n)
        inside = grid.contains(pts)
        vals = np.full(n, np.inf)
        if inside.any():
            vals[inside] = esdf_at(phi, grid, pts[inside], method="nearest")
        if vals.min() < self.config.r_safe_m:
            err = StartBlockedError if which == "start" else GoalBlockedError
            raise err(f"the {which} is above the transit ceiling ({self.config.transit_ceiling_m} "
                      f"m) and the way straight down to it from {np.round(p, 3).tolist()} m comes "
                      f"within {vals.min():.3f} m of an obstacle; raise transit_ceiling_m or "
                      "start lower")
        return [low]

    def _waypoints(self, start_T, goal_T, head: np.ndarray, mid: np.ndarray,
                   tail: np.ndarray) -> np.ndarray:
        """7-D IK targets: ``head`` at the start orientation, Slerp along ``mid``, ``tail``
        at the goal's. ``head`` ends where ``mid`` starts, ``tail`` starts where it ends."""
        step = self.config.waypoint_step_m
        parts = []
        h = _dedup(head)
        if len(h) > 1:
            parts.append(_with_orientation(resample_path(h, step)[1:], start_T))
        m = resample_path(mid, step) if len(mid) > 1 else mid
        if len(m) > 1:
            parts.append(waypoints_7d(m, start_T, goal_T)[1:])
        tl = _dedup(tail)
        if len(tl) > 1:
            parts.append(_with_orientation(resample_path(tl, step)[1:], goal_T))
        if not parts:  # start == goal
            parts.append(_with_orientation(goal_T[:3, 3][None], goal_T))
        return np.vstack(parts)

    def _solve_ik(self, waypoints: np.ndarray, q0: np.ndarray) -> list[IKResult]:
        results = self.ik.solve_path(waypoints, q0)
        last = results[-1]
        if not last.success:
            raise UnreachableError(
                f"the arm can reach the goal but not the path to it, at "
                f"{np.round(waypoints[last.waypoint, :3], 3).tolist()} m: {last.reason}. The "
                "path runs near the edge of the workspace; choose a start or goal nearer the "
                "middle of the reach")
        prev = q0
        for r in results:
            jump = float(np.max(np.abs(r.q - prev)))
            if jump > self.config.max_joint_step_rad:
                raise UnreachableError(
                    f"the IK changes arm configuration at waypoint {r.waypoint} of "
                    f"{len(waypoints)} ({jump:.2f} rad in one step, allowed "
                    f"{self.config.max_joint_step_rad}): the path passes a joint limit or a "
                    "singularity; choose a goal orientation nearer the current one")
            prev = r.q
        return results

    def _robot_points(self, traj: JointTrajectory):
        """The checked robot points along ``traj`` at joint-space steps of at most
        ``check_step_rad``: (points (N, 3) F_b, frame-origin mask (N,), frame index of
        each point (N,), the frame names, samples)."""
        q = traj.positions
        samples = [q[:1]]
        for a, b in zip(q[:-1], q[1:]):
            n = max(1, int(math.ceil(float(np.max(np.abs(b - a))) / self.config.check_step_rad)))
            s = np.linspace(0.0, 1.0, n + 1)[1:, None]
            samples.append(a + s * (b - a))
        qs = np.vstack(samples)
        frames = (self.spec.tcp_frame, *self._check_frames)
        local = [np.zeros((1, 3)), *(self._check_points[f] for f in self._check_frames)]
        owner = np.concatenate([np.full(len(o), i) for i, o in enumerate(local)])
        pts = []
        for qi in qs:
            for f, offsets in zip(frames, local):
                T = self.kin.frame_pose(qi, f)
                pts.append(offsets @ T[:3, :3].T + T[:3, 3])
        is_origin = np.concatenate([[True], *[[True] + [False] * (len(o) - 1) for o in local[1:]]])
        return (np.vstack(pts), np.tile(is_origin, len(qs)), np.tile(owner, len(qs)), frames,
                len(qs))

    def _check(self, traj: JointTrajectory, phi: np.ndarray, grid: VoxelGrid,
               observed: Optional[np.ndarray] = None) -> float:
        """Smallest Φ over tcp/gripper/camera along the trajectory; raises if below the
        limit, or if a point of their collision shapes is in a voxel ``observed``
        occupied (default: any occupied voxel, Φ = 0)."""
        flat, origin, owner, frames, n = self._robot_points(traj)
        # Frame origins keep check_clearance_m (Φ interpolated); the points of their
        # collision shapes must only stay out of what was *seen* occupied: a housing
        # corner near the table at a grasp is next to the conservative unknown space
        # by design (the tcp's own clearance covers that).
        need = np.where(origin, self.config.check_clearance_m, HOUSING_CLEARANCE_M)
        inside = grid.contains(flat)
        vals = np.full(len(flat), np.inf)
        if (inside & origin).any():
            vals[inside & origin] = esdf_at(phi, grid, flat[inside & origin], method="trilinear")
        shape = inside & ~origin
        if shape.any():
            vals[shape] = np.where(_in_voxels(observed if observed is not None
                                              else np.asarray(phi) <= 0, grid, flat[shape]),
                                   0.0, np.inf)
        worst = int(np.argmin(vals - need))
        min_clear = float(vals[worst])
        if min_clear < need[worst]:
            raise TrajectoryCheckError(
                f"the planned trajectory brings the {frames[int(owner[worst])]} within "
                f"{min_clear:.3f} m of an occupied voxel at {np.round(flat[worst], 3).tolist()} m "
                f"(sample {int(np.cumsum(origin)[worst] - 1) // len(frames)} of {n}; limit "
                f"{need[worst]} m); it was not executed. Exclude what the gripper is meant to "
                "touch, or raise r_safe")
        return min_clear

    def check_seen(self, traj: JointTrajectory, occupancy: OccupancyMap) -> None:
        """Raise TrajectoryCheckError if any checked robot point (tcp, gripper and camera,
        origins and collision shapes) along ``traj`` enters a voxel ``occupancy`` *saw*
        occupied (its unknown space does not count): the check for a straight move whose
        way is not planned, e.g. a hand coming down leaning beside a post."""
        flat, _, owner, frames, _ = self._robot_points(traj)
        grid = occupancy.grid
        inside = grid.contains(flat)
        hit = np.zeros(len(flat), dtype=bool)
        if inside.any():
            hit[inside] = _in_voxels(occupancy.occupied & ~occupancy.unknown, grid, flat[inside])
        if hit.any():
            i = int(np.argmax(hit))
            raise TrajectoryCheckError(
                f"the straight move brings the {frames[int(owner[i])]} into an occupied voxel "
                f"at {np.round(flat[i], 3).tolist()} m; it was not executed")

    # --- input checks ------------------------------------------------------------------

    def _check_q(self, q) -> np.ndarray:
        qv = np.asarray(q, dtype=float)
        if qv.shape != (self.spec.dof,) or not np.all(np.isfinite(qv)):
            raise PlanningError(f"start joints must be {self.spec.dof} finite angles (radians); "
                                f"got {np.asarray(q).shape}")
        if not self.spec.within_limits(qv, tol=1e-3):
            raise PlanningError(f"start joints {np.round(qv, 3).tolist()} are outside the joint "
                                f"limits of {self.spec.name}")
        return np.clip(qv, self.kin.lower, self.kin.upper)

    @staticmethod
    def _check_goal(goal_T) -> np.ndarray:
        T = np.asarray(goal_T, dtype=float)
        if T.shape != (4, 4) or not np.isfinite(T).all():
            raise PlanningError(f"the goal must be a finite 4x4 pose in the base frame; got "
                                f"shape {T.shape}" + ("" if T.shape != (4, 4) else " with NaN"))
        R = T[:3, :3]
        if np.abs(R.T @ R - np.eye(3)).max() > 1e-3 or np.linalg.det(R) <= 0 or \
                np.abs(T[3] - [0, 0, 0, 1]).max() > 1e-9:
            raise PlanningError("the goal's rotation is not a rotation matrix (non-unit or "
                                "reflected axes); normalise its quaternion before planning")
        return T


def _in_voxels(mask: np.ndarray, grid: VoxelGrid, points_m: np.ndarray) -> np.ndarray:
    """(N,) bool: whether each point (inside the grid) falls in a True voxel of ``mask``."""
    idx = grid.index_of(points_m)
    return np.asarray(mask)[idx[:, 0], idx[:, 1], idx[:, 2]]


def _dedup(points: np.ndarray) -> np.ndarray:
    """The polyline without consecutive repeated points."""
    p = np.atleast_2d(points)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-9])
    return p[keep]


def _join(*parts: np.ndarray) -> np.ndarray:
    return _dedup(np.vstack([np.atleast_2d(p) for p in parts]))


def _with_orientation(points: np.ndarray, T: np.ndarray) -> np.ndarray:
    q = waypoints_7d(np.vstack([T[:3, 3], T[:3, 3]]), T, T)[0, 3:]
    return np.hstack([points, np.tile(q, (len(points), 1))])


def poses_of(motion: PlannedMotion) -> np.ndarray:
    """(L, 4, 4) IK target poses of a planned motion (for pictures and tests)."""
    return poses_from_waypoints(motion.waypoints)
