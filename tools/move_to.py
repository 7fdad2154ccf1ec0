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


class MoveToArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    node: str = Field(description="Id of the SOSG node to move to, e.g. 'orange_1'.")
    grasp: bool = Field(False, description="Grasp the node's object on arrival.")
    release: bool = Field(False, description="Release the held object at the node on arrival.")
    relation: Literal["in", "on", "near"] = Field(
        "in", description="With release: put the held object in, on or next to the node.")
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
        return self


class MoveTo(Tool):
    name = "move_to"
    description = ("Objective-oriented motion: move the gripper to an object of the scene graph "
                   "along a collision-free path. With grasp=true, pick the object up "
                   "(top-down grasp, lifted afterwards); for a cabinet, grasp its drawer "
                   "handle and stay there (then operate pulls or pushes it). With "
                   "release=true, put the held object in/on/near the node and retreat.")
    Args = MoveToArgs

    def check(self, args: MoveToArgs, ctx: ToolContext) -> None:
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
        node = node_or_error(ctx, args.node, self.name)
        try:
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

    def _release(self, args: MoveToArgs, node: Node, ctx: ToolContext) -> ToolResult:
        if not ctx.holding:
            return ToolResult(False, "release needs a held object; grasp one first",
                              "not_holding")
        if ctx.holding == node.id:
            return ToolResult(False, f"cannot put {node.id} {args.relation} itself", "bad_target")
        spec = ctx.body.spec
        # Look at the destination first: its pose from a frame centred on it, and a
        # single-view occupancy that sees all of it (a container at the edge of the scan
        # views is partly unknown space there, which the planner must treat as occupied).
        look = look_down_at(ctx, node.position_m, ctx.carry_speed_scale, what=node.id)
        if look is not None and ctx.refresh is not None:
            ctx.refresh(look)
            if args.node in ctx.sosg and ctx.sosg.get(args.node).present:
                node = ctx.sosg.get(args.node)
        held = ctx.sosg.get(ctx.holding)
        frames = ([look] if look is not None else []) + list(ctx.frames)
        spots, surface_z = self.place_spots(args, node, held, ctx, frames)
        reach_below = max(ctx.held_hang_m, spec.fingertip_past_tcp_m + FINGERTIP_TABLE_CLEARANCE_M)
        z = surface_z + reach_below + PLACE_DROP_M + args.offset_m[2] - args.lower_m
        views = ([look] if look is not None else []) + \
            frames_seeing(ctx.frames, box_corners(node.position_m, node.kinematic.extents_m), k=2)
        exclude = [_node_box(node, margin_m=0.01), _node_box(held, margin_m=0.015)]
        pole = pole_part(node) if args.relation == "on" else None
        if pole is not None:   # the pole is part of the target, as its plate is
            exclude.append(_pole_box(node, pole, margin_m=0.01))
        # A ring let go over a pole slides down it onto the board.
        rest_z = float(node.position_m[2] + node.kinematic.extents_m[2] / 2) \
            if pole is not None and threads(held) else surface_z
        q_now = ctx.body.state()
        yaw_now = math.atan2(q_now.base_T_tcp[1, 0], q_now.base_T_tcp[0, 0])
        goals = []
        for xy in spots:
            # A two-finger release is symmetric under a half turn. Candidates: the current
            # heading, and the heading turned with the base (the wrist joint then stays
            # where it is), each up to a half turn; ranked by joint-limit margin there.
            turn = math.atan2(xy[1], xy[0]) - math.atan2(q_now.base_T_tcp[1, 3],
                                                         q_now.base_T_tcp[0, 3])
            cands = [yaw_now + d + k * math.pi for d in (0.0, turn) for k in (0, -1, 1)]
            yaws = [args.yaw_rad] if args.yaw_rad is not None else \
                (yaws_by_margin(ctx.planner, (xy[0], xy[1], z), cands, q_now.joint_positions)
                 or cands[:3])
            goals += [top_down((xy[0], xy[1], z), y) for y in yaws[:4]]
        goal, res = _first_that_plans(ctx, goals, f"carry to {node.id}", views, exclude,
                                      ctx.carry_speed_scale)
        xy = goal[:2, 3]
        data = {"place_T": goal.tolist(), "surface_z_m": rest_z}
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
                              f"over {node.id}", "grasp_slip", data, moved=True)
        return ToolResult(True, f"released {placed} {args.relation} {node.id}", data=data,
                          moved=True)

    def place_spots(self, args: MoveToArgs, node: Node, held: Node, ctx: ToolContext,
                    frames: list[Observation]) -> tuple[list[np.ndarray], float]:
        """Release points xy (F_b), best first, and the height of the surface under them
        (for a ring going over a pole: the pole's top)."""
        top = float(node.position_m[2] + node.kinematic.extents_m[2] / 2)
        xy = node.position_m[:2] + np.asarray(args.offset_m[:2])
        pole = pole_part(node)
        if args.relation == "on" and pole is not None:
            # A peg board: a ring goes down over its pole (released just above the pole's
            # top, centred on its axis: the tcp holds the ring at its centre), anything
            # else onto the free part of the board, away from the pole.
            if threads(held):
                return [pole.pose[:2, 3] + np.asarray(args.offset_m[:2])], float(pole.pose[2, 3])
            return [free_spot(node) + np.asarray(args.offset_m[:2])], top
        if args.relation == "on":
            return [xy], top
        if args.relation == "in":
            height = float(node.kinematic.extents_m[2])
            floor = top if height < SHALLOW_CONTAINER_M else top - 0.5 * height
            # Something already in it (the apple in the bowl the banana goes into): let go
            # above it, as a person would, not down into it.
            return [xy], max([floor, *(_top(n) for n in _inside(node, ctx, held))])
        spots = self._spots_near(node, held, ctx, frames)
        return [s + np.asarray(args.offset_m[:2]) for s in spots], 0.0

    def _spots_near(self, ref: Node, held: Node, ctx: ToolContext,
                    frames: list[Observation], k: int = 4) -> list[np.ndarray]:
        """Free, reachable spots beside ``ref``: seen by a frame first (an unseen spot is
        unknown space, which the planner treats as occupied), then by clearance from the
        other nodes' footprints."""
        spec = ctx.body.spec
        r_held = _radius(held)
        half_span = spec.gripper_max_width_m / 2 + 0.015  # open pads plus their thickness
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


def _inside(container: Node, ctx: ToolContext, held: Node) -> list[Node]:
    """The nodes resting in ``container``: centre within its footprint (its yaw-aligned
    box), bottom below its rim; not the held object."""
    R = container.pose[:3, :3]
    half = container.kinematic.extents_m[:2] / 2
    rim = _top(container)
    out = []
    for n in ctx.sosg.nodes():
        if n.id in (container.id, held.id):
            continue
        local = R[:2, :2].T @ (n.position_m[:2] - container.position_m[:2])
        bottom = float(n.position_m[2] - n.kinematic.extents_m[2] / 2)
        if np.all(np.abs(local) <= half) and bottom < rim:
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
