"""What the motion tools share: planners per speed, the occupancy of a chosen frame, and
executing a trajectory with a report.

The tools never build trajectories themselves; they ask f_plan
(:class:`unimanip.motion.planner.MotionPlanner`) for one, in one of two modes:
``planned`` (the variant's mode: collision-free through the occupancy when CFP is on,
a straight line when it is off -- the paper's V1) and ``line`` (a straight Cartesian
line through the relaxed IK, for the short vertical approach, lift and retreat moves
whose path is known to be clear because the arm just came along it, and for
``operate``'s relative increments).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from typing import Optional, Sequence

import numpy as np

from unimanip.embodiment import Embodiment, Observation, TrajectoryResult, TrajectoryStatus
from unimanip.errors import (GoalBlockedError, NoPathError, OutsideWorkspaceError, PlanningError,
                             StartBlockedError, TrajectoryCheckError, UniManipError,
                             UnreachableError)
from unimanip.memory.sosg import Role
from unimanip.motion.esdf import compute_esdf
from unimanip.motion.held import box_sample_points, carry_phi, headings_between
from unimanip.motion.kinematics import RobotKinematics
from unimanip.motion.occupancy import ExclusionBox, OccupancyMap, build_occupancy
from unimanip.motion.planner import MotionPlanner, PlannedMotion, PlannerConfig
from unimanip.motion.trajectory import smoothstep_move
from unimanip.motion.views import look_at, project

log = logging.getLogger(__name__)


def planning_failure(exc: PlanningError) -> str:
    """The tool failure kind of a planning error (reflection maps it to a diagnosis)."""
    if isinstance(exc, (UnreachableError, OutsideWorkspaceError)):
        return "unreachable"
    if isinstance(exc, (StartBlockedError, GoalBlockedError, NoPathError, TrajectoryCheckError)):
        return "no_path"
    return "unreachable"


def trajectory_failure(res: TrajectoryResult) -> str:
    return {TrajectoryStatus.CONTACT: "collision", TrajectoryStatus.LIMIT: "limit",
            TrajectoryStatus.TIMEOUT: "blocked"}.get(res.status, "")


class MotionService:
    """f_plan for the tools: one planner per (mode, speed), occupancy per frame, cached."""

    def __init__(self, kinematics: RobotKinematics, config: Optional[PlannerConfig] = None):
        self.kin = kinematics
        self.config = config or PlannerConfig()
        self._planners: dict[tuple[bool, float], MotionPlanner] = {}

    @property
    def collision_free(self) -> bool:
        return self.config.collision_free

    def planner(self, collision_free: bool, speed_scale: float) -> MotionPlanner:
        key = (bool(collision_free and self.config.collision_free), round(speed_scale, 4))
        if key not in self._planners:
            self._planners[key] = MotionPlanner(
                self.kin, replace(self.config, collision_free=key[0], speed_scale=key[1]))
        return self._planners[key]

    def occupancy(self, obs: Observation, exclude: Sequence[ExclusionBox] = ()) -> OccupancyMap:
        """M_final of one frame, minus the gripper (at the frame's joints) and ``exclude``."""
        p = self.planner(True, self.config.speed_scale)
        boxes = [*exclude, p.gripper_box(obs.joint_positions)]
        return build_occupancy(obs.depth, obs.intrinsics.K, obs.base_T_camera,
                               self.config.occupancy, (), boxes)

    def plan(self, q_start, goal_T: np.ndarray, speed_scale: float,
             obs: Optional[Observation] = None, exclude: Sequence[ExclusionBox] = (),
             straight: bool = False, held: Optional[HeldReach] = None) -> PlannedMotion:
        """A checked trajectory to ``goal_T``: through the occupancy of ``obs`` (CFP on and
        not ``straight``), else a straight line. With ``held``, the searched part keeps
        the held object ``PlannerConfig.held_clearance_m`` clear as well as the tcp
        r_safe (:mod:`unimanip.motion.held`). Raises PlanningError subclasses."""
        if straight or not self.config.collision_free or obs is None:
            return self.planner(False, speed_scale).plan(q_start, goal_T)
        if held is not None:
            exclude = [*exclude, held.box]
        occ = self.occupancy(obs, exclude)
        planner = self.planner(True, speed_scale)
        if held is None:
            return planner.plan(q_start, goal_T, occ)
        start_T = self.kin.fk(q_start)
        headings = headings_between(yaw_of_T(start_T), yaw_of_T(np.asarray(goal_T)))
        phi = carry_phi(compute_esdf(occ), occ.grid, held.points_m - start_T[:3, 3], headings,
                        self.config.r_safe_m, self.config.held_clearance_m)
        return planner.plan(q_start, goal_T, occ, phi_m=phi)


    def check_seen(self, trajectory, obs: Optional[Observation],
                   exclude: Sequence[ExclusionBox] = ()) -> None:
        """With CFP on and a frame, raise TrajectoryCheckError if ``trajectory`` (a
        straight move, not planned through the occupancy) takes the hand into something
        ``obs`` saw; nothing otherwise (V1 moves unchecked)."""
        if not self.config.collision_free or obs is None:
            return
        self.planner(True, self.config.speed_scale).check_seen(trajectory,
                                                               self.occupancy(obs, exclude))


def yaw_of_T(T: np.ndarray) -> float:
    """Heading of a pose's x axis about F_b's z, radians."""
    return math.atan2(T[1, 0], T[0, 0])


def frames_seeing(frames: Sequence[Observation], points_m: np.ndarray, k: int = 3,
                  margin_px: int = 4) -> list[Observation]:
    """Up to ``k`` of ``frames``, best first: the most of ``points_m`` (N, 3) in view (by
    ``margin_px``), then the most nearly straight down, then the latest."""
    ranked = []
    pts = np.atleast_2d(points_m)
    for i, obs in enumerate(frames):
        K = obs.intrinsics.K
        w, h = obs.intrinsics.width, obs.intrinsics.height
        seen = 0
        for p in pts:
            uv = project(obs.base_T_camera, K, p)
            if uv is not None and margin_px <= uv[0] < w - margin_px and margin_px <= uv[1] < h - margin_px:
                seen += 1
        down = -float(obs.base_T_camera[2, 2])  # optical axis . (-z): 1 = straight down
        ranked.append(((seen, down, i), obs))
    ranked.sort(key=lambda r: r[0], reverse=True)
    return [obs for _, obs in ranked[:k]]


TRANSIT_VIEW_STEP_M = 0.04
"""Spacing of the table points under a transit that :func:`transit_views` counts, metres."""


def transit_views(ctx, goal_m, points_m: Optional[np.ndarray] = None,
                  k: int = 2) -> list[Observation]:
    """The frames to plan a transit from the tcp to ``goal_m`` (F_b) through, best first:
    those seeing the most of the straight way there and of the table under it (where
    something standing in the way would be: a frame that missed it leaves it unknown,
    and unknown space above the occupancy's ceiling counts as free) and of ``points_m``."""
    now = ctx.body.state().base_T_tcp[:3, 3]
    goal = np.asarray(goal_m, dtype=float)
    n = max(2, int(np.ceil(np.linalg.norm((goal - now)[:2]) / TRANSIT_VIEW_STEP_M)) + 1)
    way = np.linspace(now, goal, n)
    # The way itself and the table under it: the view narrows towards the camera, so a
    # frame that sees the table there may still cut off the top of a post standing on it.
    pts = np.vstack([way, way * [1.0, 1.0, 0.0]])
    if points_m is not None:
        pts = np.vstack([pts, np.atleast_2d(points_m)])
    return frames_seeing(ctx.frames, pts, k=k)


def in_view(obs: Observation, point_m, margin: float = 0.06, finger_band: float = 0.22) -> bool:
    """Whether ``point_m`` (F_b) projects inside ``obs``'s image, ``margin`` (a fraction)
    from its sides and above the bottom ``finger_band``, which the fingers hide."""
    uv = project(obs.base_T_camera, obs.intrinsics.K, point_m)
    if uv is None:
        return False
    w, h = obs.intrinsics.width, obs.intrinsics.height
    return margin * w <= uv[0] <= (1 - margin) * w and margin * h <= uv[1] <= (1 - finger_band) * h


def box_corners(centre_m: np.ndarray, extents_m: np.ndarray, R: np.ndarray | None = None) -> np.ndarray:
    """The 8 corners (8, 3) of a box with full side lengths ``extents_m``."""
    R = np.eye(3) if R is None else R
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return centre_m + (signs * np.asarray(extents_m) / 2) @ R.T


def execute(body: Embodiment, motion: PlannedMotion) -> TrajectoryResult:
    return body.follow_joint_trajectory(motion.trajectory, stop_on_contact=True)


def yaws_by_margin(service: MotionService, position_m, yaws: Sequence[float], q_seed,
                   speed_scale: float = 0.5, min_margin_rad: float = 0.25) -> list[float]:
    """Of top-down headings ``yaws`` at ``position_m``, the reachable ones, best first.

    A two-finger gripper closes the same way at yaw and yaw + pi (and a round or square
    object also a quarter turn on), but the arm does not: one heading puts the last joint
    near its limit, so that the next transit drives it past the limit and the IK flips the
    wrist mid-path; another needs the wrist to turn half round on the way. Headings whose
    goal configuration keeps every joint ``min_margin_rad`` inside its limits come first,
    by least joint travel from ``q_seed`` (the oracle's rule); the rest follow by margin.
    """
    from unimanip.geometry import top_down

    ik = service.planner(False, speed_scale).ik
    lo, hi = np.asarray(service.kin.lower), np.asarray(service.kin.upper)
    q0 = np.asarray(q_seed, dtype=float)
    roomy, tight = [], []
    for yaw in yaws:
        sol = ik.solve(top_down(position_m, yaw), q0)
        if not sol.success:
            continue
        margin = float(np.min(np.minimum(sol.q - lo, hi - sol.q)))
        travel = float(np.max(np.abs(sol.q - q0)))
        (roomy if margin >= min_margin_rad else tight).append((travel, -margin, yaw))
    return [y for *_, y in sorted(roomy)] + [y for *_, y in sorted(tight, key=lambda t: t[1])]


LOOK_HEIGHT_M = 0.40
"""Camera height of a closer look (before a grasp or a place, to verify), metres."""


HOLD_MIN_OPENING_M = 0.002
"""Finger opening under which the gripper holds nothing, metres (the tools' and the
verifier's threshold)."""


def follow_held(ctx, source: str) -> None:
    """Keep the held object's node where it hangs under the tcp now (its top
    ``ctx.held_hang_m`` ... its centre half its height lower), so that a later look
    matches it rather than a stale spot. Nothing for a held fixture (a handle): it does
    not move with the hand."""
    from unimanip.memory.sosg import ROBOT_ID, Relation, Role

    if not ctx.holding or ctx.holding not in ctx.sosg:
        return
    node = ctx.sosg.get(ctx.holding)
    if node.role in (Role.ARTICULATED, Role.FIXTURE):
        return
    obs = ctx.body.state()
    if obs.gripper_opening_m < HOLD_MIN_OPENING_M:
        # The fingers met: it fell on the way. Where it lies is unknown until perception
        # finds it again, so the node is gone rather than hanging under the hand.
        ctx.sosg.remove_edges(source=ROBOT_ID, relation=Relation.HOLDING)
        ctx.sosg.mark_absent(node.id, obs.stamp_s, source=source)
        ctx.log(f"{node.id} is no longer between the fingers")
        ctx.holding = None
        ctx.held_hang_m = 0.0
        return
    T = node.pose.copy()
    T[:3, 3] = obs.base_T_tcp[:3, 3] - [0.0, 0.0, ctx.held_hang_m - node.kinematic.extents_m[2] / 2]
    ctx.sosg.update_pose(node.id, T, obs.stamp_s, source=source)


LOOK_CLEAR_Z_M = 0.18
"""Below this tcp height (F_b z, metres) a look first rises straight up: the hand may be
in a box or around a handle, where a joint-space move to the view would sweep the
fingers through it."""


def _hand_clear(ctx, label: str, speed_scale: float) -> bool:
    """Rise straight up to :data:`LOOK_CLEAR_Z_M` if the tcp is lower; False (after
    logging why) when that motion cannot be planned or does not arrive."""
    T = ctx.body.state().base_T_tcp
    if T[2, 3] >= LOOK_CLEAR_Z_M:
        return True
    up = T.copy()
    up[2, 3] = LOOK_CLEAR_Z_M
    try:
        motion = ctx.planner.plan(ctx.body.state().joint_positions, up, speed_scale,
                                  straight=True)
    except PlanningError as exc:
        ctx.log(f"no look at {label}: cannot rise first: {exc}")
        return False
    res = ctx.body.follow_joint_trajectory(motion.trajectory, stop_on_contact=True)
    if not res.reached:
        ctx.log(f"look at {label}: rising first ended with {res.status.value} {res.message}")
        return False
    return True


def look_down_at(ctx, point_m, speed_scale: Optional[float] = None,
                 what: str = "") -> Optional[Observation]:
    """Move the wrist camera above ``point_m`` (F_b; projected to the table) looking
    straight down, take one frame and keep it in ``ctx.frames``; None (after logging why)
    when the arm cannot look there or the move did not arrive. ``ctx`` is a ToolContext."""
    body = ctx.body
    label = what or str(np.round(np.asarray(point_m, dtype=float), 3).tolist())
    if not _hand_clear(ctx, label, speed_scale or ctx.speed_scale):
        return None
    q = body.state().joint_positions
    try:
        view = look_at(ctx.kinematics, np.asarray(point_m, dtype=float) * [1, 1, 0], q,
                       height_m=LOOK_HEIGHT_M, tilt_rad=0.0, yaw_rad=0.0)
    except UniManipError as exc:
        ctx.log(f"no look at {label}: {exc}")
        return None
    speed = speed_scale or ctx.speed_scale
    motion = _planned_look(ctx, q, view.q, speed, label)
    trajectory = motion.trajectory if motion is not None else \
        smoothstep_move(q, view.q, body.spec.velocity_limits, speed)
    res = body.follow_joint_trajectory(trajectory, stop_on_contact=True)
    if not res.reached:
        ctx.log(f"look at {label}: {res.status.value} {res.message}")
        return None
    obs = body.observe()
    ctx.frames.append(obs)
    return obs


def _planned_look(ctx, q, q_view, speed_scale: float, label: str) -> Optional[PlannedMotion]:
    """With CFP on, the move to a look planned through the occupancy like any other
    transit (a look above the container is where a carry goes first, with the held
    object below the hand): through the frames that best see where the tcp is and where
    it goes. None with CFP off (the variant moves in joint space, unchecked) or when no
    frame gives a path (then the guarded joint move, which stops on contact)."""
    if not ctx.planner.collision_free or not ctx.frames:
        return None
    goal_T = ctx.kinematics.fk(q_view)
    last: Optional[PlanningError] = None
    for view in transit_views(ctx, goal_T[:3, 3]):
        try:
            return ctx.planner.plan(q, goal_T, speed_scale, obs=view, held=held_reach(ctx))
        except PlanningError as exc:
            last = exc
    ctx.log(f"look at {label}: no planned path ({last}); a guarded joint move")
    return None


@dataclass(frozen=True)
class HeldReach:
    """What a carry must keep clear besides the tcp: the held object's sample points
    (F_b, where it hangs now, at the start of the motion) and its box, which is cut from
    the occupancy (it is in the hand)."""

    points_m: np.ndarray
    box: ExclusionBox


def held_reach(ctx) -> Optional[HeldReach]:
    """The held object's reach from its node (which follows the hand), None when the
    hand is empty or holds a fixture's handle (nothing hangs from the hand then)."""
    if not ctx.holding or ctx.holding not in ctx.sosg:
        return None
    node = ctx.sosg.get(ctx.holding)
    if node.role is Role.ARTICULATED:
        return None
    return HeldReach(box_sample_points(held_pose(ctx), node.kinematic.extents_m),
                     held_box(ctx))


def held_pose(ctx) -> np.ndarray:
    """(4, 4) F_b pose of the held object now: as it was grasped relative to the tcp,
    else its node's orientation hanging ``held_hang_m`` under the tcp (as
    :func:`follow_held` puts it)."""
    node = ctx.sosg.get(ctx.holding)
    tcp = ctx.body.state().base_T_tcp
    if ctx.held_in_tcp is not None and ctx.held_in_tcp[0] == ctx.holding:
        return tcp @ ctx.held_in_tcp[1]
    T = node.pose.copy()
    T[:3, 3] = tcp[:3, 3] - [0.0, 0.0, ctx.held_hang_m - node.kinematic.extents_m[2] / 2]
    return T


def node_box(node, margin_m: float, pose: Optional[np.ndarray] = None) -> ExclusionBox:
    """A node's box grown by ``margin_m``, at its pose (or ``pose``), to cut from the
    occupancy (its points dropped too)."""
    return ExclusionBox(node.pose if pose is None else pose,
                        node.kinematic.extents_m / 2 + margin_m, drop_points=True, label=node.id)


def held_box(ctx, margin_m: float = 0.015) -> ExclusionBox:
    """The held object's box where it hangs now, cut from the occupancy."""
    return node_box(ctx.sosg.get(ctx.holding), margin_m, held_pose(ctx))
