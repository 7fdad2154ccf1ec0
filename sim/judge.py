"""Judges: decide success from the physics state, never from the agent's own beliefs.

One judge per task family (ManiSkill's ``evaluate()`` pattern): every check is a
named part of the result, so a failure says which condition was not met. The judge
also reports the paper's partial-success (the correct object was grasped) and
distractor metrics (a distractor was grasped, or ended in the container).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from unimanip.geometry import invert
from unimanip.sim.placement import MOVE_TO_SUCCESS_MARGIN_M
from unimanip.sim.scene import TaskFamily
from unimanip.sim.world import SimWorld

REST_SPEED_MPS = 0.03
"""An object moving slower than this is at rest, m/s."""
FELL_BELOW_M = -0.03
"""An object whose lowest point is below this (table top = 0) fell off the table, m."""


@dataclass
class JudgeResult:
    success: bool
    family: str
    checks: dict[str, bool]
    """Each success condition by name; ``success`` is all of them."""
    reason: str
    """The first failed condition in words, or ``"ok"``."""
    target_grasped: bool
    """The command's target was held off the table at some point (the paper's PSR)."""
    distractors_grasped: list[str] = field(default_factory=list)
    """Distractors that were held off the table (the paper's Dist.)."""
    distractors_in_container: list[str] = field(default_factory=list)
    measures: dict[str, float] = field(default_factory=dict)
    """Numbers behind the checks (distances in metres)."""

    def to_dict(self) -> dict:
        return asdict(self)


def _local_xy(world: SimWorld, container_id: str, point_world) -> np.ndarray:
    T = world.object_pose(container_id)
    return (invert(T) @ np.append(np.asarray(point_world, dtype=float), 1.0))[:2]


def _inside_container(world: SimWorld, instance_id: str, container_id: str,
                      measures: dict | None = None) -> tuple[bool, bool, bool]:
    """(centre inside the footprint, resting above the floor, low enough to be in it)."""
    cont = world.objects[container_id]
    centre = world.object_pose(instance_id)[:3, 3]
    local = _local_xy(world, container_id, centre)
    inside = bool(cont.spec.contains_xy(local))
    if measures is not None:
        measures["offset_from_container_centre_m"] = float(np.hypot(*local))
    base_z = world.object_pose(container_id)[2, 3]
    lo, _ = world.object_aabb(instance_id)
    floor_z = base_z + cont.spec.floor_top_m
    above_floor = bool(lo[2] >= floor_z - 0.012)
    _, cont_hi = world.object_aabb(container_id)
    low_enough = bool(lo[2] <= cont_hi[2] + 0.01)
    return inside, above_floor, low_enough


def judge(world: SimWorld) -> JudgeResult:
    """Judge the scene's task on the world's current physics state."""
    scene = world.scene
    task = scene.task
    target = world.objects[task.target]
    checks: dict[str, bool] = {}
    measures: dict[str, float] = {}

    if task.family is TaskFamily.PUT_IN:
        inside, above, low = _inside_container(world, task.target, task.container, measures)
        checks["target_inside_container_footprint"] = inside
        checks["target_resting_on_container_floor"] = above and low
    elif task.family is TaskFamily.PUT_ON:
        base = world.objects[task.container]
        t_xy = world.object_pose(task.target)[:2, 3]
        b_xy = world.object_pose(task.container)[:2, 3]
        offset = float(np.linalg.norm(t_xy - b_xy))
        lo, _ = world.object_aabb(task.target)
        _, base_hi = world.object_aabb(task.container)
        measures["horizontal_offset_m"] = offset
        checks["target_centred_on_base"] = offset <= 0.5 * min(base.spec.extents_m[:2])
        checks["target_resting_on_base"] = bool(lo[2] >= base_hi[2] - 0.01) and bool(
            world.contacts_between(target.body_id, base.body_id))
    elif task.family is TaskFamily.MOVE_TO:
        ref = world.objects[task.container]
        t_T, r_T = world.object_pose(task.target), world.object_pose(task.container)
        dist = float(np.linalg.norm(t_T[:2, 3] - r_T[:2, 3]))
        limit = target.spec.footprint_radius_m + ref.spec.footprint_radius_m + MOVE_TO_SUCCESS_MARGIN_M
        lo, _ = world.object_aabb(task.target)
        moved = float(np.linalg.norm(t_T[:2, 3] - target.initial_T[:2, 3]))
        measures.update(distance_to_reference_m=dist, success_radius_m=limit, moved_m=moved)
        checks["target_next_to_reference"] = dist <= limit
        checks["target_on_table"] = bool(lo[2] <= 0.01)
    else:  # pragma: no cover - the enum is closed
        raise ValueError(task.family)

    checks["target_released"] = (world.held_body != target.body_id
                                 and not any(world.contacts_between(world.robot_id, target.body_id, link_a=f)
                                             for f in world.finger_idx))
    checks["target_at_rest"] = world.object_speed(task.target) < REST_SPEED_MPS
    fell = [o.instance_id for o in world.objects.values() if world.object_aabb(o.instance_id)[0][2] < FELL_BELOW_M]
    checks["nothing_fell_off_table"] = not fell
    if task.family in (TaskFamily.PUT_IN, TaskFamily.PUT_ON):
        up = world.object_pose(task.container)[:3, 2]
        checks["container_upright"] = bool(up[2] > math.cos(math.radians(25)))

    in_container = []
    if task.family is TaskFamily.PUT_IN:
        for d in scene.distractors:
            inside, above, low = _inside_container(world, d, task.container)
            if inside and low:
                in_container.append(d)
    grasped = [d for d in scene.distractors if world.objects[d].grasped]
    success = all(checks.values())
    failed = [k for k, v in checks.items() if not v]
    reason = "ok" if success else "not " + failed[0].replace("_", " ")
    if fell:
        measures["fell_count"] = float(len(fell))
    return JudgeResult(success, task.family.value, checks, reason, target.grasped,
                       grasped, in_container, measures)
