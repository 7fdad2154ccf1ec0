"""``move_to``: objective-oriented motion M(v_i, g) to a target grounded on an SOSG node.

Section IV-B.1 of the paper. The target pose comes from the node's affordance: the
top-down grasp pose and aperture w_i that perception stored (the grasp offset
J = {t, R, w} is the node's grasp pose shifted by ``offset_m``/``lower_m`` and opened to
``aperture_m``), or, with ``release``, a place pose above the node (``in`` a container,
``on`` a support, ``near`` a reference). The motion goes through f_plan with the
occupancy of a frame that sees the goal, then the gripper acts on arrival:

- grasp: look at the object from above (one fresh wrist frame: a precise pose and a
  single-view occupancy of its surroundings), open to w + margin, plan to the grasp pose
  (the planner's dock comes straight down the approach axis), close, lift straight up.
- release: plan, carrying, to the place pose, open, retreat straight up.

The tool reports measured values (gripper openings after closing and after lifting, the
tcp's final position); the agent's verify step judges the post-conditions from them and
from re-perception.
"""

from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from unimanip.embodiment import Observation
from unimanip.errors import PlanningError
from unimanip.geometry import top_down
from unimanip.memory.sosg import ROBOT_ID, Node, Part, Relation, Role
from unimanip.motion.occupancy import ExclusionBox
from unimanip.perception.rings import POLE_MAX_WIDTH_M, free_spot, pole_part, threads
from unimanip.motion.trajectory import smoothstep_move
from unimanip.tools.base import Tool, ToolArgumentError, ToolContext, ToolResult, node_or_error
from unimanip.tools.motion_support import (HOLD_MIN_OPENING_M, box_corners, follow_held,
                                           frames_seeing, held_reach, in_view, look_down_at,
                                           node_box, planning_failure, trajectory_failure,
                                           transit_views, yaws_by_margin)
from unimanip.tools.operate import straight_trajectory
from unimanip.tools.regions import RegionName, region_box, region_centre, workspace_of

TRANSIT_Z_M = 0.20
"""Height of the tcp above the table for lifts and retreats, metres."""
FINGERTIP_TABLE_CLEARANCE_M = 0.006
"""Gap kept between the fingertips and the table at a low grasp, metres."""
APERTURE_MARGIN_M = 0.03
"""How much wider than the object the fingers open before a grasp, metres."""
PLACE_DROP_M = 0.012
"""Gap between the held object's bottom and the surface it is released onto, metres."""
PART_OPENING_M = 0.045
"""Finger opening around a handle bar (a 2 cm bar, a 5 cm standoff behind it), metres."""
PART_GRIP_DEPTH_M = 0.012
"""How far below the top of a handle part (its frame) the fingertips reach, metres."""
PART_APPROACH_M = 0.08
"""A handle is approached straight down from this far above its grasp frame, metres."""
PART_CLEARANCE_HALF_M = (0.07, 0.04, 0.05)
"""Half sizes (along the part frame's x = the bar, y = the closing axis, z) of the space
around a handle grasp that the open fingers take: depth points there are the handle
itself, not obstacles. Along y it stops short of the drawer front behind the bar."""
PART_SPEED_SCALE = 0.15
"""Fraction of the joint speed limits for the last, straight approach to a handle."""
"""A gripper closed to less than this holds nothing, metres."""
SHALLOW_CONTAINER_M = 0.04
"""Containers lower than this (plates) are placed onto their top, deeper ones into them."""
LEAN_APPROACH_CLEARANCE_M = 0.03
"""A leaning grasp comes straight down from the transit height, or from higher so that
the fingertips start at least this far above the object's top, metres."""
PALM_BELOW_TOP_M = 0.045
"""A tall object is grasped with the tcp at least this high below its top, metres: the
palm, 5 cm behind the tcp, then stays 5 mm above it (a bottle's rim). Objects up to
9 cm tall are grasped at mid height, as perception proposes."""
WALL_GUESS_M = 0.008
"""Thickness assumed for a container's wall (a plate's rim) that a release keeps off,
metres. Perception measures a container's outer box, not its walls; this is the thickest
wall of the simulated object library (the basket's 8 mm; plates 4 mm, bowls 5-6 mm)."""
REST_BAND_M = 0.02
"""A thing rests on a surface (a tray, a plate's top) when its centre is over the surface's
footprint and its bottom at most this far above its top, metres: a release's
PLACE_DROP_M plus about a centimetre of perceived-height error."""
FLOOR_GRID_M = 0.01
"""Spacing of the candidate release points on a container's floor, metres."""
FLOOR_SPOTS = 4
"""At most this many free floor spots are offered to the planner, best first, each at
least the held thing's radius (and 2 cm) from those before it: a spot whose approach
does not plan is then not tried again 1 cm further on."""
NO_FREE_SPOT = "no free spot on its floor"
"""How a release into a full container says that it let go above the contents."""
SIDE_RELATIONS = ("left_of", "right_of", "in_front_of", "behind")
"""Release relations that put the held object on the table beside a node, on one side."""
SIDE_AXIS = {"left_of": (0.0, 1.0), "right_of": (0.0, -1.0), "behind": (1.0, 0.0),
             "in_front_of": (-1.0, 0.0)}
"""Unit direction (x, y) in F_b of each side relation (+x away from the robot, +y its left)."""
TABLE_SPOT_MARGIN_M = 0.01
"""A spot on the table is free when the held thing's circle keeps this far off every other
node's (:func:`_radius`), metres."""
TABLE_SPOT_RING_M = 0.02
"""Spacing of the rings of candidate spots searched around an occupied release point, m."""
TABLE_SPOT_SEARCH_M = 0.20
"""How far from the asked point a free spot is searched for, metres."""


class MoveToArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    node: Optional[str] = Field(
        None, description="Id of the SOSG node to move to, e.g. 'orange_1'. Required, except "
        "for a release at a table region (region) or point (point_m).")
    grasp: bool = Field(False, description="Grasp the node's object on arrival.")
    release: bool = Field(False, description="Release the held object at the node on arrival "
                          "(or, without a node, at region / point_m on the table).")
    relation: Literal["in", "on", "near", "left_of", "right_of", "in_front_of", "behind"] = Field(
        "in", description="With release: put the held object in, on or next to (near) the "
        "node, or on the table beside it: left_of (+y, the robot's left), right_of (-y), "
        "in_front_of (-x, nearer the robot), behind (+x, farther).")
    region: Optional[RegionName] = Field(
        None, description="With release and no node: put the held object down on the table at "
        "the centre of this cell of the workspace's 3x3 grid (top = far from the robot, "
        "left = the robot's left), or the nearest free spot to it.")
    point_m: Optional[tuple[float, float]] = Field(
        None, description="With release and no node: put the held object down on the table at "
        "this (x, y) in the base frame, metres (e.g. back where it was), or the nearest free "
        "spot to it.")
    distance_m: Optional[float] = Field(
        None, gt=0.0, le=0.3, description="With a side relation (left_of, right_of, "
        "in_front_of, behind): how far from the node's centre along that side to put the held "
        "object's centre, metres (\"10 cm to the left of the bowl\" = 0.10). Default: just "
        "clear of the node's footprint.")
    offset_m: tuple[float, float, float] = Field(
        (0.0, 0.0, 0.0), description="Shift of the target position in the base frame, metres "
        "(a grasp repair: the observed offset).")
    aperture_m: Optional[float] = Field(
        None, gt=0.0, le=0.12, description="Object width to open for, metres (default: the "
        "node's aperture w_i).")
    lower_m: float = Field(0.0, ge=-0.05, le=0.05,
                           description="Grasp this much lower than the default, metres.")
    yaw_rad: Optional[float] = Field(None, ge=-2 * math.pi, le=2 * math.pi,
                                     description="Gripper heading override, radians.")
    lean_rad: float = Field(
        0.0, ge=-1.0, le=1.0, description="With grasp: tilt of the approach axis off straight "
        "down, turning the gripper about the fingers' closing axis (its y), radians; the pads "
        "still lie flat against the object. For a vessel to be tipped far over later (pour): "
        "the wrist cannot tip the gripper that far from straight down. The heading and a "
        "half turn from it are tried (the object leans the same way in the hand).")

    @model_validator(mode="after")
    def _one_action(self) -> "MoveToArgs":
        if self.grasp and self.release:
            raise ValueError("grasp and release cannot both be set in one move_to")
        if self.lean_rad and not self.grasp:
            raise ValueError("lean_rad tilts a grasp; set grasp=true or leave lean_rad out")
        if any(abs(v) > 0.15 or not math.isfinite(v) for v in self.offset_m):
            raise ValueError("offset_m components must be finite and within +-0.15 m")
        spot = "region" if self.region is not None else "point_m" if self.point_m else None
        if self.region is not None and self.point_m is not None:
            raise ValueError("give either region or point_m, not both")
        if spot and not self.release:
            raise ValueError(f"{spot} is where a release puts the held object down; set "
                             "release=true (or leave it out and give a node)")
        if spot and self.node is not None:
            raise ValueError(f"{spot} is a place on the table, not next to a node: leave node "
                             f"out, or use node with relation (near, left_of, ...) instead")
        if spot and self.relation not in ("in", "on"):
            raise ValueError(f"relation {self.relation!r} needs a node to be relative to; "
                             f"with {spot} leave relation out")
        if self.node is None and not spot:
            raise ValueError("node is required (or, with release=true, a region or point_m "
                             "on the table)")
        if self.point_m is not None and not all(math.isfinite(v) and abs(v) <= 2.0
                                                for v in self.point_m):
            raise ValueError("point_m must be finite (x, y) within 2 m of the base, metres")
        if self.distance_m is not None and self.relation not in SIDE_RELATIONS:
            raise ValueError(f"distance_m goes with a side relation ({', '.join(SIDE_RELATIONS)}), "
                             f"not relation={self.relation!r}")
        if self.relation in SIDE_RELATIONS and not self.release:
            raise ValueError(f"relation {self.relation!r} says where a release puts the held "
                             "object; set release=true")
        return self


