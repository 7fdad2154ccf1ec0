"""Rings, frames and the poles rings thread onto: categories told by their structure.

From above, a toy ring lying flat looks like a button cap or a small bowl, a frame (a
flat square outline: VIMA-Bench's "frame" and "square") like a plate or a tray, and a
board with a pole standing on it like a plate (its pole, alone, like a button). The
classic detector scores colour, shape class and size against the lexicon's priors
(:mod:`unimanip.perception.lexicon`), which cannot tell these apart. What tells them
apart is seen in the points, and this module, run by the pipeline after each perception
update (before the parts of fixtures are attached), checks it:

- **ring** and **frame**: a proposal seen whole whose raised points (the upper half of
  its height) form a closed band around an open middle (:func:`ring_hole`): the inner
  edge of the band at least :data:`RING_MIN_HOLE_RATIO` of the way out, the band all
  round, and in the middle only what it rests on, or nothing of the cluster (a pole
  through the hole is another cluster). What the middle shows must be that surface:
  the same plane as what the view sees just outside the object
  (:data:`HOLE_ON_SUPPORT_M`). A bowl's floor is the bowl's own surface, joined to its
  wall and higher than the table by its floor (and foot); it is never a hole, whatever
  its colour or size. It is labelled ``ring`` or ``frame``, whichever's size and colour
  priors fit it better, when that fit reaches :data:`RING_MIN_FIT` (the hole stands
  for the shape class).
- **peg board**: a flat plate with a thin tall pole standing on it, seen either as one
  cluster (:func:`pole_on_plate`: most points at the plate's height, a small column
  rising well above it) or as two nodes (a thin tall node standing on a flat node's
  top, inside its footprint). The flat node becomes a ``peg board`` whose geometry is
  the plate's (its top is where things are put) and whose part ``"pole"`` is a
  top-down frame at the centre of the pole's top (+x along the board), measured only
  from views that saw the whole pole (not at the image border, not beside the
  fingers: a cut pole's top may be out of view); the pole's own node leaves the
  graph, and so do the pieces of it seen apart later (above a ring threaded on it).
- Once seen, they stay: a later view of the board without its pole in its cluster,
  or of the ring (or frame) that misses its hole (a stray pixel in it), centred on the
  known one and of its size and colour, is that board or that ring.
- Without these cues a classic proposal gets the category it would have had without
  ``ring``, ``frame`` and ``peg board`` in the lexicon (the best of the others, with
  the detector's score; undone when that is below tau_d), so these categories change
  nothing elsewhere.

Other backends' labels are kept (a learned detector sees a ring as a ring); the pole
of a board they label ``peg board`` is still found. One pole per board. Something thin
and tall standing on a flat board (an AA cell on its end) is taken for its pole: from
one view nothing tells them apart. Only the graph's nodes and the frames' points are
used; nothing of the simulator.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from typing import Callable, Optional, Sequence, Union

import numpy as np

from unimanip.embodiment import Observation
from unimanip.geometry import top_down
from unimanip.memory.sosg import SOSG, Node, Part
from unimanip.perception.geometry import fit_circle_xy, masked_points
from unimanip.perception.types import ObjectGeometry, Proposal

log = logging.getLogger(__name__)

RING = "ring"
PEG_BOARD = "peg board"
POLE = "pole"
"""Name of a peg board's part where rings are threaded on."""
FRAME = "frame"
"""A flat outline (bars around an open middle): structurally a large ring."""
STRUCTURAL = (RING, PEG_BOARD, FRAME)
"""Categories this module grants or withholds from their structure."""
SURROUND_PX = 8
"""The surface around an object is what the view saw within this many pixels of its
mask's box, the mask left out (1.2 cm at 320 x 240 and 0.45 m; the support plane
around a ring or a bowl, and little of its neighbours)."""

RING_RAISED_SHARE = 0.5
"""Points higher than this share of an object's height above its support are its
raised points (a ring's top and the upper half of its walls)."""
RING_MIN_HOLE_RATIO = 0.4
"""The raised band's inner radius over its outer radius is at least this for a ring
(a toy stacking ring: about 0.7; a solid disc or a cube: under 0.15)."""
RING_MIN_SECTORS = 14
"""Of 16 angular sectors around the centre at least this many hold raised points: a
closed band, not an arc or two posts."""
RING_MIN_OPEN_SHARE = 0.85
"""Of the cluster's points inside the hole (within 0.8 of the band's inner radius) at
least this share lies at the support (lower than a quarter of the object's height)..."""
RING_MAX_STRAY_POINTS = 5
"""...a few stray pixels higher up aside (a flying pixel off the top of a pole in it)."""
RING_MIN_SEE_THROUGH = 0.2
"""Of everything seen within the hole, at least this share lies at the support: the view
sees through the ring (around a pole in it, a third to a half of the hole)."""
RING_MIN_FIT = 0.2
"""Smallest fit of the ring's size and colour priors for a ringed cluster to be a ring
(an open bottle standing up shows a band around a deep middle too, but is too tall)."""
RING_MIN_POINTS = 30
"""Raised points needed to look for a hole."""
RING_SAME_CENTRE_M = 0.012
"""A view centred this near a known ring, of its size and colour, is that ring even when
it misses the hole (a pixel of the pole inside it, glare), metres."""

