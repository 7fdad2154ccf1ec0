"""Operational parts of fixtures from the layout of what is seen around them.

The paper's SOSG keeps, for an articulated or fixed object, its parts p_k and their
mechanism states (section III-B). A top-down depth view does not segment a drawer
handle or a button cap as *parts*: it sees separate clusters. This module turns the
layout of the clusters into parts, after every perception update:

- **Cabinet** (role ``articulated``): the handle is the small cluster that stands in
  front of one face of the cabinet -- outside its footprint along one horizontal
  axis, within its width along the other, no higher than its top, lifted off the
  table, and within :data:`MAX_HANDLE_REACH_M` of that face. It becomes the cabinet's
  part ``"drawer handle"`` and leaves the graph as an object of its own (it is not
  something to pick up). The part's pose is a grasp frame on the top of the handle's
  outermost bar (:data:`HANDLE_BAR_INSET_M` in from its outer edge, at its top): +z
  down, +x along the bar, +y the drawer's opening direction (away from the cabinet);
  how deep the fingers reach below it is the gripper's business. Its state is the gap between the
  cabinet's face and the handle's inner edge -- the drawer front, which the handle is
  fixed to: ``closed`` up to :data:`CLOSED_MAX_GAP_M`, ``open`` from
  :data:`OPEN_MIN_GAP_M`, ``ajar`` between.
- **Button** (role ``fixture``): the cap is the button node itself (a small round flat
  top); its part ``"button cap"`` has the top-down pose at the cap's top centre and a
  state from how far the cap stands out of what it sits on (its housing):
  ``released`` from :data:`RELEASED_MIN_STICK_OUT_M`, else ``pressed``.

Only geometry of the graph's nodes is used (positions, axes, extents, tops); nothing
of the simulator.
"""

from __future__ import annotations

import logging
from typing import Optional

import numpy as np

from unimanip.geometry import top_down
from unimanip.memory.sosg import SOSG, Node, Part, Role
from unimanip.perception.types import ObjectGeometry

log = logging.getLogger(__name__)

CABINET = "cabinet"
DRAWER_HANDLE = "drawer handle"
BUTTON_CAP = "button cap"

MIN_CABINET_HEIGHT_M = 0.10
"""A container-looking node lower than this is not taken for a cabinet, metres."""
CABINET_RELATIVE_FIT = 0.8
"""...nor one whose fit to the cabinet's priors is under this share of its own label's,
or under :data:`CABINET_MIN_FIT`."""
CABINET_MIN_FIT = 0.3
DRAWER_FACE_TOLERANCE_M = 0.03
"""A cabinet-coloured node whose inner edge is this close to a face is its drawer, m."""
MAX_HANDLE_REACH_M = 0.25
"""Farthest a handle's inner edge may stand off the cabinet face: the drawer's travel
plus the handle's standoff, metres."""
MAX_HANDLE_SPAN_M = 0.30
"""Longest handle cluster accepted, metres."""
MAX_HANDLE_SOLIDITY = 0.7
"""Largest share of its hull a handle's outline covers (a bar on posts: about half)."""
MIN_HANDLE_TOP_M = 0.03
"""A handle's top is at least this high above the table (it is on the drawer front), m."""
HANDLE_BAR_INSET_M = 0.01
"""The grasp is this far in from the handle's outer edge: the middle of a 2 cm bar, m."""
CLOSED_MAX_GAP_M = 0.015
"""Drawer front within this of the cabinet face: closed, metres."""
OPEN_MIN_GAP_M = 0.07
"""Drawer front at least this far out: open, metres."""
RELEASED_MIN_STICK_OUT_M = 0.006
"""A cap standing at least this far out of its housing is released, metres."""


def bar_like(geometry: ObjectGeometry) -> bool:
    """A small open outline -- a bar on posts, the table showing between them -- as a
    drawer handle is from above: footprint solidity at most :data:`MAX_HANDLE_SOLIDITY`
    and no longer than :data:`MAX_HANDLE_SPAN_M`. Fruit, cubes and bottles are solid."""
    sol = geometry.footprint_solidity
    return bool(np.isfinite(sol) and sol <= MAX_HANDLE_SOLIDITY
                and max(geometry.extents_m[:2]) <= MAX_HANDLE_SPAN_M)


