"""The Semantic-Operational State Graph (SOSG): the agent's episodic world model G = (V, E).

Each node v_i is one physical entity with its augmented state x_i = [S_i, K_i, A_i, P_i]
(paper, section III-B): the semantic configuration :class:`Semantic` (class l_i, role r_i,
language context tau_i), the kinematic and spatial constraints :class:`Kinematic`
(articulated alpha_i, grasp aperture w_i, pose R_i in the robot base frame F_b), the
physical attributes :class:`Physical` (colour c_i, shape zeta_i, material m_i) and the
operational parts :class:`Part` (p_k, delta_k) with their mechanism state. A node also keeps
its recent :class:`ObservationRecord` s, the episodic trace the reflect step reads.

Edges are typed spatial or operational relations (:class:`Relation`) made by a tool or by
:meth:`SOSG.relations_from_geometry`. Every pose is a 4x4 SE(3) array in F_b (x forward,
y left, z up as seen from the robot; metres, radians).

Nodes produced by the evaluation-only ``oracle`` backend carry ``ground_truth=True`` and
say so in :meth:`SOSG.summary_text` and in the picture of :mod:`unimanip.memory.sosg_render`.
"""

from __future__ import annotations

import copy
import json
import logging
import math
import re
from dataclasses import dataclass, field, fields
from enum import Enum
from typing import Any, Iterable, Iterator, Optional, Sequence

import numpy as np

from unimanip.errors import UniManipError
from unimanip.geometry import invert
from unimanip.memory.footprint import (  # noqa: F401  (re-exported)
    box_corners_m, convex_hull_xy, footprint_xy, vertical_span_m,
    polygon_area_m2, point_in_convex_xy, polygons_overlap_xy, polygon_gap_m)

log = logging.getLogger(__name__)

SCHEMA_VERSION = 1
"""Version of the JSON written by :meth:`SOSG.to_json`; bumped on incompatible change."""

ROBOT_ID = "robot"
"""Reserved edge endpoint for the robot itself (``robot holding orange_1``); never a node."""

GEOMETRY_SOURCE = "geometry"
"""The ``by`` of edges computed by :meth:`SOSG.relations_from_geometry`."""

SHAPES = ("sphere", "elongated", "flat_disc", "open_top_concave", "box", "unknown")
"""The shape classes zeta_i perception assigns."""


class SOSGError(UniManipError):
    """A graph operation was given an unknown id, a malformed value or an invalid edge."""


class Role(str, Enum):
    """Operational role r_i of a node: what the agent may do with it."""

    MANIPULATABLE = "manipulatable"
    """A free object the gripper can pick up and move (fruit, cube, bottle)."""
    CONTAINER = "container"
    """Holds other objects inside its footprint below its rim (plate, bowl, basket, box)."""
    SUPPORT = "support"
    """A surface others rest on that is not itself carried (table, shelf, tray, board)."""
    ARTICULATED = "articulated"
    """Has internal degrees of freedom operated through its parts (drawer, cabinet door)."""
    FIXTURE = "fixture"
    """Fixed in the workcell and only operated in place, never moved (button, switch)."""


class Relation(str, Enum):
    """Type of a directed edge ``source relation target``.

    Directional relations are from the robot's point of view in F_b: the robot looks along
    +x, so +y is its left and a smaller x is nearer to it ("in front").
    """

    ON = "on"
    """Source rests on top of target (its bottom at the target's top, centre over it)."""
    IN = "in"
    """Source lies inside target's footprint, below its rim (target is a container)."""
    NEAR = "near"
    """Gap between the two is below the near threshold (symmetric)."""
    LEFT_OF = "left_of"
    """Source is at larger y than target (robot's left)."""
    RIGHT_OF = "right_of"
    """Source is at smaller y than target (robot's right)."""
    IN_FRONT_OF = "in_front_of"
    """Source is nearer to the robot than target (smaller x)."""
    BEHIND = "behind"
    """Source is farther from the robot than target (larger x)."""
    HOLDING = "holding"
    """Source (normally :data:`ROBOT_ID`) holds target in its gripper."""
    NEXT_TO = "next_to"
    """Near and side by side on the same level, not stacked (symmetric)."""


EXCLUSIVE_GROUPS: tuple[frozenset[Relation], ...] = (
    # An object rests in exactly one place: being put "in" the plate ends being "on" the
    # table, so in and on exclude each other, not only themselves.
    frozenset({Relation.IN, Relation.ON}),
    # One gripper holds one thing.
    frozenset({Relation.HOLDING}),
)
"""Relations of which a source has at most one edge; a new one replaces the old."""

SYMMETRIC = frozenset({Relation.NEAR, Relation.NEXT_TO})
"""Relations that hold both ways; stored once per unordered pair."""

STORED_GEOMETRIC = frozenset({Relation.IN, Relation.ON, Relation.NEAR})
"""Relations :meth:`SOSG.relations_from_geometry` stores (the rest are computed on demand
by :meth:`SOSG.relation_between`, which keeps the graph and the brain's prompt small)."""


# --------------------------------------------------------------------------- validation


def _as_pose(T: Any, what: str) -> np.ndarray:
    """A float64 copy of a 4x4 rigid transform, or SOSGError saying what is wrong."""
    try:
        A = np.array(T, dtype=float)
    except (TypeError, ValueError) as exc:
        raise SOSGError(f"{what} must be a 4x4 pose array, got {T!r}") from exc
    if A.shape != (4, 4):
        raise SOSGError(f"{what} must be a 4x4 SE(3) array in F_b, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise SOSGError(f"{what} has non-finite entries: {A.tolist()}")
    R = A[:3, :3]
    # A tolerance, not exactness: poses come through float chains (quaternions, JSON).
    if (not np.allclose(A[3], [0.0, 0.0, 0.0, 1.0], atol=1e-9)
            or not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) <= 0):
        raise SOSGError(f"{what} is not a rigid transform (rotation not orthonormal or "
                        f"bottom row not [0, 0, 0, 1]): {A.tolist()}")
    return A


