"""Seeded variation of the simulated world: sizes, colours, light, table and camera.

``SimConfig.variation`` picks a level (:data:`LEVELS`): ``none`` (the world exactly as
the object table and scene describe it, bit for bit), ``standard`` or ``wide`` (about
1.75x the standard ranges). A level draws, per episode:

* per object: a size factor (extents, geometry knobs in metres, mass ∝ factor³), capped
  so a graspable object stays graspable, and a colour jitter (hue and lightness in
  CIELAB LCh);
* for the scene: the key light's direction (azimuth, elevation) and intensity, the
  table's colour, and the wrist camera's exposure error and white balance error.

Every number comes from :func:`draw_variation`, from streams of its own: one per object
(seed, scene, a constant, instance id), like ``SimWorld._spread_friction``, so adding an
object does not change the others' draws, and one for the scene's light, table and
camera. Placement's own random stream is untouched (placement of course sees the
varied sizes). The draws are uniform in [-1, 1] mapped onto the level's ranges, so the
same seed at ``wide`` is the ``standard`` draw magnified.

Why these ranges (most are chosen test ranges; where there is a source it is named):

* size ±20 %: the issue's figure, a chosen test range: produce of one kind and toy
  objects of one name come in several sizes, and a size prior fitted to one object
  table must tolerate that. Capped by ``MAX_GRASP_WIDTH_M`` for graspables.
* hue ±8°, lightness ±10 %: the issue's figures, a chosen test range: a shade a person
  still calls by the same name (8° of LCh hue is well under the 30-60° between basic
  colour names) but large enough that a single reference colour fitted to our table
  misses.
* light: azimuth ±30°, elevation ±10°, intensity ±20 % (standard) of the directional
  light: a chosen test range for a lab with ceiling lights and windows (no source: how
  far real benches differ was not measured here).
* table: its colour jittered like the objects' (a different bench or cloth) and a seeded
  wood-grain / laminate texture in that colour (``sim/textures.py``; a chosen look, the
  flat table of ``none`` is no real bench).
* exposure ±0.3 EV: a chosen test range for an auto-exposure that settles a little off
  (the D435's colour imager runs auto-exposure by default; Intel publishes no error
  figure for it).
* white balance ±800 K around D65 (6504 K): a chosen test range for auto white balance
  under mixed lab light; expressed as RGB gains along the CIE daylight locus (CIE
  15:2004), see :func:`unimanip.sim.camera.white_balance_gains`.

Colour jitter is done in CIELAB LCh (``unimanip.perception.colour.srgb_to_lab`` and its
inverse ``lab_to_srgb``), not HLS: HLS hue degrees are not perceptually even (8° of HLS hue is a
large step in yellow and hardly visible in blue) and HLS lightness is not perceived
lightness, whereas L* approximates it and LCh hue is an angle in a near-uniform space
-- the same space the perception side names colours in, so the bound is stated where
it is measured. Out-of-gamut results keep L* and hue and lose chroma until they fit.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import zlib
from dataclasses import dataclass, field
from typing import Iterable, Literal, Mapping, Optional

import numpy as np

from unimanip.perception.colour import lab_to_srgb, srgb_to_lab
from unimanip.sim.camera import (D65_CCT_K, ColourResponse, Lighting,
                                 white_balance_gains)
from unimanip.sim.objects import MAX_GRASP_WIDTH_M, ObjectSpec, footprint_radius

log = logging.getLogger(__name__)

VariationLevel = Literal["none", "standard", "wide"]
VARIATION_LEVELS: tuple[str, ...] = ("none", "standard", "wide")

_OBJECT_STREAM = 0x5CA1E
"""Constant of the per-object streams (seed, scene, this, instance id)."""
_SCENE_STREAM = 0x11647
"""Constant of the scene-wide stream (light, table, camera)."""

UNSCALED_SHAPES: tuple[str, ...] = ("ring", "peg_board")
"""Shapes that mate with another object with a set clearance (a ring over a pole): scaled
independently, a smaller ring would no longer fit a larger pole, so they keep their
size (recoloured only)."""


# --------------------------------------------------------------------------- the levels


@dataclass(frozen=True)
class VariationRanges:
    """Half-ranges of one level: each draw is uniform in [-r, +r] (factors: 1 ± r)."""

    scale: float = 0.0
    """Object size factor 1 ± scale (dimensionless)."""
    hue_deg: float = 0.0
    """Object hue shift in CIELAB LCh, degrees."""
    lightness: float = 0.0
    """Object L* factor 1 ± lightness (relative)."""
    light_azimuth_deg: float = 0.0
    """Turn of the light's direction about world z, degrees."""
    light_elevation_deg: float = 0.0
    """Change of the light's elevation above the table, degrees."""
    light_intensity: float = 0.0
    """Directional light's (diffuse and specular) strength factor 1 ± this (relative)."""
    table_hue_deg: float = 0.0
    """Table colour hue shift in CIELAB LCh, degrees."""
    table_lightness: float = 0.0
    """Table L* factor 1 ± this (relative)."""
    table_texture: bool = False
    """Give the table a seeded procedural grain (``sim/textures.py``) in its varied colour."""
    exposure_ev: float = 0.0
    """Wrist camera exposure error, stops."""
    white_balance_k: float = 0.0
    """Illuminant colour temperature around D65 the camera is not balanced for, kelvin."""


