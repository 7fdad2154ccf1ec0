"""The simulator's object library: a validated YAML table of objects and a spawner.

Objects are data: ``sim/data/objects.yaml`` lists every object the paper's tables name
(fruit and vegetables, cubes, plates, bowls, a basket) with its size, mass, friction,
colour and semantic attributes. :func:`load_object_library` validates the table with
pydantic and turns each entry into a frozen :class:`ObjectSpec`; :func:`spawn_object`
builds the pybullet body from the shape generators in :mod:`unimanip.sim.shapes`.

Units are SI throughout (metres, kilograms, radians). Frames:

* An object's *local frame* has z up and, for elongated things, x along the long axis
  as it rests on the table. ``extents_m`` are the full sizes along those axes in the
  resting pose (for round containers x and y are the circumscribed rim diameter).
* The pybullet *body frame origin* (what ``getBasePositionAndOrientation`` reports,
  since the inertial frame is left at the origin) is

  - for graspable objects (role ``manipulatable`` or ``both``, i.e. fruit and cubes):
    the **geometric centre**, the centre of the resting bounding box, so a simulator
    pose is the object's centre and the lowest point is ``height_m / 2`` below it;
  - for pure containers (plates, bowls, the basket): the **base**, the centre of the
    bottom of the floor, so the lowest point is at the origin.

  :attr:`ObjectSpec.origin_height_m` gives that offset, and :meth:`ObjectSpec.base_z`,
  :meth:`ObjectSpec.top_z` and :meth:`ObjectSpec.floor_z` convert a world origin height
  into the world heights of the lowest point, the top and the support surface.

For heights of a body that is not upright (a banana leaning in a bowl), use
:meth:`ObjectSpec.world_aabb` / :func:`object_top_z` with the body's pose: they are
exact, whereas pybullet's ``getAABB`` boxes the rotated local bounds plus margins and
reads up to ~1 cm low.

Friction values are the object's own; pybullet combines them with the other body's
(lateral: product; rolling and spinning: ``r_a * f_b + r_b * f_a``), so the effective
values depend on the table's and the gripper pads' friction.
"""

from __future__ import annotations

import functools
import hashlib
import json
import logging
import math
import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from scipy.spatial import ConvexHull, HalfspaceIntersection
from scipy.spatial.transform import Rotation

from unimanip.errors import SceneError
from unimanip.sim.shapes import (
    CONTAINER_SHAPES,
    FIXTURE_SHAPES,
    BodyGeometry,
    FixtureGeometry,
    ShapeParams,
    build_fixture,
    build_geometry,
)

log = logging.getLogger(__name__)

DEFAULT_LIBRARY_PATH = Path(__file__).resolve().parent / "data" / "objects.yaml"
"""The packaged object table (the paper's Tables I-IV)."""
EXTENSION_LIBRARY_PATH = Path(__file__).resolve().parent / "data" / "objects_long_horizon.yaml"
"""The long-horizon suite's objects (Table VI): same schema; the materials and templates
of the packaged table apply."""

_HULL_MARGIN_M = 0.001
"""pybullet's collision margin for convex hulls (getDynamicsInfo reports it)."""

_MAX_ARRAY_SHAPES = 16
"""pybullet's createCollisionShapeArray silently keeps only the first 16 children."""

MAX_GRASP_WIDTH_M = 0.055
"""Widest object the 60 mm two-finger gripper may be asked to grasp (5 mm clearance)."""

Role = Literal["manipulatable", "container", "both", "fixture"]
Surface = Literal["matte", "transparent", "reflective"]
"""How a surface looks to an active-stereo depth camera: ``matte`` reads true;
``transparent`` (clear plastic) lets it see what is behind; ``reflective`` (metal,
glaze) returns holes and outliers. Used by the depth_noise_burst fault."""
Shape = Literal["sphere", "ellipsoid", "elongated", "box", "plate", "bowl", "basket",
                "bottle", "ring", "peg_board", "frame", "zone", "cabinet", "button"]

# Which geometry knobs make sense for which shape class (anything else is a typo).
_LOFT_KNOBS = {"squareness", "tip_ratio", "star_points", "star_depth"}
_GEOMETRY_KNOBS: dict[str, set[str]] = {
    "sphere": set(),
    "ellipsoid": _LOFT_KNOBS,
    "elongated": _LOFT_KNOBS | {"bend_m"},
    "box": set(),
    "plate": {"floor_thickness_m", "wall_thickness_m", "floor_radius_m", "segments"},
    "bowl": {"floor_thickness_m", "wall_thickness_m", "floor_radius_m", "segments"},
    "basket": {"floor_thickness_m", "wall_thickness_m"},
    "bottle": {"floor_thickness_m", "wall_thickness_m", "segments"},
    "ring": {"wall_thickness_m", "segments"},
    "peg_board": {"floor_thickness_m", "pole_radius_m", "pole_offset_m"},
    "frame": {"wall_thickness_m"},
    "zone": set(),
    "cabinet": {"wall_thickness_m", "travel_m"},
    "button": {"travel_m"},
}
_NAME_RE = re.compile(r"^[a-z][a-z0-9_]*$")


# --------------------------------------------------------------------------- the spec