def _as_optional_pose(T: Any, what: str) -> Optional[np.ndarray]:
    return None if T is None else _as_pose(T, what)


def _as_vec3(v: Any, what: str, lo: float = -math.inf, hi: float = math.inf) -> np.ndarray:
    try:
        a = np.array(v, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise SOSGError(f"{what} must be 3 numbers, got {v!r}") from exc
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise SOSGError(f"{what} must be 3 finite numbers, got {v!r}")
    if np.any(a < lo) or np.any(a > hi):
        raise SOSGError(f"{what} must lie in [{lo}, {hi}], got {a.tolist()}")
    return a


def _as_unit(x: Any, what: str) -> float:
    v = float(x)
    if not 0.0 <= v <= 1.0:
        raise SOSGError(f"{what} must be in [0, 1], got {x!r}")
    return v


def _as_enum(value: Any, enum_type, what: str):
    """``enum_type(value)``, or an SOSGError listing the valid values."""
    try:
        return enum_type(value)
    except ValueError:
        raise SOSGError(f"unknown {what} {value!r}; valid {what}s: "
                        f"{', '.join(x.value for x in enum_type)}") from None


def _as_role(r: Any) -> Role:
    return _as_enum(r, Role, "role")


def _as_relation(r: Any) -> Relation:
    return _as_enum(r, Relation, "relation")


def normalise_category(category: str) -> str:
    """Class name l_i as stored: lower case, single spaces (``"Yellow  Plate"`` ->
    ``"yellow plate"``)."""
    c = " ".join(str(category).lower().split())
    if not c:
        raise SOSGError("a node's category must be a non-empty class name such as 'orange'")
    return c


def category_slug(category: str) -> str:
    """The id stem of a category: runs of non-alphanumerics become ``_`` (``"yellow_plate"``)."""
    return re.sub(r"[^a-z0-9]+", "_", normalise_category(category)).strip("_") or "object"


class _ArrayEq:
    """Field-wise ``==`` for dataclasses holding numpy arrays (the default compares arrays
    element-wise and cannot be used in an ``if``)."""

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        for f in fields(self):  # type: ignore[arg-type]
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if a is None or b is None or not np.array_equal(a, b):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]  # mutable values


# --------------------------------------------------------------------------- node state


@dataclass(eq=False)
class Semantic(_ArrayEq):
    """S_i = {l_i, r_i, tau_i}: what the entity is and what it is for."""

    category: str
    """Object class l_i, lower case (``"orange"``, ``"yellow plate"``)."""
    role: Role = Role.MANIPULATABLE
    """Operational role r_i."""
    context: str = ""
    """Natural-language context tau_i used to ground and re-find it
    (``"the orange on the left"``)."""
    candidates: tuple[tuple[str, float], ...] = ()
    """What else the entity could be: ``(category, likelihood)`` pairs, best first (the
    first is ``category``), that the detector's evidence did not tell apart (a red 5 cm
    sphere: apple, tomato); empty when the label stands alone. Grounding a phrase that
    names one of them answers "ambiguous" rather than trusting the label's tie order."""

    def __post_init__(self) -> None:
        self.category = normalise_category(self.category)
        self.role = _as_role(self.role)
        self.context = str(self.context)
        self.candidates = tuple((normalise_category(str(c)), float(v)) for c, v in self.candidates)


@dataclass(eq=False)
class Kinematic(_ArrayEq):
    """K_i = {alpha_i, w_i, R_i}: kinematic and spatial constraints, base frame F_b."""

    pose: np.ndarray
    """(4, 4) object pose R_i in F_b: origin at the box centre, z up for upright objects."""
    extents_m: np.ndarray
    """(3,) full side lengths (metres) of the object's box along the pose's x, y, z axes."""
    aperture_m: float = 0.0
    """Characteristic grasp aperture w_i (metres): the width the fingers close over; 0 if
    it is not graspable."""
    articulated: bool = False
    """alpha_i: True when the entity has internal degrees of freedom (drawer, door)."""
    grasp_T: Optional[np.ndarray] = None
    """(4, 4) top-down tcp grasp pose in F_b (the affordance), or None if none is known."""

    def __post_init__(self) -> None:
        self.pose = _as_pose(self.pose, "pose")
        self.extents_m = _as_vec3(self.extents_m, "extents_m", lo=0.0)
        self.aperture_m = float(self.aperture_m)
        if not math.isfinite(self.aperture_m) or self.aperture_m < 0.0:
            raise SOSGError(f"aperture_m must be a finite width >= 0 m, got {self.aperture_m}")
        self.articulated = bool(self.articulated)
        self.grasp_T = _as_optional_pose(self.grasp_T, "grasp_T")

    @property
    def yaw_rad(self) -> float:
        """Heading (radians) of the pose's x axis in the base xy plane, from base +x."""
        return float(math.atan2(self.pose[1, 0], self.pose[0, 0]))


@dataclass(eq=False)
class Physical(_ArrayEq):
    """A_i = {c_i, zeta_i, m_i}: intrinsic physical attributes that inform contact."""

    colour: str = "unknown"
    """Colour name c_i (``"red-orange"``)."""
    rgb: np.ndarray = field(default_factory=lambda: np.array([128.0, 128.0, 128.0]))
    """(3,) mean colour, 0-255 per channel."""
    shape: str = "unknown"
    """Shape class zeta_i, one of :data:`SHAPES`."""
    material: str = "unknown"
    """Material m_i (``"plastic"``, ``"wood"``, ``"fruit"``)."""

    def __post_init__(self) -> None:
        self.colour = str(self.colour)
        self.rgb = _as_vec3(self.rgb, "rgb", lo=0.0, hi=255.0)
        if self.shape not in SHAPES:
            raise SOSGError(f"unknown shape {self.shape!r}; valid shapes: {', '.join(SHAPES)}")
        self.material = str(self.material)


