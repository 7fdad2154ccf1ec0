"""Look around: scan views, then a closer look at whatever was cut off.

Uses only the Embodiment protocol (move, observe) and the robot's kinematics, so the
same procedure drives the simulator and a real arm. The scan views cover the table
region (:func:`unimanip.motion.views.scan_views`); an object that every view saw cut
off by the image border or hidden behind the fingers is then looked at directly
(:func:`unimanip.motion.views.look_at`), largest first, a bounded number of times,
and a cabinet seen without its drawer handle is looked at once more, straight down in
front of the face that looks at the robot.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

from unimanip.embodiment import Embodiment, Observation
from unimanip.errors import UniManipError
from unimanip.memory.sosg import SOSG, Node, Role
from unimanip.motion.kinematics import RobotKinematics
from unimanip.motion.trajectory import smoothstep_move
from unimanip.motion.views import look_at, look_at_clear_of_fingers, scan_views
from unimanip.perception.parts import DRAWER_HANDLE
from unimanip.perception.pipeline import Perception, PerceptionResult

log = logging.getLogger(__name__)

RELOOK_SHIFT_M = 0.01
"""A closer look that moved a still cut-off node this far earns it a second, metres."""
HANDLE_LOOK_AHEAD_M = 0.06
"""The look for a cabinet's missing handle aims this far out of its face, metres."""
HANDLE_LOOK_HEIGHT_M = 0.40
"""... from this high (camera), metres: the face's whole width in view."""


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
    looked: dict[str, list[np.ndarray]] = {}   # id -> where it was thought to be, per look
    for _ in range(max_closer_looks):
        # A view centred on a cut-off estimate is biased towards the part in view: a node
        # still cut off that the look moved by RELOOK_SHIFT_M gets one more, re-centred.
        cut = [n for n in graph.nodes() if n.history[-1].source.endswith(":truncated")
               and (n.id not in looked or (len(looked[n.id]) == 1 and float(np.linalg.norm(
                   n.position_m[:2] - looked[n.id][0][:2])) > RELOOK_SHIFT_M))]
        if not cut:
            break
        node = max(cut, key=lambda n: float(np.prod(n.kinematic.extents_m[:2])))
        looked.setdefault(node.id, []).append(node.position_m.copy())
        try:
            # The first look is centred on it; if it is still cut off, the second keeps
            # it clear of the fingers at the bottom of the image.
            view = look_at(kin, node.position_m * [1, 1, 0], q_now, tilt_rad=0.0, yaw_rad=0.0) \
                if len(looked[node.id]) == 1 else \
                look_at_clear_of_fingers(kin, node.position_m * [1, 1, 0], q_now,
                                         intrinsics=intrinsics)
        except UniManipError as exc:
            log.info("no closer look at %s: %s", node.id, exc)
            continue
        q_now = _look(body, perception, q_now, view.q, queries, out, speed_scale)
    for cab in graph.nodes(role=Role.ARTICULATED):
        if any(p.name == DRAWER_HANDLE for p in cab.parts):
            continue
        # A cabinet seen without its handle (often cut off at the border below the
        # drawer, or merged with its shadow): look straight down at its robot-side face.
        point = _before_face(cab)
        try:
            view = look_at(kin, point, q_now, height_m=HANDLE_LOOK_HEIGHT_M, tilt_rad=0.0,
                           yaw_rad=0.0)
        except UniManipError as exc:
            log.info("no closer look at the front of %s: %s", cab.id, exc)
            continue
        q_now = _look(body, perception, q_now, view.q, queries, out, speed_scale)
    return out


def _before_face(cab: Node) -> np.ndarray:
    """A table point (F_b) in front of the face of ``cab`` that looks at the robot's base:
    where its drawer front and handle are when it is made to be opened from here."""
    R = cab.pose[:3, :3]
    to_base = -cab.position_m[:2] / max(float(np.linalg.norm(cab.position_m[:2])), 1e-6)
    axis = max((0, 1), key=lambda a: abs(float(R[:2, a] @ to_base)))
    out_dir = R[:2, axis] * np.sign(float(R[:2, axis] @ to_base))
    half = float(cab.kinematic.extents_m[axis]) / 2
    xy = cab.position_m[:2] + out_dir * (half + HANDLE_LOOK_AHEAD_M)
    return np.array([xy[0], xy[1], 0.0])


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
