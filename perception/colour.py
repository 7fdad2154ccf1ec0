"""Colour names for pixels and objects, in CIELAB, robust to shading.

Colours are sRGB triples in 0-255 (the wrist camera's ``uint8`` RGB); Lab is CIE 1976
L*a*b* under D65 (L in 0-100). The conversion is the standard one (IEC 61966-2-1 sRGB
transfer function, the sRGB -> XYZ matrix, the CIE f(t) with its linear toe) and is
done here with numpy so that perception needs no colour library.

The palette
-----------
A colour *name* is one of :data:`COLOUR_NAMES` (the eleven basic colour terms of Berlin
and Kay plus ``beige`` and ``azure``, which the object library uses). Each name is
defined by one or more perceptual reference swatches: the sRGB values that the
participants of the XKCD colour-naming survey (R. Munroe, 2010; ~200,000 people, CC0)
most agreed on for that name and for a few of its common modifiers ("dark blue",
"golden yellow", "tan", ...), listed in :data:`PALETTE` with the survey's own label.
They are *not* taken from the simulator's object colours; the tests check that the
rendered objects come out with the names the object library gives them.

Shading
-------
A rendered (or photographed) surface shows its albedo scaled by the light it receives:
the side of a fruit away from the light is darker than its top, a shadow darker still,
without changing the surface's chromaticity much. Comparing an observed colour with the
swatches as they are would call a shaded yellow "olive" or a shaded orange "brown". So
every swatch is also compared *relit*: its sRGB values scaled by each factor of
:data:`SHADE_FACTORS` (0.6-1.0, the range between a shadowed and a fully lit face), at a
small cost of :data:`SHADE_PENALTY` Delta-E per unit of darkening so that a colour that
matches a swatch as it is prefers that swatch over a darkened lighter one (grey stays
grey rather than "white in the shade"). The name of a colour is that of the swatch at
the smallest penalised CIE76 distance (Delta-E*ab).

Dark and achromatic colours are the weak spot of any lightness-tolerant scheme: white,
grey and black differ only in lightness, so a white surface in deep shadow can read as
grey. None of the library's objects is achromatic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "COLOUR_NAMES",
    "PALETTE",
    "SHADE_FACTORS",
    "SHADE_PENALTY",
    "Swatch",
    "chromaticity",
    "colour_name",
    "dominant_colour",
    "name_pixels",
    "srgb_to_lab",
]


@dataclass(frozen=True)
class Swatch:
    """One perceptual reference colour."""

    name: str
    """The basic colour name it stands for (one of :data:`COLOUR_NAMES`)."""
    label: str
    """The XKCD colour-survey name of the swatch."""
    rgb: tuple[int, int, int]
    """sRGB, 0-255 (the survey's hex value)."""


def _hex(value: str) -> tuple[int, int, int]:
    v = value.lstrip("#")
    return int(v[0:2], 16), int(v[2:4], 16), int(v[4:6], 16)


_SURVEY: dict[str, list[tuple[str, str]]] = {
    # name: [(XKCD survey label, hex), ...]
    "red": [("red", "#e50000"), ("tomato red", "#ec2d01"), ("scarlet", "#be0119"),
            ("dark red", "#840000")],
    "orange": [("orange", "#f97306"), ("dark orange", "#c65102"), ("pumpkin", "#e17701")],
    "yellow": [("yellow", "#ffff14"), ("golden yellow", "#fec615"), ("sunflower", "#ffc512"),
               ("dark yellow", "#d5b60a"), ("mustard", "#ceb301")],
    "green": [("green", "#15b01a"), ("dark green", "#033500"), ("forest green", "#06470c"),
              ("light green", "#96f97b"), ("grass green", "#3f9b0b")],
    "blue": [("blue", "#0343df"), ("dark blue", "#00035b"), ("royal blue", "#0504aa"),
             ("bright blue", "#0165fc"), ("cobalt", "#1e488f")],
    "azure": [("azure", "#069af3"), ("sky blue", "#75bbfd"), ("light blue", "#95d0fc")],
    "purple": [("purple", "#7e1e9c"), ("dark purple", "#35063e"), ("plum", "#580f41"),
               ("violet", "#9a0eea"), ("eggplant", "#380835"), ("grape", "#6c3461")],
    "pink": [("pink", "#ff81c0"), ("dark pink", "#cb416b"), ("hot pink", "#ff028d"),
             ("light pink", "#ffd1df")],
    "brown": [("brown", "#653700"), ("light brown", "#ad8150"), ("dark brown", "#341c02")],
    "beige": [("beige", "#e6daa6"), ("tan", "#d1b26f")],
    "white": [("white", "#ffffff")],
    "black": [("black", "#000000")],
    "grey": [("grey", "#929591"), ("dark grey", "#363737"), ("light grey", "#d8dcd6")],
}

PALETTE: tuple[Swatch, ...] = tuple(
    Swatch(name, label, _hex(h)) for name, entries in _SURVEY.items() for label, h in entries
)
"""Every reference swatch, grouped by name."""

COLOUR_NAMES: tuple[str, ...] = tuple(_SURVEY)
"""The names :func:`colour_name` can return."""

SHADE_FACTORS: tuple[float, ...] = (0.6, 0.7, 0.8, 0.9, 1.0)
"""Scale factors applied to each swatch's sRGB to model shading (dimensionless)."""

SHADE_PENALTY: float = 10.0
"""Delta-E added per unit of darkening (a swatch at factor 0.6 costs 4 Delta-E)."""

# --------------------------------------------------------------------------- sRGB -> Lab

_SRGB_TO_XYZ = np.array([
    [0.4124564, 0.3575761, 0.1804375],
    [0.2126729, 0.7151522, 0.0721750],
    [0.0193339, 0.1191920, 0.9503041],
])
_D65_WHITE = np.array([0.95047, 1.0, 1.08883])
_DELTA = 6.0 / 29.0


def _linearise(c: np.ndarray) -> np.ndarray:
    """sRGB transfer function inverse: encoded [0, 1] -> linear [0, 1]."""
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


_LINEAR_LUT = _linearise(np.arange(256) / 255.0)
"""Linear value of every 8-bit sRGB code (exact for uint8 input)."""


def srgb_to_lab(rgb) -> np.ndarray:
    """CIELAB (D65) of sRGB colours.

    ``rgb`` is (..., 3), 0-255 (uint8, or float for fractional values; floats are
    clipped to [0, 255]). Returns (..., 3) float64 ``[L*, a*, b*]``, L* in 0-100.
    """
    a = np.asarray(rgb)
    if a.shape[-1:] != (3,):
        raise ValueError(f"sRGB colours must have a last axis of length 3, got shape {a.shape}")
    if a.dtype == np.uint8:
        lin = _LINEAR_LUT[a]
    else:
        lin = _linearise(np.clip(a.astype(float), 0.0, 255.0) / 255.0)
    xyz = (lin @ (_SRGB_TO_XYZ / _D65_WHITE[:, None]).T)
    f = np.where(xyz > _DELTA ** 3, np.cbrt(xyz), xyz / (3.0 * _DELTA ** 2) + 4.0 / 29.0)
    L = 116.0 * f[..., 1] - 16.0
    A = 500.0 * (f[..., 0] - f[..., 1])
    B = 200.0 * (f[..., 1] - f[..., 2])
    return np.stack([L, A, B], axis=-1)


def chromaticity(rgb) -> np.ndarray:
    """(..., 3) float32 ``rgb / (r + g + b)``: invariant to a uniform scaling (shading).

    Black (sum 0) maps to (1/3, 1/3, 1/3). Used by segmentation to find colour edges that
    shading does not create.
    """
    a = np.asarray(rgb)
    s = a.sum(axis=-1, keepdims=True, dtype=np.float32)
    black = s <= 0
    inv = np.float32(1.0) / np.where(black, np.float32(1.0), s)
    out = a * inv
    if black.any():
        out = np.where(black, np.float32(1.0 / 3.0), out)
    return out.astype(np.float32, copy=False)


# --------------------------------------------------------------------------- naming

_SWATCH_NAME_INDEX = np.array([COLOUR_NAMES.index(s.name) for s in PALETTE])
_SWATCH_RGB = np.array([s.rgb for s in PALETTE], dtype=float)
_REF_LAB = srgb_to_lab(
    (np.asarray(SHADE_FACTORS)[:, None, None] * _SWATCH_RGB[None]).reshape(-1, 3))
_REF_NAME = np.tile(_SWATCH_NAME_INDEX, len(SHADE_FACTORS))
_REF_PENALTY = np.repeat(SHADE_PENALTY * (1.0 - np.asarray(SHADE_FACTORS)), len(PALETTE))
_REF_LAB_SQ = np.sum(_REF_LAB ** 2, axis=1)


def name_pixels(rgb_pixels) -> tuple[np.ndarray, np.ndarray]:
    """Name every colour of ``rgb_pixels`` (N, 3), 0-255.

    Returns ``(name_index (N,) int, delta_e (N,) float)``: the index into
    :data:`COLOUR_NAMES` of the best (relit, penalised) swatch and the CIE76 distance
    Delta-E*ab to that relit swatch (without the penalty).
    """
    px = np.asarray(rgb_pixels)
    if px.ndim != 2 or px.shape[1] != 3:
        raise ValueError(f"rgb_pixels must be (N, 3), got shape {px.shape}")
    lab = srgb_to_lab(px)
    # |x - r|^2 = |x|^2 - 2 x.r + |r|^2 : one (N, R) product instead of an (N, R, 3) tensor.
    d2 = np.sum(lab ** 2, axis=1)[:, None] - 2.0 * lab @ _REF_LAB.T + _REF_LAB_SQ[None]
    dist = np.sqrt(np.maximum(d2, 0.0))
    best = np.argmin(dist + _REF_PENALTY[None], axis=1)
    return _REF_NAME[best], dist[np.arange(len(best)), best]


def colour_name(rgb) -> tuple[str, float]:
    """The name of one sRGB colour (3,), 0-255, and its Delta-E*ab to the matched swatch.

    The swatch is compared relit (see the module docstring), so ``delta_e`` is the
    distance to the swatch scaled by the best shading factor.
    """
    c = np.asarray(rgb, dtype=float).reshape(1, 3)
    idx, de = name_pixels(c)
    return COLOUR_NAMES[int(idx[0])], float(de[0])


_MAX_VOTERS = 8192
"""At most this many pixels vote in :func:`dominant_colour` (an even stride over them)."""

_LUT_BITS = 5
_lut_cache: list[np.ndarray] = []


def _name_lut() -> np.ndarray:
    """(32, 32, 32) uint8 name index of every sRGB colour quantised to 5 bits per channel.

    Built once (~0.1 s) from the centre of each cell with :func:`name_pixels`; a cell is
    8 sRGB codes wide, well inside the spread of a surface's shading.
    """
    if not _lut_cache:
        n = 1 << _LUT_BITS
        step = 256 // n
        grid = (np.arange(n) * step + step // 2).astype(np.uint8)
        r, g, b = np.meshgrid(grid, grid, grid, indexing="ij")
        cells = np.stack([r.ravel(), g.ravel(), b.ravel()], axis=1)
        names = np.concatenate([name_pixels(chunk)[0] for chunk in np.array_split(cells, 16)])
        _lut_cache.append(names.astype(np.uint8).reshape(n, n, n))
    return _lut_cache[0]


def dominant_colour(rgb_pixels) -> tuple[str, np.ndarray]:
    """The colour name most of ``rgb_pixels`` (N, 3) have, and their mean sRGB (3,).

    Every pixel is named on its own (relit swatches absorb the shading of sides and
    shadows); the name with the most votes wins and ``rgb_mean`` (float, 0-255) is the
    mean of the pixels that voted for it, so a specular highlight or a dark rim does not
    bias it. Pixels are named through a table of the 5-bit-per-channel quantised sRGB
    cube (built once). Deterministic: at most 8192 pixels vote, at an even stride.
    """
    px = np.asarray(rgb_pixels)
    if px.ndim != 2 or px.shape[1] != 3 or len(px) == 0:
        raise ValueError(f"rgb_pixels must be a non-empty (N, 3) array, got shape {px.shape}")
    if len(px) > _MAX_VOTERS:
        px = px[:: -(-len(px) // _MAX_VOTERS)]
    q = np.clip(px, 0, 255).astype(np.uint8) >> (8 - _LUT_BITS)
    idx = _name_lut()[q[:, 0], q[:, 1], q[:, 2]].astype(np.intp)
    votes = np.bincount(idx, minlength=len(COLOUR_NAMES))
    win = int(np.argmax(votes))
    return COLOUR_NAMES[win], px[idx == win].astype(float).mean(axis=0)