@dataclass(eq=False)
class Part(_ArrayEq):
    """One operational part (p_k, delta_k) of P_i and its mechanism state."""

    name: str
    """Part p_k, unique within its node (``"upper drawer handle"``)."""
    function: str = ""
    """Functional description delta_k (``"pull along -x to open the upper drawer"``)."""
    state: Optional[str] = None
    """Mechanism state (``"open"``, ``"closed"``, ``"pressed"``), None if unknown."""
    pose: Optional[np.ndarray] = None
    """(4, 4) part pose in F_b (e.g. the handle's grasp frame), None if unknown."""
    travel_m: Optional[float] = None
    """Measured joint coordinate of the mechanism, metres (how far a drawer is out, how far
    a cap is pressed in), None if unknown."""

    def __post_init__(self) -> None:
        self.name = " ".join(str(self.name).split())
        if self.travel_m is not None:
            self.travel_m = float(self.travel_m)
            if not math.isfinite(self.travel_m):
                raise SOSGError(f"travel_m of part {self.name!r} must be finite")
        if not self.name:
            raise SOSGError("a part needs a non-empty name such as 'upper drawer handle'")
        self.function = str(self.function)
        self.state = None if self.state is None else str(self.state)
        self.pose = _as_optional_pose(self.pose, f"pose of part {self.name!r}")


@dataclass(eq=False)
class ObservationRecord(_ArrayEq):
    """One entry of a node's episodic history: what was known about it at a time."""

    stamp_s: float
    """Time of the observation or event, seconds (episode or wall clock, as the caller uses)."""
    pose: np.ndarray
    """(4, 4) node pose in F_b at that time."""
    part_states: dict[str, str] = field(default_factory=dict)
    """State of each part with a known state, by part name."""
    source: str = ""
    """Who produced it: a perception backend (``"classic"``, ``"oracle"``) or a tool."""
    confidence: float = 1.0
    """Confidence of the observation, [0, 1]."""
    present: bool = True
    """False for the record that marks the node as gone."""

    def __post_init__(self) -> None:
        self.stamp_s = float(self.stamp_s)
        self.pose = _as_pose(self.pose, "record pose")
        self.part_states = {str(k): str(v) for k, v in self.part_states.items()}
        self.source = str(self.source)
        self.confidence = _as_unit(self.confidence, "record confidence")
        self.present = bool(self.present)


@dataclass(eq=False)
class Node(_ArrayEq):
    """A vertex v_i of the SOSG with its state x_i = [S_i, K_i, A_i, P_i]."""

    id: str
    """Stable id ``<category slug>_<n>`` (``"orange_1"``), never reused in a graph."""
    semantic: Semantic
    kinematic: Kinematic
    physical: Physical = field(default_factory=Physical)
    parts: list[Part] = field(default_factory=list)
    confidence: float = 1.0
    """Confidence of the latest observation, [0, 1]."""
    backend: str = ""
    """The detector (or tool) whose observation is current."""
    ground_truth: bool = False
    """True once any observation came from the evaluation-only ``oracle`` backend (its pose
    is then simulator ground truth, which a real robot never has)."""
    history: list[ObservationRecord] = field(default_factory=list)
    """Recent observations, oldest first, bounded by the graph's ``history_limit``."""
    last_seen_s: float = 0.0
    """Stamp of the latest observation, seconds."""
    present: bool = True
    """False once the node is known to be gone (not merely unseen)."""

    def __post_init__(self) -> None:
        self.confidence = _as_unit(self.confidence, f"confidence of {self.id}")
        self.ground_truth = bool(self.ground_truth)
        self.last_seen_s = float(self.last_seen_s)
        names = [p.name.lower() for p in self.parts]
        if len(names) != len(set(names)):
            raise SOSGError(f"{self.id}: part names must be unique, got {names}")

    # Short-hands that every consumer wants.
    @property
    def category(self) -> str:
        return self.semantic.category

    @property
    def role(self) -> Role:
        return self.semantic.role

    @property
    def pose(self) -> np.ndarray:
        """(4, 4) pose in F_b (the array itself, not a copy)."""
        return self.kinematic.pose

    @property
    def position_m(self) -> np.ndarray:
        """(3,) position of the node's centre in F_b, metres (a copy)."""
        return self.kinematic.pose[:3, 3].copy()

    def part(self, name: str) -> Part:
        """The part called ``name`` (case-insensitive), or SOSGError listing the parts."""
        key = " ".join(str(name).split()).lower()
        for p in self.parts:
            if p.name.lower() == key:
                return p
        raise SOSGError(f"{self.id} has no part {name!r}; its parts: "
                        f"{', '.join(p.name for p in self.parts) or '(none)'}")

    def part_states(self) -> dict[str, str]:
        """State of each part whose state is known, by part name."""
        return {p.name: p.state for p in self.parts if p.state is not None}


@dataclass(eq=False)
class Edge(_ArrayEq):
    """A directed edge ``source_id relation target_id`` of E."""

    source_id: str
    relation: Relation
    target_id: str
    stamp_s: float = 0.0
    """When it was made, seconds."""
    by: str = ""
    """The tool or process that made it (``"geometry"``, ``"move_to"``, ``"verify"``)."""
    confidence: float = 1.0
    """Belief in the relation, [0, 1]."""

    def __post_init__(self) -> None:
        self.relation = _as_relation(self.relation)
        self.stamp_s = float(self.stamp_s)
        self.by = str(self.by)
        self.confidence = _as_unit(self.confidence, "edge confidence")

    def text(self) -> str:
        """``"orange_1 in yellow_plate_1"``."""
        return f"{self.source_id} {self.relation.value} {self.target_id}"


