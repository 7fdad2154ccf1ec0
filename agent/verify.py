"""F_verify: the evidence for an operation's post-conditions (section IV-D.1).

Two modalities, both from the robot's own sensing:

- *geometric consistency*: the tool's report (did the motion arrive, what did the
  gripper read after closing and after lifting), proprioception now (gripper opening:
  holding or not; tcp pose against the op's goal within tolerance);
- *visual-semantic consistency*: for placements, re-perceive the destination and check
  that the SOSG transitioned as expected (the object ``in`` / ``on`` / ``near`` the
  reference, and seen there in the new frame).

The result is a :class:`~unimanip.agent.ops.Verdict` with one named check per
condition; the brain's ``verify`` has the last word (the rule brain takes the evidence).
"""

from __future__ import annotations

import logging
from typing import Any, Callable, Optional

import numpy as np

from unimanip.agent.ops import SIDE_KINDS, Expect, ExpectKind, Op, Verdict
from unimanip.embodiment import Embodiment, Observation
from unimanip.geometry import rotation_angle
from unimanip.memory.sosg import SOSG, Relation, Role
from unimanip.tools.base import ToolResult
from unimanip.tools.motion_support import HOLD_MIN_OPENING_M

log = logging.getLogger(__name__)

POSE_TOL_M = 0.02
POSE_TOL_RAD = 0.1
_REL = {ExpectKind.IN: Relation.IN, ExpectKind.ON: Relation.ON, ExpectKind.NEAR: Relation.NEAR}


