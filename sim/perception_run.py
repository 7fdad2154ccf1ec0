"""Perceive a scene in the simulator: the scan (``perception.scan``), frames, the SOSG.

What ``unimanip perceive`` runs, and what the perception tests and benchmark build on.
The simulator moves the arm to the scan views and renders the frames; the pipeline sees
only those observations (the ``oracle`` backend aside, which reads the segmentation and
says so). Ground truth is returned separately, for judging only.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

from unimanip.embodiment import Observation
from unimanip.perception.pipeline import Perception, PerceptionConfig, PerceptionResult
from unimanip.perception.scan import scan
from unimanip.sim.config import SimConfig
from unimanip.sim.embodiment import SimEmbodiment
from unimanip.sim.scene import Scene
from unimanip.sim.world import SimWorld


@dataclass
class GroundTruthObject:
    instance_id: str
    category: str
    colour: str
    centre_m: np.ndarray
    """(3,) centre of the object's exact bounding box, F_b metres."""
    extents_m: np.ndarray
    """(3,) bounding-box size (axis-aligned in F_b), metres."""


@dataclass
class ScenePerception:
    scene: Scene
    seed: int
    frames: list[Observation]
    result: PerceptionResult
    truth: dict[str, GroundTruthObject] = field(default_factory=dict)
    """Simulator ground truth, for judging only (never given to the pipeline)."""
    render_ms: float = 0.0


def perceive_scene(scene: Scene, seed: int = 0, backend: str = "classic",
                   config: Optional[SimConfig] = None, queries: Sequence[str] = (),
                   perception_config: Optional[PerceptionConfig] = None,
                   robot: Optional[str] = None) -> ScenePerception:
    """Scan ``scene`` (seeded) with the wrist camera and run the pipeline on the frames."""
    with SimWorld(scene, seed=seed, config=config, robot=robot) as world:
        body = SimEmbodiment(world)
        kwargs = {"body": body} if backend == "oracle" else {}
        perception = Perception(backend, perception_config, **kwargs)
        scanned = scan(body, perception, queries)
        frames, result, render_ms = scanned.frames, scanned.result, scanned.render_ms
        truth = {}
        for iid, obj in world.objects.items():
            lo, hi = world.object_aabb(iid)
            truth[iid] = GroundTruthObject(iid, obj.spec.category, obj.spec.colour,
                                           (lo + hi) / 2, hi - lo)
        return ScenePerception(scene, seed, frames, result, truth, render_ms)