@dataclass(frozen=True)
class RelationParams:
    """Thresholds of the geometric relations (metres)."""

    near_gap_m: float = 0.05
    """Two objects are near when both their horizontal and their vertical gap are below this."""
    rim_margin_m: float = 0.02
    """An object is in a container when its bottom is at most this above the rim."""
    contact_tol_m: float = 0.02
    """An object is on another when its bottom is within this of the other's top."""
    direction_deadband_m: float = 0.02
    """Centre offsets smaller than this state no left/right/front/behind relation."""


@dataclass(frozen=True)
class _Geo:
    """A node's derived geometry, computed once per relation pass."""

    centre: np.ndarray
    footprint: np.ndarray
    bottom: float
    top: float
    area: float


def _geo(node: Node) -> _Geo:
    k = node.kinematic
    fp = footprint_xy(k.pose, k.extents_m)
    bottom, top = vertical_span_m(k.pose, k.extents_m)
    return _Geo(k.pose[:3, 3].copy(), fp, bottom, top, polygon_area_m2(fp))


# --------------------------------------------------------------------------- the graph


class SOSG:
    """The Semantic-Operational State Graph G = (V, E) of one workspace, in F_b.

    Nodes are kept in insertion order; ids are ``<category slug>_<n>`` with n counting per
    category from 1 and never reused, so an id a plan refers to stays valid. Not thread-safe.
    """

    def __init__(self, history_limit: int = 50, params: Optional[RelationParams] = None):
        """``history_limit``: observations kept per node (the most recent); ``params``: the
        thresholds of the geometric relations."""
        if int(history_limit) < 1:
            raise SOSGError(f"history_limit must be >= 1, got {history_limit}")
        self.history_limit = int(history_limit)
        self.params = params or RelationParams()
        self._nodes: dict[str, Node] = {}
        self._edges: list[Edge] = []
        self._next_index: dict[str, int] = {}

    # ----------------------------------------------------------------- nodes

    def __len__(self) -> int:
        return len(self._nodes)

    def __contains__(self, node_id: object) -> bool:
        return node_id in self._nodes

    def __iter__(self) -> Iterator[Node]:
        """Every node, gone ones included, in insertion order (use :meth:`nodes` to filter)."""
        return iter(list(self._nodes.values()))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SOSG):
            return NotImplemented
        return (self.history_limit == other.history_limit and self.params == other.params
                and self._next_index == other._next_index
                and list(self._nodes) == list(other._nodes)
                and all(a == b for a, b in zip(self._nodes.values(), other._nodes.values()))
                and self._edges == other._edges)

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"SOSG({len(self._nodes)} nodes, {len(self._edges)} edges)"

    def _new_id(self, category: str) -> str:
        slug = category_slug(category)
        n = self._next_index.get(slug, 0) + 1
        while f"{slug}_{n}" in self._nodes:  # an explicit id may have taken the slot
            n += 1
        self._next_index[slug] = n
        return f"{slug}_{n}"

    def add_node(self, category: str, pose: np.ndarray, extents_m: Sequence[float], *,
                 role: Role | str = Role.MANIPULATABLE, context: str = "",
                 aperture_m: Optional[float] = None, articulated: bool = False,
                 grasp_T: Optional[np.ndarray] = None, physical: Optional[Physical] = None,
                 parts: Iterable[Part] = (), confidence: float = 1.0, backend: str = "",
                 ground_truth: bool = False, stamp_s: float = 0.0,
                 node_id: Optional[str] = None) -> Node:
        """Insert a new node and return it; its history starts with this observation.

        ``pose`` (4, 4) and ``grasp_T`` are in F_b; ``extents_m`` are full side lengths along
        the pose axes. ``aperture_m`` defaults to the smaller horizontal extent (what the
        fingers would close over). ``node_id`` overrides the generated id (it must be new).
        """
        category = normalise_category(category)
        if node_id is not None and node_id in self._nodes:
            raise SOSGError(f"node id {node_id!r} already exists; pick another or use upsert")
        if node_id == ROBOT_ID:
            raise SOSGError(f"{ROBOT_ID!r} is reserved for the robot itself")
        ext = _as_vec3(extents_m, "extents_m", lo=0.0)
        kin = Kinematic(pose=pose, extents_m=ext,
                        aperture_m=float(min(ext[0], ext[1])) if aperture_m is None
                        else aperture_m, articulated=articulated, grasp_T=grasp_T)
        node = Node(id=node_id or self._new_id(category),
                    semantic=Semantic(category, role, context), kinematic=kin,
                    physical=copy.deepcopy(physical) if physical is not None else Physical(),
                    parts=[copy.deepcopy(p) for p in parts], confidence=confidence,
                    backend=str(backend), ground_truth=ground_truth, last_seen_s=stamp_s)
        node.history.append(self._record(node, stamp_s, node.backend, node.confidence))
        self._nodes[node.id] = node
        log.debug("SOSG: added %s at %s m (%s)", node.id, np.round(node.position_m, 3),
                  node.backend or "no backend")
        return node

    def remove_node(self, node_id: str) -> Node:
        """Delete a node and every edge touching it (a wrong detection); return it."""
        node = self.get(node_id)
        del self._nodes[node_id]
        self.remove_edges(source=node_id)
        self.remove_edges(target=node_id)
        return node

    def get(self, node_id: str) -> Node:
        """The node with this id, or SOSGError listing the known ids."""
        try:
            return self._nodes[node_id]
        except KeyError:
            raise SOSGError(f"no node {node_id!r} in the SOSG; known ids: "
                            f"{', '.join(self._nodes) or '(none)'}") from None

    def nodes(self, category: Optional[str] = None, role: Optional[Role | str] = None,
              present_only: bool = True) -> list[Node]:
        """Nodes in insertion order, filtered by category (normalised), role and presence."""
        cat = normalise_category(category) if category is not None else None
        rl = _as_role(role) if role is not None else None
        return [n for n in self._nodes.values()
                if (cat is None or n.category == cat) and (rl is None or n.role == rl)
                and (n.present or not present_only)]

    def match_radius_m(self, node: Node) -> float:
        """Re-identification radius of a node: max(0.05, half its largest horizontal extent)."""
        return max(0.05, 0.5 * float(np.max(node.kinematic.extents_m[:2])))

    def match(self, category: str, position_m: Sequence[float],
              radius_m: Optional[float] = None, present_only: bool = True) -> Optional[Node]:
        """The node of the same category whose centre is nearest to ``position_m`` (F_b,
        metres) within ``radius_m`` (default :meth:`match_radius_m` of each candidate), or
        None. With ``present_only=False`` a gone node may match too, present ones first."""
        p = _as_vec3(position_m, "position_m")
        best: Optional[tuple[tuple[bool, float], Node]] = None
        for n in self.nodes(category=category, present_only=present_only):
            d = float(np.linalg.norm(n.position_m - p))
            r = self.match_radius_m(n) if radius_m is None else float(radius_m)
            key = (not n.present, d)
            if d <= r and (best is None or key < best[0]):
                best = (key, n)
        return None if best is None else best[1]

    def upsert(self, category: str, pose: np.ndarray, extents_m: Sequence[float],
               stamp_s: float, source: str, *, confidence: float = 1.0,
               role: Optional[Role | str] = None, context: str = "",
               aperture_m: Optional[float] = None, articulated: Optional[bool] = None,
               grasp_T: Optional[np.ndarray] = None, physical: Optional[Physical] = None,
               parts: Iterable[Part] = (), part_states: Optional[dict[str, str]] = None,
               ground_truth: bool = False,
               radius_m: Optional[float] = None) -> tuple[Node, bool]:
        """Fold one observation into the graph: update the matching node or insert one.

        Matching is by category and centre distance (:meth:`match`, gone nodes included so
        a returning object keeps its id). On update the pose, extents and the given fields
        move to the observation, unspecified ones are kept (role, context, physical), a
        record is appended to the history (bounded by ``history_limit``) and the node is
        present again. ``parts`` replace same-named parts and add new ones; ``part_states``
        then set states by part name. Returns ``(node, created)``.
        """
        pos = _as_pose(pose, "pose")[:3, 3]
        node = self.match(category, pos, radius_m=radius_m, present_only=False)
        if node is None:
            node = self.add_node(category, pose, extents_m, role=role or Role.MANIPULATABLE,
                                 context=context, aperture_m=aperture_m,
                                 articulated=bool(articulated), grasp_T=grasp_T,
                                 physical=physical, parts=parts, confidence=confidence,
                                 backend=source, ground_truth=ground_truth, stamp_s=stamp_s)
            if part_states:
                self._apply_part_states(node, part_states)
                node.history[-1].part_states = node.part_states()
            return node, True

        old_pose = node.kinematic.pose
        new_pose = _as_pose(pose, "pose")
        self._move(node, new_pose, move_grasp=grasp_T is None)
        k = node.kinematic
        k.extents_m = _as_vec3(extents_m, "extents_m", lo=0.0)
        if aperture_m is not None:
            k.aperture_m = float(aperture_m)
        if articulated is not None:
            k.articulated = bool(articulated)
        if grasp_T is not None:
            k.grasp_T = _as_pose(grasp_T, "grasp_T")
        if role is not None:
            node.semantic.role = _as_role(role)
        if context:
            node.semantic.context = str(context)
        if physical is not None:
            node.physical = copy.deepcopy(physical)
        for p in parts:
            self._put_part(node, copy.deepcopy(p))
        if part_states:
            self._apply_part_states(node, part_states)
        node.confidence = _as_unit(confidence, "confidence")
        node.backend = str(source)
        # Sticky: once simulator ground truth informed a node, its state is not a pure
        # perception estimate any more and every report must say so.
        node.ground_truth = node.ground_truth or bool(ground_truth)
        if not node.present:
            log.info("SOSG: %s seen again at %s m", node.id, np.round(new_pose[:3, 3], 3))
        node.present = True
        self._observe(node, stamp_s, source, node.confidence)
        log.debug("SOSG: updated %s, moved %.3f m", node.id,
                  float(np.linalg.norm(new_pose[:3, 3] - old_pose[:3, 3])))
        return node, False

    def update_pose(self, node_id: str, pose: np.ndarray, stamp_s: float, source: str,
                    confidence: Optional[float] = None) -> Node:
        """Move a node to ``pose`` (4, 4, F_b), e.g. after a tool placed it; its grasp pose
        and part poses move rigidly with it. Appends a history record."""
        node = self.get(node_id)
        self._move(node, _as_pose(pose, "pose"), move_grasp=True)
        if confidence is not None:
            node.confidence = _as_unit(confidence, "confidence")
        node.present = True
        self._observe(node, stamp_s, source, node.confidence)
        return node

    def add_part(self, node_id: str, part: Part) -> Part:
        """Add a part to a node, or replace the part of the same name."""
        node = self.get(node_id)
        return self._put_part(node, copy.deepcopy(part))

    def set_part_state(self, node_id: str, part: str, state: str, stamp_s: float,
                       source: str = "") -> Part:
        """Set a part's mechanism state (``"upper drawer handle"`` -> ``"open"``) and record
        it in the node's history; SOSGError if the node has no such part."""
        node = self.get(node_id)
        p = node.part(part)
        p.state = str(state)
        self._observe(node, stamp_s, source, node.confidence, touch=False)
        return p

    def mark_absent(self, node_id: str, stamp_s: float, source: str = "") -> Node:
        """Mark a node as known to be gone: it leaves :meth:`nodes` (by default), its edges
        are dropped and a ``present=False`` record is appended. ``last_seen_s`` stays the
        last time it was actually seen."""
        node = self.get(node_id)
        node.present = False
        n = self.remove_edges(source=node_id) + self.remove_edges(target=node_id)
        self._observe(node, stamp_s, source, node.confidence, touch=False, present=False)
        log.debug("SOSG: %s marked absent (%d edges dropped)", node_id, n)
        return node

    # Helpers of the node operations.

    def _record(self, node: Node, stamp_s: float, source: str, confidence: float,
                present: bool = True) -> ObservationRecord:
        return ObservationRecord(stamp_s=stamp_s, pose=node.kinematic.pose.copy(),
                                 part_states=node.part_states(), source=source,
                                 confidence=confidence, present=present)

    def _observe(self, node: Node, stamp_s: float, source: str, confidence: float,
                 touch: bool = True, present: bool = True) -> None:
        node.history.append(self._record(node, stamp_s, source, confidence, present))
        del node.history[:-self.history_limit]
        if touch:
            node.last_seen_s = float(stamp_s)

    @staticmethod
    def _move(node: Node, new_pose: np.ndarray, move_grasp: bool) -> None:
        # Grasp and part poses are attached to the object: carry them along rather than
        # leave a grasp pointing at where the object used to be.
        delta = new_pose @ invert(node.kinematic.pose)
        k = node.kinematic
        if move_grasp and k.grasp_T is not None:
            k.grasp_T = _as_pose(delta @ k.grasp_T, "grasp_T")
        for p in node.parts:
            if p.pose is not None:
                p.pose = _as_pose(delta @ p.pose, f"pose of part {p.name!r}")
        k.pose = new_pose

    @staticmethod
    def _put_part(node: Node, part: Part) -> Part:
        for i, p in enumerate(node.parts):
            if p.name.lower() == part.name.lower():
                node.parts[i] = part
                return part
        node.parts.append(part)
        return part

    @staticmethod
    def _apply_part_states(node: Node, part_states: dict[str, str]) -> None:
        for name, state in part_states.items():
            node.part(name).state = str(state)

    # ----------------------------------------------------------------- edges

    def _check_endpoint(self, node_id: str) -> None:
        if node_id != ROBOT_ID:
            self.get(node_id)

    def add_edge(self, source_id: str, relation: Relation | str, target_id: str,
                 stamp_s: float = 0.0, by: str = "", confidence: float = 1.0) -> Edge:
        """Add ``source relation target`` and return it.

        For exclusive relations (:data:`EXCLUSIVE_GROUPS`: in/on together, holding) the
        source's existing edge of the group is replaced; an identical edge (either direction
        for symmetric ones) is replaced too, so edges never duplicate. Endpoints must be
        node ids or :data:`ROBOT_ID`.
        """
        rel = _as_relation(relation)
        self._check_endpoint(source_id)
        self._check_endpoint(target_id)
        if source_id == target_id:
            raise SOSGError(f"an edge needs two different nodes, got {source_id} {rel.value} "
                            f"{target_id}")
        group = next((g for g in EXCLUSIVE_GROUPS if rel in g), frozenset())
        keep = []
        for e in self._edges:
            same = e.relation == rel and (
                (e.source_id, e.target_id) == (source_id, target_id)
                or (rel in SYMMETRIC and (e.source_id, e.target_id) == (target_id, source_id)))
            exclusive = e.relation in group and e.source_id == source_id
            if not (same or exclusive):
                keep.append(e)
        self._edges = keep
        edge = Edge(source_id, rel, target_id, stamp_s=stamp_s, by=by, confidence=confidence)
        self._edges.append(edge)
        return edge

    def edges(self, source: Optional[str] = None, relation: Optional[Relation | str] = None,
              target: Optional[str] = None, involving: Optional[str] = None) -> list[Edge]:
        """Stored edges matching every given filter (``involving``: either end), in order."""
        rel = _as_relation(relation) if relation is not None else None
        return [e for e in self._edges
                if (source is None or e.source_id == source)
                and (rel is None or e.relation == rel)
                and (target is None or e.target_id == target)
                and (involving is None or involving in (e.source_id, e.target_id))]

    def remove_edges(self, source: Optional[str] = None,
                     relation: Optional[Relation | str] = None,
                     target: Optional[str] = None) -> int:
        """Delete the stored edges matching every given filter; return how many went."""
        doomed = self.edges(source=source, relation=relation, target=target)
        ids = {id(e) for e in doomed}
        self._edges = [e for e in self._edges if id(e) not in ids]
        return len(doomed)

    # ----------------------------------------------------------------- geometry

    def relations_from_geometry(self, stamp_s: float) -> list[Edge]:
        """Recompute the stored spatial relations (in, on, near) of present nodes from their
        poses and extents; return the edges made.

        Every stored in/on/near edge is replaced, whoever made it (poses are the evidence);
        holding and other relations stay. For each present node not held by the robot
        (a held object moves with the gripper, it rests nowhere):

        - ``in``: its centre lies in the footprint of a container of larger footprint, its
          bottom is at most ``rim_margin_m`` above the rim (the container's top) and not
          below the container's bottom. The object's bottom rather than its centre is
          compared with the rim because in a shallow container such as a plate the centre
          of a fruit sits above the rim. Of several, the innermost (highest bottom) wins.
        - ``on`` (when not in): its centre lies over another's footprint (a resting object's
          centre of mass is over its support) and its bottom is within ``contact_tol_m``
          of that one's top. Of several, the highest top wins.
        - ``near``: horizontal and vertical gaps both below ``near_gap_m``, stored once per
          pair (earlier node as source), never between an object and what (transitively)
          carries it.
        """
        present = self.nodes()
        geo = {n.id: _geo(n) for n in present}
        held = {e.target_id for e in self.edges(source=ROBOT_ID, relation=Relation.HOLDING)}
        for rel in STORED_GEOMETRIC:
            self.remove_edges(relation=rel)

        made: list[Edge] = []
        parent: dict[str, str] = {}
        for a in present:
            if a.id in held:
                continue
            ga = geo[a.id]
            inside = [b for b in present
                      if b.id != a.id and b.id not in held and b.role == Role.CONTAINER
                      and self._is_in(ga, geo[b.id])]
            if inside:
                b = max(inside, key=lambda n: (geo[n.id].bottom, -geo[n.id].area))
                rel = Relation.IN
            else:
                under = [b for b in present
                         if b.id != a.id and b.id not in held and self._is_on(ga, geo[b.id])]
                if not under:
                    continue
                b = max(under, key=lambda n: geo[n.id].top)
                rel = Relation.ON
            parent[a.id] = b.id
            made.append(self.add_edge(a.id, rel, b.id, stamp_s, by=GEOMETRY_SOURCE,
                                      confidence=min(a.confidence, b.confidence)))

        def carriers(node_id: str) -> set[str]:
            seen: set[str] = set()
            while node_id in parent and parent[node_id] not in seen:
                node_id = parent[node_id]
                seen.add(node_id)
            return seen

        for i, a in enumerate(present):
            for b in present[i + 1:]:
                if b.id in carriers(a.id) or a.id in carriers(b.id):
                    continue
                if self._is_near(geo[a.id], geo[b.id]):
                    made.append(self.add_edge(a.id, Relation.NEAR, b.id, stamp_s,
                                              by=GEOMETRY_SOURCE,
                                              confidence=min(a.confidence, b.confidence)))
        log.debug("SOSG: %d geometric relations over %d nodes", len(made), len(present))
        return made

    def _is_in(self, a: _Geo, b: _Geo) -> bool:
        m = self.params.rim_margin_m
        return (a.area < b.area and point_in_convex_xy(a.centre, b.footprint)
                and a.bottom <= b.top + m and a.bottom >= b.bottom - m)

    def _is_on(self, a: _Geo, b: _Geo) -> bool:
        return (point_in_convex_xy(a.centre, b.footprint)
                and abs(a.bottom - b.top) <= self.params.contact_tol_m
                and a.centre[2] > b.centre[2])

    def _is_near(self, a: _Geo, b: _Geo) -> bool:
        vgap = max(0.0, a.bottom - b.top, b.bottom - a.top)
        g = self.params.near_gap_m
        return vgap < g and polygon_gap_m(a.footprint, b.footprint) < g

    def relation_between(self, a_id: str, b_id: str) -> list[Relation]:
        """Every relation from ``a`` to ``b``: the stored edges a -> b (and symmetric ones
        b -> a) plus, computed now from the centres, the directional relations from the
        robot's point of view in F_b (+y is the robot's left, smaller x is in front, i.e.
        nearer to it; offsets under ``direction_deadband_m`` state nothing) and ``next_to``
        (near, same level, footprints apart). In :class:`Relation` order."""
        a, b = self.get(a_id), self.get(b_id)
        out = {e.relation for e in self.edges(source=a_id, target=b_id)}
        out |= {e.relation for e in self.edges(source=b_id, target=a_id)
                if e.relation in SYMMETRIC}
        ga, gb = _geo(a), _geo(b)
        d = ga.centre - gb.centre
        db = self.params.direction_deadband_m
        if d[1] > db:
            out.add(Relation.LEFT_OF)
        elif d[1] < -db:
            out.add(Relation.RIGHT_OF)
        if d[0] < -db:
            out.add(Relation.IN_FRONT_OF)
        elif d[0] > db:
            out.add(Relation.BEHIND)
        if (self._is_near(ga, gb) and not polygons_overlap_xy(ga.footprint, gb.footprint)
                and abs(ga.bottom - gb.bottom) <= self.params.contact_tol_m):
            out.add(Relation.NEXT_TO)
        return [r for r in Relation if r in out]

    # ----------------------------------------------------------------- copies and text

    def copy(self) -> "SOSG":
        """A deep copy: changing it leaves this graph untouched (e.g. a plan's expected graph)."""
        return copy.deepcopy(self)

    def to_dict(self) -> dict:
        """Plain JSON-ready data: arrays as nested lists, enums as their values."""
        return {
            "version": SCHEMA_VERSION,
            "frame": "F_b",
            "history_limit": self.history_limit,
            "params": {f.name: getattr(self.params, f.name) for f in fields(RelationParams)},
            "next_index": dict(self._next_index),
            "nodes": [_node_to_dict(n) for n in self._nodes.values()],
            "edges": [{"source_id": e.source_id, "relation": e.relation.value,
                       "target_id": e.target_id, "stamp_s": e.stamp_s, "by": e.by,
                       "confidence": e.confidence} for e in self._edges],
        }

    @classmethod
    def from_dict(cls, data: dict) -> "SOSG":
        """The graph :meth:`to_dict` described; SOSGError on a malformed document."""
        try:
            if data.get("version") != SCHEMA_VERSION:
                raise SOSGError(f"SOSG document version {data.get('version')!r} is not "
                                f"{SCHEMA_VERSION}; re-save it with this version")
            g = cls(history_limit=data["history_limit"], params=RelationParams(**data["params"]))
            g._next_index = {str(k): int(v) for k, v in data["next_index"].items()}
            for nd in data["nodes"]:
                node = _node_from_dict(nd)
                if node.id in g._nodes:
                    raise SOSGError(f"duplicate node id {node.id!r} in SOSG document")
                g._nodes[node.id] = node
            for ed in data["edges"]:
                g._check_endpoint(ed["source_id"])
                g._check_endpoint(ed["target_id"])
                g._edges.append(Edge(**ed))
        except SOSGError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise SOSGError(f"malformed SOSG document: {exc!r}") from exc
        return g

    def to_json(self, indent: Optional[int] = None) -> str:
        """JSON text of the whole graph; :meth:`from_json` gives back an equal graph."""
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_json(cls, text: str) -> "SOSG":
        """The graph written by :meth:`to_json`."""
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise SOSGError(f"SOSG JSON does not parse: {exc}") from exc
        if not isinstance(data, dict):
            raise SOSGError("SOSG JSON must be an object as written by SOSG.to_json")
        return cls.from_dict(data)

    def summary_text(self, max_nodes: int = 30) -> str:
        """Compact text of the graph for a brain's prompt: one line per present node, then
        the stored edges among the shown nodes, then the ids of gone nodes. Positions are
        node centres in F_b (metres), sizes the box extents (cm)."""
        shown = self.nodes()[:max(0, max_nodes)]
        hidden = len(self.nodes()) - len(shown)
        lines = [f"SOSG (frame F_b: x forward, y left, z up; metres): {len(self.nodes())} "
                 f"objects, {len(self._edges)} relations"]
        lines += [node_line(n) for n in shown]
        if hidden:
            lines.append(f"... and {hidden} more objects not listed")
        ids = {n.id for n in shown} | {ROBOT_ID}
        rel = [e.text() for e in self._edges if e.source_id in ids and e.target_id in ids]
        if rel:
            lines.append("relations:")
            lines += [f"  {t}" for t in rel]
        gone = [n.id for n in self._nodes.values() if not n.present]
        if gone:
            lines.append(f"gone: {', '.join(gone)}")
        return "\n".join(lines)