class MoveTo(Tool):
    name = "move_to"
    description = ("Objective-oriented motion: move the gripper to an object of the scene graph "
                   "along a collision-free path. With grasp=true, pick the object up "
                   "(top-down grasp, lifted afterwards); for a cabinet, grasp its drawer "
                   "handle and stay there (then operate pulls or pushes it). With "
                   "release=true, put the held object in/on/near the node and retreat; "
                   "relation left_of/right_of/in_front_of/behind puts it on the table on "
                   "that side of the node (distance_m from the node's centre, else just "
                   "clear of it). A release without a node puts it on the table: at a "
                   "region of the workspace (region, e.g. 'top_right'; top = far from the "
                   "robot, left = the robot's left) or at point_m (x, y) in the base frame, "
                   "or the nearest free spot to it.")
    Args = MoveToArgs

    def check(self, args: MoveToArgs, ctx: ToolContext) -> None:
        if args.node is None:   # a release at a region or point of the table: in reach?
            table_spots(table_target(args, ctx), None, [], ctx.body.spec, k=1)
            return
        node = node_or_error(ctx, args.node, self.name)
        if args.grasp and grasp_part(node) is None:
            width = args.aperture_m or node.kinematic.aperture_m
            if width <= 0 or width > ctx.body.spec.gripper_max_width_m:
                raise ToolArgumentError(
                    f"move_to: {node.id} is {width * 100:.1f} cm across where the fingers would "
                    f"close; the gripper opens to {ctx.body.spec.gripper_max_width_m * 100:.0f} cm. "
                    "Choose an object that fits the gripper")

    # -- the tool ------------------------------------------------------------------------

    def run(self, args: MoveToArgs, ctx: ToolContext) -> ToolResult:
        node = node_or_error(ctx, args.node, self.name) if args.node is not None else None
        try:
            if node is None:   # the validator allows this only for a release
                return self._release(args, None, ctx)
            if args.grasp and grasp_part(node) is not None:
                return self._grasp_part(args, node, ctx)
            if args.grasp:
                return self._grasp(args, node, ctx)
            if args.release:
                return self._release(args, node, ctx)
            return self._go_above(args, node, ctx)
        except PlanningError as exc:
            return ToolResult(False, str(exc), planning_failure(exc), moved=True)

    # -- grasp ---------------------------------------------------------------------------

    def _grasp(self, args: MoveToArgs, node: Node, ctx: ToolContext) -> ToolResult:
        if ctx.holding:
            return ToolResult(False, f"already holding {ctx.holding}; release it first",
                              "holding_other")
        spec = ctx.body.spec
        res = rise(ctx)
        if res is not None:
            return res
        obs, node = _look_again(ctx, node, node.position_m, node.id)
        if isinstance(node, ToolResult):
            return node
        goal = self.grasp_pose(node, ctx, args)
        if args.lean_rad:
            goals = self._lean_goals(node, goal, args.lean_rad, ctx)
        else:
            # A given heading also works turned by pi (the fingers close the same way).
            goals = both_headings(goal[:3, 3], args.yaw_rad) if args.yaw_rad is not None \
                else [top_down(goal[:3, 3], y) for y in self._grasp_yaws(node, goal, ctx)] or [goal]
        width = args.aperture_m or node.kinematic.aperture_m
        ctx.body.set_gripper(min(spec.gripper_max_width_m, width + APERTURE_MARGIN_M))
        corners = box_corners(node.position_m, node.kinematic.extents_m)
        views = ([obs] if obs is not None else []) + frames_seeing(ctx.frames, corners, k=2)
        exclude = [_node_box(node, margin_m=0.015)]
        if args.lean_rad:
            goal, res = self._lean_in(ctx, node, goals, views, exclude)
        else:
            goal, res = _first_that_plans(ctx, goals, "to the grasp", views, exclude,
                                          ctx.speed_scale)
        if res is not None:
            return res
        closed = ctx.body.set_gripper(0.0, force_n=40.0)
        ctx.log(f"close gripper on {node.id}: opening {closed.opening_m * 1000:.1f} mm")
        data = {"opening_closed_m": closed.opening_m, "grasp_T": goal.tolist(),
                "expected_width_m": width}
        if closed.opening_m < HOLD_MIN_OPENING_M:
            return ToolResult(False, f"the gripper closed on nothing at {node.id}",
                              "missed_grasp", data, moved=True)
        hang = goal[2, 3] - (node.position_m[2] - node.kinematic.extents_m[2] / 2)
        ctx.holding = node.id
        ctx.held_hang_m = float(max(hang, 0.0))
        ctx.held_in_tcp = (node.id, np.linalg.inv(ctx.body.state().base_T_tcp) @ node.pose)
        ctx.sosg.add_edge(ROBOT_ID, Relation.HOLDING, node.id, by=self.name)
        lift = goal.copy()
        lift[2, 3] = TRANSIT_Z_M
        res = _move(ctx, lift, "lift", None, (), ctx.carry_speed_scale, straight=True)
        opening = ctx.body.state().gripper_opening_m
        data["opening_lifted_m"] = opening
        if res is not None:
            res.data.update(data)
            return res
        if opening < HOLD_MIN_OPENING_M:
            _lost(ctx)
            # Where it fell is unknown: the node is gone until perception finds it again.
            ctx.sosg.mark_absent(node.id, ctx.body.state().stamp_s, source=self.name)
            return ToolResult(False, f"{node.id} slipped out while lifting", "grasp_slip",
                              data, moved=True)
        # The object now travels with the gripper: keep its node where it hangs, so that a
        # later look matches it rather than a stale spot on the table.
        follow_held(ctx, self.name)
        return ToolResult(True, f"grasped {node.id}", data=data, moved=True)

    def _lean_goals(self, node: Node, goal: np.ndarray, lean_rad: float,
                    ctx: ToolContext) -> list[np.ndarray]:
        """Leaning grasp poses: ``goal``'s heading and a half turn from it (the pads close
        the same way, and the object leans the same way in the hand; the lean only
        mirrors in the world), the one whose start above the object keeps the joints
        farthest from their limits first."""
        yaw = math.atan2(goal[1, 0], goal[0, 0])
        above = (goal[0, 3], goal[1, 3], _lean_above_z(node, ctx))
        yaws = yaws_by_margin(ctx.planner, above, [yaw, yaw + math.pi],
                              ctx.body.state().joint_positions) or [yaw, yaw + math.pi]
        return [leaning(top_down(goal[:3, 3], y), lean_rad) for y in yaws]

    def _lean_in(self, ctx: ToolContext, node: Node, goals: list[np.ndarray],
                 views: list[Observation], exclude):
        """A leaning grasp: over the object, upright at the heading the hand has now; turn
        there to the grasp's heading; then straight down around the object, leaning on
        the way. (The planner's dock comes in along the approach axis, which, leaning,
        would sweep the fingers and palm sideways across the object's top; and its
        waypoints, 2 cm apart, cannot turn the wrist far on a short path.) The turn is
        tried for each of ``goals`` in turn. Returns (goal, failure or None) as
        :func:`_first_that_plans`."""
        z = _lean_above_z(node, ctx)
        x, y = goals[0][:2, 3]
        now = ctx.body.state().base_T_tcp
        over = top_down((x, y, z), math.atan2(now[1, 0], now[0, 0]))
        _, res = _first_that_plans(ctx, [over], "above the grasp", views, exclude,
                                   ctx.speed_scale)
        if res is not None:
            return goals[0], res
        last: Optional[PlanningError] = None
        for goal in goals:
            state = ctx.body.state()
            turned = top_down((x, y, z), math.atan2(goal[1, 0], goal[0, 0]))
            try:
                trajectory = straight_trajectory(ctx, state.joint_positions, state.base_T_tcp,
                                                 turned, ctx.speed_scale)
                # The turn and the way down are straight moves: with CFP they must at
                # least stay out of what the views saw (a post beside the object; the
                # other heading swings the camera to the other side).
                down = ctx.planner.plan(trajectory.positions[-1], goal, ctx.speed_scale * 0.5,
                                        straight=True).trajectory
                for t in (trajectory, down):
                    ctx.planner.check_seen(t, views[0] if views else None, exclude)
            except PlanningError as exc:
                last = exc
                continue
            res = ctx.body.follow_joint_trajectory(trajectory, stop_on_contact=True)
            ctx.log(f"turn to the grasp heading: {res.status.value} {res.message}".strip())
            if not res.reached:
                return goal, ToolResult(False, f"motion 'turn to the grasp heading' ended with "
                                        f"{res.status.value}: {res.message}",
                                        trajectory_failure(res), {"contacts": res.contacts},
                                        moved=True)
            return goal, _move(ctx, goal, "down around the object, leaning", None, exclude,
                               ctx.speed_scale * 0.5, straight=True)
        raise last  # type: ignore[misc]

    def _grasp_part(self, args: MoveToArgs, node: Node, ctx: ToolContext) -> ToolResult:
        """Grasp a fixture's handle part where perception put its grasp frame: from
        :data:`PART_APPROACH_M` above, straight down with the fingers open around it,
        close; no lift (the part is fixed to its body)."""
        if ctx.holding:
            return ToolResult(False, f"already holding {ctx.holding}; release it first",
                              "holding_other")
        res = rise(ctx)
        if res is not None:
            return res
        part = grasp_part(node)
        obs, node = _look_again(ctx, node, part.pose[:3, 3], f"{node.id} {part.name}")
        if isinstance(node, ToolResult):
            return node
        part = grasp_part(node) or part
        goal = part.pose.copy()
        goal[:3, 3] += np.asarray(args.offset_m)
        # As high as the fingertips still reach PART_GRIP_DEPTH_M down the part: the palm
        # then stays above whatever the part is fixed to (a cabinet's front).
        goal[2, 3] += ctx.body.spec.fingertip_past_tcp_m - PART_GRIP_DEPTH_M - args.lower_m
        if args.yaw_rad is not None:
            goal = top_down(goal[:3, 3], args.yaw_rad)
        # The fingers close along the part frame's y; either heading of x grips the same.
        flipped = goal.copy()
        flipped[:3, :2] *= -1.0
        above = [g.copy() for g in (goal, flipped)]
        for g in above:
            g[2, 3] += PART_APPROACH_M
        opening = min(ctx.body.spec.gripper_max_width_m, args.aperture_m or PART_OPENING_M)
        ctx.body.set_gripper(opening)
        exclude = [ExclusionBox(goal, np.array(PART_CLEARANCE_HALF_M), drop_points=True,
                                label=f"{node.id} {part.name}")]
        views = ([obs] if obs is not None else []) + frames_seeing(ctx.frames, [goal[:3, 3]], k=2)
        start, res = _first_that_plans(ctx, above, f"above the {part.name}", views, exclude,
                                       ctx.speed_scale)
        if res is not None:
            return res
        goal = goal if start is above[0] else flipped
        res = _move(ctx, goal, f"down around the {part.name}", None, exclude,
                    PART_SPEED_SCALE, straight=True)
        if res is not None:
            return res
        closed = ctx.body.set_gripper(0.0, force_n=40.0)
        ctx.log(f"close gripper on the {part.name} of {node.id}: opening "
                f"{closed.opening_m * 1000:.1f} mm")
        data = {"opening_closed_m": closed.opening_m, "grasp_T": goal.tolist(), "part": part.name}
        if closed.opening_m < HOLD_MIN_OPENING_M:
            return ToolResult(False, f"the gripper closed on nothing at the {part.name} of "
                              f"{node.id}", "missed_grasp", data, moved=True)
        ctx.holding = node.id
        ctx.held_hang_m = 0.0
        ctx.sosg.add_edge(ROBOT_ID, Relation.HOLDING, node.id, by=self.name)
        return ToolResult(True, f"grasped the {part.name} of {node.id}", data=data, moved=True)

    def grasp_pose(self, node: Node, ctx: ToolContext, args: MoveToArgs) -> np.ndarray:
        """The tcp grasp pose (4x4, F_b): the node's affordance plus the repair offsets."""
        spec = ctx.body.spec
        base = node.kinematic.grasp_T if node.kinematic.grasp_T is not None else \
            top_down(node.position_m, node.kinematic.yaw_rad)
        p = base[:3, 3] + np.asarray(args.offset_m)
        # High enough on a tall object for the palm to clear its top.
        top = float(node.position_m[2] + node.kinematic.extents_m[2] / 2)
        p[2] = max(p[2], top - PALM_BELOW_TOP_M)
        p[2] -= args.lower_m
        p[2] = max(p[2], spec.fingertip_past_tcp_m + FINGERTIP_TABLE_CLEARANCE_M)
        if args.yaw_rad is not None:
            yaw = args.yaw_rad
        else:
            yaw = math.atan2(base[1, 0], base[0, 0])
            # Round and square things close the same way a quarter turn on.
            symmetric = math.pi / 2 if _square(node) else math.pi
            yaw = natural_yaw(p[:2], yaw, symmetric)
        return leaning(top_down(p, yaw), args.lean_rad)

    def _grasp_yaws(self, node: Node, goal: np.ndarray, ctx: ToolContext) -> list[float]:
        """The grasp's symmetric headings, those whose arm configuration keeps the joints
        farthest from their limits first (the carry then has room to turn)."""
        yaw = math.atan2(goal[1, 0], goal[0, 0])
        step = math.pi / 2 if _square(node) else math.pi
        n = int(round(2 * math.pi / step))
        return yaws_by_margin(ctx.planner, goal[:3, 3], [yaw + k * step for k in range(n)],
                              ctx.body.state().joint_positions)

    # -- release -------------------------------------------------------------------------

    def _release(self, args: MoveToArgs, node: Optional[Node], ctx: ToolContext) -> ToolResult:
        """Release the held object at ``node`` (``args.relation``), or, with ``node`` None,
        on the table at ``args.region`` / ``args.point_m``."""
        if not ctx.holding:
            return ToolResult(False, "release needs a held object; grasp one first",
                              "not_holding")
        if node is not None and ctx.holding == node.id:
            return ToolResult(False, f"cannot put {node.id} {args.relation} itself", "bad_target")
        spec = ctx.body.spec
        where = f"{args.relation} {node.id}" if node is not None else table_target_name(args)
        centre = node.position_m if node is not None else \
            np.append(table_target(args, ctx), 0.0)
        # Look at the destination first: its pose from a frame centred on it, and a
        # single-view occupancy that sees all of it (a container at the edge of the scan
        # views is partly unknown space there, which the planner must treat as occupied).
        look = look_down_at(ctx, centre, ctx.carry_speed_scale,
                            what=node.id if node is not None else where)
        if look is not None and ctx.refresh is not None:
            ctx.refresh(look)
            if node is not None and args.node in ctx.sosg and ctx.sosg.get(args.node).present:
                node = ctx.sosg.get(args.node)
        held = ctx.sosg.get(ctx.holding)
        frames = ([look] if look is not None else []) + list(ctx.frames)
        tiers = self.release_tiers(args, node, held, ctx, frames)
        reach_below = max(ctx.held_hang_m, spec.fingertip_past_tcp_m + FINGERTIP_TABLE_CLEARANCE_M)
        seen_corners = box_corners(node.position_m, node.kinematic.extents_m) \
            if node is not None else [np.append(s, 0.0) for s in tiers[0][0][:1]]
        views = ([look] if look is not None else []) + frames_seeing(ctx.frames, seen_corners, k=2)
        exclude = ([_node_box(node, margin_m=0.01)] if node is not None else []) + \
            [_node_box(held, margin_m=0.015)]
        pole = pole_part(node) if node is not None and args.relation == "on" else None
        if pole is not None:   # the pole is part of the target, as its plate is
            exclude.append(_pole_box(node, pole, margin_m=0.01))
        q_now = ctx.body.state()
        yaw_now = math.atan2(q_now.base_T_tcp[1, 0], q_now.base_T_tcp[0, 0])
        # The preferred release points first (a free spot on a container's floor); when
        # none of them plans, the next tier (letting go above what is already there).
        for i, (spots, surface_z, placement) in enumerate(tiers):
            z = surface_z + reach_below + PLACE_DROP_M + args.offset_m[2] - args.lower_m
            goals = []
            for xy in spots:
                # A two-finger release is symmetric under a half turn. Candidates: the
                # current heading, and the heading turned with the base (the wrist joint
                # then stays where it is), each up to a half turn; ranked by joint-limit
                # margin there.
                turn = math.atan2(xy[1], xy[0]) - math.atan2(q_now.base_T_tcp[1, 3],
                                                             q_now.base_T_tcp[0, 3])
                cands = [yaw_now + d + k * math.pi for d in (0.0, turn) for k in (0, -1, 1)]
                yaws = [args.yaw_rad] if args.yaw_rad is not None else \
                    (yaws_by_margin(ctx.planner, (xy[0], xy[1], z), cands, q_now.joint_positions)
                     or cands[:3])
                goals += [top_down((xy[0], xy[1], z), y) for y in yaws[:4]]
            try:
                goal, res = _first_that_plans(ctx, goals, f"carry to {node.id if node else where}",
                                              views, exclude,
                                              ctx.carry_speed_scale)
                break
            except PlanningError:
                if i == len(tiers) - 1:
                    raise
                ctx.log(f"release {held.id} {where}: {placement} does not "
                        f"plan; trying {tiers[i + 1][2]}")
        ctx.log(f"release {held.id} {where}: {placement}")
        # A ring let go over a pole slides down it onto the board.
        rest_z = float(node.position_m[2] + node.kinematic.extents_m[2] / 2) \
            if pole is not None and threads(held) else surface_z
        xy = goal[:2, 3]
        data = {"place_T": goal.tolist(), "surface_z_m": rest_z, "placement": placement}
        if res is not None:
            res.data.update(data)
            return res
        before = ctx.body.state().gripper_opening_m
        data["opening_before_release_m"] = before
        ctx.body.set_gripper(spec.gripper_max_width_m)
        placed = ctx.holding
        _lost(ctx)
        if before >= HOLD_MIN_OPENING_M:
            # Where it should now rest; the verifier's look confirms or corrects it.
            rest_T = held.pose.copy()
            rest_T[:3, 3] = [xy[0], xy[1], rest_z + held.kinematic.extents_m[2] / 2]
            ctx.sosg.update_pose(placed, rest_T, ctx.body.state().stamp_s, source=self.name)
        up = goal.copy()
        up[2, 3] = max(TRANSIT_Z_M, z)
        res = _move(ctx, up, "retreat", None, (), ctx.speed_scale, straight=True)
        if res is not None:
            res.data.update(data)
            return res
        if before < HOLD_MIN_OPENING_M:
            ctx.sosg.mark_absent(placed, ctx.body.state().stamp_s, source=self.name)
            return ToolResult(False, f"{placed} was no longer in the gripper when it arrived "
                              f"{where}", "grasp_slip", data, moved=True)
        full = placement.startswith(NO_FREE_SPOT)
        return ToolResult(True, f"released {placed} {where}"
                          + (f" ({placement})" if full else ""), data=data, moved=True)

    def place_spots(self, args: MoveToArgs, node: Node, held: Node, ctx: ToolContext,
                    frames: list[Observation]) -> tuple[list[np.ndarray], float]:
        """Release points xy (F_b), best first, and the height of the surface under them
        (for a ring going over a pole: the pole's top): the first of :meth:`release_tiers`."""
        spots, surface_z, _ = self.release_tiers(args, node, held, ctx, frames)[0]
        return spots, surface_z

    def release_tiers(self, args: MoveToArgs, node: Node, held: Node, ctx: ToolContext,
                      frames: list[Observation]) -> list[tuple[list[np.ndarray], float, str]]:
        """Where to let go, in order of preference: (release points xy (F_b) best first,
        height of the surface under them, what they are, for the log and the report).

        ``in`` or ``on`` a container or support with things already in or on it: first
        the free spots of its floor (:func:`floor_spots`), then, or only when none fits
        (it is full), its centre above what is already there. Empty, it is its centre,
        as for a single object.

        Without a node (``region`` / ``point_m``): on the table (z = 0) at that point, or
        the nearest free reachable spot around it (:func:`table_spots`). A side relation
        (``left_of`` ...): on the table beside the node on that side (:func:`side_spots`)."""
        if node is None:
            target = table_target(args, ctx)
            # A region is a cell of the table: the spot stays inside it (a full cell is
            # an error to report, not a reason to put the thing somewhere else).
            within = region_box(args.region, workspace_of(ctx)) if args.region else None
            spots = table_spots(target, held, _others(ctx, held), ctx.body.spec, frames,
                                within=within)
            free = bool(np.allclose(spots[0], target))
            return [([s + np.asarray(args.offset_m[:2]) for s in spots], 0.0,
                     f"the table {table_target_name(args)}"
                     + ("" if free else ", the nearest free reachable spot to it"))]
        if args.relation in SIDE_RELATIONS:
            spots = side_spots(node, args.relation, held, _others(ctx, held, node),
                               ctx.body.spec, frames, args.distance_m)
            return [([s + np.asarray(args.offset_m[:2]) for s in spots], 0.0,
                     f"the table {args.relation.replace('_', ' ')} it")]
        top = float(node.position_m[2] + node.kinematic.extents_m[2] / 2)
        off = np.asarray(args.offset_m[:2])
        xy = node.position_m[:2] + off
        pole = pole_part(node)
        if args.relation == "on" and pole is not None:
            # A peg board: a ring goes down over its pole (released just above the pole's
            # top, centred on its axis: the tcp holds the ring at its centre), anything
            # else onto the free part of the board, away from the pole.
            if threads(held):
                return [([pole.pose[:2, 3] + off], float(pole.pose[2, 3]), "over its pole")]
            return [([free_spot(node) + off], top, "on the board, away from its pole")]
        if args.relation == "near":
            spots = self._spots_near(node, held, ctx, frames)
            return [([s + off for s in spots], 0.0, "beside it")]
        if args.relation == "on":
            surface = top
        else:
            height = float(node.kinematic.extents_m[2])
            surface = top if height < SHALLOW_CONTAINER_M else top - 0.5 * height
        if node.role not in (Role.CONTAINER, Role.SUPPORT):
            if args.relation == "on":   # on top of a cube, say: centred on it
                return [([xy], top, "on its top")]
            # Something already in it (the apple in the bowl the banana goes into): let go
            # above it, as a person would, not down into it.
            return [([xy], max([surface, *(_top(n) for n in _inside(node, ctx, held))]),
                     "its centre")]
        # What already rests in or on it (a thing on a tray sits on its top face, up to
        # REST_BAND_M above it; in a bowl, below its rim).
        contents = _inside(node, ctx, held, above_m=REST_BAND_M)
        if not contents:
            return [([xy], surface, "the centre of its floor (nothing there yet)")]
        names = ", ".join(n.id for n in contents)
        # Let go above them, as a person would, not down into them: the fallback.
        above = ([xy], max([surface, *(_top(n) for n in contents)]),
                 f"{NO_FREE_SPOT} beside {names}: let go above them at its centre")
        spec = ctx.body.spec
        r_held = plan_radius(held)
        # Where the fingertips will be as they open (as _release computes the tcp height).
        reach_below = max(ctx.held_hang_m, spec.fingertip_past_tcp_m + FINGERTIP_TABLE_CLEARANCE_M)
        tips_z = surface + reach_below + PLACE_DROP_M + args.offset_m[2] - args.lower_m \
            - spec.fingertip_past_tcp_m
        # Off the wall by its thickness and by the held thing's radius; when the fingertips
        # open below the rim (down in a bowl or bin), also by the open pads' reach.
        margin = WALL_GUESS_M + (max(r_held, _open_half_span(spec)) if tips_z < top else r_held)
        spots = floor_spots(node, held, contents, margin_m=margin,
                            reach_m=(spec.min_reach_m + 0.02, spec.reach_m - 0.02),
                            offset_xy=off,
                            enough_gap_m=max(_open_half_span(spec) - r_held, 0.01))
        if not spots:
            return [above]
        return [(spots, surface, f"a free spot on its floor, clear of {names}"), above]

    def _spots_near(self, ref: Node, held: Node, ctx: ToolContext,
                    frames: list[Observation], k: int = 4) -> list[np.ndarray]:
        """Free, reachable spots beside ``ref``: seen by a frame first (an unseen spot is
        unknown space, which the planner treats as occupied), then by clearance from the
        other nodes' footprints."""
        spec = ctx.body.spec
        r_held = _radius(held)
        half_span = _open_half_span(spec)
        others = [n for n in ctx.sosg.nodes() if n.id not in (ref.id, held.id)]
        scored = []
        for ang in np.linspace(-math.pi, math.pi, 24, endpoint=False):
            # Out from the reference's footprint edge in this direction (not its diagonal:
            # beside a banana's long side is 2 cm from its centre line, not 8), far enough
            # for the open fingers, near enough to be next to it.
            gap = _edge_distance(ref, ang) + max(r_held, half_span) + 0.01
            xy = ref.position_m[:2] + gap * np.array([math.cos(ang), math.sin(ang)])
            r = float(np.hypot(*xy))
            if not (spec.min_reach_m + 0.02 <= r <= spec.reach_m - 0.02):
                continue
            clear = min((float(np.linalg.norm(xy - n.position_m[:2])) - _radius(n)
                         for n in others), default=1.0)
            seen = any(in_view(f, np.append(xy, 0.0)) for f in frames)
            scored.append(((seen, min(clear, 0.05), clear), xy))
        if not scored:
            raise ToolArgumentError(f"move_to: no reachable spot next to {ref.id}")
        scored.sort(key=lambda s: s[0], reverse=True)
        return [xy for _, xy in scored[:k]]

    # -- plain transit ---------------------------------------------------------------------

    def _go_above(self, args: MoveToArgs, node: Node, ctx: ToolContext) -> ToolResult:
        p = node.position_m + np.asarray(args.offset_m)
        p[2] = max(TRANSIT_Z_M, p[2] + node.kinematic.extents_m[2] / 2 + 0.1)
        # Over a container with something in hand, line the held thing (grasped across
        # its narrow side: its long axis is the tcp's x) up with the container's long
        # axis, ready to go down into a narrow opening.
        along = node.kinematic.yaw_rad if ctx.holding and node.role is Role.CONTAINER else 0.0
        if args.yaw_rad is not None:
            goals = [top_down(p, args.yaw_rad)]
        else:
            # The natural heading first: the other may be the one the wrist reaches
            # without passing a joint limit.
            goals = both_headings(p, natural_yaw(p[:2], along, math.pi))
        views = transit_views(ctx, p, box_corners(node.position_m, node.kinematic.extents_m), k=3)
        speed = ctx.carry_speed_scale if ctx.holding else ctx.speed_scale
        goal, res = _first_that_plans(ctx, goals, f"above {node.id}", views, (), speed)
        follow_held(ctx, self.name)
        return res or ToolResult(True, f"above {node.id}", data={"goal_T": goal.tolist()},
                                 moved=True)