class Verifier:
    """Builds the evidence for one op. ``look`` re-perceives around a point (F_b) and
    returns the stamp of the new observation (None when no look was possible);
    ``rescan(subject)`` re-perceives the whole table from the scan views (re-identifying
    ``subject`` if it is seen anew) and returns the stamp from which its frames count."""

    def __init__(self, body: Embodiment, sosg: SOSG,
                 look: Optional[Callable[[np.ndarray], Optional[float]]] = None,
                 reperceive: bool = True,
                 rescan: Optional[Callable[[Optional[str]], Optional[float]]] = None,
                 workspace: Optional[Callable[[], Any]] = None) -> None:
        self.workspace = workspace
        """Gives the table workspace named regions split (``tools.regions.Workspace``)."""
        self.body = body
        self.sosg = sosg
        self.look = look
        self.reperceive = reperceive
        self.rescan = rescan

    def evidence(self, op: Op, result: ToolResult) -> Verdict:
        checks: dict[str, bool] = {"tool succeeded": bool(result.ok)}
        measures: dict[str, float] = {}
        reasons: list[str] = [] if result.ok else [result.message or "the tool failed"]
        obs = self.body.state()
        measures["gripper_opening_m"] = float(obs.gripper_opening_m)
        stamp: Optional[float] = None
        for e in op.expect:
            name = e.text()
            if e.kind is ExpectKind.HOLDING:
                ok = obs.gripper_opening_m >= HOLD_MIN_OPENING_M
                lifted = result.data.get("opening_lifted_m")
                ok = ok and (lifted is None or lifted >= HOLD_MIN_OPENING_M) and result.ok
                checks[name] = bool(ok)
                if not ok:
                    reasons.append(f"not holding {e.subject}: gripper reads "
                                   f"{obs.gripper_opening_m * 1000:.1f} mm")
            elif e.kind is ExpectKind.RELEASED:
                ok = obs.gripper_opening_m > 0.8 * self.body.spec.gripper_max_width_m or \
                    not result.ok
                checks[name] = bool(ok)
            elif e.kind is ExpectKind.POSE_REACHED:
                ok, err_m, err_rad = _pose_reached(obs, result)
                measures.update(pose_err_m=err_m, pose_err_rad=err_rad)
                checks[name] = ok
                if not ok:
                    reasons.append(f"tcp {err_m * 100:.1f} cm / {err_rad:.2f} rad from its goal")
            elif e.kind in _REL:
                if not result.ok:
                    checks[name] = False
                    continue
                if stamp is None and self.reperceive and self.look is not None:
                    ref = self.sosg.get(e.reference).position_m if e.reference in self.sosg \
                        else None
                    stamp = self.look(ref) if ref is not None else None
                ok, why = self._relation(e, stamp)
                if not ok and stamp is not None:
                    ok = self._merged_stack(e, result, stamp)
                    if ok:
                        name += " (seen merged with it)"
                if not ok and stamp is not None and self.rescan is not None \
                        and not self._seen_since(e.subject, stamp):
                    # Not seen at all from right above: walls can hide what went down a
                    # narrow opening from so close. The scan views look in from the side.
                    stamp = self.rescan(e.subject)
                    ok, why = self._relation(e, stamp)
                    if ok:
                        name += " (seen from the scan views)"
                checks[name] = ok
                if not ok:
                    reasons.append(why)
            elif e.kind in SIDE_KINDS or e.kind is ExpectKind.AT:
                if not result.ok:
                    checks[name] = False
                    continue
                if stamp is None and self.reperceive and self.look is not None:
                    at = self._where_expected(e, result)
                    stamp = self.look(at) if at is not None else None
                ok, why = self._placed(e, stamp)
                checks[name] = ok
                if not ok:
                    reasons.append(why)
            elif e.kind is ExpectKind.PART_STATE:
                # The state is what perception sees now (a drawer's front against its
                # cabinet's face), not what the command meant to do: look again first.
                if stamp is None and result.ok and self.reperceive and self.look is not None \
                        and e.subject in self.sosg:
                    stamp = self.look(_part_point(self.sosg.get(e.subject), e.part))
                node = self.sosg.get(e.subject) if e.subject in self.sosg else None
                state = node.part(e.part).state if node is not None and e.part else None
                ok = state == e.state
                checks[name] = ok
                if not ok:
                    reasons.append(f"{e.subject}.{e.part} is {state or 'unknown'}, not {e.state}")
        success = all(checks.values())
        return Verdict(success=success, checks=checks,
                       reason="ok" if success else (reasons[0] if reasons else "a check failed"),
                       measures=measures)

    def _seen_since(self, node_id: Optional[str], stamp: float) -> bool:
        if node_id is None or node_id not in self.sosg:
            return False
        node = self.sosg.get(node_id)
        return node.present and node.last_seen_s >= stamp - 1e-6

    def _merged_stack(self, e: Expect, result: ToolResult, stamp: float) -> bool:
        """A placed object seen as one with what it rests on: a freshly seen node over the
        release point whose top is where the placed object's top should be (+-1.5 cm).

        Depth clustering cannot split two touching objects stacked on each other (a cube
        on a cube is one cluster, taller); the height of that cluster is still evidence."""
        place = result.data.get("place_T")
        surface = result.data.get("surface_z_m")
        if place is None or surface is None or e.subject not in self.sosg:
            return False
        xy = np.asarray(place)[:2, 3]
        expected_top = float(surface) + float(self.sosg.get(e.subject).kinematic.extents_m[2])
        for n in self.sosg.nodes():
            if n.last_seen_s < stamp - 1e-6 or n.id == e.subject:
                continue
            half = n.kinematic.extents_m[:2] / 2
            local = n.pose[:3, :3].T @ (np.append(xy, n.position_m[2]) - n.position_m)
            top = n.position_m[2] + n.kinematic.extents_m[2] / 2
            if np.all(np.abs(local[:2]) <= half + 0.01) and abs(top - expected_top) <= 0.015:
                return True
        return False

    def _where_expected(self, e: Expect, result: ToolResult) -> Optional[np.ndarray]:
        """Where to look for a placed object: the release point, else the reference."""
        place = result.data.get("place_T")
        if place is not None:
            return np.asarray(place)[:3, 3]
        if e.reference in self.sosg:
            return self.sosg.get(e.reference).position_m
        return None

    def _placed(self, e: Expect, stamp: Optional[float]) -> tuple[bool, str]:
        """A side of a reference or a place on the table, from the positions seen."""
        from unimanip.tools.regions import default_workspace, in_region

        if e.subject not in self.sosg:
            return False, f"{e.subject} is not in the scene graph"
        if stamp is not None and not self._seen_since(e.subject, stamp):
            return False, f"{e.subject} was not seen on looking again"
        s = self.sosg.get(e.subject)
        if e.kind is ExpectKind.AT:
            if e.region is not None:
                ws = self.workspace() if self.workspace is not None else default_workspace()
                ok = in_region(s.position_m[:2], e.region, ws)
                return ok, "" if ok else (f"{e.subject} at ({s.position_m[0]:.2f}, "
                                          f"{s.position_m[1]:.2f}) is not in the {e.region} region")
            d = float(np.linalg.norm(s.position_m[:2] - np.asarray(e.point_m)))
            ok = d <= POINT_TOL_M
            return ok, "" if ok else f"{e.subject} is {d * 100:.1f} cm from where it should be"
        if e.reference not in self.sosg:
            return False, f"{e.reference} is not in the scene graph"
        ok, why = side_holds(s, self.sosg.get(e.reference), e.kind.value)
        return ok, "" if ok else f"{e.subject} is not {e.kind.value} {e.reference}: {why}"

    def _relation(self, e: Expect, stamp: Optional[float]) -> tuple[bool, str]:
        if e.subject not in self.sosg or e.reference not in self.sosg:
            return False, f"{e.subject} or {e.reference} is not in the scene graph"
        if stamp is not None and not self._seen_since(e.subject, stamp):
            return False, f"{e.subject} was not seen {e.kind.value} {e.reference} on looking again"
        rels = self.sosg.relation_between(e.subject, e.reference)
        if _REL[e.kind] in rels or (e.kind is ExpectKind.NEAR and Relation.NEXT_TO in rels):
            return True, ""
        # The graph says "in" for anything resting within a container's footprint; a
        # thing put "on" a plate (or a tray, a bin's floor) is exactly that.
        if (e.kind is ExpectKind.ON and Relation.IN in rels
                and self.sosg.get(e.reference).role is Role.CONTAINER):
            return True, ""
        have = ", ".join(r.value for r in rels) or "no relation"
        return False, f"{e.subject} is not {e.kind.value} {e.reference} ({have})"