def attach_parts(sosg: SOSG, stamp_s: float,
                 handle_candidates: Optional[set[str]] = None) -> dict[str, str]:
    """Find the parts of every present cabinet and button in ``sosg`` (see the module
    docstring) and update them in place; returns {id of a node folded into a part: id
    of the node that has the part now}.

    ``handle_candidates``: ids of the nodes that may be handles (the pipeline passes
    those it just saw :func:`bar_like`); None lets any small node be one. The records
    this adds to a node's history keep the source of its latest observation
    ("classic:truncated" stays a cut-off view), which later views read."""
    folded: dict[str, str] = {}
    cabinets = sosg.nodes(role=Role.ARTICULATED)
    for cab in cabinets:
        folded.update(_fold_drawer_body(sosg, cab))
    maybe = [n for n in sosg.nodes() if n.role is not Role.ARTICULATED and _could_be_cabinet(n)]
    for cab in cabinets + maybe:
        if cab.id not in sosg or not cab.present:
            continue
        handle = _handle_of(sosg, cab, handle_candidates)
        if handle is None:
            continue
        node, pull_dir, gap = handle
        if cab.role is not Role.ARTICULATED:
            old = cab.id
            cab = _relabel(sosg, cab, CABINET, stamp_s)
            folded[old] = cab.id
            folded.update(_fold_drawer_body(sosg, cab))
        part = Part(DRAWER_HANDLE, function=_pull_text(pull_dir), state=drawer_state(gap),
                    pose=_handle_grasp(node, pull_dir), travel_m=gap)
        sosg.add_part(cab.id, part)
        sosg.set_part_state(cab.id, DRAWER_HANDLE, part.state, stamp_s,
                            source=cab.history[-1].source)
        sosg.remove_node(node.id)
        folded[node.id] = cab.id
        log.debug("%s: %s is its drawer handle, drawer %s (gap %.3f m)", cab.id, node.id,
                  part.state, gap)
    for cab in sosg.nodes(role=Role.ARTICULATED):
        if any(p.name == DRAWER_HANDLE for p in cab.parts):
            folded.update(_fold_stale_fronts(sosg, cab))
    for btn in sosg.nodes(role=Role.FIXTURE):
        stick = _stick_out(sosg, btn)
        top = btn.position_m + [0.0, 0.0, btn.kinematic.extents_m[2] / 2]
        state = None if stick is None else \
            ("released" if stick >= RELEASED_MIN_STICK_OUT_M else "pressed")
        sosg.add_part(btn.id, Part(BUTTON_CAP, function="press down to switch",
                                   state=state, pose=top_down(top, btn.kinematic.yaw_rad)))
        if state is not None:
            sosg.set_part_state(btn.id, BUTTON_CAP, state, stamp_s, source=btn.history[-1].source)
    return folded


def _could_be_cabinet(n: Node) -> bool:
    """A container that fits the cabinet's priors nearly as well as its own label's and
    is tall enough: with its drawer pulled out a cabinet looks like an open box."""
    from unimanip.perception.lexicon import default_lexicon

    lex = default_lexicon()
    if n.role is not Role.CONTAINER or CABINET not in lex or n.category not in lex \
            or n.kinematic.extents_m[2] < MIN_CABINET_HEIGHT_M:
        return False
    shape = n.physical.shape if n.physical.shape in lex.shape_names else None
    colour = lex.normalise_colour(n.physical.colour) if n.physical.colour else None
    cues = (shape, n.kinematic.extents_m, colour)
    fit = lex.category_likelihood(CABINET, *cues)
    return fit >= CABINET_MIN_FIT and fit >= CABINET_RELATIVE_FIT * lex.category_likelihood(
        n.category, *cues)