BOARD_MAX_HEIGHT_M = 0.04
"""A peg board's plate is at most this thick, metres."""
POLE_MAX_WIDTH_M = 0.04
"""A pole is at most this wide, metres."""
POLE_MIN_RISE_M = 0.03
"""A pole's top stands at least this far above the plate it stands on, metres."""
POLE_MIN_SLENDERNESS = 1.5
"""A pole seen as a node of its own is at least this many times as tall as it is wide."""
POLE_COLUMN_STEP_M = 0.015
"""Within one cluster, points this far above the plate's top belong to the pole, metres."""
POLE_MAX_SHARE = 0.15
"""The pole is at most this share of its board's cluster's points."""
POLE_MIN_POINTS = 15
"""Points a pole needs in a cluster."""
POLE_TOP_BAND_M = 0.005
"""The pole's top face: its points within this of its highest, metres."""
BOARD_MIN_FIT = 0.15
"""Smallest fit of the peg board's priors (size, colour, outline) for a plate with a
pole on it to be one."""
POLE_AXIS_TOLERANCE_M = 0.012
"""A thin node centred this near a board's pole axis is a piece of that pole, metres."""
STAND_ON_TOLERANCE_M = 0.01
"""A pole node's bottom is at most this below the plate's top (it stands on it), metres."""


# --------------------------------------------------------------------------- cues


@dataclass(frozen=True)
class RingHole:
    """A closed band around an open middle, seen in one view (F_b, metres)."""

    centre_xy: np.ndarray
    """(2,) centre of the band."""
    outer_radius_m: float
    inner_radius_m: float


@dataclass(frozen=True)
class PoleSeen:
    """A thin pole standing on a flat plate (F_b, metres)."""

    top_m: np.ndarray
    """(3,) centre of the pole's top."""
    width_m: float
    """Its larger horizontal extent."""
    plate_top_z_m: float
    """Height of the top of the plate it stands on."""


