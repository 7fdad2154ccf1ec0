"""The perception pipeline: wrist frames -> proposals -> masks -> 3-D -> SOSG nodes.

The paper's hierarchical open-vocabulary pipeline (section IV-A.2):

1. *coarse retrieval*: the detector proposes regions for the text queries; proposals
   scoring at least the confidence threshold tau_d are kept;
2. *fine refinement*: each kept proposal gets a pixel mask (the backend's own, or, for
   box-only backends, the depth-segmented object that fills most of the box);
3. *3-D*: the masked depth becomes points in the base frame, and those give a robust
   centroid, extents, principal axes, a top-down grasp pose and its aperture
   (:mod:`unimanip.perception.geometry`);
4. *SOSG*: the estimate is inserted, or updates the node of the same category nearby
   (episodic history kept); the categories the detector could not tell apart travel
   with it (:mod:`unimanip.perception.candidates`).

Several frames (the scan views) fold into one graph. An object cut by an image border
is still inserted, but it does not overwrite a node an earlier, uncut view estimated.

Grounding a referring expression ("the left plate", "the bowl next to the banana") on the
graph is :func:`unimanip.perception.grounding.ground`: one node, or an ambiguity or
absence that says what was seen, never a guess.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Optional, Sequence, Union

import numpy as np

from unimanip.embodiment import Observation
from unimanip.errors import ConfigError
from unimanip.memory.sosg import SOSG, Node, Physical, Role
from unimanip.perception import candidates as label_candidates
from unimanip.perception.geometry import masked_points, object_geometry
from unimanip.perception.parts import attach_parts, bar_like
from unimanip.perception.rings import fold_rings_and_poles
from unimanip.perception.types import Detector, LabelCandidates, ObjectGeometry, Proposal

log = logging.getLogger(__name__)

_TRUNCATED = ":truncated"


@dataclass(frozen=True)
class PerceptionConfig:
    """Thresholds of the pipeline."""

    score_threshold: float = 0.2
    """tau_d: proposals scoring below this are not kept (reported as rejected). The
    classic detector's scores discount a close runner-up category (a blue bowl that
    could be a basket scores about 0.2-0.3), so its threshold sits lower than a learned
    detector's would."""
    min_points: int = 30
    """A mask with fewer valid depth points than this gives no 3-D estimate."""
    border_px: int = 2
    """A mask this close to the image border is *truncated* (the object runs out of view)."""
    robot_clearance_m: float = 0.12
    """A detection whose centre is this near the base frame's z axis (horizontally) is the
    robot's own base or arm seen from the wrist, not an object on the table, metres."""

    def __post_init__(self) -> None:
        if not 0.0 <= self.score_threshold <= 1.0:
            raise ConfigError(f"score_threshold (tau_d) must be in [0, 1]; got {self.score_threshold}")


@dataclass
class Detection:
    """One kept proposal and what it became."""

    proposal: Proposal
    geometry: ObjectGeometry
    node_id: str
    created: bool
    """A new node (True) or an update of a known one."""
    truncated: bool
    """The mask touches the image border: the estimate covers only what was in view."""


@dataclass
class PerceptionResult:
    sosg: SOSG
    detections: list[Detection] = field(default_factory=list)
    rejected: list[Proposal] = field(default_factory=list)
    """Proposals below tau_d or with too little depth, with the reason in attributes."""
    backend: str = ""
    ground_truth: bool = False
    """True when the oracle backend (simulator segmentation) made the proposals."""
    timings_ms: dict[str, float] = field(default_factory=dict)
    frame_errors: list[str] = field(default_factory=list)
    """Frames the backend could not use, with why (they added nothing)."""


