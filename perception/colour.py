"""Colour names for pixels and objects, calibrated on the XKCD colour survey, in CIELAB.

Colours are sRGB triples in 0-255 (the wrist camera's ``uint8`` RGB); Lab is CIE 1976
L*a*b* under D65 (L in 0-100). The conversion is the standard one (IEC 61966-2-1 sRGB
transfer function, the sRGB -> XYZ matrix, the CIE f(t) with its linear toe) and is
done here with numpy so that perception needs no colour library.

The names
---------
A colour *name* -- what a node can carry -- is one of :data:`COLOUR_NAMES`: the eleven
basic colour terms of Berlin and Kay (1969), ``azure`` and ``beige`` (which the object
library uses), and ``cyan`` and ``magenta``, the two hue names between them that the
XKCD survey's respondents use most (its head words "teal", "turquoise", "aqua", "cyan":
31 labels of rgb.txt; "magenta", "fuchsia": 9). ``olive``, ``mauve``, ``maroon`` and
other words without a name of their own take the name the survey's swatch for the word
gets (:func:`word_name`: olive -> green). A colour *word* -- what a command or
a survey label may say -- maps to a name through :data:`COLOUR_WORDS` ("teal" -> cyan,
"violet" / "lavender" / "lilac" -> purple, "tan" / "khaki" -> beige, "silver" / "gray"
-> grey, "navy" -> blue); the words are the name itself and the survey's own frequent
head words that are kinds of it (counts of rgb.txt in :data:`COLOUR_WORDS`' comments).

The calibration
---------------
Every name is defined by the survey's swatches (:data:`PALETTE`): each label of the
XKCD survey's rgb.txt (949 colours, :mod:`unimanip.perception.colour_names`, CC0) whose
head -- its longest final run of words that is a colour word -- names it: "dull teal",
"greyish teal" and "teal" are cyan swatches, "dusty lavender" and "faded purple" purple
ones, "muted blue" a blue one, "pinkish grey" a grey one. Labels without a colour-word
head ("grapefruit", "denim", "mauve", "blue/green") are left out: the survey does not
say which name they belong to. The palettes of the benchmarks (CLIPort, Code as
Policies, VIMA, CALVIN) are never used to choose swatches: they are a held-out check
(:mod:`unimanip.sim.palette_check`).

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
grey rather than "white in the shade"). The name of a colour is decided by the
:data:`NEIGHBOURS` (15) survey swatches at the smallest penalised CIE76 distance
(Delta-E*ab), voting with inverse-square distance weights: the survey's 664 named
swatches are dense enough that CIE76's known non-uniformity matters little at these
distances (CIEDE2000 named the survey's own swatches no better in leave-one-out: 79-81 %
against 81-82.6 %), and several voters keep one odd label ("coral pink" beside "light
red") from deciding alone.

The survey makes lightness part of some names (a dark orange is its "orangish brown", a
dark light-blue its "blue"), so a lone shaded pixel may take a neighbouring name.
:func:`dominant_colour` names an object by the vote of its pixels, leaving out those
darker than the shading range (:data:`LIT_FRACTION`), so the lit faces decide.

Near names
----------
:func:`name_similarity` says how near two names are, from the survey's own geometry:
the CIEDE2000 distance between the names' *focal* swatches (the survey's colour for the
bare name: "cyan" #00ffff, "purple" #7e1e9c), relit as above, turned into a similarity
``exp(-ln 2 (d / D)^2)`` whose half-way distance ``D`` (:data:`SIMILARITY_HALF_DE`) is
the survey's extent of a name: the distance from a name's focal swatch within which
90 % of the swatches respondents gave that name lie. A name whose focal colour lies
within that extent of another's is half-similar to it or more. Names at least
:data:`NEAR_COLOUR_SIMILARITY` (0.5, that distance) similar are *near names*
(:func:`near_names`: magenta -> pink, purple; blue -> azure, purple; white -> grey,
beige; cyan has none, its focal #00ffff being far from every other): a command's
"magenta" accepts an object named pink when no magenta one is seen.

Dark and achromatic colours are the weak spot of any lightness-tolerant scheme: white,
grey and black differ only in lightness, so a white surface in deep shadow can read as
grey (and white and grey are near names for that reason).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Optional

import numpy as np

from unimanip.perception.colour_names import XKCD_SURVEY

__all__ = [
    "COLOUR_NAMES",
    "COLOUR_WORDS",
    "FOCAL",
    "LIT_FRACTION",
    "NEAR_COLOUR_SIMILARITY",
    "NEIGHBOURS",
    "VOTE_SOFTENING_DE",
    "PALETTE",
    "SHADE_FACTORS",
    "SRGB_TO_XYZ",
    "XYZ_TO_SRGB",
    "lab_to_srgb",
    "srgb_decode",
    "srgb_encode",
    "SHADE_PENALTY",
    "SIMILARITY_HALF_DE",
    "SPREAD_QUANTILE",
    "Swatch",
    "cell_names",
    "chromaticity",
    "colour_name",
    "colour_votes",
    "delta_e_2000",
    "dominant_colour",
    "name_pixels",
    "name_similarity",
    "near_names",
    "srgb_to_lab",
    "swatch_name",
    "word_name",
]


@dataclass(frozen=True)
class Swatch:
    """One perceptual reference colour."""

    name: str
    """The colour name it stands for (one of :data:`COLOUR_NAMES`)."""
    label: str
    """The XKCD colour-survey label of the swatch."""
    rgb: tuple[int, int, int]
    """sRGB, 0-255 (the survey's hex value)."""


_NAME_WORDS: dict[str, tuple[str, ...]] = {
    # name: the words that name it. Counts: labels of the survey's rgb.txt with that head.
    "red": ("red", "crimson", "scarlet"),                  # red 36
    "orange": ("orange",),                                 # orange 25
    "yellow": ("yellow", "gold"),                          # yellow 39, gold 4
    "green": ("green", "lime"),                            # green 171, lime 8
    "cyan": ("cyan", "teal", "turquoise", "aqua"),         # 6, 12, 7, 6
    # Light blue, a basic term of its own in some languages (Russian goluboy): the
    # survey's "azure", "light blue" (one of its most frequent names) and the English
    # names of light blues ("sky", "pale", "baby", "powder" blue).
    "azure": ("azure", "light blue", "sky blue", "pale blue", "baby blue", "powder blue"),
    "blue": ("blue", "navy"),                              # blue 111, navy 3
    "purple": ("purple", "violet", "lavender", "lilac"),   # 48, 8, 7, 6
    "magenta": ("magenta", "fuchsia"),                     # 7, 2
    "pink": ("pink", "rose"),                              # pink 53, rose 8
    "brown": ("brown", "chocolate"),                       # brown 45, chocolate 2
    "beige": ("beige", "tan", "khaki", "cream"),           # 4, 7, 3, 2
    "white": ("white",),                                   # white 2
    "grey": ("grey", "gray", "silver"),                    # grey 26, silver 1
    "black": ("black",),                                   # black 2
}

COLOUR_NAMES: tuple[str, ...] = tuple(_NAME_WORDS)
"""The names :func:`colour_name` can return."""

COLOUR_WORDS: dict[str, str] = {w: n for n, words in _NAME_WORDS.items() for w in words}
"""Colour word -> the name it is a kind of (see the module docstring)."""

_MAX_WORDS = max(len(w.split()) for w in COLOUR_WORDS)


def swatch_name(label: str) -> Optional[str]:
    """The colour name a survey label belongs to by its head, or None.

    The head is the longest final run of the label's words that is a colour word:
    "pale sky blue" -> azure ("sky blue"), "dusty teal" -> cyan, "blue/green" -> None.
    """
    words = label.lower().split()
    for k in range(min(_MAX_WORDS, len(words)), 0, -1):
        name = COLOUR_WORDS.get(" ".join(words[-k:]))
        if name is not None:
            return name
    return None


PALETTE: tuple[Swatch, ...] = tuple(
    Swatch(n, label, rgb) for n in COLOUR_NAMES
    for label, rgb in XKCD_SURVEY if swatch_name(label) == n
)
"""Every reference swatch, grouped by name."""

_SURVEY_RGB: dict[str, tuple[int, int, int]] = dict(XKCD_SURVEY)

FOCAL: dict[str, tuple[int, int, int]] = {n: _SURVEY_RGB[n] for n in COLOUR_NAMES}
"""The survey's colour for each bare name (sRGB 0-255): what near names are measured from."""

SHADE_FACTORS: tuple[float, ...] = (0.6, 0.7, 0.8, 0.9, 1.0)
"""Scale factors applied to each swatch's sRGB to model shading (dimensionless)."""

SHADE_PENALTY: float = 10.0
"""Delta-E added per unit of darkening (a swatch at factor 0.6 costs 4 Delta-E)."""

NEAR_COLOUR_SIMILARITY: float = 0.5
"""Names at least this similar are near names: focal colours within
:data:`SIMILARITY_HALF_DE` of each other (see the module docstring)."""

# --------------------------------------------------------------------------- sRGB -> Lab

_SRGB_TO_XYZ = np.array([
    [0.4124564, 0.3575761, 0.1804375],
    [0.2126729, 0.7151522, 0.0721750],
    [0.0193339, 0.1191920, 0.9503041],
])
_D65_WHITE = np.array([0.95047, 1.0, 1.08883])
_DELTA = 6.0 / 29.0


XYZ_TO_SRGB = np.linalg.inv(_SRGB_TO_XYZ)
"""CIE XYZ (D65, Y = 1) -> linear sRGB."""
SRGB_TO_XYZ = _SRGB_TO_XYZ
"""Linear sRGB -> CIE XYZ (D65, Y = 1), IEC 61966-2-1."""


def srgb_decode(c: np.ndarray) -> np.ndarray:
    """sRGB transfer function inverse: encoded [0, 1] -> linear [0, 1]."""
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """sRGB transfer function: linear -> encoded (inverse of :func:`srgb_decode`).
    Not clipped: values outside [0, 1] (out of gamut) keep their sign and come out
    outside [0, 1] too; clip first for an image."""
    linear = np.asarray(linear, dtype=float)
    return np.where(linear <= 0.0031308, 12.92 * linear,
                    1.055 * np.sign(linear) * np.abs(linear) ** (1.0 / 2.4) - 0.055)


def lab_to_srgb(lab) -> np.ndarray:
    """sRGB (..., 3), 0-255 float, *unclipped*, of CIELAB (D65) colours: the inverse of
    :func:`srgb_to_lab` with the same standard constants (IEC 61966-2-1, CIE 15:2004).
    Values outside [0, 255] are out of the sRGB gamut."""
    lab = np.asarray(lab, dtype=float)
    fy = (lab[..., 0] + 16.0) / 116.0
    f = np.stack([fy + lab[..., 1] / 500.0, fy, fy - lab[..., 2] / 200.0], axis=-1)
    xyz = np.where(f > _DELTA, f ** 3, 3.0 * _DELTA ** 2 * (f - 4.0 / 29.0)) * _D65_WHITE
    return srgb_encode(xyz @ XYZ_TO_SRGB.T) * 255.0


_LINEAR_LUT = srgb_decode(np.arange(256) / 255.0)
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
        lin = srgb_decode(np.clip(a.astype(float), 0.0, 255.0) / 255.0)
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


def delta_e_2000(lab1, lab2) -> np.ndarray:
    """CIEDE2000 colour difference of CIELAB colours (..., 3) (broadcast), kL = kC = kH = 1.

    The formula of CIE 142-2001 as written out by Sharma, Wu and Dalal (2005, "The
    CIEDE2000 color-difference formula: implementation notes, supplementary test data,
    and mathematical observations"), whose test pairs the tests check.
    """
    L1, a1, b1 = np.moveaxis(np.asarray(lab1, dtype=float), -1, 0)
    L2, a2, b2 = np.moveaxis(np.asarray(lab2, dtype=float), -1, 0)
    c_mean = (np.hypot(a1, b1) + np.hypot(a2, b2)) / 2.0
    g = 0.5 * (1.0 - np.sqrt(c_mean ** 7 / (c_mean ** 7 + 25.0 ** 7)))
    a1p, a2p = (1.0 + g) * a1, (1.0 + g) * a2
    c1p, c2p = np.hypot(a1p, b1), np.hypot(a2p, b2)
    h1p = np.degrees(np.arctan2(b1, a1p)) % 360.0
    h2p = np.degrees(np.arctan2(b2, a2p)) % 360.0
    chroma0 = c1p * c2p == 0
    dh = h2p - h1p
    dh = np.where(dh > 180.0, dh - 360.0, np.where(dh < -180.0, dh + 360.0, dh))
    dh = np.where(chroma0, 0.0, dh)
    dL, dC = L2 - L1, c2p - c1p
    dH = 2.0 * np.sqrt(c1p * c2p) * np.sin(np.radians(dh / 2.0))
    L_mean, cp_mean = (L1 + L2) / 2.0, (c1p + c2p) / 2.0
    hs = h1p + h2p
    h_mean = np.where(chroma0, hs, np.where(np.abs(h1p - h2p) <= 180.0, hs / 2.0,
                                            np.where(hs < 360.0, (hs + 360.0) / 2.0,
                                                     (hs - 360.0) / 2.0)))
    t = (1.0 - 0.17 * np.cos(np.radians(h_mean - 30.0))
         + 0.24 * np.cos(np.radians(2 * h_mean))
         + 0.32 * np.cos(np.radians(3 * h_mean + 6.0))
         - 0.20 * np.cos(np.radians(4 * h_mean - 63.0)))
    d_theta = 30.0 * np.exp(-(((h_mean - 275.0) / 25.0) ** 2))
    r_c = 2.0 * np.sqrt(cp_mean ** 7 / (cp_mean ** 7 + 25.0 ** 7))
    s_l = 1.0 + 0.015 * (L_mean - 50.0) ** 2 / np.sqrt(20.0 + (L_mean - 50.0) ** 2)
    s_c = 1.0 + 0.045 * cp_mean
    s_h = 1.0 + 0.015 * cp_mean * t
    r_t = -np.sin(np.radians(2.0 * d_theta)) * r_c
    return np.sqrt((dL / s_l) ** 2 + (dC / s_c) ** 2 + (dH / s_h) ** 2
                   + r_t * (dC / s_c) * (dH / s_h))


# --------------------------------------------------------------------------- naming

NEIGHBOURS: int = 15
"""Swatches that vote on a colour's name (k of a k-nearest-neighbour rule), each with
Shepard's inverse-square weight ``1 / (Delta-E + VOTE_SOFTENING_DE)^2``. Tuned on the
survey alone: leave-one-out naming of its own swatches, each also darkened by every
:data:`SHADE_FACTORS` factor, is right for 80.6 % of them with 1 neighbour, 81.6 % with
3, 82.0 % with 5, 82.3 % with 7, 82.4 % with 9 and 82.6 % with 15 (the best tried);
inverse-distance (not squared) weights give 81.5-81.8 %, and unweighted votes let a
name with few swatches (black and white have 2 each) lose even its own focal colour to
a crowd of near neighbours."""

VOTE_SOFTENING_DE: float = 2.3
"""Delta-E*ab added to a voter's distance before weighting: the CIE76 just-noticeable
difference (Mahy, Van Eycken and Oosterlinck 1994; Sharma 2003), so that swatches
closer than one JND vote about equally."""

_SWATCH_NAME_INDEX = np.array([COLOUR_NAMES.index(s.name) for s in PALETTE])
_SWATCH_RGB = np.array([s.rgb for s in PALETTE], dtype=float)
# (shade, swatch) flattened shade-major: reference r = shade * len(PALETTE) + swatch.
_REF_LAB = srgb_to_lab(
    (np.asarray(SHADE_FACTORS)[:, None, None] * _SWATCH_RGB[None]).reshape(-1, 3))
_REF_PENALTY = SHADE_PENALTY * (1.0 - np.asarray(SHADE_FACTORS))
_REF_LAB_SQ = np.sum(_REF_LAB ** 2, axis=1)


def _swatch_distances(lab: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, P) penalised and (N, P) plain CIE76 distance of each colour to each swatch at
    the swatch's best shading factor."""
    n_sw = len(PALETTE)
    lab_sq = np.sum(lab ** 2, axis=1)[:, None]
    pen_best = dist_best = None
    for i in range(len(SHADE_FACTORS)):
        rows = slice(i * n_sw, (i + 1) * n_sw)
        # |x - r|^2 = |x|^2 - 2 x.r + |r|^2 : an (N, P) product, no (N, P, 3) tensor.
        d = np.sqrt(np.maximum(lab_sq - 2.0 * lab @ _REF_LAB[rows].T + _REF_LAB_SQ[None, rows],
                               0.0))
        p = d + _REF_PENALTY[i]
        if pen_best is None:
            pen_best, dist_best = p, d
        else:
            better = p < pen_best
            np.copyto(pen_best, p, where=better)
            np.copyto(dist_best, d, where=better)
    return pen_best, dist_best


def name_pixels(rgb_pixels) -> tuple[np.ndarray, np.ndarray]:
    """Name every colour of ``rgb_pixels`` (N, 3), 0-255.

    Each swatch is taken at its best shading factor (penalised CIE76, module docstring);
    the :data:`NEIGHBOURS` nearest swatches vote, weighted by inverse squared distance.
    Returns ``(name_index (N,) int, delta_e (N,) float)``: the index into
    :data:`COLOUR_NAMES` and the CIE76 distance Delta-E*ab to the nearest relit swatch
    of that name (without the penalty).
    """
    px = np.asarray(rgb_pixels)
    if px.ndim != 2 or px.shape[1] != 3:
        raise ValueError(f"rgb_pixels must be (N, 3), got shape {px.shape}")
    n = len(px)
    if n == 0:
        return np.zeros(0, dtype=np.intp), np.zeros(0)
    pen, dist = _swatch_distances(srgb_to_lab(px))
    k = min(NEIGHBOURS, len(PALETTE))
    near = np.argpartition(pen, k - 1, axis=1)[:, :k]
    order = np.argsort(np.take_along_axis(pen, near, 1), axis=1)
    near = np.take_along_axis(near, order, 1)                      # (N, k) nearest first
    names = _SWATCH_NAME_INDEX[near]
    weight = 1.0 / (np.take_along_axis(pen, near, 1) + VOTE_SOFTENING_DE) ** 2
    votes = np.zeros((n, len(COLOUR_NAMES)))
    rows = np.arange(n)
    for j in range(k):
        # One voter per row at each rank: plain fancy-index addition is exact.
        votes[rows, names[:, j]] += weight[:, j]
    win = np.argmax(votes, axis=1)
    first = np.argmax(names == win[:, None], axis=1)               # nearest of the winner
    return win, dist[rows, near[rows, first]]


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
_UNNAMED = 255
_lut = np.full((1 << _LUT_BITS,) * 3, _UNNAMED, dtype=np.uint8)
"""Name index of every sRGB colour quantised to 5 bits per channel, filled on demand."""


def cell_names(px: np.ndarray) -> np.ndarray:
    """(N,) name index of uint8-able sRGB pixels (N, 3) through the quantised table.

    A cell is named from its centre with :func:`name_pixels` the first time a pixel
    falls in it (an image has a few hundred distinct cells; the whole cube would take
    seconds); a cell is 8 sRGB codes wide, well inside the spread of a surface's
    shading. Concurrent callers may name a cell twice, with the same result.
    """
    q = np.clip(px, 0, 255).astype(np.uint8) >> (8 - _LUT_BITS)
    idx = _lut[q[:, 0], q[:, 1], q[:, 2]]
    missing = idx == _UNNAMED
    if missing.any():
        cells = np.unique(q[missing], axis=0)
        step = 256 >> _LUT_BITS
        centres = cells.astype(np.int64) * step + step // 2
        _lut[cells[:, 0], cells[:, 1], cells[:, 2]] = name_pixels(centres)[0].astype(np.uint8)
        idx = _lut[q[:, 0], q[:, 1], q[:, 2]]
    return idx.astype(np.intp)


LIT_FRACTION: float = min(SHADE_FACTORS)
"""Pixels vote on an object's name when their value (max of R, G, B: it scales with the
light a face gets) is at least this fraction (0.6) of the object's lit level (the 90th
percentile value, so that a specular highlight of up to 10 % of the pixels does not set
it): darker pixels lie outside the shading range the relit swatches model (a cast
shadow, a dark rim, the gap under a rim) and would be named by their darkness -- the
survey calls a dark orange "orangish brown", rightly for a surface in full light."""

_LIT_PERCENTILE = 90.0


def _voters(rgb_pixels) -> np.ndarray:
    """The lit pixels (M, 3) of ``rgb_pixels`` (N, 3) that vote (at most 8192, an even
    stride; see :data:`LIT_FRACTION`)."""
    px = np.asarray(rgb_pixels)
    if px.ndim != 2 or px.shape[1] != 3 or len(px) == 0:
        raise ValueError(f"rgb_pixels must be a non-empty (N, 3) array, got shape {px.shape}")
    if len(px) > _MAX_VOTERS:
        px = px[:: -(-len(px) // _MAX_VOTERS)]
    value = np.clip(px, 0, 255).max(axis=1).astype(float)
    lit = value >= LIT_FRACTION * np.percentile(value, _LIT_PERCENTILE)
    return px[lit]


def dominant_colour(rgb_pixels) -> tuple[str, np.ndarray]:
    """The colour name most of the lit pixels of ``rgb_pixels`` (N, 3) have, and their
    mean sRGB (3,).

    Every lit pixel (:data:`LIT_FRACTION`) is named on its own (relit swatches absorb
    what shading remains); the name with the most votes wins and ``rgb_mean`` (float,
    0-255) is the mean of the pixels that voted for it, so a specular highlight or a dark
    rim does not bias it. Pixels are named through a table of the 5-bit-per-channel
    quantised sRGB cube (named on demand). Deterministic: at most 8192 pixels vote, at an
    even stride.
    """
    px = _voters(rgb_pixels)
    idx = cell_names(px)
    votes = np.bincount(idx, minlength=len(COLOUR_NAMES))
    win = int(np.argmax(votes))
    return COLOUR_NAMES[win], px[idx == win].astype(float).mean(axis=0)


def colour_votes(rgb_pixels) -> list[tuple[str, float]]:
    """``[(name, share), ...]`` of the lit pixels of ``rgb_pixels`` (N, 3), most votes
    first, shares summing to 1: how an object's pixels split between names (55 % cyan,
    45 % grey), for a caller that keeps a second name when the first does not dominate.
    The first entry is :func:`dominant_colour`'s name."""
    px = _voters(rgb_pixels)
    idx = cell_names(px)
    votes = np.bincount(idx, minlength=len(COLOUR_NAMES)) / len(idx)
    order = np.argsort(-votes, kind="stable")
    return [(COLOUR_NAMES[i], float(votes[i])) for i in order if votes[i] > 0]


# --------------------------------------------------------------------------- near names


def _relit_distance(rgb_a, rgb_b) -> float:
    """CIEDE2000 between two sRGB colours when either may be seen shaded: the smallest
    ``delta_e_2000(k a, b) + SHADE_PENALTY (1 - k)`` over :data:`SHADE_FACTORS` and both
    orders (symmetric)."""
    k = np.asarray(SHADE_FACTORS)[:, None]
    pen = SHADE_PENALTY * (1.0 - np.asarray(SHADE_FACTORS))
    a, b = np.asarray(rgb_a, dtype=float), np.asarray(rgb_b, dtype=float)
    ab = delta_e_2000(srgb_to_lab(k * a), srgb_to_lab(b)) + pen
    ba = delta_e_2000(srgb_to_lab(k * b), srgb_to_lab(a)) + pen
    return float(min(ab.min(), ba.min()))


SPREAD_QUANTILE: float = 0.9
"""The share of a name's survey swatches taken as the name's extent (a convention, the
usual "90 % of the members" of a category; not fitted to anything): see
:data:`SIMILARITY_HALF_DE`."""


def _half_distance() -> float:
    """The :data:`SPREAD_QUANTILE` quantile of the relit CIEDE2000 of every named survey
    swatch to its own name's focal swatch (the focal swatches themselves left out)."""
    k = np.asarray(SHADE_FACTORS)[:, None, None]
    pen = SHADE_PENALTY * (1.0 - np.asarray(SHADE_FACTORS))[:, None]
    rgb = _SWATCH_RGB
    focal = np.array([FOCAL[s.name] for s in PALETTE], dtype=float)
    # Either may be the shaded one, as in _relit_distance.
    d1 = delta_e_2000(srgb_to_lab(k * rgb[None]), srgb_to_lab(focal)[None]) + pen
    d2 = delta_e_2000(srgb_to_lab(k * focal[None]), srgb_to_lab(rgb)[None]) + pen
    d = np.minimum(d1.min(axis=0), d2.min(axis=0))
    own = np.array([s.label != s.name for s in PALETTE])
    return float(np.quantile(d[own], SPREAD_QUANTILE))


SIMILARITY_HALF_DE: float = _half_distance()
"""Relit CIEDE2000 at which two names are half-similar: the extent of a name in the
survey, i.e. the distance from a name's focal swatch within which 90 % of the survey's
swatches of that name lie (all names pooled; computed from the survey at import: 20.6).
A name whose focal colour lies within another's extent is a near name of it."""


@lru_cache(maxsize=None)
def _name_similarity(a: str, b: str) -> float:
    if a == b:
        return 1.0
    d = _relit_distance(FOCAL[a], FOCAL[b])
    return float(math.exp(-math.log(2.0) * (d / SIMILARITY_HALF_DE) ** 2))


def name_similarity(a: str, b: str) -> float:
    """How near colour names ``a`` and ``b`` are, in [0, 1] (1 only when equal; symmetric).

    ``exp(-ln 2 (d / SIMILARITY_HALF_DE)^2)`` of the relit CIEDE2000 ``d`` between the
    names' focal survey swatches (module docstring). ValueError for an unknown name.
    """
    for n in (a, b):
        if n not in FOCAL:
            raise ValueError(f"unknown colour name {n!r}; names: {', '.join(COLOUR_NAMES)}")
    return _name_similarity(*sorted((a, b)))


def near_names(name: str, threshold: float = NEAR_COLOUR_SIMILARITY) -> tuple[str, ...]:
    """The other names at least ``threshold`` similar to ``name``, nearest first."""
    sims = [(name_similarity(name, n), n) for n in COLOUR_NAMES if n != name]
    return tuple(n for s, n in sorted(sims, reverse=True) if s >= threshold)


def word_name(word: str) -> Optional[str]:
    """The colour name of a colour word: its :data:`COLOUR_WORDS` entry, else the name
    the survey's own swatch for the word gets ("olive" #6e750e, "mauve" #ae7181), else
    None (a word the survey does not have)."""
    w = " ".join(word.lower().split())
    if w in COLOUR_WORDS:
        return COLOUR_WORDS[w]
    if w in _SURVEY_RGB:
        return colour_name(_SURVEY_RGB[w])[0]
    return None