def ring_hole(points_m: np.ndarray, support_z_m: float, top_z_m: float,
              around_m: Optional[np.ndarray] = None,
              surround_m: Optional[np.ndarray] = None) -> Optional[RingHole]:
    """The hole of a ring lying flat (or of any closed band around an open middle: a
    frame), from its cluster's F_b points (N, 3), or None.

    Raised points (above :data:`RING_RAISED_SHARE` of the height between ``support_z_m``
    and ``top_z_m``) must form a closed band (:data:`RING_MIN_SECTORS` of 16 sectors)
    whose inner radius is at least :data:`RING_MIN_HOLE_RATIO` of its outer one, around
    a middle where the cluster's points, if any, lie at the support
    (:data:`RING_MIN_OPEN_SHARE`). ``around_m`` (M, 3), the F_b points of everything the
    view saw there (other clusters too), must show the support through the middle
    (:data:`RING_MIN_SEE_THROUGH` of them low): a pole through a ring leaves a gap that
    does, the cap of a button in its housing does not.

    ``surround_m`` (K, 3), what the view saw just outside the object (its mask's box
    grown by a margin, the mask left out), settles what the low middle is. A hole
    shows the surface the ring rests on: the middle's low points lie in the plane of
    that surface seen around the ring (within :data:`HOLE_ON_SUPPORT_M`). A bowl's
    floor is the bowl's own surface, joined to its wall and higher than the table by
    its floor (and foot): a shallow bowl's floor is as low as the object's lowest
    visible point, and passes the tests above, but not this one."""
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    height = float(top_z_m - support_z_m)
    if height <= 0.004 or len(pts) < RING_MIN_POINTS:
        return None
    raised = pts[pts[:, 2] > support_z_m + RING_RAISED_SHARE * height]
    if len(raised) < RING_MIN_POINTS:
        return None
    centre, _, _ = fit_circle_xy(raised[:, :2])
    d = np.linalg.norm(raised[:, :2] - centre, axis=1)
    r_in, r_out = (float(v) for v in np.percentile(d, [2.0, 98.0]))
    if r_out <= 0.0 or r_in < RING_MIN_HOLE_RATIO * r_out:
        return None
    ang = np.arctan2(raised[:, 1] - centre[1], raised[:, 0] - centre[0])
    sectors = np.unique(np.floor((ang + np.pi) / (2 * np.pi) * 16).astype(int) % 16)
    if len(sectors) < RING_MIN_SECTORS:
        return None
    inside = pts[np.linalg.norm(pts[:, :2] - centre, axis=1) < 0.8 * r_in]
    low_z = support_z_m + 0.25 * height
    high = int((inside[:, 2] >= low_z).sum())
    if high > max(RING_MAX_STRAY_POINTS, (1.0 - RING_MIN_OPEN_SHARE) * len(inside)):
        return None
    middle = inside[inside[:, 2] < low_z]
    if around_m is not None:
        a = np.asarray(around_m, dtype=float).reshape(-1, 3)
        a = a[np.all(np.isfinite(a), axis=1)]
        a_in = a[np.linalg.norm(a[:, :2] - centre, axis=1) < 0.8 * r_in]
        if len(a_in) and float((a_in[:, 2] < low_z).mean()) < RING_MIN_SEE_THROUGH:
            return None
        if len(a_in):
            middle = a_in[a_in[:, 2] < low_z]
    if surround_m is not None and len(middle) >= RING_MIN_POINTS:
        s = np.asarray(surround_m, dtype=float).reshape(-1, 3)
        s = s[np.all(np.isfinite(s), axis=1)]
        # the surface it rests on: what lies outside its outline (a piece of its own
        # floor cut off as a cluster of its own lies inside it), the highest such
        # surface below its band (a taller neighbour is left out; of a board it lies on
        # and the table beyond the board's edge, the board)
        s = s[(s[:, 2] < low_z) & _outside_outline(raised[:, :2], s[:, :2])]
        if len(s) >= RING_MIN_POINTS:
            rise = float(np.median(middle[:, 2]) - np.percentile(s[:, 2], 75.0))
            log.debug("ring_hole: middle %.1f mm above the surface around", rise * 1000)
            if rise > HOLE_ON_SUPPORT_M:
                return None   # the middle is the object's own floor: a bowl, a tray
    return RingHole(np.asarray(centre, dtype=float), r_out, r_in)


