"""``operate``: operation-oriented motion O(t, r), a relative 6-DoF increment of the tcp.

Section IV-B.2 of the paper. With T_curr the current tcp pose in F_b and ΔT(t, r) the
increment (translation ``t`` metres, rotation ``r`` = roll, pitch, yaw radians about the
frame's x, y, z axes):

- ``frame="ee"``:   T_new = T_curr · ΔT  (axes of the end-effector frame F_e);
- ``frame="base"``: T_new = ΔT · T_curr  (axes of the base frame F_b). The rotation part
  of ΔT turns about the tcp's own position (ΔT = Trans(t) · Trans(p) · R · Trans(-p)
  with p the tcp position): a literal rotation about the base origin would swing the
  tool through the workspace for a small twist, which no pull, press or tilt means.

The motion is a straight Cartesian line with Slerp orientations through the relaxed IK
(the increments are short and usually in contact: pulling a handle, pressing a button),
optionally followed by a gripper action. Every increment is bounded (0.4 m, pi rad). A
large turn (a tilt to pour) is solved in segments of at most ``ROTATION_STEP_RAD``, each
from where the last one ended, so the IK follows the arm's configuration through it.
"""

from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator
from scipy.spatial.transform import Rotation

from unimanip.errors import PlanningError
from unimanip.motion.planner import PlannerConfig
from unimanip.motion.trajectory import JointTrajectory, time_parameterise
from unimanip.tools.base import Tool, ToolContext, ToolResult
from unimanip.memory.sosg import ROBOT_ID, Relation
from unimanip.tools.motion_support import follow_held, planning_failure, trajectory_failure

MAX_TRANSLATION_M = 0.4
MAX_ROTATION_RAD = math.pi
ROTATION_STEP_RAD = 0.1
"""Largest turn of the tcp planned as one straight segment, radians. One segment's IK
targets are its two ends, and the planner refuses a joint step of more than 0.35 rad
between targets; tipping the tcp far over, the wrist joints turn up to twice as fast
as the tcp."""


def _bounded(v: tuple[float, float, float], limit: float, what: str):
    if any(not math.isfinite(x) for x in v):
        raise ValueError(f"{what} must be finite numbers")
    if float(np.linalg.norm(v)) > limit:
        raise ValueError(f"{what} is {np.linalg.norm(v):.3f} long; at most {limit} per operate")
    return v


class OperateArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    frame: Literal["base", "ee"] = Field(
        "base", description="Frame of the increment: 'base' (F_b) or 'ee' (end effector F_e).")
    t: tuple[float, float, float] = Field(
        (0.0, 0.0, 0.0), description="Translation [dx, dy, dz] in metres along the frame's axes.")
    r: tuple[float, float, float] = Field(
        (0.0, 0.0, 0.0), description="Rotation [roll, pitch, yaw] in radians about the frame's axes.")
    gripper: Optional[Literal["open", "close"]] = Field(
        None, description="Gripper action after the motion.")
    speed: float = Field(0.2, gt=0.0, le=1.0, description="Fraction of the joint speed limits.")

    @field_validator("t")
    @classmethod
    def _t(cls, v):
        return _bounded(v, MAX_TRANSLATION_M, "t")

    @field_validator("r")
    @classmethod
    def _r(cls, v):
        return _bounded(v, MAX_ROTATION_RAD, "r")


def increment(T_curr: np.ndarray, frame: str, t, r) -> np.ndarray:
    """T_new for an increment (see the module docstring); 4x4, F_b."""
    dT = np.eye(4)
    dT[:3, :3] = Rotation.from_euler("xyz", r).as_matrix()
    dT[:3, 3] = t
    if frame == "ee":
        return T_curr @ dT
    out = T_curr.copy()
    out[:3, :3] = dT[:3, :3] @ T_curr[:3, :3]
    out[:3, 3] = T_curr[:3, 3] + np.asarray(t, dtype=float)
    return out


def straight_trajectory(ctx: ToolContext, q0, start_T: np.ndarray, goal_T: np.ndarray,
                        speed: float) -> JointTrajectory:
    """A joint trajectory moving the tcp along the straight line from ``start_T`` to
    ``goal_T`` (4x4, F_b), turning uniformly (shortest arc). A turn of more than
    :data:`ROTATION_STEP_RAD` is planned segment by segment, each from the joints where
    the last one ended, and timed as one motion. Raises PlanningError."""
    turn = Rotation.from_matrix(goal_T[:3, :3] @ start_T[:3, :3].T).as_rotvec()
    n = math.ceil(float(np.linalg.norm(turn)) / ROTATION_STEP_RAD - 1e-9)
    if n <= 1:
        return ctx.planner.plan(q0, goal_T, speed, straight=True).trajectory
    path = [np.asarray(q0, dtype=float)]
    for k in range(1, n + 1):
        s = k / n
        T = np.eye(4)
        T[:3, :3] = Rotation.from_rotvec(s * turn).as_matrix() @ start_T[:3, :3]
        T[:3, 3] = (1 - s) * start_T[:3, 3] + s * goal_T[:3, 3]
        segment = ctx.planner.plan(path[-1], T, speed, straight=True).trajectory
        path += list(segment.positions[1:])
    config = getattr(ctx.planner, "config", None) or PlannerConfig()
    dof = len(path[0])
    return time_parameterise(np.vstack(path), np.asarray(ctx.body.spec.velocity_limits),
                             np.full(dof, config.acceleration_limit_radps2), speed)


class Operate(Tool):
    name = "operate"
    description = ("Operation-oriented motion: move the gripper by a relative 6-DoF increment "
                   "(translation t in metres, rotation r in radians) in the base frame or the "
                   "end-effector frame, along a straight line; then optionally open or close "
                   "the gripper. For pulls, pushes, presses, twists and tilts.")
    Args = OperateArgs

    def run(self, args: OperateArgs, ctx: ToolContext) -> ToolResult:
        body = ctx.body
        obs = body.state()
        goal = increment(obs.base_T_tcp, args.frame, args.t, args.r)
        data = {"start_T": obs.base_T_tcp.tolist(), "goal_T": goal.tolist(), "frame": args.frame}
        if ctx.should_stop():
            return ToolResult(False, "stopped by the user", "interrupted", data)
        if np.linalg.norm(args.t) > 1e-6 or np.linalg.norm(args.r) > 1e-6:
            try:
                trajectory = straight_trajectory(ctx, obs.joint_positions, obs.base_T_tcp, goal,
                                                 args.speed)
            except PlanningError as exc:
                return ToolResult(False, str(exc), planning_failure(exc), data)
            res = body.follow_joint_trajectory(trajectory, stop_on_contact=True)
            follow_held(ctx, self.name)
            ctx.log(f"operate {args.frame} t={list(args.t)} r={list(args.r)}: {res.status.value}")
            if not res.reached:
                return ToolResult(False, f"operate stopped: {res.status.value} {res.message}",
                                  trajectory_failure(res), data, moved=True)
        if args.gripper is not None:
            width = body.spec.gripper_max_width_m if args.gripper == "open" else 0.0
            g = body.set_gripper(width)
            data["opening_m"] = g.opening_m
            if args.gripper == "open" and ctx.holding:
                # Let go: the node stays where it was let go (the verifier's look confirms
                # or corrects it); the hand no longer carries it.
                ctx.sosg.remove_edges(source=ROBOT_ID, relation=Relation.HOLDING)
                ctx.holding = None
                ctx.held_hang_m = 0.0
        return ToolResult(True, "operated", data=data, moved=True)