LEVELS: dict[str, VariationRanges] = {
    "none": VariationRanges(),
    "standard": VariationRanges(scale=0.20, hue_deg=8.0, lightness=0.10,
                                light_azimuth_deg=30.0, light_elevation_deg=10.0,
                                light_intensity=0.20, table_hue_deg=8.0, table_lightness=0.10,
                                table_texture=True, exposure_ev=0.3, white_balance_k=800.0),
    # About 1.75x standard (the issue: "roughly 1.5-2x").
    "wide": VariationRanges(scale=0.35, hue_deg=14.0, lightness=0.18,
                            light_azimuth_deg=55.0, light_elevation_deg=18.0,
                            light_intensity=0.35, table_hue_deg=14.0, table_lightness=0.18,
                            table_texture=True, exposure_ev=0.5, white_balance_k=1400.0),
}
"""The ranges of each level (see the module docstring for why)."""

MIN_LIGHT_ELEVATION_DEG = 20.0
"""Lowest elevation the light may be turned to, degrees: a guard for ranges wider than the
levels' (the default light stands 63° high, so standard and wide stay above 45°). Grazing
light would cast shadows longer than the table; the value is chosen, not tuned."""


def ranges(level: str) -> VariationRanges:
    """The ranges of ``level``; ValueError naming the levels for anything else."""
    try:
        return LEVELS[level]
    except KeyError:
        raise ValueError(f"unknown variation level {level!r}; choose "
                         f"{', '.join(VARIATION_LEVELS)}") from None


# --------------------------------------------------------------------------- the draw


@dataclass(frozen=True)
class ObjectDraw:
    """One object's draw (before any cap)."""

    scale: float
    """Size factor as drawn (dimensionless)."""
    hue_shift_deg: float
    lightness_factor: float