# --------------------------------------------------------------------------- helpers


def both_headings(position_m, yaw_rad: float) -> list[np.ndarray]:
    """Top-down tcp poses at ``position_m`` (F_b) with ``yaw_rad`` and turned by pi: a
    two-finger gripper closes the same way at both, the wrist may reach only one."""
    return [top_down(position_m, yaw_rad), top_down(position_m, yaw_rad + math.pi)]


def leaning(T: np.ndarray, lean_rad: float) -> np.ndarray:
    """The tcp pose ``T`` turned about its own y axis (the fingers' closing axis) by
    ``lean_rad``, about the tcp point: a top-down pose leaning (4x4, F_b)."""
    if lean_rad == 0.0:
        return T
    c, s = math.cos(lean_rad), math.sin(lean_rad)
    out = T.copy()
    out[:3, :3] = T[:3, :3] @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return out


def _lean_above_z(node: Node, ctx: ToolContext) -> float:
    """Height of the tcp above an object where a leaning grasp starts down, metres."""
    top = float(node.position_m[2] + node.kinematic.extents_m[2] / 2)
    return max(TRANSIT_Z_M, top + ctx.body.spec.fingertip_past_tcp_m + LEAN_APPROACH_CLEARANCE_M)


def natural_yaw(xy, yaw: float, symmetric: float) -> float:
    """Of the symmetric equivalents of ``yaw``, the one nearest the radial heading.

    Looking down from above a point, the wrist's natural heading is along the radial
    direction from the base; choosing near it keeps the last joint far from its limits.
    """
    natural = math.atan2(xy[1], xy[0])
    k = round((natural - yaw) / symmetric)
    candidates = [yaw + (k + d) * symmetric for d in (-1, 0, 1)]
    return min(candidates, key=lambda a: abs(math.remainder(a - natural, 2 * math.pi)))


