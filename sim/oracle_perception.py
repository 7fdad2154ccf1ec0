"""The ``oracle`` detector: the simulator's own segmentation, as perfect proposals.

It exists only as the upper bound in evaluation. Every proposal it makes says so
(``attributes["ground_truth"] = True``, backend ``"oracle"``), and the SOSG marks the
nodes it feeds. It lives in ``sim/`` because it reads the simulator; the agent side
reaches it only through the detector registry, by name.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from unimanip.embodiment import Observation
from unimanip.errors import UniManipError
from unimanip.perception.types import Proposal
from unimanip.sim.embodiment import SimEmbodiment


SHAPE_CLASS = {"sphere": "sphere", "ellipsoid": "sphere", "elongated": "elongated",
               "box": "box", "plate": "flat_disc", "bowl": "open_top_concave",
               "basket": "open_top_concave"}
"""The object library's geometry kinds as the perception shape classes the SOSG uses."""


class OracleDetector:
    """Ground-truth proposals from the segmentation of the body's last observation."""

    name = "oracle"
    ground_truth = True
    min_pixel_fraction = 150 / (640 * 480)
    """Masks smaller than this share of the image are not proposed."""

    def __init__(self, body: SimEmbodiment | None = None) -> None:
        if body is None:
            raise UniManipError("the oracle detector reads the simulator: build it with the "
                                "simulated body, get_detector('oracle', body=body); it is for "
                                "evaluation upper bounds only")
        self.body = body

    def detect(self, obs: Observation, queries: Sequence[str] = ()) -> list[Proposal]:
        seg = self.body.last_segmentation
        if seg is None or seg.shape != obs.depth.shape:
            raise UniManipError("the oracle detector needs the observation the body took last "
                                "(call body.observe() and pass that observation)")
        world = self.body.world
        # The robot's own pixels (the fingers at the image bottom) hide what is behind.
        robot = seg == world.robot_id
        near_robot = robot.copy()
        near_robot[1:] |= robot[:-1]
        near_robot[:-1] |= robot[1:]
        near_robot[:, 1:] |= near_robot[:, :-1].copy()
        near_robot[:, :-1] |= near_robot[:, 1:].copy()
        words = [w for q in queries for w in q.lower().replace(",", " ").split()]
        out = []
        # A sliver at the image edge says little (the classic detector ignores the same).
        min_px = max(20, int(self.min_pixel_fraction * seg.size))
        for instance_id, obj in world.objects.items():
            mask = seg == obj.body_id
            if mask.sum() < min_px:
                continue
            if words and not any(obj.spec.matches(w) for w in words):
                continue
            ys, xs = np.nonzero(mask)
            box = np.array([xs.min(), ys.min(), xs.max() + 1, ys.max() + 1], dtype=float)
            out.append(Proposal(
                label=obj.spec.category, score=1.0, box_xyxy=box, mask=mask,
                query=" ".join(queries), backend=self.name,
                attributes={"ground_truth": True, "instance_id": instance_id,
                            "occluded": bool((mask & near_robot).any()),
                            "colour": obj.spec.colour,
                            "shape": SHAPE_CLASS.get(obj.spec.shape, "unknown"),
                            "material": obj.spec.material}))
        return out