def node_line(n: Node) -> str:
    """One summary line: ``orange_1: orange (manipulatable) red-orange sphere at (0.41,
    0.12, 0.03) m, 5.1x5.0x4.9 cm, grasp 5.0 cm [classic 0.93]``."""
    x, y, z = n.position_m
    ex = n.kinematic.extents_m * 100.0
    desc = " ".join(w for w in (n.physical.colour, n.physical.shape) if w and w != "unknown")
    s = f"{n.id}: {n.category} ({n.role.value})"
    if desc:
        s += f" {desc}"
    if n.physical.material and n.physical.material != "unknown":
        s += f" {n.physical.material}"
    s += f" at ({x:.2f}, {y:.2f}, {z:.2f}) m, {ex[0]:.1f}x{ex[1]:.1f}x{ex[2]:.1f} cm"
    if n.kinematic.aperture_m > 0:
        s += f", grasp {n.kinematic.aperture_m * 100.0:.1f} cm"
    if n.kinematic.articulated:
        s += ", articulated"
    if n.parts:
        s += ", parts: " + "; ".join(
            p.name + (f"={p.state}" if p.state is not None else "")
            + (f" ({p.travel_m * 100:.1f} cm)" if p.travel_m is not None else "") for p in n.parts)
    if n.semantic.context:
        s += f', "{n.semantic.context}"'
    s += f" [{n.backend or 'unknown'} {n.confidence:.2f}]"
    if n.ground_truth:
        s += " [oracle: ground truth]"
    return s


