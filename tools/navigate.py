"""``navigate``: the mobile base's docking primitive N(O_target, d_obj, d_goal).

Section IV-B of the paper: on a mobile manipulator the toolset gains a navigation
primitive that drives the base to a manipulation-feasible configuration in front of a
target entity; afterwards ``move_to`` and ``operate`` work unchanged. Only bodies whose
``is_mobile`` is true get this tool (|T_fixed| = 2, |T_mobile| = 3).

The target's distance d_obj is estimated from its SOSG node (the latest ego-centric
observation, base frame F_b); the base turns to face it and drives straight until the
remaining distance is ``d_goal_m``. The base frame moves with the base, so every node of
the SOSG is re-expressed in the new F_b from the odometry change.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from unimanip.embodiment import Embodiment, Odometry
from unimanip.tools.base import Tool, ToolContext, ToolResult, node_or_error


class NavigateArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    node: str = Field(description="Id of the SOSG node to dock to, e.g. 'table_1'.")
    d_goal_m: float = Field(0.45, ge=0.15, le=2.0,
                            description="Desired distance from the base to the target, metres.")
    speed_mps: float = Field(0.2, gt=0.0, le=0.5, description="Forward speed, m/s.")
    turn_radps: float = Field(0.6, gt=0.0, le=1.5, description="Turning speed, rad/s.")


def _planar(odo: Odometry) -> np.ndarray:
    c, s = math.cos(odo.yaw_rad), math.sin(odo.yaw_rad)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:2, 3] = [odo.x_m, odo.y_m]
    return T


class Navigate(Tool):
    name = "navigate"
    description = ("Drive the mobile base to face an object of the scene graph and stop at a "
                   "docking distance d_goal_m from it; the scene graph is re-expressed in the "
                   "new base frame. Only on mobile robots.")
    Args = NavigateArgs

    def available(self, body: Embodiment) -> bool:
        return bool(getattr(body, "is_mobile", False))

    def run(self, args: NavigateArgs, ctx: ToolContext) -> ToolResult:
        body = ctx.body
        if not self.available(body):
            return ToolResult(False, f"{body.spec.title} has no mobile base", "bad_arguments")
        node = node_or_error(ctx, args.node, self.name)
        x, y = node.position_m[:2]
        d_obj = float(math.hypot(x, y))
        heading = math.atan2(y, x)
        start = body.odometry() or Odometry()
        if ctx.should_stop():
            return ToolResult(False, "stopped by the user", "interrupted")
        if abs(heading) > 1e-3:
            body.drive(0.0, math.copysign(args.turn_radps, heading), abs(heading) / args.turn_radps)
        ahead = d_obj - args.d_goal_m
        if abs(ahead) > 1e-3:
            body.drive(math.copysign(args.speed_mps, ahead), 0.0, abs(ahead) / args.speed_mps)
        end = body.odometry() or Odometry()
        # odom_T_base before and after: a point fixed in the world moves by the inverse.
        delta = np.linalg.inv(_planar(end)) @ _planar(start)
        stamp = body.state().stamp_s
        for n in ctx.sosg.nodes():
            ctx.sosg.update_pose(n.id, delta @ n.pose, stamp, source=self.name)
        remaining = float(np.hypot(*ctx.sosg.get(node.id).position_m[:2]))
        ctx.log(f"navigate to {node.id}: {d_obj:.2f} m -> {remaining:.2f} m")
        ok = abs(remaining - args.d_goal_m) <= 0.05
        return ToolResult(ok, f"docked {remaining:.2f} m from {node.id}" if ok else
                          f"stopped {remaining:.2f} m from {node.id}, wanted {args.d_goal_m:.2f}",
                          "" if ok else "blocked",
                          {"d_obj_m": d_obj, "remaining_m": remaining}, moved=True)