@dataclass(frozen=True)
class VariationDraw:
    """Everything one episode varies (simulator side; the agent never sees it)."""

    level: str
    seed: int
    scene: str
    objects: Mapping[str, ObjectDraw] = field(default_factory=dict)
    """Per instance id."""
    light_azimuth_shift_deg: float = 0.0
    light_elevation_shift_deg: float = 0.0
    light_intensity_factor: float = 1.0
    table_hue_shift_deg: float = 0.0
    table_lightness_factor: float = 1.0
    table_texture: bool = False
    """Whether the table gets a procedural texture (its grain drawn from a stream of its own)."""
    exposure_ev: float = 0.0
    illuminant_k: float = D65_CCT_K
    """Colour temperature of the light the wrist camera is not balanced for, kelvin."""

    @property
    def is_none(self) -> bool:
        return self.level == "none"

    def lighting(self, base: Lighting = Lighting()) -> Lighting:
        """``base`` with its direction turned and its directional strength scaled."""
        if self.is_none or (self.light_azimuth_shift_deg == 0.0 and self.light_intensity_factor
                            == 1.0 and self.light_elevation_shift_deg == 0.0):
            return base   # exactly: the trigonometry below would round the direction
        d = np.asarray(base.direction_world, dtype=float)
        norm = float(np.linalg.norm(d))
        azimuth = math.atan2(d[1], d[0]) + math.radians(self.light_azimuth_shift_deg)
        elevation = math.asin(d[2] / norm) + math.radians(self.light_elevation_shift_deg)
        elevation = min(max(elevation, math.radians(MIN_LIGHT_ELEVATION_DEG)), math.radians(89.0))
        direction = (norm * math.cos(elevation) * math.cos(azimuth),
                     norm * math.cos(elevation) * math.sin(azimuth), norm * math.sin(elevation))
        f = self.light_intensity_factor
        return dataclasses.replace(base, direction_world=tuple(float(v) for v in direction),
                                   diffuse=base.diffuse * f, specular=base.specular * f)

    def camera_response(self) -> ColourResponse:
        """The wrist camera's exposure and white balance under this draw."""
        if self.is_none:
            return ColourResponse()
        return ColourResponse(exposure_ev=self.exposure_ev,
                              white_balance_gains=white_balance_gains(self.illuminant_k))

    def table_rgba(self, rgba) -> tuple[float, float, float, float]:
        return jitter_rgba(rgba, self.table_hue_shift_deg, self.table_lightness_factor)

    def scene_log(self, base: Lighting = Lighting()) -> dict:
        """The scene-wide part of the draw, for ``SimWorld.perturbation_log``."""
        light = self.lighting(base)
        response = self.camera_response()
        return {
            "light": {"azimuth_shift_deg": round(self.light_azimuth_shift_deg, 4),
                      "elevation_shift_deg": round(self.light_elevation_shift_deg, 4),
                      "intensity_factor": round(self.light_intensity_factor, 6),
                      "direction_world": [round(v, 6) for v in light.direction_world],
                      "diffuse": round(light.diffuse, 6), "specular": round(light.specular, 6)},
            "exposure_ev": round(self.exposure_ev, 6),
            "white_balance": {"illuminant_k": round(self.illuminant_k, 2),
                              "balanced_for_k": D65_CCT_K,
                              "gains_rgb": [round(g, 6) for g in response.white_balance_gains]},
        }


def _stream(seed: int, scene: str, *extra: int) -> np.random.Generator:
    return np.random.default_rng([int(seed), zlib.crc32(scene.encode()), *extra])


def draw_variation(level: str, seed: int, scene_name: str,
                   instance_ids: Iterable[str]) -> VariationDraw:
    """The episode's variation at ``level`` (see :data:`LEVELS`), from the episode seed.

    Each object's draw comes from its own stream (seed, scene, a constant, its instance
    id); the light, table and camera from one more. Three (objects) or seven (scene)
    uniform numbers in [-1, 1] are always drawn, whatever the level, and scaled by its
    ranges: ``none`` is all identities.
    """
    r = ranges(level)
    objects = {}
    for iid in instance_ids:
        u = _stream(seed, scene_name, _OBJECT_STREAM, zlib.crc32(iid.encode())).uniform(-1, 1, 3)
        objects[iid] = ObjectDraw(scale=1.0 + r.scale * float(u[0]),
                                  hue_shift_deg=r.hue_deg * float(u[1]),
                                  lightness_factor=1.0 + r.lightness * float(u[2]))
    u = _stream(seed, scene_name, _SCENE_STREAM).uniform(-1, 1, 7)
    return VariationDraw(
        level=level, seed=int(seed), scene=scene_name, objects=objects,
        light_azimuth_shift_deg=r.light_azimuth_deg * float(u[0]),
        light_elevation_shift_deg=r.light_elevation_deg * float(u[1]),
        light_intensity_factor=1.0 + r.light_intensity * float(u[2]),
        table_hue_shift_deg=r.table_hue_deg * float(u[3]),
        table_lightness_factor=1.0 + r.table_lightness * float(u[4]),
        table_texture=r.table_texture,
        exposure_ev=r.exposure_ev * float(u[5]),
        illuminant_k=D65_CCT_K + r.white_balance_k * float(u[6]))