# --------------------------------------------------------------------------- JSON helpers


def _arr(a: Optional[np.ndarray]) -> Optional[list]:
    return None if a is None else np.asarray(a, dtype=float).tolist()


def _part_to_dict(p: Part) -> dict:
    return {"name": p.name, "function": p.function, "state": p.state, "pose": _arr(p.pose),
            "travel_m": p.travel_m}


def _record_to_dict(r: ObservationRecord) -> dict:
    return {"stamp_s": r.stamp_s, "pose": _arr(r.pose), "part_states": dict(r.part_states),
            "source": r.source, "confidence": r.confidence, "present": r.present}


def _semantic_to_dict(sem: Semantic) -> dict:
    out = {"category": sem.category, "role": sem.role.value, "context": sem.context}
    if sem.candidates:   # only when the label is in doubt: most nodes' JSON stays as it was
        out["candidates"] = [list(c) for c in sem.candidates]
    return out


def _node_to_dict(n: Node) -> dict:
    k, ph = n.kinematic, n.physical
    return {
        "id": n.id,
        "semantic": _semantic_to_dict(n.semantic),
        "kinematic": {"pose": _arr(k.pose), "extents_m": _arr(k.extents_m),
                      "aperture_m": k.aperture_m, "articulated": k.articulated,
                      "grasp_T": _arr(k.grasp_T)},
        "physical": {"colour": ph.colour, "rgb": _arr(ph.rgb), "shape": ph.shape,
                     "material": ph.material},
        "parts": [_part_to_dict(p) for p in n.parts],
        "confidence": n.confidence,
        "backend": n.backend,
        "ground_truth": n.ground_truth,
        "history": [_record_to_dict(r) for r in n.history],
        "last_seen_s": n.last_seen_s,
        "present": n.present,
    }


def _node_from_dict(d: dict) -> Node:
    return Node(
        id=str(d["id"]),
        semantic=Semantic(**d["semantic"]),
        kinematic=Kinematic(**d["kinematic"]),
        physical=Physical(**d["physical"]),
        parts=[Part(**p) for p in d["parts"]],
        confidence=d["confidence"],
        backend=d["backend"],
        ground_truth=d["ground_truth"],
        history=[ObservationRecord(**r) for r in d["history"]],
        last_seen_s=d["last_seen_s"],
        present=d["present"],
    )


__all__ = [
    "EXCLUSIVE_GROUPS", "GEOMETRY_SOURCE", "ROBOT_ID", "SHAPES", "STORED_GEOMETRIC",
    "SYMMETRIC", "Edge", "Kinematic", "Node", "ObservationRecord", "Part", "Physical",
    "Relation", "RelationParams", "Role", "SOSG", "SOSGError", "Semantic", "box_corners_m",
    "category_slug", "convex_hull_xy", "footprint_xy", "node_line", "normalise_category",
    "point_in_convex_xy", "polygon_area_m2", "polygon_gap_m", "polygons_overlap_xy",
    "vertical_span_m",
]