class Perception:
    """A detector backend plus the pipeline that turns its proposals into SOSG nodes."""

    def __init__(self, detector: Union[Detector, str] = "classic",
                 config: Optional[PerceptionConfig] = None, **detector_kwargs) -> None:
        if isinstance(detector, str):
            from unimanip.perception.registry import get_detector

            detector = get_detector(detector, **detector_kwargs)
        self.detector = detector
        self.config = config or PerceptionConfig()

    @property
    def ground_truth(self) -> bool:
        return bool(getattr(self.detector, "ground_truth", False))

    def perceive(self, obs: Observation | Sequence[Observation], queries: Sequence[str] = (),
                 sosg: Optional[SOSG] = None) -> PerceptionResult:
        """Fold one frame (or several, in order) into ``sosg`` (a new graph if None)."""
        frames = [obs] if isinstance(obs, Observation) else list(obs)
        graph = sosg if sosg is not None else SOSG()
        result = PerceptionResult(graph, backend=self.detector.name,
                                  ground_truth=self.ground_truth)
        t_all = time.perf_counter()
        for i, frame in enumerate(frames):
            self._one(frame, queries, result, i)
        stamp = frames[-1].stamp_s if frames else 0.0
        fold_rings_and_poles(self, frames, result)   # rings, and poles into their boards
        bars = {d.node_id for d in result.detections if bar_like(d.geometry)}
        owner = attach_parts(graph, stamp, handle_candidates=bars)
        for d in result.detections:   # a handle's detections now belong to its cabinet
            d.node_id = owner.get(d.node_id, d.node_id)
        graph.relations_from_geometry(stamp)
        result.timings_ms["total"] = (time.perf_counter() - t_all) * 1e3
        return result

    def _one(self, obs: Observation, queries: Sequence[str], result: PerceptionResult,
             frame: int = 0) -> None:
        cfg = self.config
        t = time.perf_counter()
        try:
            proposals = self.detector.detect(obs, queries)
        except ValueError as exc:
            # A frame the backend cannot use (all depth invalid, a noise burst): it adds
            # nothing to the graph, and the caller sees why; the next frame may be fine.
            log.warning("frame %d skipped by %s: %s", frame, self.detector.name, exc)
            result.frame_errors.append(f"frame {frame}: {exc}")
            _add(result.timings_ms, "detect", t)
            return
        _add(result.timings_ms, "detect", t)
        t = time.perf_counter()
        for prop in proposals:
            prop.attributes["frame"] = frame
            if prop.score < cfg.score_threshold:
                prop.attributes["rejected"] = f"score {prop.score:.2f} below tau_d {cfg.score_threshold}"
                result.rejected.append(prop)
                continue
            mask = prop.mask if prop.mask is not None else self._refine(obs, prop)
            if mask is None:
                prop.attributes["rejected"] = "no object mask inside the box"
                result.rejected.append(prop)
                continue
            geom = prop.attributes.get("geometry")
            if not isinstance(geom, ObjectGeometry):
                points, rgb = masked_points(obs, mask)
                if len(points) < cfg.min_points:
                    prop.attributes["rejected"] = f"only {len(points)} depth points in the mask"
                    result.rejected.append(prop)
                    continue
                geom = object_geometry(points, rgb)
            if float(np.hypot(*geom.centroid_m[:2])) < cfg.robot_clearance_m:
                prop.attributes["rejected"] = (f"centre {np.hypot(*geom.centroid_m[:2]):.2f} m "
                                               "from the robot's base axis: the robot itself")
                result.rejected.append(prop)
                continue
            # Cut off by the image border, or partly hidden (the backend says: behind the
            # gripper's fingers): either way only part of the object is in view.
            truncated = _touches_border(mask, cfg.border_px) or bool(prop.attributes.get("occluded"))
            if truncated and self._round(prop):
                geom = _complete_round(obs, mask, geom, cfg.border_px)
            if self._maybe_articulated(prop, geom):
                geom = _top_face(obs, mask, geom)
            node_id, created = self._fold(result.sosg, prop, geom, truncated, obs.stamp_s)
            result.detections.append(Detection(prop, geom, node_id, created, truncated))
        _add(result.timings_ms, "lift_and_fold", t)

    def _fold(self, sosg: SOSG, prop: Proposal, geom: ObjectGeometry, truncated: bool,
              stamp_s: float) -> tuple[str, bool]:
        source = prop.backend + (_TRUNCATED if truncated else "")
        # An object cut by the image border shows only part of its shape, so its label
        # and its centre are less trustworthy than a whole view's. The node this
        # observation is of (its *twin*) is updated only by a better view: a whole view
        # replaces a cut one (whatever the labels: a cut-off orange can look like a
        # carrot), a cut view replaces a cut one only if it shows more of the object
        # (a larger footprint),
        # and never a whole one.
        radius = None
        inherited = None   # what an undecided earlier view of it left open
        if truncated:
            host = _host(sosg, geom, prop.attributes.get("colour"))
            if host is not None:
                # A cut-off sliver of the same colour inside a whole object's footprint
                # (a plate's rim at the image border) is part of that object.
                return host.id, False
        label = prop.label
        twin = _twin(sosg, geom, label, truncated, prop.attributes.get("colour"))
        if twin is not None:
            twin_cut = _cut(twin)
            if truncated and (not twin_cut or _area(geom.extents_m) <= _area(twin.kinematic.extents_m)):
                return twin.id, False
            if not truncated and twin_cut and _fragment_of(geom, twin):
                return twin.id, False
            if twin.role is Role.ARTICULATED and twin.parts:
                # Recognised by its parts (a cabinet by its drawer handle): it stays what
                # it is, whatever the next look at it alone suggests.
                label = twin.category
            now = prop.attributes.get("candidates")
            if (twin.category != label and not twin_cut and isinstance(now, LabelCandidates)
                    and twin.category in now.categories):
                # The same object again, and this view could not tell its label from a
                # look-alike's either (a tie broken the other way): it stays what it was.
                label = twin.category
            before = label_candidates.of_node(twin)
            if (twin.category != label and not twin_cut and before is not None
                    and label in before.categories):
                # An earlier view left this label open and this one decides it (it saw
                # the strawberry's seeds): the undecided node gives way to the decided one.
                log.debug("%s (undecided: %s) is a %s", twin.id, before.text(), label)
                sosg.remove_node(twin.id)
                inherited, twin = before, None
        if twin is not None:
            if twin.category != label:
                if twin_cut:
                    log.debug("%s (seen cut off) replaced by a better view of a %s", twin.id, prop.label)
                    sosg.remove_node(twin.id)
            else:  # the same object, better seen: keep its id
                radius = float(np.linalg.norm(twin.position_m - geom.centroid_m)) + 1e-6
        attrs = prop.attributes
        colour = attrs.get("colour", "")
        physical = Physical(colour=colour, rgb=np.asarray(attrs.get("rgb", geom.mean_rgb), float),
                            shape=attrs.get("shape", "unknown"),
                            material=attrs.get("material", ""))
        role = (attrs.get("role") if label == prop.label else None) or _default_role(label)
        context = prop.query or f"{colour} {label}".strip()
        node, created = sosg.upsert(
            label, geom.pose, geom.extents_m, stamp_s, source, confidence=prop.score,
            role=role, context=context, aperture_m=geom.aperture_m, grasp_T=geom.grasp_T,
            physical=physical, ground_truth=bool(attrs.get("ground_truth", False)),
            radius_m=radius)
        # What else the object could be: a label the scores did not give (kept by its
        # parts) stands alone; otherwise what every view of it left open (one view that
        # saw a strawberry's seeds is not undone by the next that missed them).
        cands = attrs.get("candidates")
        if not (isinstance(cands, LabelCandidates) and label in cands.categories):
            cands = None
        else:
            cands = label_candidates.merge(inherited if created else label_candidates.of_node(node),
                                           cands, label)
        label_candidates.attach(node, cands)
        if not truncated:
            _drop_pieces_inside(sosg, node)
        return node.id, created

    @staticmethod
    def _maybe_articulated(prop: Proposal, geom: ObjectGeometry) -> bool:
        """Labelled an articulated category, or one is among its runners-up and it is as
        tall as :func:`~unimanip.perception.parts` wants a cabinet (with its drawer out
        a cabinet looks like a basket until its handle is seen)."""
        from unimanip.perception.lexicon import default_lexicon
        from unimanip.perception.parts import MIN_CABINET_HEIGHT_M

        lex = default_lexicon()

        def articulated(name: str) -> bool:
            return name in lex and lex.get(name).role == Role.ARTICULATED.value

        if articulated(prop.label):
            return True
        return geom.extents_m[2] >= MIN_CABINET_HEIGHT_M and any(
            articulated(n) for n in prop.attributes.get("category_scores", {}))

    @staticmethod
    def _round(prop: Proposal) -> bool:
        """Round objects (plates, bowls) whose visible rim fixes their centre when cut."""
        if prop.attributes.get("shape") not in ("flat_disc", "open_top_concave"):
            return False
        try:
            from unimanip.perception.lexicon import default_lexicon

            return "round" in default_lexicon().get(prop.label).description.lower() or \
                prop.label in ("plate", "bowl")
        except Exception:
            return prop.label in ("plate", "bowl")

    def _refine(self, obs: Observation, prop: Proposal) -> Optional[np.ndarray]:
        """A mask for a box-only proposal: the depth-segmented object filling most of the box."""
        from unimanip.perception.segmentation import segment_objects

        x0, y0, x1, y1 = (int(round(v)) for v in prop.box_xyxy)
        best, best_overlap = None, 0.0
        for cand in segment_objects(obs):
            inside = cand.mask[max(y0, 0):max(y1, 0), max(x0, 0):max(x1, 0)].sum()
            overlap = inside / max(1, cand.mask.sum())
            if overlap > best_overlap:
                best, best_overlap = cand.mask, overlap
        return best if best_overlap >= 0.5 else None