# --------------------------------------------------------------------------- colour

def _in_gamut(rgb255: np.ndarray, tol: float = 1e-6) -> bool:
    return bool(np.all(rgb255 >= -tol) and np.all(rgb255 <= 255.0 + tol))


def jitter_rgba(rgba, hue_shift_deg: float, lightness_factor: float
                ) -> tuple[float, float, float, float]:
    """``rgba`` (components in [0, 1]) with its LCh hue turned by ``hue_shift_deg`` and
    its L* multiplied by ``lightness_factor`` (L* kept in [0, 100]); alpha unchanged.

    Chroma is kept unless the result leaves the sRGB gamut; then it is reduced (L* and
    hue kept) until the colour fits, so the stated hue and lightness bounds hold exactly.
    """
    rgba = tuple(float(c) for c in rgba)
    if hue_shift_deg == 0.0 and lightness_factor == 1.0:
        return rgba
    L, a, b = srgb_to_lab(np.asarray(rgba[:3]) * 255.0)
    chroma, hue = math.hypot(a, b), math.atan2(b, a) + math.radians(hue_shift_deg)
    L = min(max(L * lightness_factor, 0.0), 100.0)

    def rgb_at(c: float) -> np.ndarray:
        return lab_to_srgb([L, c * math.cos(hue), c * math.sin(hue)])

    rgb = rgb_at(chroma)
    if not _in_gamut(rgb):
        lo, hi = 0.0, chroma   # chroma 0 (a grey of that L*) is always in gamut
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if _in_gamut(rgb_at(mid)) else (lo, mid)
        rgb = rgb_at(lo)
    out = np.clip(rgb / 255.0, 0.0, 1.0)
    return (float(out[0]), float(out[1]), float(out[2]), rgba[3])


# --------------------------------------------------------------------------- sizes


def max_scale(spec: ObjectSpec) -> float:
    """Largest size factor that keeps ``spec`` as graspable as the library made it:
    its grasp width may grow to ``MAX_GRASP_WIDTH_M`` (what the gripper closes on) and
    no further; inf for objects that are not grasped whole."""
    if spec.is_graspable and spec.grasp_width_m:
        return MAX_GRASP_WIDTH_M / spec.grasp_width_m
    return math.inf


def _metres(value: Optional[float], scale: float) -> Optional[float]:
    return None if value is None else float(value) * scale


def varied_spec(spec: ObjectSpec, scale: float = 1.0,
                rgba: Optional[tuple[float, float, float, float]] = None,
                accent_rgba: Optional[tuple[float, float, float, float]] = None) -> ObjectSpec:
    """``spec`` scaled by ``scale`` about its origin and recoloured.

    Scales the extents, every geometry knob in metres (wall and floor thickness, floor
    radius, bend, pole radius and offset; ``travel_m`` too), the grasp width, and the
    mass by ``scale**3`` (same density); re-derives the footprint radius, floor height
    and interior from the scaled geometry. Friction coefficients and lever arms stay
    (material properties). Fixtures are never scaled (their joints and URDF): a scale
    other than 1 for one is a ValueError, as is one that breaks the shape generator's
    rules. The geometry caches key on the whole spec, so the scaled object gets its own.
    """
    if scale <= 0 or not math.isfinite(scale):
        raise ValueError(f"scale must be positive and finite, got {scale}")
    if spec.is_fixture and scale != 1.0:
        raise ValueError(f"{spec.name!r} is a fixture; fixtures are not scaled")
    changes: dict = {}
    if rgba is not None:
        changes["rgba"] = tuple(float(c) for c in rgba)
    if accent_rgba is not None:
        changes["accent_rgba"] = tuple(float(c) for c in accent_rgba)
    if scale != 1.0:
        g = spec.geometry
        geometry = dataclasses.replace(
            g, bend_m=g.bend_m * scale, floor_thickness_m=g.floor_thickness_m * scale,
            wall_thickness_m=g.wall_thickness_m * scale,
            floor_radius_m=_metres(g.floor_radius_m, scale), travel_m=g.travel_m * scale,
            pole_radius_m=g.pole_radius_m * scale, pole_offset_m=g.pole_offset_m * scale)
        changes.update(extents_m=tuple(float(e) * scale for e in spec.extents_m),
                       mass_kg=spec.mass_kg * scale ** 3, geometry=geometry,
                       grasp_width_m=_metres(spec.grasp_width_m, scale))
    if not changes:
        return spec
    out = dataclasses.replace(spec, **changes)
    if scale != 1.0:
        geom = out.body_geometry()   # raises ValueError when the generator refuses it
        derived: dict = {"footprint_radius_m": footprint_radius(geom)}
        if out.is_container:
            derived.update(floor_top_m=geom.floor_top_m,
                           interior_half_extents_m=geom.interior_half_xy_m,
                           interior_round=geom.interior_round)
        out = dataclasses.replace(out, **derived)
    return out