def _square(node: Node) -> bool:
    """Round or square in plan view (a quarter turn closes the fingers on the same width):
    a sphere or box whose two footprint sides differ by at most 15 %."""
    a, b = sorted(float(v) for v in node.kinematic.extents_m[:2])
    return node.physical.shape in ("sphere", "box") and a > 0 and b / a <= 1.15


def _edge_distance(node: Node, direction_rad: float) -> float:
    """Distance from the node's centre to its footprint rectangle's edge along a base-frame
    direction, metres."""
    hx, hy = (max(float(v), 1e-3) / 2 for v in node.kinematic.extents_m[:2])
    phi = direction_rad - node.kinematic.yaw_rad
    return 1.0 / max(abs(math.cos(phi)) / hx, abs(math.sin(phi)) / hy)


def _pole_box(board: Node, pole: Part, margin_m: float) -> ExclusionBox:
    """The space of a peg board's pole, from the board's bottom to the pole's top."""
    bottom = float(board.position_m[2] - board.kinematic.extents_m[2] / 2)
    top = float(pole.pose[2, 3])
    T = np.eye(4)
    T[:3, 3] = [pole.pose[0, 3], pole.pose[1, 3], (bottom + top) / 2]
    half = POLE_MAX_WIDTH_M / 2 + margin_m
    return ExclusionBox(T, (half, half, (top - bottom) / 2 + margin_m), drop_points=True,
                        label=f"{board.id} {pole.name}")