def _relabel(sosg: SOSG, node: Node, category: str, stamp_s: float) -> Node:
    """``node`` as a new node of ``category`` (role articulated); the old one is removed."""
    new, _ = sosg.upsert(category, node.pose.copy(), node.kinematic.extents_m, stamp_s,
                         node.history[-1].source,
                         confidence=node.confidence, role=Role.ARTICULATED,
                         context=f"{node.physical.colour} {category}".strip(),
                         aperture_m=node.kinematic.aperture_m, physical=node.physical)
    sosg.remove_node(node.id)
    log.debug("%s has a drawer handle: it is %s", node.id, new.id)
    return new


def drawer_state(gap_m: float) -> str:
    """``closed`` / ``ajar`` / ``open`` from the drawer front's gap to the cabinet face."""
    if gap_m <= CLOSED_MAX_GAP_M:
        return "closed"
    return "open" if gap_m >= OPEN_MIN_GAP_M else "ajar"


def opening_direction(part: Part) -> Optional[np.ndarray]:
    """(3,) unit direction in F_b that opens the drawer of a ``drawer handle`` part (its
    grasp frame's +y), None when the part has no pose."""
    if part.pose is None:
        return None
    return np.asarray(part.pose[:3, 1], dtype=float)


def _fold_drawer_body(sosg: SOSG, cab: Node) -> dict[str, str]:
    """Remove the pulled-out drawer seen as an object of its own: a node of the cabinet's
    colour, no higher than its top, within its width, whose inner edge touches one face
    (within :data:`DRAWER_FACE_TOLERANCE_M`) and which lies outside it. Returns
    {removed id: cabinet id}."""
    R = cab.pose[:3, :3]
    half = cab.kinematic.extents_m[:2] / 2
    cab_top = cab.position_m[2] + cab.kinematic.extents_m[2] / 2
    out: dict[str, str] = {}
    for n in sosg.nodes():
        if n.id == cab.id or n.role is Role.ARTICULATED or n.physical.colour != cab.physical.colour:
            continue
        if n.position_m[2] + n.kinematic.extents_m[2] / 2 > cab_top + 0.005:
            continue
        local = R[:, :2].T @ (n.position_m - cab.position_m)
        n_half = _half_along(n, R[:, :2])
        for a in (0, 1):
            b = 1 - a
            inner = abs(local[a]) - n_half[a] - half[a]
            if abs(inner) <= DRAWER_FACE_TOLERANCE_M and abs(local[b]) <= half[b] + 0.02 \
                    and abs(local[a]) > half[a]:
                sosg.remove_node(n.id)
                out[n.id] = cab.id
                log.debug("%s is the pulled-out drawer of %s", n.id, cab.id)
                break
    return out


def _fold_stale_fronts(sosg: SOSG, cab: Node) -> dict[str, str]:
    """Remove cabinet-coloured articulated nodes without parts that stand in front of a
    cabinet's handle face, within its width: earlier views of its drawer pulled out
    (the drawer has moved since; they are the same cabinet)."""
    handle = next(p for p in cab.parts if p.name == DRAWER_HANDLE)
    out_dir = opening_direction(handle)
    if out_dir is None:
        return {}
    across = np.array([-out_dir[1], out_dir[0], 0.0])
    half_w = float(np.abs(_half_along(cab, np.column_stack([across, out_dir]))[0]))
    face = float(cab.position_m @ out_dir) + float(
        np.abs(_half_along(cab, np.column_stack([out_dir, across]))[0]))
    out: dict[str, str] = {}
    for n in sosg.nodes(role=Role.ARTICULATED):
        if n.id == cab.id or n.parts or n.physical.colour != cab.physical.colour:
            continue
        ahead = float(n.position_m @ out_dir) - face
        side = abs(float((n.position_m - cab.position_m) @ across))
        if 0.0 <= ahead <= MAX_HANDLE_REACH_M and side <= half_w:
            sosg.remove_node(n.id)
            out[n.id] = cab.id
            log.debug("%s was a view of %s's drawer out", n.id, cab.id)
    return out


