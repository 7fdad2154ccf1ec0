"""Seeded, collision-free, in-reach placement of a scene's objects on the table."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Optional

import numpy as np

from unimanip.errors import SceneError
from unimanip.robots import RobotSpec
from unimanip.sim.objects import ObjectSpec
from unimanip.sim.scene import Scene, TaskFamily


@dataclass(frozen=True)
class PlacedObject:
    instance_id: str
    spec: ObjectSpec
    x_m: float
    y_m: float
    yaw_rad: float


MOVE_TO_SUCCESS_MARGIN_M = 0.05
"""move_to succeeds when the centres are at most r_target + r_reference + this apart."""


def place_objects(scene: Scene, library: dict[str, ObjectSpec], robot: RobotSpec,
                  rng: np.random.Generator,
                  specs: Optional[Mapping[str, ObjectSpec]] = None) -> list[PlacedObject]:
    """Positions and headings for every object of ``scene``, in scene order.

    ``specs`` (by instance id) overrides the library entry of an instance: the world's
    varied object (``SimConfig.variation``), whose size placement must respect.

    Fixed placements are kept as given. Random ones are drawn, largest footprint
    first, uniformly in their region, subject to: the centre within the robot's
    top-down reach band, footprints at least ``min_gap_m`` apart, and for move_to
    the target clearly away from its reference (so that doing nothing fails).
    Raises SceneError naming the object that could not be placed.
    """
    cfg = scene.placement
    # Greedy sampling can paint itself into a corner; start over a few times, each
    # attempt with its share of the try budget.
    restarts = 10
    stuck = ""
    for _ in range(restarts):
        placed, stuck = _try_place(scene, library, robot, rng, max(1, cfg.max_tries // restarts),
                                   specs or {})
        if placed is not None:
            return [placed[o.instance_id] for o in scene.objects]
    raise SceneError(
        f"scene {scene.name}: could not place {stuck!r} collision-free within reach "
        f"after {cfg.max_tries} tries; enlarge placement.region or remove objects"
    )


def _try_place(scene: Scene, library: dict[str, ObjectSpec], robot: RobotSpec,
               rng: np.random.Generator, tries: int,
               specs: Mapping[str, ObjectSpec]) -> tuple[dict[str, PlacedObject] | None, str]:
    cfg = scene.placement

    def spec_of(o) -> ObjectSpec:
        return specs.get(o.instance_id) or library[o.object]

    # Every object a goal names (not only the first goal's): all of them must be within
    # reach, and placing them first keeps a distractor or a wide-region target from
    # taking the narrow region a container was given (lh05 seed 6 could not place its bowl).
    task_objects = set(scene.task.objects)
    order = sorted(scene.objects, key=lambda o: (o.xy is None, o.instance_id not in task_objects,
                                                 -spec_of(o).footprint_radius_m))
    placed: dict[str, PlacedObject] = {}
    for o in order:
        spec = spec_of(o)
        region = o.region or cfg.region
        for _ in range(tries):
            if o.xy is not None:
                x, y = o.xy
            else:
                x = rng.uniform(*region.x)
                y = rng.uniform(*region.y)
            yaw = o.yaw if o.yaw is not None else rng.uniform(-math.pi, math.pi)
            # Only what the task handles must be within the arm's reach; distractors
            # just have to be on the table.
            if o.xy is None and o.instance_id in task_objects and not _in_reach(x, y, robot):
                continue
            if not _on_table(x, y, spec, scene):
                if o.xy is not None:
                    raise SceneError(f"scene {scene.name}: fixed position of {o.instance_id!r} "
                                     "is not on the table")
                continue
            if _clear(o.instance_id, x, y, spec, placed, scene):
                placed[o.instance_id] = PlacedObject(o.instance_id, spec, x, y, yaw)
                break
            if o.xy is not None:
                raise SceneError(
                    f"scene {scene.name}: fixed position of {o.instance_id!r} overlaps another object"
                )
        else:
            return None, o.instance_id
    return placed, ""


def _on_table(x: float, y: float, spec: ObjectSpec, scene: Scene) -> bool:
    t = scene.table
    r = spec.footprint_radius_m
    return (t.x_offset_m + r <= x <= t.x_offset_m + t.size_m[0] - r
            and -t.size_m[1] / 2 + r <= y <= t.size_m[1] / 2 - r)


def _in_reach(x: float, y: float, robot: RobotSpec) -> bool:
    r = math.hypot(x, y)
    return robot.min_reach_m <= r <= robot.reach_m


def _clear(instance_id: str, x: float, y: float, spec: ObjectSpec,
           placed: dict[str, PlacedObject], scene: Scene) -> bool:
    task = scene.task
    for other in placed.values():
        gap = scene.placement.min_gap_m
        if task.family is TaskFamily.MOVE_TO and {instance_id, other.instance_id} == {task.target, task.container}:
            gap = MOVE_TO_SUCCESS_MARGIN_M + scene.placement.min_separation_target_m
        need = spec.footprint_radius_m + other.spec.footprint_radius_m + gap
        if math.hypot(x - other.x_m, y - other.y_m) < need:
            return False
    return True