def _radius(node: Node) -> float:
    return float(np.hypot(*node.kinematic.extents_m[:2]) / 2)


def _open_half_span(spec) -> float:
    """How far the open finger pads reach out from the tcp, metres: half the widest
    opening plus the pads' thickness."""
    return spec.gripper_max_width_m / 2 + 0.015


def plan_radius(node: Node) -> float:
    """Radius of the circle about the node's centre that holds its footprint, metres:
    for a round thing (a sphere, or a near-square footprint of anything but a box: an
    orange, a cup) half its larger side, else half its footprint's diagonal (a box turns
    its corners through that)."""
    a, b = sorted(float(v) for v in node.kinematic.extents_m[:2])
    if node.physical.shape == "sphere" or (node.physical.shape != "box" and a > 0
                                           and b / a <= 1.15):
        return b / 2
    return float(np.hypot(a, b) / 2)


def round_footprint(node: Node) -> bool:
    """Whether the node's outline seen from above is a disc (a plate, a bowl) rather than
    its box: the lexicon's ``footprint`` for its category when it says, else a flat or
    open-topped thing whose two footprint sides differ by at most 15 %."""
    try:
        from unimanip.perception.lexicon import default_lexicon

        lex = default_lexicon()
        _, category = lex.split_label(node.category)
        said = lex.get(category).footprint if category else None
    except Exception:   # no lexicon: judge by the outline
        said = None
    if said is not None:
        return said == "round"
    a, b = sorted(float(v) for v in node.kinematic.extents_m[:2])
    return node.physical.shape in ("flat_disc", "open_top_concave", "sphere") and a > 0 \
        and b / a <= 1.15


def floor_spots(container: Node, held: Node, contents: list[Node], margin_m: float,
                reach_m: tuple[float, float] = (0.0, math.inf), offset_xy=(0.0, 0.0),
                enough_gap_m: float = 0.02, k: int = FLOOR_SPOTS) -> list[np.ndarray]:
    """Free release points for ``held`` on ``container``'s floor, xy in F_b (``offset_xy``
    added), best first; [] when none fits (the container is full).

    Candidates: a FLOOR_GRID_M grid over the container's footprint (its pose's yaw-aligned
    extents; the inscribed ellipse when :func:`round_footprint`) shrunk by ``margin_m``,
    and that shrunk outline itself. Free: the held thing's circle (:func:`plan_radius`)
    clear of every content's circle. Reachable: the point with the offset lies within
    ``reach_m`` (min, max) of the base axis. Best first: the largest gap to the contents
    (centre distance less both radii), counted up to ``enough_gap_m`` (more room is no
    better: the open fingers no longer reach the neighbour), then nearest the centre, then
    by grid position (deterministic). Of those, up to ``k``, each at least the held
    thing's radius (and 2 cm) from the ones before it."""
    hx, hy = (float(v) / 2 - margin_m for v in container.kinematic.extents_m[:2])
    if hx < 0.0 or hy < 0.0:
        return []
    round_ = round_footprint(container)

    def axis(h: float) -> np.ndarray:
        n = int(math.floor(h / FLOOR_GRID_M + 1e-9))
        return np.unique(np.concatenate([FLOOR_GRID_M * np.arange(-n, n + 1), [-h, h]]))

    U, V = (g.ravel() for g in np.meshgrid(axis(hx), axis(hy), indexing="ij"))
    if round_:
        inside = (U / max(hx, 1e-9)) ** 2 + (V / max(hy, 1e-9)) ** 2 <= 1.0 + 1e-9
        t = np.linspace(-math.pi, math.pi, 48, endpoint=False)
        U = np.concatenate([U[inside], hx * np.cos(t)])
        V = np.concatenate([V[inside], hy * np.sin(t)])
    local = np.stack([U, V], axis=1)
    c, s = math.cos(container.kinematic.yaw_rad), math.sin(container.kinematic.yaw_rad)
    pts = container.position_m[:2] + local @ np.array([[c, s], [-s, c]])
    out = pts + np.asarray(offset_xy, dtype=float)[:2]
    r_held = plan_radius(held)
    if contents:
        centres = np.array([n.position_m[:2] for n in contents])
        radii = np.array([plan_radius(n) for n in contents])
        gap = (np.linalg.norm(pts[:, None, :] - centres[None, :, :], axis=2)
               - r_held - radii[None, :]).min(axis=1)
    else:
        gap = np.full(len(pts), math.inf)
    reach = np.hypot(out[:, 0], out[:, 1])
    ok = (gap >= 0.0) & (reach >= reach_m[0]) & (reach <= reach_m[1])
    if not ok.any():
        return []
    idx = np.flatnonzero(ok)
    score = np.round(np.minimum(gap[idx], enough_gap_m), 6)
    centre_d = np.round(np.hypot(U[idx], V[idx]), 6)
    order = idx[np.lexsort((V[idx], U[idx], centre_d, -score))]
    return [out[i].copy() for i in _spread_out(pts, order, max(r_held, 0.02), k)]


