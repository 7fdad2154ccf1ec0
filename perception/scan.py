"""Look around: scan views, then a closer look at whatever was cut off.

Uses only the Embodiment protocol (move, observe) and the robot's kinematics, so the
same procedure drives the simulator and a real arm. The scan views cover the table
region (:func:`unimanip.motion.views.scan_views`); an object that every view saw cut
off by the image border or hidden behind the fingers is then looked at directly
(:func:`unimanip.motion.views.look_at`), largest first, a bounded number of times.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

from unimanip.embodiment import Embodiment, Observation
from unimanip.errors import UniManipError
from unimanip.memory.sosg import SOSG
from unimanip.motion.kinematics import RobotKinematics
from unimanip.motion.trajectory import smoothstep_move
from unimanip.motion.views import look_at, scan_views
from unimanip.perception.pipeline import Perception, PerceptionResult

log = logging.getLogger(__name__)


@dataclass
class ScanResult:
    result: PerceptionResult
    frames: list[Observation] = field(default_factory=list)
    render_ms: float = 0.0
    """Wall time spent waiting for observations (rendering, in simulation)."""


def scan(body: Embodiment, perception: Perception, queries: Sequence[str] = (),
         sosg: Optional[SOSG] = None, max_closer_looks: int = 3,
         speed_scale: float = 0.5) -> ScanResult:
    """Scan the table and fold every frame into ``sosg`` (a new graph if None)."""
    spec = body.spec
    kin = RobotKinematics(spec)
    intrinsics = getattr(body, "intrinsics", None)
    graph = sosg if sosg is not None else SOSG()
    out = ScanResult(PerceptionResult(graph, backend=perception.detector.name,
                                      ground_truth=perception.ground_truth))
    q_now = body.state().joint_positions
    for view in scan_views(kin, spec.observe_q, intrinsics=intrinsics):
        q_now = _look(body, perception, q_now, view.q, queries, out, speed_scale)
    looked: set[str] = set()
    for _ in range(max_closer_looks):
        cut = [n for n in graph.nodes() if n.id not in looked
               and n.history[-1].source.endswith(":truncated")]
        if not cut:
            break
        node = max(cut, key=lambda n: float(np.prod(n.kinematic.extents_m[:2])))
        looked.add(node.id)
        try:
            view = look_at(kin, node.position_m * [1, 1, 0], q_now, tilt_rad=0.0, yaw_rad=0.0)
        except UniManipError as exc:
            log.info("no closer look at %s: %s", node.id, exc)
            continue
        q_now = _look(body, perception, q_now, view.q, queries, out, speed_scale)
    return out


def _look(body: Embodiment, perception: Perception, q_now, q, queries, out: ScanResult,
          speed_scale: float) -> np.ndarray:
    """Move to ``q``, take a frame, fold it in; returns the joints the frame was taken at."""
    spec = body.spec
    body.follow_joint_trajectory(smoothstep_move(q_now, q, spec.velocity_limits, speed_scale))
    t = time.perf_counter()
    obs = body.observe()
    out.render_ms += (time.perf_counter() - t) * 1e3
    i = len(out.frames)
    out.frames.append(obs)
    one = perception.perceive(obs, queries, out.result.sosg)
    for item in [d.proposal for d in one.detections] + one.rejected:
        item.attributes["frame"] = i
    out.result.detections += one.detections
    out.result.rejected += one.rejected
    out.result.frame_errors += one.frame_errors
    for k, v in one.timings_ms.items():
        out.result.timings_ms[k] = out.result.timings_ms.get(k, 0.0) + v
    return obs.joint_positions