FRAGMENT_HEIGHT_RATIO = 0.4
"""A whole view less than this share of the height a cut view of the same object showed
is a fragment of it, not a better view (see :func:`_fragment_of`)."""
FRAGMENT_MIN_HEIGHT_M = 0.05
"""... when the cut view showed at least this height, metres."""


def _fragment_of(geom: ObjectGeometry, twin: Node) -> bool:
    """Whether a whole view (``geom``) shows only a piece of what a cut view of ``twin``
    showed: a cut-off view can make an object look shorter across, never lower, so a
    whole view far lower than it saw only a top part -- the rim of a clear, thin-walled
    bottle straight below the camera, the body lost in the table's depth."""
    cut_h = float(twin.kinematic.extents_m[2])
    return cut_h >= FRAGMENT_MIN_HEIGHT_M and float(geom.extents_m[2]) < FRAGMENT_HEIGHT_RATIO * cut_h


TOP_FACE_BAND_M = 0.005
"""Points within this of an articulated object's top make its top face, metres."""


def _top_face(obs: Observation, mask: np.ndarray, geom: ObjectGeometry) -> ObjectGeometry:
    """The geometry of an articulated object's top face only (points within
    :data:`TOP_FACE_BAND_M` of its top), from its support up.

    A cabinet with its drawer pulled out is one cluster from above, carcass and drawer;
    the drawer front stands a little lower than the carcass top. Keeping the node to the
    carcass leaves the drawer's travel visible: the gap between the carcass face and
    the handle is the drawer's opening (:mod:`unimanip.perception.parts`)."""
    points, rgb = masked_points(obs, mask)
    support = float(geom.centroid_m[2] - geom.extents_m[2] / 2)
    keep = np.isfinite(points).all(axis=1) & (points[:, 2] >= geom.top_z_m - TOP_FACE_BAND_M)
    if keep.sum() < 20:
        return geom
    return object_geometry(points[keep], rgb[keep], table_z_m=support)