def table_target(args: MoveToArgs, ctx: ToolContext) -> np.ndarray:
    """The asked release point (x, y) on the table, F_b: the centre of ``args.region`` of
    the context's workspace (:func:`unimanip.tools.regions.workspace_of`), or
    ``args.point_m``."""
    if args.region is not None:
        return region_centre(args.region, workspace_of(ctx))
    return np.asarray(args.point_m, dtype=float)


def table_target_name(args: MoveToArgs) -> str:
    if args.region is not None:
        return f"at {args.region}"
    return f"at ({args.point_m[0]:.3f}, {args.point_m[1]:.3f}) m"


def _others(ctx: ToolContext, held: Optional[Node], ref: Optional[Node] = None) -> list[Node]:
    """The present nodes a table release must keep clear of: all but the held one (and
    the reference a side release is relative to)."""
    skip = {n.id for n in (held, ref) if n is not None}
    return [n for n in ctx.sosg.nodes() if n.id not in skip]


def _table_candidates(pts: np.ndarray, r_held: float, others: list[Node], spec,
                      frames: list[Observation]):
    """(reachable mask, clearance, free mask, seen mask) of candidate table points: the
    clearance of the held thing's circle from every other node's (:func:`_radius`), free
    when at least TABLE_SPOT_MARGIN_M; reachable as :meth:`MoveTo._spots_near` asks."""
    r = np.hypot(pts[:, 0], pts[:, 1])
    reach = (r >= spec.min_reach_m + 0.02) & (r <= spec.reach_m - 0.02)
    if others:
        centres = np.array([n.position_m[:2] for n in others])
        radii = np.array([_radius(n) for n in others])
        clear = (np.linalg.norm(pts[:, None, :] - centres[None], axis=2)
                 - radii[None, :]).min(axis=1) - r_held
    else:
        clear = np.full(len(pts), 1.0)
    free = clear >= TABLE_SPOT_MARGIN_M
    seen = np.array([any(in_view(f, np.append(p, 0.0)) for f in frames) for p in pts],
                    dtype=bool) if frames else np.zeros(len(pts), dtype=bool)
    return reach, clear, free, seen


def table_spots(target_xy, held: Optional[Node], others: list[Node], spec,
                frames: list[Observation] = (), k: int = 4,
                r_held: Optional[float] = None, within=None) -> list[np.ndarray]:
    """Release points on the table (xy, F_b) for a held thing asked to go at
    ``target_xy``, best first: the point itself when it is free and reachable, else the
    nearest free reachable points around it (rings TABLE_SPOT_RING_M apart, out to
    TABLE_SPOT_SEARCH_M), each at least the held thing's radius (and 2 cm) from those
    before it. Free: the held thing's circle (:func:`_radius`) at least
    TABLE_SPOT_MARGIN_M off every node of ``others``. Ties go to a spot a frame sees,
    then to the larger clearance. When nothing near is free, the most clear spots.
    ``within`` ((x_lo, x_hi), (y_lo, y_hi)) keeps only points inside that box.
    ToolArgumentError when nothing around the point is within reach."""
    target = np.asarray(target_xy, dtype=float)[:2]
    r_held = (_radius(held) if held is not None else 0.0) if r_held is None else r_held
    pts, dist = [target], [0.0]
    n_rings = int(round(TABLE_SPOT_SEARCH_M / TABLE_SPOT_RING_M))
    for i in range(1, n_rings + 1):
        rho = i * TABLE_SPOT_RING_M
        n = max(8, int(math.ceil(2 * math.pi * rho / TABLE_SPOT_RING_M)))
        for ang in np.linspace(-math.pi, math.pi, n, endpoint=False):
            pts.append(target + rho * np.array([math.cos(ang), math.sin(ang)]))
            dist.append(rho)
    pts, dist = np.array(pts), np.array(dist)
    if within is not None:
        # ((x_lo, x_hi), (y_lo, y_hi)): only points whose centre is in that box.
        (x0, x1), (y0, y1) = within
        keep = (pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)
        pts, dist = pts[keep], dist[keep]
    reach, clear, free, seen = _table_candidates(pts, r_held, others, spec, frames)
    idx = np.flatnonzero(reach)
    if not len(idx):
        raise ToolArgumentError(f"move_to: ({target[0]:.3f}, {target[1]:.3f}) m on the table "
                                f"is out of the arm's reach ({spec.min_reach_m:.2f}-"
                                f"{spec.reach_m:.2f} m from the base), and so is everything "
                                f"within {TABLE_SPOT_SEARCH_M:.2f} m of it")
    # Free ones nearest the asked point first; if none is free, the clearest.
    first = np.where(free[idx], np.round(dist[idx], 6), 10.0 - np.minimum(clear[idx], 1.0))
    order = idx[np.lexsort((-np.round(np.minimum(clear[idx], 0.05), 6), ~seen[idx], first,
                            ~free[idx]))]
    return [pts[i].copy() for i in _spread_out(pts, order, max(r_held, 0.02), k)]


def _spread_out(pts: np.ndarray, order, spread_m: float, k: int) -> list[int]:
    """Up to ``k`` indices taken in ``order``, each at least ``spread_m`` from those
    already taken (so a spot that fails to plan is not retried 1 cm away)."""
    chosen: list[int] = []
    for i in order:
        if all(np.linalg.norm(pts[i] - pts[j]) >= spread_m for j in chosen):
            chosen.append(int(i))
            if len(chosen) == k:
                break
    return chosen


SIDE_OFFSETS_RAD = tuple(math.radians(d) for d in (0, 10, -10, 20, -20, 30, -30))
"""Headings off a side's axis at which beside-spots are tried (all well inside the 45
degree cone that makes the side), nearest the axis first."""
SIDE_FARTHER_M = (0.0, 0.02, 0.04, 0.06)
"""Without ``distance_m``: how much farther than just clear of the reference a beside-spot
may be tried when the nearer ones are taken, metres."""