@dataclass(frozen=True)
class AppliedObject:
    """What the variation did to one object."""

    spec: ObjectSpec
    scale: float
    """The factor applied (after caps)."""
    capped_by: str = ""
    """Why it differs from the drawn factor: ``grasp_width``, ``fixture``, ``mating_shape``,
    ``fill``, ``geometry``, ``placement`` (empty: as drawn)."""

    def log(self, base: ObjectSpec, drawn: ObjectDraw) -> dict:
        return {"object": base.name, "scale_drawn": round(drawn.scale, 6),
                "scale": round(self.scale, 6), "capped_by": self.capped_by,
                "hue_shift_deg": round(drawn.hue_shift_deg, 4),
                "lightness_factor": round(drawn.lightness_factor, 6),
                "rgba": [round(c, 6) for c in self.spec.rgba],
                "base_rgba": [round(c, 6) for c in base.rgba],
                "extents_m": [round(e, 6) for e in self.spec.extents_m],
                "mass_kg": round(self.spec.mass_kg, 6)}


def apply_object_draw(spec: ObjectSpec, draw: ObjectDraw, fits=None,
                      allow_scale: bool = True) -> AppliedObject:
    """``spec`` under its draw: recoloured always; scaled by the drawn factor unless it
    is a fixture or a mating shape, capped to :func:`max_scale` for graspables, and kept
    at 1 when the scaled geometry is refused or ``fits(scaled_spec)`` (e.g. a vessel's
    fill still fits) says False. ``allow_scale=False`` recolours only."""
    rgba = jitter_rgba(spec.rgba, draw.hue_shift_deg, draw.lightness_factor)
    accent = None if spec.accent_rgba is None else \
        jitter_rgba(spec.accent_rgba, draw.hue_shift_deg, draw.lightness_factor)
    scale, why = draw.scale, ""
    if not allow_scale:
        scale, why = 1.0, "placement"
    elif spec.is_fixture:
        scale, why = 1.0, "fixture"
    elif spec.shape in UNSCALED_SHAPES:
        scale, why = 1.0, "mating_shape"
    elif scale > max_scale(spec):
        scale, why = max_scale(spec), "grasp_width"
    recoloured = varied_spec(spec, 1.0, rgba, accent)
    if scale == 1.0:
        return AppliedObject(recoloured, 1.0, why if draw.scale != 1.0 else "")
    try:
        out = varied_spec(spec, scale, rgba, accent)
    except ValueError as exc:
        log.info("variation: %s not scaled x%.3f: %s", spec.name, scale, exc)
        return AppliedObject(recoloured, 1.0, "geometry")
    if fits is not None and not fits(out):
        return AppliedObject(recoloured, 1.0, "fill")
    return AppliedObject(out, scale, why)


def table_texture_available() -> bool:
    """Whether ``unimanip.sim.textures`` offers ``table_texture`` and ``apply_texture``."""
    try:
        from unimanip.sim import textures  # noqa: F401  (written by another change)
    except ImportError:
        return False
    return hasattr(textures, "table_texture") and hasattr(textures, "apply_texture")