@dataclass(frozen=True)
class ObjectSpec:
    """One object of the library, as the scene loader, judges and oracle see it.

    Sizes in metres, mass in kilograms; see the module docstring for the frames.
    Container-only fields (``interior_*``, ``floor_top_m``) are also set for a cube,
    which is both graspable and a support ("blue cube on green cube").
    """

    name: str
    """Library key, e.g. ``"orange"``, ``"yellow_plate"``, ``"blue_cube"``."""
    category: str
    """What it is, e.g. ``"orange"``, ``"plate"``, ``"cube"``."""
    colour: str
    """Colour name a person would use, e.g. ``"yellow"``."""
    rgba: tuple[float, float, float, float]
    """Visual colour, components in [0, 1]."""
    shape: Shape
    """Shape class: sphere, ellipsoid, elongated, box, plate, bowl, basket, bottle (an
    open tube with a floor), ring, peg_board (a plate with a pole), or a fixture's
    (cabinet, button)."""
    material: str
    """organic, plastic, ceramic, wicker, wood (or a material the YAML adds)."""
    surface: Surface
    """How the depth camera sees it (see :data:`Surface`)."""
    role: Role
    """``manipulatable`` (can be picked), ``container`` (things go in/on it), ``both``, or
    ``fixture`` (an articulated body with a fixed base: cabinet, button)."""
    extents_m: tuple[float, float, float]
    """Full size along local x, y, z when resting, metres."""
    mass_kg: float
    lateral_friction: float
    rolling_friction: float
    """Rolling-resistance lever arm, metres (pybullet's rollingFriction)."""
    spinning_friction: float
    """Torsional friction lever arm about the contact normal, metres."""
    restitution: float
    linear_damping: float
    angular_damping: float
    grasp_width_m: float | None
    """Width across the narrowest horizontal axis (what the fingers close on), metres;
    None for objects that are not grasped (containers)."""
    aliases: tuple[str, ...]
    """Other words for it, e.g. ``("dish",)`` for a plate."""
    geometry: ShapeParams
    """Shape-specific knobs (see :class:`unimanip.sim.shapes.ShapeParams`)."""
    floor_top_m: float | None = None
    """Height of the support surface (container floor top, cube top) above the object's
    lowest point, metres; None for objects nothing is put into or onto."""
    interior_half_extents_m: tuple[float, float] | None = None
    """Half-size (x, y) of the interior footprint in the local frame, metres: for round
    containers both are the interior radius at the rim."""
    interior_round: bool = False
    """True when the interior footprint is a disc (plates, bowls)."""
    accent_rgba: tuple[float, float, float, float] | None = None
    """Fixtures: colour of the other parts (the cabinet's handle, the button's housing)."""
    footprint_radius_m: float = 0.0
    """Radius of a vertical cylinder about the origin that holds the whole body (collision
    and visual), metres -- valid at any yaw, for collision-free placement. Computed from
    the generated geometry at load time."""
    notes: str = ""

    # ---- derived sizes

    @property
    def is_graspable(self) -> bool:
        return self.role in ("manipulatable", "both")

    @property
    def is_fixture(self) -> bool:
        """True for articulated fixtures (fixed base, one prismatic joint)."""
        return self.role == "fixture"

    def fixture(self) -> FixtureGeometry:
        """The links of a fixture (cabinet, button); ValueError for other objects."""
        if not self.is_fixture:
            raise ValueError(f"object {self.name!r} is not a fixture")
        return _fixture_geometry(self)

    @property
    def is_container(self) -> bool:
        """True for objects other things are put in or on (containers and cubes)."""
        return self.role in ("container", "both")

    @property
    def height_m(self) -> float:
        """Height when resting, metres."""
        return self.extents_m[2]

    @property
    def origin_height_m(self) -> float:
        """Height of the body-frame origin above the lowest point when resting, metres:
        ``height_m / 2`` for graspables (origin at the centre), 0 for containers."""
        return self.height_m / 2 if self.is_graspable else 0.0

    @property
    def interior_radius_m(self) -> float | None:
        """Interior radius at the rim of a round container, metres; None otherwise."""
        if self.interior_half_extents_m is None or not self.interior_round:
            return None
        return self.interior_half_extents_m[0]

    # ---- frame conversions (upright object, world z up)

    def base_z(self, origin_z: float) -> float:
        """World height of the lowest point given the world height of the origin."""
        return origin_z - self.origin_height_m

    def top_z(self, origin_z: float) -> float:
        """World height of the top given the world height of the origin."""
        return self.base_z(origin_z) + self.height_m

    def floor_z(self, origin_z: float) -> float | None:
        """World height of the support surface (floor top / cube top), or None."""
        if self.floor_top_m is None:
            return None
        return self.base_z(origin_z) + self.floor_top_m

    def contains_xy(self, local_xy, margin_m: float = 0.0) -> bool:
        """Whether a point (x, y) in the object's local frame lies over the interior.

        ``margin_m`` > 0 shrinks the interior (a stricter test); < 0 grows it. Objects
        without an interior contain nothing.
        """
        if self.interior_half_extents_m is None:
            return False
        x, y = float(local_xy[0]), float(local_xy[1])
        hx, hy = self.interior_half_extents_m
        if self.interior_round:
            return math.hypot(x, y) <= hx - margin_m
        return abs(x) <= hx - margin_m and abs(y) <= hy - margin_m

    def matches(self, word: str) -> bool:
        """Whether a noun (``"plate"``, ``"dish"``, ``"yellow_plate"``) names this object."""
        w = word.strip().lower().replace(" ", "_")
        return w in (self.name, self.category) or w in (
            a.lower().replace(" ", "_") for a in self.aliases)

    def world_aabb(self, world_T_body: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tight world bounds (lo, hi) of the body at pose ``world_T_body`` (4x4), metres.

        Computed from the generated geometry, so ``lo[2]`` is the true lowest point at
        any orientation; pybullet's ``getAABB`` boxes the rotated local bounds and, for
        a tilted banana, reads ~1 cm low.
        """
        return self.body_geometry().collision_aabb(world_T_body)

    def body_geometry(self) -> BodyGeometry:
        """Collision and visual geometry in the body frame (origin per the convention)."""
        return _body_geometry(self)


@functools.lru_cache(maxsize=64)
def _fixture_geometry(spec: ObjectSpec) -> FixtureGeometry:
    return build_fixture(spec.shape, spec.extents_m, spec.geometry)


@functools.lru_cache(maxsize=256)
def _body_geometry(spec: ObjectSpec) -> BodyGeometry:
    geom = build_geometry(spec.shape, spec.extents_m, spec.geometry)
    if spec.shape in CONTAINER_SHAPES or spec.shape in FIXTURE_SHAPES:
        # Built with the base at z = 0; containers keep it there.
        return geom
    if not spec.is_graspable:  # a pure container that is a box: origin at the base
        return geom.translated((0.0, 0.0, spec.height_m / 2))
    return geom


# --------------------------------------------------------------------------- the schema


class _Material(BaseModel):
    """Friction defaults of a material (an entry may override any of them)."""

    model_config = ConfigDict(extra="forbid")
    lateral_friction: float = Field(gt=0, le=3)
    rolling_friction: float = Field(ge=0, le=0.05)
    spinning_friction: float = Field(ge=0, le=0.05)
    restitution: float = Field(default=0.0, ge=0, le=1)


class _Geometry(BaseModel):
    model_config = ConfigDict(extra="forbid")
    squareness: float = Field(default=2.0, ge=1.5, le=12)
    tip_ratio: float = Field(default=1.0, gt=0, le=1)
    star_points: int = Field(default=0, ge=0, le=12)
    star_depth: float = Field(default=0.0, ge=0, lt=0.6)
    bend_m: float = Field(default=0.0, ge=0, le=0.1)
    floor_thickness_m: float = Field(default=0.006, gt=0, le=0.03)
    wall_thickness_m: float = Field(default=0.005, gt=0, le=0.03)
    floor_radius_m: float | None = Field(default=None, gt=0)
    segments: int = Field(default=24, ge=8, le=64)
    travel_m: float = Field(default=0.0, ge=0, le=0.3)
    pole_radius_m: float = Field(default=0.01, gt=0, le=0.05)
    pole_offset_m: float = Field(default=0.0, ge=-0.5, le=0.5)


class _Entry(BaseModel):
    """One object entry after template and material defaults are merged in."""

    model_config = ConfigDict(extra="forbid")
    category: str = Field(min_length=1)
    colour: str = Field(min_length=1)
    rgba: tuple[float, float, float, float]
    shape: Shape
    material: str
    surface: Surface = "matte"
    role: Role
    extents_m: tuple[float, float, float]
    mass_kg: float = Field(gt=0, le=5)
    lateral_friction: float = Field(gt=0, le=3)
    rolling_friction: float = Field(ge=0, le=0.05)
    spinning_friction: float = Field(ge=0, le=0.05)
    restitution: float = Field(default=0.0, ge=0, le=1)
    linear_damping: float = Field(default=0.04, ge=0, le=1)
    angular_damping: float = Field(default=0.04, ge=0, le=1)
    grasp_width_m: float | None = Field(default=None, gt=0)
    accent_rgba: tuple[float, float, float, float] | None = None
    aliases: tuple[str, ...] = ()
    geometry: _Geometry = Field(default_factory=_Geometry)
    notes: str = ""

    @model_validator(mode="after")
    def _consistent(self) -> _Entry:
        # Messages start with the field's name: the loader reports it as the field.
        if any(not 0 <= c <= 1 for c in self.rgba):
            raise ValueError(f"rgba: components must be in [0, 1], got {list(self.rgba)}")
        x, y, z = self.extents_m
        if min(self.extents_m) <= 0 or max(self.extents_m) > 1.0:
            raise ValueError(f"extents_m: sizes must be in (0, 1] m, got {list(self.extents_m)}")
        if self.geometry.star_points in (1, 2):
            raise ValueError("geometry: star_points must be 0 (round) or at least 3")
        given = self.geometry.model_fields_set
        wrong = sorted(given - _GEOMETRY_KNOBS[self.shape])
        if wrong:
            allowed = ", ".join(sorted(_GEOMETRY_KNOBS[self.shape])) or "none"
            raise ValueError(f"geometry: {', '.join(wrong)} does not apply to shape "
                             f"{self.shape!r} (allowed: {allowed})")
        if self.shape == "sphere" and (max(x, y, z) - min(x, y, z)) > 0.01 * max(x, y, z):
            raise ValueError("extents_m: a sphere needs equal x, y, z "
                             f"(got {list(self.extents_m)}); use shape 'ellipsoid'")
        if self.shape == "zone" and z > 0.01:
            raise ValueError(f"extents_m: a zone is a flat area on the table, at most 0.01 m "
                             f"high (got {z})")
        if self.shape in ("plate", "bowl") and abs(x - y) > 1e-6:
            raise ValueError(f"extents_m: a round {self.shape} needs x == y (the diameter)")
        if self.shape == "elongated" and x < max(y, z):
            raise ValueError("extents_m: an elongated object lies along its local x, so x "
                             f"must be its longest size (got {list(self.extents_m)})")
        bend = self.geometry.bend_m
        if bend > 0 and abs(y - (z + bend)) > 0.003:
            raise ValueError(f"extents_m: a bent body's y ({y}) must be its thickness z "
                             f"({z}) plus geometry.bend_m ({bend})")
        graspable = self.role in ("manipulatable", "both")
        if (self.role == "fixture") != (self.shape in FIXTURE_SHAPES):
            raise ValueError(f"role: shapes {', '.join(FIXTURE_SHAPES)} and only they are "
                             f"fixtures (got role {self.role!r}, shape {self.shape!r})")
        if self.accent_rgba is not None and any(not 0 <= c <= 1 for c in self.accent_rgba):
            raise ValueError("accent_rgba: components must be in [0, 1]")
        if self.role == "fixture":
            if self.grasp_width_m is not None:
                raise ValueError("grasp_width_m: a fixture is not grasped whole")
            if self.geometry.travel_m <= 0:
                raise ValueError("geometry: a fixture needs travel_m > 0")
        elif graspable:
            if self.shape in CONTAINER_SHAPES:
                raise ValueError(f"role: a {self.shape} is a container, not graspable")
            narrow = z if bend > 0 else min(x, y)
            width = self.grasp_width_m if self.grasp_width_m is not None else narrow
            if width > narrow + 1e-9:
                raise ValueError(f"grasp_width_m: {width} is wider than the object's "
                                 f"narrowest horizontal size {narrow}")
            if width > MAX_GRASP_WIDTH_M:
                field = "grasp_width_m" if self.grasp_width_m is not None else "extents_m"
                raise ValueError(
                    f"{field}: grasp width {width:.3f} m exceeds {MAX_GRASP_WIDTH_M} m, the "
                    "widest the 60 mm gripper can close on; use a smaller (toy) size")
            self.grasp_width_m = width
        else:
            if self.grasp_width_m is not None:
                raise ValueError("grasp_width_m: only graspable objects have one; "
                                 f"role is {self.role!r}")
            if self.shape not in CONTAINER_SHAPES + ("box",):
                raise ValueError(f"role: a {self.shape} cannot be a container "
                                 f"(use one of {', '.join(CONTAINER_SHAPES)} or box)")
        return self


class _Library(BaseModel):
    model_config = ConfigDict(extra="forbid")
    version: int = 1
    materials: dict[str, dict[str, Any]]
    templates: dict[str, dict[str, Any]] = Field(default_factory=dict)
    objects: dict[str, dict[str, Any]]


# --------------------------------------------------------------------------- loading


def _format_errors(where: str, err: ValidationError,
                   model: type[BaseModel] | None = None) -> list[str]:
    """One line per pydantic error: '<where>, field '<field>': <what> (got <input>)'."""
    lines = []
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"])
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden" and model is not None:
            known = model.model_fields if len(e["loc"]) == 1 else (
                _Geometry.model_fields if e["loc"][0] == "geometry" else {})
            names = (["template"] if model is _Entry and len(e["loc"]) == 1 else []) + list(known)
            msg = f"unknown field (known: {', '.join(names)})"
        if not loc and ":" in msg:  # model-level check: the message names the field
            loc, msg = (s.strip() for s in msg.split(":", 1))
        got = ""
        if e["type"] not in ("missing", "value_error") and not isinstance(e.get("input"), dict):
            got = f" (got {e.get('input')!r})"
        lines.append(f"{where}, field {loc!r}: {msg}{got}" if loc else f"{where}: {msg}{got}")
    return lines


def _merge(base: dict, over: dict) -> dict:
    """Shallow merge with one level of nesting for 'geometry' (entry keys win)."""
    out = dict(base)
    for k, v in over.items():
        if k == "geometry" and isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = {**out[k], **v}
        else:
            out[k] = v
    return out


def _spec_from_entry(name: str, entry: _Entry) -> ObjectSpec:
    g = entry.geometry
    params = ShapeParams(**g.model_dump())
    spec = ObjectSpec(
        name=name, category=entry.category, colour=entry.colour,
        rgba=tuple(float(c) for c in entry.rgba), shape=entry.shape,
        material=entry.material, surface=entry.surface, role=entry.role,
        extents_m=tuple(float(e) for e in entry.extents_m), mass_kg=entry.mass_kg,
        lateral_friction=entry.lateral_friction, rolling_friction=entry.rolling_friction,
        spinning_friction=entry.spinning_friction, restitution=entry.restitution,
        linear_damping=entry.linear_damping, angular_damping=entry.angular_damping,
        grasp_width_m=entry.grasp_width_m, aliases=tuple(entry.aliases),
        geometry=params, notes=entry.notes.strip(),
        accent_rgba=None if entry.accent_rgba is None else tuple(float(c) for c in entry.accent_rgba))
    geom = _body_geometry(spec)  # may raise ValueError
    derived: dict[str, Any] = {"footprint_radius_m": footprint_radius(geom)}
    if spec.is_container:
        derived.update(floor_top_m=geom.floor_top_m,
                       interior_half_extents_m=geom.interior_half_xy_m,
                       interior_round=geom.interior_round)
    return ObjectSpec(**{**spec.__dict__, **derived})


def footprint_radius(geom: BodyGeometry) -> float:
    """Largest horizontal distance from the origin to any collision or visual point, m."""
    r = float(np.max(np.hypot(geom.visual.vertices[:, 0], geom.visual.vertices[:, 1])))
    for part in geom.collision:
        if part.kind == "convex_mesh":
            assert part.vertices is not None
            pts = part.vertices + np.asarray(part.position)
            r = max(r, float(np.max(np.hypot(pts[:, 0], pts[:, 1]))))
        elif part.kind == "box":
            assert part.half_extents is not None
            R = Rotation.from_quat(part.quat_xyzw).as_matrix()
            signs = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)])
            pts = (signs * part.half_extents) @ R.T + part.position
            r = max(r, float(np.max(np.hypot(pts[:, 0], pts[:, 1]))))
        else:  # capsule / cylinder: the axis end points plus the radius bound it
            assert part.radius is not None and part.length is not None
            axis = Rotation.from_quat(part.quat_xyzw).as_matrix()[:, 2]
            for sgn in (-1.0, 1.0):
                end = np.asarray(part.position) + sgn * axis * part.length / 2
                r = max(r, float(math.hypot(end[0], end[1])) + part.radius)
    return r


def parse_object_library(data: Any, source: str = "<data>") -> dict[str, ObjectSpec]:
    """Validate an already-parsed YAML document; see :func:`load_object_library`."""
    if not isinstance(data, dict):
        raise SceneError(f"object library {source}: expected a mapping with 'materials' and "
                         f"'objects', got {type(data).__name__}")
    try:
        lib = _Library.model_validate(data)
    except ValidationError as e:
        lines = _format_errors(f"object library {source}", e, _Library)
        raise SceneError("\n".join(lines)) from None
    materials: dict[str, _Material] = {}
    broken_materials: set[str] = set()  # already reported; entries using them are skipped
    problems: list[str] = []
    for mname, mdata in lib.materials.items():
        try:
            materials[mname] = _Material.model_validate(mdata)
        except ValidationError as e:
            broken_materials.add(mname)
            problems += _format_errors(f"object library {source}: material {mname!r}", e,
                                       _Material)
    specs: dict[str, ObjectSpec] = {}
    for name, raw in lib.objects.items():
        where = f"object library {source}: entry {name!r}"
        if not _NAME_RE.match(str(name)):
            problems.append(f"{where}: the name must be lower_snake_case (a-z, 0-9, _)")
            continue
        if not isinstance(raw, dict):
            problems.append(f"{where}: expected a mapping of fields, got {raw!r}")
            continue
        fields = dict(raw)
        tname = fields.pop("template", None)
        if tname is not None:
            if tname not in lib.templates:
                problems.append(f"{where}, field 'template': unknown template {tname!r} "
                                f"(known: {', '.join(sorted(lib.templates)) or 'none'})")
                continue
            fields = _merge(lib.templates[tname], fields)
        mat = fields.get("material")
        if mat is None:
            problems.append(f"{where}, field 'material': Field required")
            continue
        if mat in broken_materials:
            continue
        if mat not in materials:
            problems.append(f"{where}, field 'material': unknown material {mat!r} "
                            f"(known: {', '.join(sorted(materials))})")
            continue
        fields = {**materials[mat].model_dump(), **fields}
        try:
            entry = _Entry.model_validate(fields)
            specs[name] = _spec_from_entry(name, entry)
        except ValidationError as e:
            problems += _format_errors(where, e, _Entry)
        except ValueError as e:  # the shape generator refused the geometry
            problems.append(f"{where}, field 'geometry': {e}")
    if problems:
        raise SceneError("\n".join(problems))
    if not specs:
        raise SceneError(f"object library {source}: 'objects' is empty")
    return specs


@functools.lru_cache(maxsize=1)
def _default_library() -> dict[str, ObjectSpec]:
    return _load(DEFAULT_LIBRARY_PATH)


@functools.lru_cache(maxsize=1)
def _extended_library() -> dict[str, ObjectSpec]:
    base_data = _read_yaml(DEFAULT_LIBRARY_PATH)
    ext = _read_yaml(EXTENSION_LIBRARY_PATH)
    if not isinstance(ext, dict) or not isinstance(base_data, dict):
        raise SceneError(f"object library {EXTENSION_LIBRARY_PATH}: expected a mapping")
    merged = {"version": ext.get("version", 1),
              "materials": {**base_data.get("materials", {}), **ext.get("materials", {})},
              "templates": {**base_data.get("templates", {}), **ext.get("templates", {})},
              "objects": ext.get("objects") or {}}
    extra = parse_object_library(merged, str(EXTENSION_LIBRARY_PATH))
    base = _default_library()
    clash = sorted(set(extra) & set(base))
    if clash:
        raise SceneError(f"object library {EXTENSION_LIBRARY_PATH}: {', '.join(clash)} "
                         f"already in {DEFAULT_LIBRARY_PATH.name}")
    return {**base, **extra}


LIBRARY_ENV = "UNIMANIP_OBJECT_LIBRARY"
"""Environment variable: object-library files (a path list, ``os.pathsep``-separated)
added to the built-in library for every run."""


@functools.lru_cache(maxsize=1)
def _builtin_vocabulary() -> tuple[dict[str, Any], dict[str, Any]]:
    """(materials, templates) of the packaged tables, which user libraries may use."""
    materials: dict[str, Any] = {}
    templates: dict[str, Any] = {}
    for path in (DEFAULT_LIBRARY_PATH, EXTENSION_LIBRARY_PATH):
        data = _read_yaml(path)
        materials.update(data.get("materials") or {})
        templates.update(data.get("templates") or {})
    return materials, templates


def parse_user_library(data: Any, source: str, known: dict[str, ObjectSpec],
                       extra_materials: dict[str, Any] | None = None,
                       extra_templates: dict[str, Any] | None = None) -> dict[str, ObjectSpec]:
    """A user's object library (a file or a scene's ``define:``) on top of ``known``.

    Same format and validation as ``sim/data/objects.yaml``, except that ``materials``
    and ``templates`` are optional: the packaged ones (and ``extra_*``, e.g. those of
    the library files a scene also names) apply, and the file's own override them. A
    name that is already in ``known`` is an error naming both (a built-in object is
    never shadowed, and two libraries do not silently disagree).
    """
    if not isinstance(data, dict):
        raise SceneError(f"object library {source}: expected a mapping with 'objects', got "
                         f"{type(data).__name__}")
    wrong = sorted(set(data) - {"version", "materials", "templates", "objects"})
    if wrong:
        raise SceneError(f"object library {source}: unknown field {wrong[0]!r} (known: "
                         "version, materials, templates, objects)")
    materials, templates = _builtin_vocabulary()
    merged = {"version": data.get("version", 1),
              "materials": {**materials, **(extra_materials or {}), **(data.get("materials") or {})},
              "templates": {**templates, **(extra_templates or {}), **(data.get("templates") or {})},
              "objects": data.get("objects") or {}}
    if not isinstance(merged["objects"], dict):
        raise SceneError(f"object library {source}, field 'objects': expected a mapping of "
                         f"name -> entry, got {type(merged['objects']).__name__}")
    builtin = _extended_library()
    clash = [n for n in merged["objects"] if n in known]
    if clash:
        name = clash[0]
        where = "a built-in object" if name in builtin else "an object defined in another library"
        raise SceneError(f"object library {source}: entry {name!r} shadows {where} of the same "
                         "name; give it a name of its own (e.g. prefixed with your suite)")
    return parse_object_library(merged, source)


def env_library_paths() -> tuple[Path, ...]:
    """The library files :data:`LIBRARY_ENV` names (empty entries skipped)."""
    raw = os.environ.get(LIBRARY_ENV, "")
    return tuple(Path(p).expanduser() for p in raw.split(os.pathsep) if p.strip())


def _file_key(path: Path) -> tuple[str, float]:
    try:
        return str(path.resolve()), path.stat().st_mtime
    except OSError:
        return str(path), -1.0


def library_for(files: tuple[Path, ...] = (), define: dict[str, Any] | None = None,
                source: str = "scene") -> dict[str, ObjectSpec]:
    """The table a scene draws from: built-in + ``$UNIMANIP_OBJECT_LIBRARY`` files +
    ``files`` (a scene's ``object_library:``) + ``define`` (a scene's inline entries).

    Raises SceneError naming the file (or the scene's ``define``), the entry and the
    field. Cached by the files' paths and modification times and the definitions.
    """
    paths = tuple(env_library_paths()) + tuple(Path(f) for f in files)
    key = tuple(_file_key(p) for p in paths)
    text = json.dumps(define or {}, sort_keys=True, default=str)
    return dict(_library_for(key, text, source))


@functools.lru_cache(maxsize=64)
def _library_for(key: tuple[tuple[str, float], ...], define_json: str,
                 source: str) -> dict[str, ObjectSpec]:
    lib = dict(_extended_library())
    env = set(str(p.resolve()) for p in env_library_paths())
    materials: dict[str, Any] = {}
    templates: dict[str, Any] = {}
    for path_text, _ in key:
        path = Path(path_text)
        label = f"{path} (from ${LIBRARY_ENV})" if path_text in env else str(path)
        if not path.exists():
            raise SceneError(f"object library {label}: no such file")
        data = _read_yaml(path)
        lib.update(parse_user_library(data, label, lib, materials, templates))
        if isinstance(data, dict):
            materials.update(data.get("materials") or {})
            templates.update(data.get("templates") or {})
    define = json.loads(define_json)
    if define:
        lib.update(parse_user_library({"objects": define}, f"{source}, define:", lib,
                                      materials, templates))
    return lib


def _read_yaml(path: Path) -> Any:
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise SceneError(f"object library {path}: cannot read it ({e.strerror})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise SceneError(f"object library {path}: not valid YAML: {e}") from None


def _load(path: Path) -> dict[str, ObjectSpec]:
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise SceneError(f"object library {path}: cannot read it ({e.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise SceneError(f"object library {path}: not valid YAML: {e}") from None
    return parse_object_library(data, str(path))


def load_object_library(path: Path | None = None, *,
                        extensions: bool = False) -> dict[str, ObjectSpec]:
    """The object table as ``{name: ObjectSpec}``.

    ``path=None`` reads the packaged ``sim/data/objects.yaml`` once and caches it;
    with ``extensions=True`` also the long-horizon suite's objects
    (``sim/data/objects_long_horizon.yaml``: fixtures, bins, breads, ...), which is
    the table scenes and :class:`~unimanip.sim.world.SimWorld` draw from.
    Raises :class:`~unimanip.errors.SceneError` naming the entry and field when the
    file is malformed (missing field, bad value, unknown shape or material, a graspable
    object too wide for the gripper, ...); every problem is listed, one per line.
    """
    if path is None or Path(path).resolve() == DEFAULT_LIBRARY_PATH:
        return dict(_extended_library() if extensions else _default_library())
    return _load(Path(path))


def get_object(name: str, library: dict[str, ObjectSpec] | None = None) -> ObjectSpec:
    """The spec called ``name``; SceneError listing the known names if there is none."""
    lib = load_object_library(extensions=True) if library is None else library
    try:
        return lib[name]
    except KeyError:
        raise SceneError(f"unknown object {name!r}; known objects: "
                         f"{', '.join(sorted(lib))}") from None


def object_top_z(spec: ObjectSpec, world_T_body: np.ndarray) -> float:
    """World height of the highest point of ``spec`` posed at ``world_T_body`` (4x4), m.

    Exact at any orientation (from the generated geometry). For an upright body this
    equals ``spec.top_z(world_T_body[2, 3])``.
    """
    return float(spec.world_aabb(world_T_body)[1][2])


# --------------------------------------------------------------------------- spawning


def _inertia_diagonal(spec: ObjectSpec) -> tuple[float, float, float]:
    """Principal moments about the origin axes, kg m^2.

    Solid ellipsoid for round things, solid box otherwise (containers too: their mass
    is mostly in the floor and rim, so a box of the same size is the right order and
    keeps them from spinning up when something lands on the rim). Bullet's own guess
    for convex hulls and compounds is the bounding-box one for every shape.
    """
    x, y, z = spec.extents_m
    m = spec.mass_kg
    k = 1 / 20 if spec.shape in ("sphere", "ellipsoid", "elongated") else 1 / 12
    return (k * m * (y * y + z * z), k * m * (x * x + z * z), k * m * (x * x + y * y))


def _inset_convex(vertices: np.ndarray, margin_m: float) -> np.ndarray:
    """Corners of a convex polytope with every face moved inwards by ``margin_m``."""
    hull = ConvexHull(vertices)
    halfspaces = hull.equations.copy()  # rows (n, d) with n . x + d <= 0 inside
    halfspaces[:, -1] += margin_m
    inside = vertices.mean(axis=0)
    return HalfspaceIntersection(halfspaces, inside).intersections


def _obj_text(pieces: list[np.ndarray]) -> str:
    """A Wavefront OBJ with one object (its convex hull's triangles) per piece."""
    lines, base = ["# unimanip convex pieces: one object per convex hull"], 1
    for i, verts in enumerate(pieces):
        hull = ConvexHull(verts)
        lines.append(f"o piece{i}")
        lines += [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in verts]
        lines += [f"f {a + base} {b + base} {c + base}" for a, b, c in hull.simplices]
        base += len(verts)
    return "\n".join(lines) + "\n"


def _pieces_file(text: str, suffix: str = ".obj") -> Path:
    """Write (once) an OBJ text to a per-user cache folder, named by its content.

    Content-addressed names keep concurrent processes and pybullet's own file cache
    from ever seeing a stale or half-written file.
    """
    user = os.getuid() if hasattr(os, "getuid") else "user"
    folder = Path(tempfile.gettempdir()) / f"unimanip-shapes-{user}"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{hashlib.sha1(text.encode()).hexdigest()[:20]}{suffix}"
    if not path.exists():
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    return path


@functools.lru_cache(maxsize=256)
def _collision_input(spec: ObjectSpec) -> tuple[str, Any]:
    """What pybullet needs to build the spec's collision shape, computed once per spec.

    ``("vertices", list)`` for one convex hull, ``("obj", text)`` for many convex
    pieces, ``("array", kwargs)`` for up to 16 primitives. Bullet inflates convex hulls
    by its collision margin, so hull vertices are inset by that much first: the contact
    surface is then the generated (visual) surface, and a spawned body neither floats
    nor drops by a millimetre. Boxes, cylinders and capsules keep their exact size in
    Bullet and need no correction.
    """
    import pybullet as p

    parts = spec.body_geometry().collision
    kinds = {"box": p.GEOM_BOX, "cylinder": p.GEOM_CYLINDER, "capsule": p.GEOM_CAPSULE}
    if all(pt.kind == "convex_mesh" for pt in parts):
        inset = []
        for pt in parts:
            assert pt.vertices is not None
            v = np.asarray(pt.vertices, dtype=float)
            if pt.normals is not None:  # smooth loft: move along the vertex normals
                v = v - _HULL_MARGIN_M * np.asarray(pt.normals)
            else:  # faceted piece: move every face plane
                v = _inset_convex(v, _HULL_MARGIN_M)
            R = Rotation.from_quat(pt.quat_xyzw).as_matrix()
            inset.append(v @ R.T + np.asarray(pt.position))
        if len(inset) == 1:
            return "vertices", inset[0].tolist()
        # Shape arrays take no vertex lists (and at most 16 children); an OBJ with one
        # object per piece becomes a compound of convex hulls, any number of them.
        return "obj", _obj_text(inset)
    if all(pt.kind in kinds for pt in parts) and len(parts) <= _MAX_ARRAY_SHAPES:
        return "array", dict(
            shapeTypes=[kinds[pt.kind] for pt in parts],
            halfExtents=[list(pt.half_extents or (0.0, 0.0, 0.0)) for pt in parts],
            radii=[pt.radius or 0.0 for pt in parts],
            lengths=[pt.length or 0.0 for pt in parts],
            collisionFramePositions=[list(pt.position) for pt in parts],
            collisionFrameOrientations=[list(pt.quat_xyzw) for pt in parts])
    raise SceneError(f"object {spec.name!r}: a compound collision shape is either all "
                     f"convex pieces or at most {_MAX_ARRAY_SHAPES} boxes/cylinders/"
                     f"capsules; got {[pt.kind for pt in parts]}")


def _collision_shape(client: int, spec: ObjectSpec) -> int:
    """A new pybullet collision shape for ``spec`` in ``client``."""
    import pybullet as p

    kind, data = _collision_input(spec)
    if kind == "vertices":
        return p.createCollisionShape(p.GEOM_MESH, vertices=data, physicsClientId=client)
    if kind == "obj":
        return p.createCollisionShape(p.GEOM_MESH, fileName=str(_pieces_file(data)),
                                      physicsClientId=client)
    return p.createCollisionShapeArray(**data, physicsClientId=client)


def spawn_object(client: int, spec: ObjectSpec, xy: tuple[float, float], yaw: float = 0.0,
                 z_base: float = 0.0) -> int:
    """Create ``spec`` as a pybullet body resting on a surface at height ``z_base``.

    The body's lowest point is placed at ``z_base`` (world metres), its local x axis at
    ``yaw`` radians about world z, its origin over world ``xy``. The origin is the
    object's geometric centre for graspables and the base (bottom centre of the floor)
    for containers, so the origin height is ``z_base + spec.origin_height_m``. Sets
    mass, inertia, friction, restitution, damping and colour; returns the body id.

    The centre of mass is the origin (pybullet then reports the origin as the base
    pose): the centre for graspables, the floor for containers -- lower than a real
    container's, which only makes it steadier when something lands on the rim.
    Tapered fruit are generated in their stable resting tilt, so nothing rolls or
    drops when the simulation starts.
    """
    import pybullet as p

    if spec.is_fixture:
        return _spawn_fixture(client, spec, xy, yaw, z_base)
    from unimanip.sim import textures  # imports this module's types: import late

    col = _collision_shape(client, spec)
    # The visual mesh, with procedural surface detail (a tomato's calyx, a strawberry's
    # seeds) where the kind has any: then UV-mapped and white, the colour in the texture.
    vis = textures.create_visual_shape(client, spec)
    if col < 0 or vis < 0:
        raise SceneError(f"pybullet refused the shapes of object {spec.name!r}")
    origin = (float(xy[0]), float(xy[1]), float(z_base) + spec.origin_height_m)
    body = p.createMultiBody(
        baseMass=spec.mass_kg, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
        basePosition=origin, baseOrientation=p.getQuaternionFromEuler((0.0, 0.0, yaw)),
        physicsClientId=client)
    textures.texture_body(client, body, spec)
    p.changeDynamics(
        body, -1, lateralFriction=spec.lateral_friction,
        rollingFriction=spec.rolling_friction, spinningFriction=spec.spinning_friction,
        restitution=spec.restitution, linearDamping=spec.linear_damping,
        angularDamping=spec.angular_damping, localInertiaDiagonal=_inertia_diagonal(spec),
        physicsClientId=client)
    log.debug("spawned %s as body %d at %s yaw %.3f", spec.name, body, origin, yaw)
    return body


# --------------------------------------------------------------------------- fills

FILL_GAP_M = 0.001
"""Clearance between neighbouring drops, and between drops and the walls, when a fill
is spawned, metres: nothing starts in contact, so nothing is pushed apart."""


def fill_positions(count: int, radius_m: float, vessel: ObjectSpec) -> np.ndarray:
    """Centres (count x 3) of a vessel's drops as spawned, in its body frame, metres.

    Layers from the floor up: a ring of drops as close to the wall as fits, plus one
    in the middle when there is room; every other layer turned by half a step so a
    drop rests in the dip between two below it. Raises ValueError when the drops do
    not fit below the rim.
    """
    geom = vessel.body_geometry()
    if geom.floor_top_m is None or geom.interior_half_xy_m is None or "rim_z_m" not in geom.notes:
        raise ValueError(f"{vessel.name!r} is not an open vessel (no floor, interior and rim)")
    step = 2 * radius_m + FILL_GAP_M
    ring_r = geom.interior_half_xy_m[0] - radius_m - FILL_GAP_M
    if ring_r < 0:
        raise ValueError(f"drops of radius {radius_m} m do not fit in {vessel.name!r}")
    # Drops on the ring: chord between neighbours >= step.
    on_ring = int(math.pi / math.asin(min(1.0, step / (2 * ring_r)))) if ring_r > step / 2 else 1
    if on_ring < 2:
        on_ring, ring_r = 1, 0.0
    middle = ring_r >= step
    per_layer = on_ring + int(middle)
    bottom = -vessel.height_m / 2 if vessel.is_graspable else 0.0
    z0 = bottom + geom.floor_top_m + radius_m + FILL_GAP_M
    out = []
    for k in range(count):
        layer, slot = divmod(k, per_layer)
        z = z0 + layer * step
        if slot == on_ring:
            out.append((0.0, 0.0, z))
            continue
        a = 2 * math.pi * (slot + 0.5 * (layer % 2)) / on_ring
        out.append((ring_r * math.cos(a), ring_r * math.sin(a), z))
    pts = np.asarray(out, dtype=float)
    if pts[:, 2].max() + radius_m > geom.notes["rim_z_m"] - radius_m:
        raise ValueError(f"{count} drops of radius {radius_m} m stand higher than the rim of "
                         f"{vessel.name!r} less one drop ({per_layer} per layer); use fewer or smaller")
    return pts


def spawn_fill(client: int, fill, vessel: ObjectSpec, world_T_vessel: np.ndarray) -> list[int]:
    """Create a vessel's drops (``fill``: a :class:`unimanip.sim.scene.Fill`) inside it.

    ``world_T_vessel`` is the vessel's (4, 4) world pose; returns the drops' body ids.
    The drops share one collision and one visual sphere; they roll freely (no rolling
    or spinning friction) and do not bounce.
    """
    import pybullet as p

    centres = fill_positions(fill.count, fill.radius_m, vessel)
    world = centres @ np.asarray(world_T_vessel)[:3, :3].T + np.asarray(world_T_vessel)[:3, 3]
    col = p.createCollisionShape(p.GEOM_SPHERE, radius=fill.radius_m, physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_SPHERE, radius=fill.radius_m, rgbaColor=list(fill.rgba),
                              physicsClientId=client)
    bodies = []
    for c in world:
        body = p.createMultiBody(fill.mass_kg, col, vis, basePosition=c.tolist(),
                                 physicsClientId=client)
        p.changeDynamics(body, -1, lateralFriction=fill.lateral_friction, rollingFriction=0.0,
                         spinningFriction=0.0, restitution=0.0, linearDamping=0.1,
                         angularDamping=0.1, physicsClientId=client)
        bodies.append(body)
    log.debug("filled %s with %d drops", vessel.name, len(bodies))
    return bodies


# --------------------------------------------------------------------------- fixtures

FIXTURE_FRICTION_FORCE_N = 3.0
"""Coulomb friction of a drawer's slide: a velocity motor at zero speed with this force, N."""
BUTTON_SPRING_FORCE_N = 4.0
"""Largest force of the button's return spring (a weak position motor towards 0), N."""
BUTTON_SPRING_GAIN = 0.3


def _urdf_geometry(part) -> str:
    if part.kind == "box":
        return '<box size="%.5f %.5f %.5f"/>' % tuple(2 * h for h in part.half_extents)
    if part.kind == "cylinder":
        return f'<cylinder radius="{part.radius:.5f}" length="{part.length:.5f}"/>'
    raise ValueError(f"fixture parts are boxes or cylinders, got {part.kind}")


def _urdf_link(name: str, parts, mass: float, rgba, accent) -> str:
    elems = []
    for fp in parts:
        pt = fp.part
        rpy = Rotation.from_quat(pt.quat_xyzw).as_euler("xyz")
        origin = '<origin xyz="%.5f %.5f %.5f" rpy="%.5f %.5f %.5f"/>' % (*pt.position, *rpy)
        colour = "accent" if fp.accent else "main"
        g = _urdf_geometry(pt)
        elems.append(f"<visual>{origin}<geometry>{g}</geometry><material name=\"{colour}\"/></visual>")
        elems.append(f"<collision>{origin}<geometry>{g}</geometry></collision>")
    inertia = max(mass * 1e-3, 1e-6)
    return (f'<link name="{name}"><inertial><origin xyz="0 0 0"/><mass value="{mass:.4f}"/>'
            f'<inertia ixx="{inertia:.3e}" iyy="{inertia:.3e}" izz="{inertia:.3e}" ixy="0" ixz="0" iyz="0"/>'
            f'</inertial>{"".join(elems)}</link>')


def fixture_urdf(spec: ObjectSpec) -> str:
    """URDF text of a fixture (pybullet loads it with a fixed base)."""
    fx = spec.fixture()
    main = " ".join(f"{c:.4f}" for c in spec.rgba)
    acc = " ".join(f"{c:.4f}" for c in (spec.accent_rgba or spec.rgba))
    out = [f'<?xml version="1.0"?><robot name="{spec.name}">',
           f'<material name="main"><color rgba="{main}"/></material>',
           f'<material name="accent"><color rgba="{acc}"/></material>',
           _urdf_link("base", fx.base_parts, 1.0, spec.rgba, spec.accent_rgba)]
    for ln in fx.links:
        out.append(_urdf_link(ln.name, ln.parts, ln.mass_kg, spec.rgba, spec.accent_rgba))
        limit = ""
        if ln.joint == "prismatic":
            limit = ('<axis xyz="%.4f %.4f %.4f"/>' % ln.axis
                     + f'<limit lower="{ln.limits[0]:.5f}" upper="{ln.limits[1]:.5f}" '
                       'effort="200" velocity="1.0"/>')
        out.append(f'<joint name="{ln.name}_joint" type="{ln.joint}"><parent link="{ln.parent}"/>'
                   f'<child link="{ln.name}"/><origin xyz="%.5f %.5f %.5f"/>{limit}</joint>'
                   % ln.origin)
    out.append("</robot>")
    return "\n".join(out) + "\n"


def fixture_links(client: int, body: int) -> dict[str, int]:
    """Link index of each named link of a spawned fixture (``base`` is -1)."""
    import pybullet as p

    links = {"base": -1}
    for j in range(p.getNumJoints(body, physicsClientId=client)):
        info = p.getJointInfo(body, j, physicsClientId=client)
        links[info[12].decode()] = j
    return links


def _spawn_fixture(client: int, spec: ObjectSpec, xy, yaw: float, z_base: float) -> int:
    import pybullet as p

    path = _pieces_file(fixture_urdf(spec), suffix=".urdf")
    body = p.loadURDF(str(path), basePosition=(float(xy[0]), float(xy[1]), float(z_base)),
                      baseOrientation=p.getQuaternionFromEuler((0.0, 0.0, yaw)),
                      useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE,
                      physicsClientId=client)
    if body < 0:
        raise SceneError(f"pybullet refused the fixture {spec.name!r}")
    fx = spec.fixture()
    links = fixture_links(client, body)
    for link in links.values():
        p.changeDynamics(body, link, lateralFriction=spec.lateral_friction,
                         spinningFriction=spec.spinning_friction,
                         rollingFriction=spec.rolling_friction, restitution=spec.restitution,
                         physicsClientId=client)
    set_fixture_drive(client, body, links[fx.joint_link], spec)
    log.debug("spawned fixture %s as body %d at %s yaw %.3f", spec.name, body, xy, yaw)
    return body


def set_fixture_drive(client: int, body: int, joint: int, spec: ObjectSpec) -> None:
    """The passive drive of the moving joint: slide friction (drawer) or a spring (button)."""
    import pybullet as p

    if spec.shape == "button":
        p.setJointMotorControl2(body, joint, p.POSITION_CONTROL, targetPosition=0.0,
                                force=BUTTON_SPRING_FORCE_N, positionGain=BUTTON_SPRING_GAIN,
                                velocityGain=1.0, physicsClientId=client)
    else:
        p.setJointMotorControl2(body, joint, p.VELOCITY_CONTROL, targetVelocity=0.0,
                                force=FIXTURE_FRICTION_FORCE_N, physicsClientId=client)