def side_spots(ref: Node, relation: str, held: Optional[Node], others: list[Node], spec,
               frames: list[Observation] = (), distance_m: Optional[float] = None,
               k: int = 4) -> list[np.ndarray]:
    """Release points on the table beside ``ref`` on the ``relation`` side (left_of = +y,
    right_of = -y, behind = +x, in_front_of = -x in F_b), best first.

    Each lies along a heading within SIDE_OFFSETS_RAD of the side's axis from ``ref``'s
    centre, at ``distance_m`` from it when given (Code-as-Policies' "10 cm to the left of
    the bowl": the point 10 cm from its centre), else, as for ``near``
    (:meth:`MoveTo._spots_near`), out from its footprint's edge by the larger of the held
    thing's radius and the open fingers' reach, plus 1 cm (then up to SIDE_FARTHER_M
    farther). Reachable ones only; free ones first (as :func:`table_spots`), then the
    nearest, nearest the axis, seen by a frame, clearest."""
    ax, ay = SIDE_AXIS[relation]
    a0 = math.atan2(ay, ax)
    r_held = _radius(held) if held is not None else 0.0
    half_span = _open_half_span(spec)
    pts, keys = [], []
    for off in SIDE_OFFSETS_RAD:
        ang = a0 + off
        u = np.array([math.cos(ang), math.sin(ang)])
        if distance_m is not None:
            gaps = [(float(distance_m), 0.0)]
        else:
            base = _edge_distance(ref, ang) + max(r_held, half_span) + 0.01
            gaps = [(base + e, e) for e in SIDE_FARTHER_M]
        for gap, extra in gaps:
            pts.append(ref.position_m[:2] + gap * u)
            keys.append((extra, abs(off)))
    pts = np.array(pts)
    reach, clear, free, seen = _table_candidates(pts, r_held, others, spec, frames)
    idx = np.flatnonzero(reach)
    if not len(idx):
        raise ToolArgumentError(f"move_to: no reachable spot {relation} {ref.id} on the "
                                f"table (the arm reaches {spec.min_reach_m:.2f}-"
                                f"{spec.reach_m:.2f} m from its base)")
    extra = np.array([keys[i][0] for i in idx])
    off = np.round(np.array([keys[i][1] for i in idx]), 6)
    order = idx[np.lexsort((-np.round(np.minimum(clear[idx], 0.05), 6), ~seen[idx], off, extra,
                            ~free[idx]))]
    return [pts[i].copy() for i in order[:k]]


def _node_box(node: Node, margin_m: float) -> ExclusionBox:
    return node_box(node, margin_m)


def _look_again(ctx: ToolContext, node: Node, point_m, what: str):
    """A look from above at ``point_m`` folded into the SOSG: (the frame or None, the
    node as now seen), or (frame, a not_found ToolResult) when the node is gone."""
    obs = look_down_at(ctx, point_m, what=what)
    if obs is None or ctx.refresh is None:
        return obs, node
    ctx.refresh(obs)
    if node.id not in ctx.sosg or not ctx.sosg.get(node.id).present:
        return obs, ToolResult(False, f"{node.id} was not seen again where it was expected",
                               "not_found", moved=True)
    return obs, ctx.sosg.get(node.id)


def grasp_part(node: Node) -> Optional[Part]:
    """The part a grasp of ``node`` takes hold of: a handle with a grasp frame, for a node
    operated through its parts (a cabinet); None for everything picked up whole."""
    if node.role is not Role.ARTICULATED:
        return None
    return next((p for p in node.parts if "handle" in p.name.lower() and p.pose is not None),
                None)


def _top(node: Node) -> float:
    return float(node.position_m[2] + node.kinematic.extents_m[2] / 2)


def _inside(container: Node, ctx: ToolContext, held: Node, above_m: float = 0.0) -> list[Node]:
    """The nodes resting in ``container``: centre within its footprint (its yaw-aligned
    box), bottom below its rim (with ``above_m``, up to that far above it: what rests on
    a tray's top); not the held object."""
    R = container.pose[:3, :3]
    half = container.kinematic.extents_m[:2] / 2
    rim = _top(container)
    out = []
    for n in ctx.sosg.nodes():
        if n.id in (container.id, held.id):
            continue
        local = R[:2, :2].T @ (n.position_m[:2] - container.position_m[:2])
        bottom = float(n.position_m[2] - n.kinematic.extents_m[2] / 2)
        if np.all(np.abs(local) <= half) and bottom < rim + above_m:
            out.append(n)
    return out


def _lost(ctx: ToolContext) -> None:
    if ctx.holding:
        ctx.sosg.remove_edges(source=ROBOT_ID, relation=Relation.HOLDING)
    ctx.holding = None
    ctx.held_hang_m = 0.0


def _back_inside(ctx: ToolContext) -> Optional[ToolResult]:
    """If a look left the tcp outside the planning workspace (over the robot's base, when
    looking at something near it), go back to the observation pose in joint space: a
    plan cannot start outside its map."""
    T = ctx.body.state().base_T_tcp
    occ = ctx.planner.config.occupancy
    if np.all((T[:3, 3] >= occ.workspace_lower_m) & (T[:3, 3] <= occ.workspace_upper_m)):
        return None
    body = ctx.body
    res = body.follow_joint_trajectory(smoothstep_move(
        body.state().joint_positions, body.spec.observe_q, body.spec.velocity_limits,
        ctx.speed_scale))
    if res.reached:
        return None
    return ToolResult(False, f"back to the observation pose: {res.status.value} {res.message}",
                      trajectory_failure(res), moved=True)


def rise(ctx: ToolContext) -> Optional[ToolResult]:
    """If the tcp is low (after a failed grasp), go straight up to the transit height."""
    T = ctx.body.state().base_T_tcp
    if T[2, 3] >= TRANSIT_Z_M - 0.03:
        return None
    up = T.copy()
    up[2, 3] = TRANSIT_Z_M
    return _move(ctx, up, "rise", None, (), ctx.speed_scale, straight=True)


def _first_that_plans(ctx: ToolContext, goals: list[np.ndarray], what: str,
                      views: list[Observation], exclude, speed: float):
    """Run the motion to the first goal that plans, trying every goal with each view's
    occupancy in turn (best view first: a goal that one frame saw only partly is unknown,
    hence occupied, space there, and free in a frame that saw it whole).

    Returns (goal, None) on arrival, (goal, failure) if it failed on the way; raises the
    last PlanningError if nothing plans (nothing has moved then)."""
    last: Optional[PlanningError] = None
    # Views outer: a path through the frame that sees the way best, with any of the
    # goals, before one through a frame that may have missed what stands in the way.
    for view in (views or [None]):
        for goal in goals:
            try:
                return goal, _move(ctx, goal, what, view, exclude, speed)
            except PlanningError as exc:
                last = exc
    raise last  # type: ignore[misc]


def _move(ctx: ToolContext, goal: np.ndarray, what: str, view: Optional[Observation],
          exclude, speed: float, straight: bool = False) -> Optional[ToolResult]:
    """Plan and run one motion; None when it arrived, else the failure as a ToolResult.
    Planning errors propagate (nothing has moved for this segment)."""
    if ctx.should_stop():
        return ToolResult(False, "stopped by the user", "interrupted")
    if not straight:
        res = _back_inside(ctx)
        if res is not None:
            return res
    q = ctx.body.state().joint_positions
    motion = ctx.planner.plan(q, goal, speed, obs=view, exclude=exclude, straight=straight,
                              held=held_reach(ctx))
    ctx.motions.append({"what": what, "duration_s": float(motion.trajectory.times_s[-1]),
                        "waypoints": int(len(motion.trajectory.times_s)),
                        "relaxed": int(motion.relaxed_waypoints),
                        "collision_free": bool(motion.collision_free),
                        "plan_ms": float(motion.timings_ms.get("total", 0.0))})
    res = ctx.body.follow_joint_trajectory(motion.trajectory, stop_on_contact=True)
    ctx.log(f"{what}: {res.status.value} {res.message}".strip())
    if res.reached:
        return None
    return ToolResult(False, f"motion '{what}' ended with {res.status.value}: {res.message}",
                      trajectory_failure(res), {"contacts": res.contacts}, moved=True)