def _default_role(category: str) -> Role:
    try:
        from unimanip.perception.lexicon import default_lexicon

        entry = default_lexicon().get(category)
        return Role(entry.role)
    except Exception:  # an unknown category is something to pick up
        return Role.MANIPULATABLE


def _complete_round(obs: Observation, mask: np.ndarray, geom: ObjectGeometry,
                    border_px: int) -> ObjectGeometry:
    """A cut-off round object's centre and diameter from a circle through its visible rim."""
    from dataclasses import replace

    from unimanip.perception.geometry import fit_circle_xy, outline_points

    rim = outline_points(obs, mask, border_px)
    if len(rim) < 12:
        return geom
    c, r, rms = fit_circle_xy(rim[:, :2])
    seen = float(max(geom.extents_m[0], geom.extents_m[1]))
    # Only a plausible circle: a good fit, at least as big as what was seen, not absurd.
    if not (rms < 0.005 and seen - 0.01 <= 2 * r <= 2.5 * seen and r < 0.3):
        return geom
    centroid = geom.centroid_m.copy()
    shift = c - centroid[:2]
    centroid[:2] = c
    extents = geom.extents_m.copy()
    extents[0] = extents[1] = 2 * r
    grasp = geom.grasp_T.copy()
    grasp[:2, 3] += shift
    return replace(geom, centroid_m=centroid, extents_m=extents, grasp_T=grasp,
                   aperture_m=2 * r)


def _area(extents_m) -> float:
    """Footprint area, square metres: how much of an object a cut-off view shows."""
    return float(extents_m[0] * extents_m[1])


def _span(extents_m) -> float:
    """Largest horizontal extent, metres."""
    return float(max(extents_m[0], extents_m[1]))