def _outside_outline(outline_xy: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """(K,) bool: which of ``xy`` (K, 2) lie outside the convex hull of ``outline_xy``
    (N, 2), metres (all of them when the hull is degenerate)."""
    from scipy.spatial import ConvexHull, Delaunay, QhullError

    try:
        hull = ConvexHull(outline_xy)
        return Delaunay(outline_xy[hull.vertices]).find_simplex(xy) < 0
    except (QhullError, ValueError):
        return np.ones(len(xy), dtype=bool)


HOLE_ON_SUPPORT_M = 0.002
"""What a hole shows lies within this of the surface seen around the object, metres.
A ring's hole is the table (or the board) it lies on: measured 0.0-0.1 mm above the
surface around it on the renders, and a frame's open middle 0.0-0.4 mm. A bowl's floor
stands its floor thickness above the table, plus its foot: 4 mm for the thinnest
floors met (the simulator's 4 mm-floor bowls, footless; real ceramic and plastic
bowls have 3-8 mm floors on a 3-10 mm foot ring). 2 mm is half the thinnest floor and
2.5 sigma of a D435's depth noise at 0.45 m (0.8 mm; one pixel, the medians compared
here are over 30 and more). Structural, so it holds for a bowl of any colour and in
any light; a floor thinner than 2 mm (a sheet-metal tray) would pass, and is left to
the size priors."""


def pole_on_plate(points_m: np.ndarray, support_z_m: float,
                  cut: Union[np.ndarray, Callable[[], np.ndarray], None] = None
                  ) -> Optional[PoleSeen]:
    """A thin pole standing on a flat plate, both in one cluster's F_b points (N, 3), or
    None: most points at the plate's top (at most :data:`BOARD_MAX_HEIGHT_M` above the
    support), and one small column (:data:`POLE_MAX_SHARE` of the points at most, no
    wider than :data:`POLE_MAX_WIDTH_M`) rising at least :data:`POLE_MIN_RISE_M` above
    it. ``cut`` (N,) bool (or a function giving it, called only for a cluster that has
    such a column) marks points whose pixels lie at the image border or next to
    something hiding them (the fingers): a column with any is not seen whole (its top
    may be out of view) and gives None."""
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    finite = np.all(np.isfinite(pts), axis=1)
    pts = pts[finite]
    if len(pts) < 10 * POLE_MIN_POINTS:
        return None
    h = pts[:, 2] - support_z_m
    plate_top = float(np.percentile(h, 70.0))
    if not 0.0 < plate_top <= BOARD_MAX_HEIGHT_M:
        return None
    tall = h > plate_top + POLE_COLUMN_STEP_M
    n = int(tall.sum())
    if n < POLE_MIN_POINTS or n > POLE_MAX_SHARE * len(pts):
        return None
    col = pts[tall]
    lo, hi = np.percentile(col[:, :2], [2.0, 98.0], axis=0)
    width = float(np.max(hi - lo))
    if width > POLE_MAX_WIDTH_M:
        return None
    top = float(np.percentile(col[:, 2], 99.0))
    if top - (support_z_m + plate_top) < POLE_MIN_RISE_M:
        return None
    if cut is not None:
        cut = np.asarray(cut() if callable(cut) else cut, dtype=bool)[finite]
        if cut[tall].any():
            return None
    face = col[col[:, 2] >= top - POLE_TOP_BAND_M]
    xy = np.median(face[:, :2], axis=0) if len(face) >= 3 else np.median(col[:, :2], axis=0)
    return PoleSeen(np.array([xy[0], xy[1], top]), width, support_z_m + plate_top)


def pole_node(n: Node) -> bool:
    """A node that may be a pole seen apart: thin (:data:`POLE_MAX_WIDTH_M`), at least
    :data:`POLE_MIN_RISE_M` tall and :data:`POLE_MIN_SLENDERNESS` times its width."""
    w = float(max(n.kinematic.extents_m[:2]))
    h = float(n.kinematic.extents_m[2])
    return n.category not in STRUCTURAL and w <= POLE_MAX_WIDTH_M and h >= POLE_MIN_RISE_M \
        and h >= POLE_MIN_SLENDERNESS * w


def pole_part(node: Node) -> Optional[Part]:
    """The ``pole`` part of a peg board (its top-down frame at the pole's top), or None."""
    return next((p for p in node.parts if p.name.lower() == POLE and p.pose is not None), None)


def threads(held: Node) -> bool:
    """Whether ``held`` goes over a pole rather than onto a board: a ring, whose hole
    this module saw. That the hole is wider than the pole is assumed, not measured (a
    toy stacking ring's 37 mm hole goes over a 20 mm pole with 8 mm to spare)."""
    return held.category == RING


def free_spot(board: Node) -> np.ndarray:
    """(2,) F_b xy of the middle of a peg board's free part: between its far end (away
    from the pole) and the pole, along the board's long axis; the board's centre when
    it has no pole. Metres."""
    part = pole_part(board)
    centre = board.position_m[:2]
    if part is None:
        return centre
    axis = board.pose[:2, 0] / max(float(np.linalg.norm(board.pose[:2, 0])), 1e-9)
    s_pole = float((part.pose[:2, 3] - centre) @ axis)
    half = float(board.kinematic.extents_m[0]) / 2
    far = -half if s_pole >= 0 else half
    near = s_pole - np.sign(s_pole) * POLE_MAX_WIDTH_M / 2 if s_pole else 0.0
    return centre + 0.5 * (far + near) * axis


# --------------------------------------------------------------------------- the pass


def fold_rings_and_poles(perception, frames: Sequence[Observation], result) -> None:
    """Grant or withhold ``ring`` and ``peg board`` for this update's proposals, fold the
    poles into their boards (see the module docstring). ``perception`` is the
    :class:`~unimanip.perception.pipeline.Perception` that made ``result`` (its
    detections and rejected proposals) from ``frames``; the graph is changed in place."""
    from unimanip.perception.lexicon import default_lexicon

    lex = default_lexicon()
    if RING not in lex or PEG_BOARD not in lex or not frames:
        return
    sosg: SOSG = result.sosg
    items = [(d, d.proposal) for d in result.detections]
    items += [(None, p) for p in result.rejected
              if str(p.attributes.get("rejected", "")).startswith("score")]
    points: dict[str, np.ndarray] = {}
    for det, prop in items:
        i = int(prop.attributes.get("frame", 0))
        if prop.mask is None or not 0 <= i < len(frames):
            continue
        _relabel_proposal(perception, lex, frames[i], det, prop, result, points)
    _fold_poles_seen_apart(sosg, lex, frames[-1].stamp_s, result, points)


def _relabel_proposal(perception, lex, frame: Observation, det, prop: Proposal, result,
                      points_by_node: dict) -> None:
    """Give one proposal of this update the category its structure says (classic ones),
    refold it if that changed, and find a board's pole in it. ``points_by_node`` gets the
    F_b points of the node it ends in."""
    sosg: SOSG = result.sosg
    geom = det.geometry if det is not None else prop.attributes.get("geometry")
    if not isinstance(geom, ObjectGeometry):
        return
    truncated = det.truncated if det is not None else _cut(prop, perception)
    node = sosg.get(det.node_id) if det is not None and det.node_id in sosg else None
    written = node is not None and _written_by(node, geom, frame.stamp_s)
    seen: dict = {}

    def points() -> np.ndarray:   # the mask's F_b points, lifted when first wanted
        if "points" not in seen:
            seen["points"], seen["rgb"] = masked_points(frame, prop.mask)
        return seen["points"]

    support = float(geom.centroid_m[2] - geom.extents_m[2] / 2)
    ext = geom.extents_m
    pole = None
    if ext[2] >= POLE_MIN_RISE_M and max(ext[:2]) >= 2 * POLE_MAX_WIDTH_M:
        pole = pole_on_plate(points(), support, lambda: _cut_points(frame, prop.mask, perception))
    thin = max(ext[:2]) <= POLE_MAX_WIDTH_M and ext[2] >= POLE_MIN_RISE_M
    if prop.backend == "classic":
        min_fit = float(getattr(perception.detector, "min_fit", 0.02))
        def around() -> tuple[np.ndarray, np.ndarray]:
            """All the frame saw in the mask's box; and just outside the mask."""
            if "around" not in seen:
                mask = np.asarray(prop.mask, dtype=bool)
                seen["around"] = (masked_points(frame, _box(mask))[0],
                                  masked_points(frame, _box(mask, SURROUND_PX) & ~mask)[0])
            return seen["around"]

        label, score, new_geom = _structural_label(lex, prop, geom, points, around, support,
                                                   pole, _cut(prop, perception, occluded=False),
                                                   sosg, node, min_fit)
    else:
        label, score = prop.label, prop.score
        new_geom = _plate_geometry(geom, pole) if label == PEG_BOARD and pole is not None \
            else geom
    tau = perception.config.score_threshold
    if label is None or score < tau:
        if det is not None:   # it would not have been kept: undo its fold
            if written:
                sosg.remove_node(node.id)
            result.detections[:] = [d for d in result.detections if d is not det]
            if label is not None:
                prop.attributes["rejected"] = f"score {score:.2f} below tau_d {tau}"
                result.rejected.append(prop)
        return
    if det is not None and label == prop.label and new_geom is geom:
        if written and abs(score - prop.score) > 1e-9:
            node.confidence = float(min(1.0, score))   # the score it would have had
            node.history[-1].confidence = node.confidence
        prop.score = float(min(1.0, score))
        if label == PEG_BOARD and pole is not None and node is not None:
            _set_pole(sosg, node, pole)
        if node is not None and thin:
            points_by_node[node.id] = points()
        return
    attrs = dict(prop.attributes)
    attrs.pop("rejected", None)
    if label != prop.label:
        cat = lex.get(label)
        scores = {k: v for k, v in attrs.get("category_scores", {}).items() if k != label}
        attrs.update(role=cat.role, material=cat.material,
                     category_scores={label: round(float(score), 3), **scores})
    attrs["geometry"] = new_geom
    new_prop = replace(prop, label=label, score=float(min(1.0, score)), attributes=attrs)
    if written and node.category != label:
        sosg.remove_node(node.id)
    node_id, created = perception._fold(sosg, new_prop, new_geom, truncated, frame.stamp_s)
    log.debug("%s seen as a %s (%s)", node_id, label, "new" if created else "update")
    if label == PEG_BOARD and pole is not None and node_id in sosg:
        _set_pole(sosg, sosg.get(node_id), pole)
    if thin:
        points_by_node[node_id] = points()
    if det is not None:
        det.proposal, det.geometry, det.node_id, det.created = new_prop, new_geom, node_id, created
    else:
        from unimanip.perception.pipeline import Detection

        result.rejected[:] = [q for q in result.rejected if q is not prop]
        result.detections.append(Detection(new_prop, new_geom, node_id, created, truncated))


def _structural_label(lex, prop: Proposal, geom: ObjectGeometry,
                      points: Callable[[], np.ndarray],
                      around: Callable[[], tuple[np.ndarray, np.ndarray]],
                      support: float, pole: Optional[PoleSeen], cut_off: bool, sosg: SOSG,
                      node: Optional[Node], min_fit: float
                      ) -> tuple[Optional[str], float, ObjectGeometry]:
    """(label, score, geometry) of a classic proposal given the structural cues
    (``points()`` gives its F_b points, ``around()`` those of all that was seen in its
    box and of what was seen just outside it); label None when no category fits well
    enough to be proposed."""
    attrs = prop.attributes
    shape = attrs.get("shape") if attrs.get("shape") in lex.shape_names else None
    colour = attrs.get("colour") or None
    whole = not (attrs.get("truncated") or attrs.get("occluded"))
    fill = geom.footprint_fill if whole else None
    if not cut_off:   # a ring or a frame cut by the image border shows no closed band
        fits = {c: lex.category_likelihood(c, None, geom.extents_m, colour, fill)
                for c in (RING, FRAME) if c in lex}
        best = max(fits, key=fits.get) if fits else None
        if best is not None and fits[best] >= RING_MIN_FIT:
            near, outside = around()
            if ring_hole(points(), support, geom.top_z_m, near, outside) is not None:
                return best, fits[best], geom
    if pole is not None:   # the lexicon's size of a peg board is with its pole
        fit = lex.category_likelihood(PEG_BOARD, None, geom.extents_m, colour, fill)
        if fit >= BOARD_MIN_FIT:
            return PEG_BOARD, fit, _plate_geometry(geom, pole)
    board = _board_seen_before(sosg, geom, colour, node)
    if board is not None:
        return PEG_BOARD, max(board.confidence, 0.3), geom
    ring = None if cut_off else _ring_seen_before(sosg, geom, colour)
    if ring is not None:   # this view misses the hole that an earlier one saw
        return ring.category, max(ring.confidence, 0.3), geom
    best_two = list(attrs.get("category_scores", {}))[:2]
    if prop.label not in STRUCTURAL and not set(best_two) & set(STRUCTURAL):
        return prop.label, prop.score, geom     # neither took part in its label or score
    ranked = [(c, s) for c, s in lex.rank_categories(shape, geom.extents_m, colour, fill)
              if c not in STRUCTURAL]
    if not ranked or ranked[0][1] < min_fit:
        return None, 0.0, geom
    if prop.label not in STRUCTURAL and ranked[0][0] != prop.label:
        # Queries reordered the detector's ranking: keep its label, only rescore it.
        label = prop.label
        fit = dict(ranked).get(label, 0.0)
        others = [s for c, s in ranked if c != label]
    else:
        label, fit = ranked[0]
        others = [s for _, s in ranked[1:]]
    runner = others[0] if others else 0.0
    score = fit * fit / (fit + runner) if fit + runner > 0 else 0.0
    return label, float(score), geom


def _plate_geometry(geom: ObjectGeometry, pole: PoleSeen) -> ObjectGeometry:
    """The cluster's geometry with the pole left out: the footprint (the pole stands
    inside it) up to the plate's top."""
    support = float(geom.centroid_m[2] - geom.extents_m[2] / 2)
    height = max(pole.plate_top_z_m - support, 1e-3)
    centroid = geom.centroid_m.copy()
    centroid[2] = support + height / 2
    extents = geom.extents_m.copy()
    extents[2] = height
    grasp = geom.grasp_T.copy()
    grasp[2, 3] = centroid[2]
    return replace(geom, centroid_m=centroid, extents_m=extents, grasp_T=grasp,
                   top_z_m=float(pole.plate_top_z_m))


def _board_seen_before(sosg: SOSG, geom: ObjectGeometry, colour: Optional[str],
                       node: Optional[Node]) -> Optional[Node]:
    """A present peg board with a pole of which ``geom`` (flat, of a compatible colour,
    about its size, centred on it) is a view without the pole in the cluster (``node``,
    what this view was folded into, may be that board itself)."""
    if geom.extents_m[2] > BOARD_MAX_HEIGHT_M + 0.005:
        return None
    span = float(max(geom.extents_m[:2]))
    for b in sosg.nodes(category=PEG_BOARD):
        if pole_part(b) is None:
            continue
        if colour and b.physical.colour and b.physical.colour != colour:
            continue
        b_span = float(max(b.kinematic.extents_m[:2]))
        if not 0.7 * b_span <= span <= 1.3 * b_span:
            continue
        local = b.pose[:3, :3].T @ (geom.centroid_m - b.position_m)
        if np.all(np.abs(local[:2]) <= b.kinematic.extents_m[:2] / 2 + 0.01):
            return b
    return None


def _ring_seen_before(sosg: SOSG, geom: ObjectGeometry, colour: Optional[str]) -> Optional[Node]:
    """A present ring or frame that ``geom`` (of a compatible colour and about its size,
    centred within :data:`RING_SAME_CENTRE_M` of it) is another view of."""
    span = float(max(geom.extents_m[:2]))
    for r in [n for c in (RING, FRAME) for n in sosg.nodes(category=c)]:
        if np.allclose(r.position_m, geom.centroid_m, atol=1e-9):
            continue   # the node this very view made (its label is what is checked here)
        if colour and r.physical.colour and r.physical.colour != colour:
            continue
        r_span = float(max(r.kinematic.extents_m[:2]))
        if not 0.75 * r_span <= span <= 1.33 * r_span or \
                abs(float(r.kinematic.extents_m[2]) - float(geom.extents_m[2])) > 0.01:
            continue
        if float(np.linalg.norm(r.position_m[:2] - geom.centroid_m[:2])) <= RING_SAME_CENTRE_M:
            return r
    return None


def _set_pole(sosg: SOSG, board: Node, pole: PoleSeen) -> None:
    rise = pole.top_m[2] - pole.plate_top_z_m
    text = (f"thread a ring down over it: {pole.width_m * 1000:.0f} mm across, "
            f"{rise * 1000:.0f} mm above the board")
    sosg.add_part(board.id, Part(POLE, function=text,
                                 pose=top_down(pole.top_m, board.kinematic.yaw_rad)))


def _fold_poles_seen_apart(sosg: SOSG, lex, stamp_s: float, result,
                           points_by_node: dict) -> None:
    """Poles seen as nodes of their own.

    A slender node (:func:`pole_node`) standing on a flat node's top, inside its
    footprint, is that node's pole: the flat node becomes (or stays) a peg board with the
    part. A thin node standing on a peg board at its pole (within
    :data:`POLE_AXIS_TOLERANCE_M` of its axis) is a piece of that pole (the part of it
    seen above a ring threaded on it). Either way the node leaves the graph. The pole's
    top is the centre of its top face in this update's points when it was seen in them."""
    for p in [n for n in sosg.nodes() if n.category not in STRUCTURAL]:
        span = float(max(p.kinematic.extents_m[:2]))
        if span > POLE_MAX_WIDTH_M or p.id not in sosg:
            continue
        bottom = float(p.position_m[2] - p.kinematic.extents_m[2] / 2)
        top = float(p.position_m[2] + p.kinematic.extents_m[2] / 2)
        for b in sosg.nodes():
            if b.id == p.id or b.category in (RING, FRAME) or b.kinematic.extents_m[2] > BOARD_MAX_HEIGHT_M \
                    or max(b.kinematic.extents_m[:2]) < 3 * span:
                continue
            b_top = float(b.position_m[2] + b.kinematic.extents_m[2] / 2)
            local = b.pose[:3, :3].T @ (p.position_m - b.position_m)
            if np.any(np.abs(local[:2]) > b.kinematic.extents_m[:2] / 2):
                continue
            # Well inside the flat node's outline a thin node cannot reach the table
            # through it: a bottom reported lower is its support estimate (the table
            # seen beyond the board's edge), not where it stands.
            inside = bool(np.all(np.abs(local[:2]) <= b.kinematic.extents_m[:2] / 2 - span))
            if bottom < b_top - STAND_ON_TOLERANCE_M and not inside:
                continue
            known = pole_part(b) if b.category == PEG_BOARD else None
            piece = known is not None and top >= b_top + 0.01 and float(np.linalg.norm(
                known.pose[:2, 3] - p.position_m[:2])) <= POLE_AXIS_TOLERANCE_M
            whole = not p.history[-1].source.endswith(":truncated")
            if not piece and not (whole and pole_node(p) and top >= b_top + POLE_MIN_RISE_M):
                continue      # (a pole cut off by the image border may show no top)
            if b.category != PEG_BOARD:
                if b.backend.split(":")[0] != "classic" or _board_fit(lex, b, top) < BOARD_MIN_FIT:
                    continue
                b = _relabel(sosg, b, stamp_s, result)
            if whole and (known is None or abs(top - float(known.pose[2, 3])) <= POLE_TOP_BAND_M):
                _set_pole(sosg, b, _pole_of(p, points_by_node.get(p.id), b_top))
            sosg.remove_node(p.id)
            for d in result.detections:
                if d.node_id == p.id:
                    d.node_id = b.id
            log.debug("%s is %s pole of %s", p.id, "a piece of the" if piece else "the", b.id)
            break


def _pole_of(p: Node, points: Optional[np.ndarray], plate_top_z_m: float) -> PoleSeen:
    """The pole that node ``p`` shows: its top face's centre in its points (F_b, (N, 3),
    when known), else the middle of its box top."""
    top = float(p.position_m[2] + p.kinematic.extents_m[2] / 2)
    xy = p.position_m[:2]
    if points is not None and len(points):
        pts = points[np.all(np.isfinite(points), axis=1)]
        face = pts[pts[:, 2] >= top - POLE_TOP_BAND_M]
        if len(face) >= 3:
            xy = np.median(face[:, :2], axis=0)
    return PoleSeen(np.array([xy[0], xy[1], top]), float(max(p.kinematic.extents_m[:2])),
                    plate_top_z_m)


def _board_fit(lex, n: Node, pole_top_z_m: float) -> float:
    """How well flat node ``n`` with a pole up to ``pole_top_z_m`` fits a peg board's
    priors (size with the pole, colour)."""
    colour = lex.normalise_colour(n.physical.colour) if n.physical.colour else None
    extents = n.kinematic.extents_m.copy()
    extents[2] = pole_top_z_m - float(n.position_m[2] - n.kinematic.extents_m[2] / 2)
    return lex.category_likelihood(PEG_BOARD, None, extents, colour)


def _relabel(sosg: SOSG, node: Node, stamp_s: float, result) -> Node:
    """``node`` as a new peg board node (same geometry and source); the old one goes."""
    from unimanip.perception.lexicon import default_lexicon

    cat = default_lexicon().get(PEG_BOARD)
    new, _ = sosg.upsert(PEG_BOARD, node.pose.copy(), node.kinematic.extents_m, stamp_s,
                         node.history[-1].source, confidence=node.confidence, role=cat.role,
                         context=f"{node.physical.colour} {PEG_BOARD}".strip(),
                         aperture_m=node.kinematic.aperture_m, grasp_T=node.kinematic.grasp_T,
                         physical=node.physical)
    sosg.remove_node(node.id)
    for d in result.detections:
        if d.node_id == node.id:
            d.node_id = new.id
    return new


def _written_by(node: Node, geom: ObjectGeometry, stamp_s: float) -> bool:
    """Whether ``node``'s latest record is the observation ``geom`` (not a twin kept)."""
    return abs(node.last_seen_s - stamp_s) < 1e-9 and \
        bool(np.allclose(node.position_m, geom.centroid_m, atol=1e-9))


def _box(mask: np.ndarray, margin_px: int = 0) -> np.ndarray:
    """(H, W) bool: the bounding box of ``mask``'s pixels, grown by ``margin_px``."""
    out = np.zeros_like(mask, dtype=bool)
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    if len(rows):
        m = int(margin_px)
        out[max(rows[0] - m, 0):rows[-1] + 1 + m, max(cols[0] - m, 0):cols[-1] + 1 + m] = True
    return out


def _cut_points(frame: Observation, mask: np.ndarray, perception) -> np.ndarray:
    """(N,) bool over the points of ``mask`` (in :func:`masked_points` order): pixels
    within the border margin of the image, or within two pixels of the gripper's fingers
    in view (as :mod:`unimanip.perception.segmentation` finds them)."""
    from scipy import ndimage

    from unimanip.perception.segmentation import SegmentationConfig, _gripper_region

    depth = np.asarray(frame.depth, dtype=np.float32)
    valid = np.isfinite(depth) & (depth > 0)
    rows, cols = np.nonzero(np.asarray(mask, dtype=bool) & (depth > 0))
    h, w = depth.shape
    b = perception.config.border_px + 1
    out = (rows < b) | (rows >= h - b) | (cols < b) | (cols >= w - b)
    cfg = SegmentationConfig()
    fingers = _gripper_region(depth, valid, cfg.gripper_max_depth_m,
                              int(round(cfg.gripper_margin_px * w / 640.0)))
    if fingers.any():
        out |= ndimage.binary_dilation(fingers, iterations=2)[rows, cols]
    return out


def _cut(prop: Proposal, perception, occluded: bool = True) -> bool:
    """Truncated as the pipeline says it: the mask at the image border, or (with
    ``occluded``) partly hidden behind the fingers."""
    px = perception.config.border_px
    m = prop.mask
    return bool(m[:px].any() or m[-px:].any() or m[:, :px].any() or m[:, -px:].any()
                or (occluded and prop.attributes.get("occluded")))
