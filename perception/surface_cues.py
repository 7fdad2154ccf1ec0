"""Surface cues: how a segment's colours split, and where the minority colours sit.

A tomato is red with a green cap on top; a strawberry red with green at one end and
yellow dots all over; an orange orange with a small dull spot on top. Size and the
dominant colour do not tell these apart; the colour *distribution* can. Given a
segment's RGB pixels (and, optionally, their heights above the table and their positions
on it), :func:`surface_cues` names every pixel, separates *shading* (pixels another name
calls, but with the chromaticity of the dominant colour: the shaded side of an orange
reads "brown") from *surface colour* (chromaticity really different: a calyx, seeds, a
stalk), and reports each surface colour's share and where on the object it is.

Pure function of its inputs: numpy only, no simulator. Colour names come from
:func:`unimanip.perception.colour.cell_names` (the quantised table the node's colour is
named through, each 5-bit-per-channel cell named once from its centre) and the dominant name from
:func:`unimanip.perception.colour.dominant_colour`, so the cue agrees with the node's
colour attribute.

Frames: heights in metres above the support (table) plane; positions (N, 2) or (N, 3)
in any metric frame whose first two axes span the table plane (F_b).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Optional

import numpy as np

from unimanip.perception.colour import COLOUR_NAMES, cell_names, chromaticity, dominant_colour

__all__ = ["ColourPatch", "SurfaceCues", "surface_cues", "CHROMA_DISTINCT", "MIN_SHARE"]

Where = Literal["top", "end", "side", "spread", "unknown"]

CHROMA_DISTINCT = 0.08
"""A pixel is another surface colour, not the dominant one shaded, when its
chromaticity ``rgb / (r + g + b)`` is farther than this from the dominant pixels' mean
chromaticity: the segmentation's own colour-edge step
(:class:`unimanip.perception.segmentation.SegmentationConfig.chroma_step`), which
shading does not cross."""
DARK_SUM = 60
"""Pixels with r + g + b below this (0-765) have no reliable chromaticity (the same
floor as segmentation's ``chroma_min_sum``); they count as shading."""
MIN_SHARE = 0.005
"""Secondary colours below this share of the pixels (and under 5 pixels) are noise."""
TOP_FRACTION = 0.75
"""A patch is on the *top* when the median height of its pixels is at least this
fraction of the object's height (the upper quarter: a calyx or stalk on a round fruit
seen from above sits at 0.85-1.0)."""
END_FRACTION = 0.6
"""A patch is at an *end* when the median distance of its pixels from the middle along
the object's long axis is at least this fraction of the half length."""
SPREAD_RATIO = 0.6
"""A patch is *spread* over the object (seeds, speckles) when its pixels' spread about
their own centre, per axis, is at least this fraction of the whole object's."""


@dataclass(frozen=True)
class ColourPatch:
    """One minority surface colour of a segment."""

    name: str
    """Colour name (:data:`unimanip.perception.colour.COLOUR_NAMES`)."""
    share: float
    """Share of all the segment's pixels, in [0, 1]."""
    where: Where
    """``top`` (upper quarter of the height), ``end`` (an end of the long axis),
    ``spread`` (dotted all over), ``side`` (none of those), ``unknown`` (no heights or
    positions given)."""
    height_frac: Optional[float] = None
    """Median height of its pixels / the object's height (0 bottom, 1 top)."""
    axial_frac: Optional[float] = None
    """Median |position along the long axis| / half length (0 middle, 1 tip)."""


@dataclass(frozen=True)
class SurfaceCues:
    """The colour distribution of one segment."""

    dominant: str
    """The dominant colour name (as :func:`dominant_colour` gives it)."""
    dominant_share: float
    """Share of pixels named ``dominant``, in [0, 1]."""
    shade_share: float
    """Share of pixels named otherwise whose chromaticity is the dominant colour's
    (shading, dark pixels): not surface colour."""
    secondary: tuple[ColourPatch, ...]
    """Minority surface colours, largest share first."""
    pixel_count: int

    def share_of(self, name: str) -> float:
        """Share of surface colour ``name`` (the dominant's, a secondary's, or 0)."""
        if name == self.dominant:
            return self.dominant_share
        return next((p.share for p in self.secondary if p.name == name), 0.0)


def _long_axis(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(centre (2,), unit long axis (2,)) of 2-D points (principal component)."""
    c = xy.mean(axis=0)
    cov = np.cov((xy - c).T) if len(xy) > 2 else np.eye(2)
    w, v = np.linalg.eigh(np.atleast_2d(cov))
    return c, v[:, int(np.argmax(w))]


def surface_cues(rgb_pixels, heights_m=None, positions_m=None) -> SurfaceCues:
    """The colour distribution of a segment's pixels (see the module docstring).

    ``rgb_pixels`` (N, 3) uint8 sRGB; ``heights_m`` (N,) metres above the table, and
    ``positions_m`` (N, 2 or 3) metres, both optional and aligned with the pixels.
    Raises ValueError for an empty or malformed input.
    """
    px = np.asarray(rgb_pixels)
    if px.ndim != 2 or px.shape[1] != 3 or len(px) == 0:
        raise ValueError(f"rgb_pixels must be a non-empty (N, 3) array, got shape {px.shape}")
    px = np.clip(px, 0, 255).astype(np.uint8)
    n = len(px)
    names = cell_names(px)
    dominant, _ = dominant_colour(px)
    d_idx = COLOUR_NAMES.index(dominant)
    is_dom = names == d_idx
    chroma = chromaticity(px)
    ref = chroma[is_dom].mean(axis=0) if is_dom.any() else chroma.mean(axis=0)
    distinct = (np.linalg.norm(chroma - ref, axis=1) > CHROMA_DISTINCT) & (
        px.astype(np.int32).sum(axis=1) >= DARK_SUM) & ~is_dom

    h = None if heights_m is None else np.asarray(heights_m, dtype=float).reshape(-1)
    xy = None if positions_m is None else np.asarray(positions_m, dtype=float)[:, :2]
    for arr, what in ((h, "heights_m"), (xy, "positions_m")):
        if arr is not None and len(arr) != n:
            raise ValueError(f"{what} has {len(arr)} entries for {n} pixels")
    h_top = float(np.percentile(h, 99)) if h is not None else 0.0
    if xy is not None:
        centre, axis = _long_axis(xy)
        along = (xy - centre) @ axis
        half = max(float(np.percentile(np.abs(along), 99)), 1e-6)
        spread_all = np.std(xy - centre, axis=0)

    patches = []
    counts = np.bincount(names[distinct], minlength=len(COLOUR_NAMES))
    for k in np.argsort(-counts, kind="stable"):
        c = int(counts[k])
        if c < max(5, MIN_SHARE * n):
            break
        sel = distinct & (names == k)
        hf = af = None
        where: Where = "unknown"
        if h is not None and h_top > 0:
            hf = float(np.median(h[sel]) / h_top)
        if xy is not None:
            af = float(np.median(np.abs(along[sel])) / half)
            own = np.std(xy[sel] - xy[sel].mean(axis=0), axis=0)
            spread = bool(np.all(own >= SPREAD_RATIO * np.maximum(spread_all, 1e-9)))
        if xy is not None and spread:
            where = "spread"
        elif hf is not None and hf >= TOP_FRACTION:
            where = "top"
        elif af is not None and af >= END_FRACTION:
            where = "end"
        elif hf is not None or af is not None:
            where = "side"
        patches.append(ColourPatch(COLOUR_NAMES[int(k)], c / n, where, hf, af))
    return SurfaceCues(dominant=dominant, dominant_share=float(is_dom.mean()),
                       shade_share=float((~is_dom & ~distinct).mean()),
                       secondary=tuple(patches), pixel_count=n)