def _handle_of(sosg: SOSG, cab: Node, candidates: Optional[set[str]] = None
               ) -> Optional[tuple[Node, np.ndarray, float]]:
    """(handle node, opening direction, gap) of the nearest handle-like cluster."""
    R = cab.pose[:3, :3]
    half = cab.kinematic.extents_m[:2] / 2
    cab_top = cab.position_m[2] + cab.kinematic.extents_m[2] / 2
    best: Optional[tuple[float, Node, np.ndarray, float]] = None
    for n in sosg.nodes():
        if n.id == cab.id or n.role in (Role.ARTICULATED, Role.FIXTURE) \
                or (candidates is not None and n.id not in candidates):
            continue
        top = n.position_m[2] + n.kinematic.extents_m[2] / 2
        if max(n.kinematic.extents_m[:2]) > MAX_HANDLE_SPAN_M or top < MIN_HANDLE_TOP_M \
                or top > cab_top:
            continue
        local = R[:, :2].T @ (n.position_m - cab.position_m)     # along the cabinet's axes
        n_half = _half_along(n, R[:, :2])
        for a in (0, 1):
            b = 1 - a
            gap = abs(local[a]) - n_half[a] - half[a]             # face to the inner edge
            if gap < -0.01 or gap > MAX_HANDLE_REACH_M or abs(local[b]) > half[b]:
                continue
            direction = np.sign(local[a]) * R[:, a]
            if best is None or gap < best[0]:
                best = (gap, n, direction, max(gap, 0.0))
    return None if best is None else best[1:]


def _half_along(n: Node, axes_xy: np.ndarray) -> np.ndarray:
    """Half extents of node ``n``'s footprint box along two horizontal axes (3, 2)."""
    corners = np.array([[sx, sy] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)])
    pts = corners * n.kinematic.extents_m[:2]                       # in n's own axes
    world = pts @ n.pose[:2, :2].T                                  # F_b xy offsets
    proj = world @ axes_xy[:2, :]
    return np.abs(proj).max(axis=0)


def _handle_grasp(handle: Node, pull_dir: np.ndarray) -> np.ndarray:
    """The grasp frame on top of the handle's outer bar (+z down, +x along the bar, +y
    the opening direction), 4x4 in F_b."""
    d = np.array([pull_dir[0], pull_dir[1], 0.0])
    d /= np.linalg.norm(d)
    depth = float(np.abs(_half_along(handle, np.column_stack([d, [-d[1], d[0], 0.0]]))[0]))
    top = handle.position_m[2] + handle.kinematic.extents_m[2] / 2
    p = handle.position_m.copy()
    p[:2] += d[:2] * max(depth - HANDLE_BAR_INSET_M, 0.0)
    p[2] = top
    T = np.eye(4)
    z = np.array([0.0, 0.0, -1.0])
    x = np.cross(d, z)                  # along the bar, so that z x x = +d (right-handed)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, p
    return T


def _pull_text(pull_dir: np.ndarray) -> str:
    return (f"pull along ({pull_dir[0]:+.2f}, {pull_dir[1]:+.2f}, 0) in F_b to open the "
            "drawer, push back to close it")


def _stick_out(sosg: SOSG, btn: Node) -> Optional[float]:
    """How far the button's top stands above the top of what it sits in (its housing):
    the highest other node whose footprint holds the button's centre and whose top is
    below the button's; None when there is none (then the state is unknown)."""
    top = btn.position_m[2] + btn.kinematic.extents_m[2] / 2
    best = None
    for n in sosg.nodes():
        if n.id == btn.id:
            continue
        n_top = n.position_m[2] + n.kinematic.extents_m[2] / 2
        local = n.pose[:3, :3].T @ (btn.position_m - n.position_m)
        if np.all(np.abs(local[:2]) <= n.kinematic.extents_m[:2] / 2) and n_top < top:
            best = n_top if best is None else max(best, n_top)
    return None if best is None else float(top - best)