def _host(sosg: SOSG, geom: ObjectGeometry, colour):
    """A whole-seen, larger node of ``colour`` whose footprint holds ``geom``'s centre."""
    if not colour:
        return None
    span = _span(geom.extents_m)
    for n in sosg.nodes():
        if _cut(n) or n.physical.colour != colour:
            continue
        other = _span(n.kinematic.extents_m)
        d = float(np.linalg.norm(n.position_m[:2] - geom.centroid_m[:2]))
        if other > 1.5 * span and d <= 0.5 * other:
            return n
    return None


def _twin(sosg: SOSG, geom: ObjectGeometry, category: str, cut: bool,
          colour: Optional[str] = None):
    """The present node that is probably the same object as ``geom``, or None.

    Near enough (centres within half the larger footprint, 3 cm at least) and of a
    similar size (the smaller footprint at least half the larger; any size for the same
    category when either view is cut off, or for the same colour when both are): an
    orange lying in a plate is inside the plate's footprint but is not the plate, while
    two cut-off pieces of one brown basket are one basket even when one piece, alone,
    looks more like a loaf.
    """
    best, best_d = None, np.inf
    span = _span(geom.extents_m)
    for n in sosg.nodes():
        other = _span(n.kinematic.extents_m)
        d = float(np.linalg.norm(n.position_m[:2] - geom.centroid_m[:2]))
        similar = min(span, other) >= 0.5 * max(span, other)
        reach = 0.5 * max(span, other)
        if n.category != category and not _colours_compatible(colour, n.physical.colour):
            # A view does not change an object's colour much: a grey handle beside a cut-off
            # beige cabinet is another object, however alike their sizes.
            continue
        same_colour_cut = bool(colour) and cut and _cut(n) and n.physical.colour == colour
        if (n.category == category and (cut or _cut(n))) or same_colour_cut:
            # A cut-off view of the same kind of thing may show much less of it, and
            # its centre may lie anywhere within the object's footprint.
            similar = True
            diagonals = (float(np.hypot(*geom.extents_m[:2])),
                         float(np.hypot(*n.kinematic.extents_m[:2])))
            # Two cut-off pieces of one thing may sit at opposite ends of it: they are
            # one if their footprints could touch.
            reach = 0.5 * (sum(diagonals) if same_colour_cut else max(diagonals))
        if d <= max(0.03, reach) and similar and d < best_d:
            best, best_d = n, d
    return best


COMPATIBLE_COLOUR_SIMILARITY = 0.3
"""Colour names at least this similar (the lexicon's confusion table: red/orange, blue/
azure, ...) may be one object seen twice."""


def _colours_compatible(a: Optional[str], b: Optional[str]) -> bool:
    if not a or not b or a == b:
        return True
    from unimanip.perception.lexicon import default_lexicon

    lex = default_lexicon()
    if lex.normalise_colour(a) is None or lex.normalise_colour(b) is None:
        return True   # a colour word the lexicon does not know: no evidence either way
    return lex.colour_similarity(a, b) >= COMPATIBLE_COLOUR_SIMILARITY


def _drop_pieces_inside(sosg: SOSG, whole) -> None:
    """Remove cut-off views of ``whole`` it explains: present nodes last seen cut off, of
    its category or a compatible colour, no larger than it, whose centre lies inside its
    footprint (a bottle's end seen at the image border before the whole bottle was)."""
    R = whole.pose[:3, :3]
    half = whole.kinematic.extents_m[:2] / 2 + 0.01
    for n in sosg.nodes():
        if n.id == whole.id or not _cut(n) or _span(n.kinematic.extents_m) > _span(
                whole.kinematic.extents_m):
            continue
        if n.category != whole.category and not (
                n.physical.colour == whole.physical.colour and n.physical.colour):
            continue
        local = R[:, :2].T @ (n.position_m - whole.position_m)
        if np.all(np.abs(local) <= half):
            log.debug("%s (seen cut off) is part of %s", n.id, whole.id)
            sosg.remove_node(n.id)


def _cut(node) -> bool:
    return node.history[-1].source.endswith(_TRUNCATED)


def _touches_border(mask: np.ndarray, px: int) -> bool:
    return bool(mask[:px].any() or mask[-px:].any() or mask[:, :px].any() or mask[:, -px:].any())


def _add(timings: dict[str, float], key: str, t0: float) -> None:
    timings[key] = timings.get(key, 0.0) + (time.perf_counter() - t0) * 1e3