POINT_TOL_M = 0.04
"""A thing put down at a point is there within this, metres: the release lands within
about 2 cm of the tcp (PLACE_DROP_M above the table, the pads' slip), plus 2 cm of
perceived-centroid error."""
SIDE_HALF_ANGLE_RAD = np.pi / 4
"""A side holds within 45 degrees of its axis (a quarter of the circle each way)."""
SIDE_MAX_GAP_M = 0.12
"""Largest gap between the two footprints for "left of" etc., metres: next to it, not
at the other end of the table. Our choice: the 10 cm a command may ask for ("10 cm to
the left of") plus 2 cm of perceived-extent error."""


def side_holds(subject: Any, ref: Any, relation: str) -> tuple[bool, str]:
    """Whether ``subject`` lies on ``relation``'s side of ``ref`` (SOSG nodes; base
    frame: +x away from the robot, +y its left): within 45 degrees of the side's axis,
    footprints at most :data:`SIDE_MAX_GAP_M` apart."""
    from unimanip.perception.query import SIDE_AXES

    axis = SIDE_AXES[relation]
    d = subject.position_m[:2] - ref.position_m[:2]
    dist = float(np.linalg.norm(d))
    if dist < 1e-6:
        return False, "on top of it"
    angle = float(np.arccos(np.clip(np.dot(d / dist, axis), -1.0, 1.0)))
    r = lambda n: float(max(n.kinematic.extents_m[:2])) / 2  # noqa: E731
    gap = dist - r(subject) - r(ref)
    if angle > SIDE_HALF_ANGLE_RAD:
        return False, f"{np.degrees(angle):.0f} degrees off that side"
    if gap > SIDE_MAX_GAP_M:
        return False, f"{gap * 100:.0f} cm away"
    return True, ""


def _part_point(node, part: Optional[str]) -> np.ndarray:
    """Where to look to see a part's state: the part (a drawer handle shows, with the
    cabinet face behind it, how far the drawer is out), else the node's centre."""
    p = next((q for q in node.parts if part and q.name.lower() == part.lower()), None)
    return p.pose[:3, 3].copy() if p is not None and p.pose is not None else node.position_m


def _pose_reached(obs: Observation, result: ToolResult) -> tuple[bool, float, float]:
    goal = result.data.get("goal_T")
    if goal is None:
        return bool(result.ok), 0.0, 0.0
    G = np.asarray(goal)
    err_m = float(np.linalg.norm(G[:3, 3] - obs.base_T_tcp[:3, 3]))
    err_rad = rotation_angle(G[:3, :3], obs.base_T_tcp[:3, :3])
    return err_m <= POSE_TOL_M and err_rad <= POSE_TOL_RAD, err_m, err_rad
