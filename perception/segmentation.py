"""Object candidates from one RGB-D frame without a learned model (the ``classic`` backend).

Input is an :class:`~unimanip.embodiment.Observation` only (RGB, depth, intrinsics,
camera pose); output is one :class:`Candidate` per object on the table, with its pixel
mask, its F_b points, 3-D box and grasp (:class:`ObjectGeometry`), colour name and shape
class. Frames and conventions are those of :mod:`unimanip.perception.geometry`.

Pipeline of :func:`segment_frame` (``Segmentation.timings_ms`` times each step):

1. ``points`` - back-project every pixel to F_b. Pixels with no depth are ignored
   throughout. *Flying pixels* (a depth farther than ``max(flying_step_m,
   flying_rel * depth)`` from all eight neighbours: the sensor's mixed depths at
   silhouettes) are dropped, so they cannot bridge two objects.
2. ``gripper`` - the wrist camera sees its own fingers at the bottom of the image:
   mostly no depth (nearer than the sensor's minimum range) with valid rims at
   0.11-0.15 m. Every pixel nearer than ``gripper_max_depth_m`` (0.16 m) is finger,
   with the no-depth region connected to such pixels, grown by ``gripper_margin_px``;
   none of it can become (part of) a candidate. A candidate bordering it is flagged
   ``occluded``.
3. ``table`` - RANSAC plane (:func:`~unimanip.perception.geometry.fit_table_plane`) over
   up to 4000 of the remaining points. RANSAC rather than the mode of a z histogram
   (the camera pose is known, so that would work for a level table) because it also
   takes a tilted table or a pose error, for ~2 ms; its inlier spread ``sigma``
   measures the depth noise.
4. ``mask`` - pixels higher than ``max(min_height_m, noise_k * sigma)`` above the
   plane and lower than ``max_height_m``, then a 3x3 opening (isolated noise pixels,
   one-pixel spurs).
5. ``label`` - connected components of the mask in image space (4-neighbours), where
   two neighbouring pixels are *not* connected when their F_b points are more than
   ``edge_step_m`` apart (a depth discontinuity: the silhouette of an orange over a plate
   floor) or when their shading-invariant chromaticities ``rgb / (r + g + b)`` differ by
   more than ``chroma_step`` (a colour edge without a depth step: a cube's bottom edge
   on the cube below, a banana resting on a plate's rim). Components smaller than
   ``min_pixels`` (at 640x480; scaled with the image area), and thin ones (a basket's
   near rim seen edge-on, under 2.5 px wide on average and under 4 ``min_pixels``), join
   the big component they touch most (thin ones only one of their own colour), or are
   dropped. *Surface markings* -- a smaller component cut from the one it borders most
   by colour alone, its border depth-continuous (a tomato's calyx, a stalk, a label) --
   join that component: :func:`_merge_markings`.
6. ``components`` - holes in each component's mask (a plate's floor where it is within
   the noise of the table, pixels without depth: anything within ``HOLE_MAX_HEIGHT_M``
   of the table) are filled unless another component owns them, so a container's mask
   covers its rim and floor while an object lying *inside* it stays its own candidate.
   Then two components of the same colour name that an object *in front of them* splits
   apart (a banana lying across a plate, a cube standing on a cube and hiding the lower
   cube's corner) are joined: see :func:`_merge_occluded_splits`.
7. ``candidates`` - per component: its points, support height (below), geometry
   (:func:`~unimanip.perception.geometry.object_geometry` from the support up, its
   horizontal box from the points of the mask's outline pixels),
   dominant colour and shape class; ``truncated`` when the mask touches the image
   border (the object may extend out of view: it is kept).

Support height: a top-down view does not see where an object touches what it rests on,
so the object's bottom is estimated from its surroundings. Pixels just outside the mask
that are depth-continuous with it and no higher than its lowest visible points are
*contact* pixels. Those on the table, or on a component that is lower (top not above
the object's lowest visible point + 1 cm, and at least 1 cm below the object's top),
support it: the table around a cube's foot, the cube under a cube. Their median z is
the support when they are at least 5 % of the mask's outline (and 5 pixels). A taller
or equally tall neighbour (the wall of the bowl a fruit lies in, touching its ends; a
box standing next to it) does not support. Without supporting contact (a sphere's
silhouette always has a depth step) the lower quartile of z in a 3-pixel ring around
the mask is used: the table, or a plate's floor under an orange (the quartile rather
than the median because part of the ring may lie on a taller neighbour). Either is
clipped to lie between the table and the object's lowest visible point.

Thresholds and why (D435 at 0.45 m above the table: sigma_z ~ 0.8 mm, 1 mm steps):

- ``min_height_m = 3.5 mm`` with ``noise_k = 4``: the table's residuals stay within
  +-2 mm, and a plate's floor (5 mm thick in the library) must be kept; at 6 mm about
  half of a plate floor would be lost. The few table pixels above the threshold are
  removed by the opening and the size filter. With a noisier sensor the threshold
  rises with the measured noise.
- ``edge_step_m = 12 mm``: within an object neighbouring points are a pixel footprint
  apart (0.7 mm at 640x480, 1.5 mm at 320x240) and at most ~8 mm at a sphere's limb at
  320x240; the silhouette of a fruit lying on a plate floor steps 12-30 mm. Steeper
  surfaces (a basket wall seen almost edge-on) break into slivers, which step 5
  rejoins.
- ``chroma_step = 0.08``: shading scales a pixel's RGB and leaves its chromaticity
  alone, so a shadow does not cut an object; the library's touching pairs differ by
  0.1-0.4 (orange on a yellow plate 0.2, cucumber on a green plate 0.1). Pixels darker
  than ``chroma_min_sum`` (r + g + b < 60) have unreliable chromaticity and are never
  cut by colour. Same-coloured touching objects without a depth step between them (two
  yellow cubes stacked) stay one candidate: no cue separates them here.
- ``min_pixels = 150`` at 640x480: the smallest library object (a 28 mm grape) covers
  ~900 pixels at 0.45 m, a third of that at 0.8 m.
- ``max_occluder_gap_m = 5 cm``: the widest occluder to look across (a banana is 3.4 cm
  thick, a cube 4 cm).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
from scipy import ndimage

from unimanip.embodiment import Observation
from unimanip.errors import ConfigError
from unimanip.perception.colour import dominant_colour
from unimanip.perception.geometry import (
    TablePlane,
    fit_table_plane,
    object_geometry,
    points_image,
)
from unimanip.perception.shape import classify_shape
from unimanip.motion.occupancy import unsupported_pixels
from unimanip.perception.types import ObjectGeometry

__all__ = ["Candidate", "Segmentation", "SegmentationConfig", "segment_frame", "segment_objects"]

log = logging.getLogger(__name__)

_CROSS = ndimage.generate_binary_structure(2, 1)
_SQUARE = np.ones((3, 3), dtype=bool)


@dataclass(frozen=True)
class SegmentationConfig:
    """Settings of :func:`segment_frame` (see the module docstring for the reasons)."""

    min_height_m: float = 0.0035
    """A pixel belongs to an object when it is higher than this above the table, metres..."""
    noise_k: float = 4.0
    """... or ``noise_k`` times the measured table noise, whichever is larger."""
    max_height_m: float = 0.30
    """Pixels higher than this above the table are ignored, metres (arm, camera rigs)."""
    gripper_max_depth_m: float = 0.16
    """Depths nearer than this are the gripper's own fingers, metres."""
    gripper_margin_px: float = 4.0
    """Margin grown around the finger region, pixels at 640 px width (scaled)."""
    flying_step_m: float = 0.004
    """A pixel farther than max(this, ``flying_rel`` x depth) from all 8 neighbours is a
    flying pixel, metres."""
    flying_rel: float = 0.01
    """Relative part of the flying-pixel step (0.01 = 4.5 mm at 0.45 m)."""
    edge_step_m: float = 0.012
    """Neighbouring pixels whose F_b points are farther apart are not connected, metres."""
    chroma_step: float = 0.08
    """Neighbouring pixels whose chromaticities differ more are not connected."""
    chroma_min_sum: float = 60.0
    """Pixels with r + g + b below this are never cut by colour (0-765 scale)."""
    opening: bool = True
    """Apply a 3x3 binary opening to the above-table mask."""
    min_pixels: int = 150
    """Smallest candidate at 640x480, pixels (scaled with the image area)."""
    table_inlier_m: float = 0.004
    """RANSAC inlier distance of the table plane, metres."""
    table_iterations: int = 128
    """RANSAC hypotheses for the table plane."""
    table_max_tilt_deg: float = 25.0
    """Largest angle between the table normal and base +z, degrees."""
    seed: int = 0
    """Seed of the RANSAC generator (the result is deterministic)."""
    max_occluder_gap_m: float = 0.05
    """Two same-coloured components with at most this much of a nearer object between
    them are one object split by it (a banana across a plate), metres; 0 = never merge."""

    def __post_init__(self) -> None:
        positive = ("min_height_m", "max_height_m", "gripper_max_depth_m", "flying_step_m",
                    "edge_step_m", "chroma_step", "table_inlier_m")
        for name in positive:
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ConfigError(f"SegmentationConfig.{name} must be positive, got {v}")
        if self.max_height_m <= self.min_height_m:
            raise ConfigError("SegmentationConfig.max_height_m must exceed min_height_m")
        if self.min_pixels < 1 or self.table_iterations < 1:
            raise ConfigError("SegmentationConfig.min_pixels and table_iterations must be >= 1")


@dataclass
class Candidate:
    """One object found in the frame (image coordinates of that frame, F_b metres)."""

    mask: np.ndarray
    """(H, W) bool pixels of the object (a container's includes its rim and floor)."""
    points_m: np.ndarray
    """(N, 3) F_b points of the mask's pixels with valid depth, metres."""
    rgb: np.ndarray
    """(N, 3) uint8 colours of those points."""
    geometry: ObjectGeometry
    colour: str
    """Dominant colour name (:data:`unimanip.perception.colour.COLOUR_NAMES`)."""
    shape: str
    """Shape class (:data:`unimanip.perception.shape.SHAPES`)."""
    shape_scores: dict
    """Soft score in [0, 1] per shape class."""
    box_xyxy: np.ndarray
    """(4,) float [x0, y0, x1, y1] pixel box (exclusive max), as in ``Proposal``."""
    pixel_count: int
    """Pixels in ``mask``."""
    truncated: bool = False
    """The mask touches the image border: part of the object may be out of view."""
    occluded: bool = False
    """The mask borders the gripper's fingers: part of the object may be hidden."""
    support_z_m: float = 0.0
    """Base z of what the object rests on (table, plate floor, lower cube), metres."""


@dataclass
class Segmentation:
    """Everything :func:`segment_frame` found in one frame."""

    candidates: list[Candidate]
    """Largest first."""
    table: TablePlane
    labels: np.ndarray
    """(H, W) int32: ``i + 1`` on the pixels of ``candidates[i]``, 0 elsewhere."""
    object_mask: np.ndarray
    """(H, W) bool: pixels above the table (step 4), before splitting."""
    gripper_mask: np.ndarray
    """(H, W) bool: pixels of the gripper's fingers (step 2)."""
    height_threshold_m: float = 0.0
    """Height above the table from which a pixel belonged to an object, metres."""
    timings_ms: dict = field(default_factory=dict)
    """Milliseconds per step (see the module docstring) and ``total``."""


# --------------------------------------------------------------------------- helpers


def _rank(x: np.ndarray, q: float) -> float:
    """The order statistic of 1-D ``x`` nearest to percentile ``q`` (a fast percentile)."""
    k = int(round(q / 100.0 * (len(x) - 1)))
    return float(np.partition(x, k)[k])


def _dilate_square(m: np.ndarray, r: int) -> np.ndarray:
    """Binary dilation by a (2r+1)^2 square (separable shifted ORs; outside = False)."""
    out = m.copy()
    for _ in range(r):
        row = out.copy()
        row[:, 1:] |= out[:, :-1]
        row[:, :-1] |= out[:, 1:]
        out = row.copy()
        out[1:, :] |= row[:-1, :]
        out[:-1, :] |= row[1:, :]
    return out


def _erode_square(m: np.ndarray) -> np.ndarray:
    """Binary erosion by the 3x3 square; outside the image counts as True (unlike
    scipy's default), so no pixel is lost merely for touching the border."""
    row = m.copy()
    row[:, 1:] &= m[:, :-1]
    row[:, :-1] &= m[:, 1:]
    out = row.copy()
    out[1:, :] &= row[:-1, :]
    out[:-1, :] &= row[1:, :]
    return out


def _open_square(m: np.ndarray) -> np.ndarray:
    """3x3 binary opening (erosion then dilation); objects cut by the border keep their
    border pixels."""
    return _dilate_square(_erode_square(m), 1) & m


def _gripper_region(depth: np.ndarray, valid: np.ndarray, max_depth_m: float,
                    margin_px: int) -> np.ndarray:
    """(H, W) bool: near pixels, the invalid region connected to them, grown by a margin."""
    near = valid & (depth < max_depth_m)
    if not near.any():
        return near
    lab, _ = ndimage.label(near | ~valid, structure=_SQUARE)
    ids = np.unique(lab[near])
    region = np.isin(lab, ids[ids > 0])
    if margin_px > 0:
        rows, cols = np.nonzero(region)
        h, w = region.shape
        r0, r1 = max(rows.min() - margin_px, 0), min(rows.max() + margin_px + 1, h)
        c0, c1 = max(cols.min() - margin_px, 0), min(cols.max() + margin_px + 1, w)
        sub = ndimage.maximum_filter(region[r0:r1, c0:c1].view(np.uint8),
                                     size=2 * margin_px + 1, mode="constant")
        region[r0:r1, c0:c1] = sub.astype(bool)
    return region


def _same_colour_links(rgb: np.ndarray, step: float,
                       min_sum: float) -> tuple[np.ndarray, np.ndarray]:
    """(H, W-1) and (H-1, W) bool: 4-neighbours whose chromaticities differ by <= step.

    Chromaticity is ``rgb / (r + g + b)``; its three components sum to one, so the
    Euclidean distance follows from the r and g differences alone:
    ``d^2 = dr^2 + dg^2 + (dr + dg)^2``. Pairs with a pixel darker than ``min_sum``
    always count as the same colour.
    """
    r = rgb[..., 0].astype(np.float32)
    g = rgb[..., 1].astype(np.float32)
    s = r + g
    s += rgb[..., 2]
    bright = s >= min_sum
    np.maximum(s, np.float32(1.0), out=s)
    r /= s
    g /= s
    s2 = np.float32(step * step)
    out = []
    for a, b in (((slice(None), slice(1, None)), (slice(None), slice(None, -1))),
                 ((slice(1, None), slice(None)), (slice(None, -1), slice(None)))):
        dr = r[a] - r[b]
        dg = g[a] - g[b]
        db = dr + dg
        d2 = dr * dr
        d2 += dg * dg
        d2 += db * db
        out.append((d2 <= s2) | ~(bright[a] & bright[b]))
    return out[0], out[1]


def _label_with_cuts(mask: np.ndarray, link_x: np.ndarray,
                     link_y: np.ndarray) -> tuple[np.ndarray, int]:
    """Connected components of ``mask`` using only the given 4-neighbour links.

    ``link_x`` (H, W-1) joins (v, u) and (v, u+1); ``link_y`` (H-1, W) joins (v, u) and
    (v+1, u). Exact: the pixels and their links are laid on a (2H-1, 2W-1) grid (pixels
    at even coordinates, links between them) and labelled there with 4-connectivity.
    """
    h, w = mask.shape
    g = np.zeros((2 * h - 1, 2 * w - 1), dtype=bool)
    g[::2, ::2] = mask
    g[::2, 1::2] = link_x
    g[1::2, ::2] = link_y
    lab, n = ndimage.label(g, structure=_CROSS)
    return lab[::2, ::2], n


HOLE_MAX_HEIGHT_M = 0.01
"""Holes filled into a mask are pixels without depth or at most this high above the table
(the library's container floors are 5-8 mm thick), metres."""
THIN_PX = 2.5
"""A component whose area is under this many pixels times its longer box side is thin."""


def _absorb_small(labels: np.ndarray, n: int, min_px: int, adjacency: np.ndarray,
                  same_x: np.ndarray, same_y: np.ndarray) -> tuple[np.ndarray, int]:
    """Merge small components into the big one they touch most.

    Small: fewer than ``min_px`` pixels, or fewer than ``4 min_px`` and thin (on average
    under ``THIN_PX`` pixels across its longer box side: a basket's near rim seen edge-on,
    a wall sliver). ``adjacency`` (H, W) bool is where touching counts (the above-table
    mask); a thin component only joins a neighbour it touches across a same-colour link
    (``same_x`` (H, W-1), ``same_y`` (H-1, W)). Small components touching no big one are
    dropped unless thin-but-not-tiny (>= ``min_px``), which are kept. Returns labels
    renumbered 1..K.
    """
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    big = sizes >= min_px
    thin = np.zeros(n + 1, dtype=bool)
    for k, sl in enumerate(ndimage.find_objects(labels), start=1):
        if sl is not None and big[k] and sizes[k] < 4 * min_px:
            longest = max(sl[0].stop - sl[0].start, sl[1].stop - sl[1].start)
            thin[k] = sizes[k] < THIN_PX * longest
    big &= ~thin
    big[0] = False
    if big[1:].all():
        return labels, n
    small = ~big
    small[0] = False
    keys = []
    lab_adj = np.where(adjacency, labels, 0)
    for a, b, same in ((lab_adj[:, :-1], lab_adj[:, 1:], same_x),
                       (lab_adj[:-1, :], lab_adj[1:, :], same_y)):
        differ = a != b
        pa, pb = a[differ].astype(np.int64), b[differ].astype(np.int64)
        sc = same[differ]
        for p, q in ((pa, pb), (pb, pa)):
            # A thin component joins only a neighbour of its own colour.
            sel = small[p] & big[q] & (sc | ~thin[p])
            if sel.any():
                keys.append(p[sel] * (n + 1) + q[sel])
    mapping = np.arange(n + 1)
    mapping[small] = 0
    if keys:
        uniq, counts = np.unique(np.concatenate(keys), return_counts=True)
        src, dst = np.divmod(uniq, n + 1)
        order = np.lexsort((-counts, src))  # per small label, most contacts first
        src, dst = src[order], dst[order]
        first = np.ones(len(src), dtype=bool)
        first[1:] = src[1:] != src[:-1]
        mapping[src[first]] = dst[first]
    # Thin components that touch nothing big stay themselves.
    alone = thin & (mapping == 0)
    mapping[alone] = np.flatnonzero(alone)
    big |= alone
    keep = np.flatnonzero(big)
    renum = np.zeros(n + 1, dtype=np.int32)
    renum[keep] = np.arange(1, len(keep) + 1, dtype=np.int32)
    return renum[mapping[labels]], len(keep)


MARKING_MAX_SHARE = 0.5
"""A surface marking has at most this many pixels per pixel of its host: the host's
colour is the object's dominant one, so what is cut off it is the minority."""
MARKING_MIN_CONTINUOUS = 0.9
"""At least this share of the 4-neighbour pairs across a marking's border with its host
are depth-continuous (the two were cut apart by colour alone). Measured at 640x480 from
the observation pose: calyxes, stalks and end caps of the textured library fruit (the
library layouts and every VLA / clutter scene, seeds 0-1: 23 splits) all measure 1.00;
an object on or in another (orange, mango, strawberry on plates, banana across a plate,
tomato in the basket, a cube on a cube) 0.00-0.64, the highest a sliver of the lower
cube. 0.9 sits between, with room for a few noisy pairs."""
MARKING_MIN_BORDER = 0.35
"""At least this share of a marking's outline (its 4-neighbour pairs with other pixels,
above-table or not) borders its host: measured 0.53-1.00 for the markings above (all of
it for a calyx enclosed by the fruit, about half for a cap at an elongated fruit's end).
A guard for a case the library does not have: a box abutting another of the same height
is depth-continuous with it but shares at most one of its four sides (0.25)."""


def _merge_markings(labels: np.ndarray, n: int, cont_x: np.ndarray,
                    cont_y: np.ndarray) -> tuple[np.ndarray, int]:
    """Join surface markings (a tomato's calyx, a stalk, a label) to the object they are on.

    A component A is a marking on component B when B is the component it borders most,
    A has at most :data:`MARKING_MAX_SHARE` of B's pixels, at least
    :data:`MARKING_MIN_CONTINUOUS` of the pairs across the A-B border are
    depth-continuous (no surface step: they were cut by colour alone), at least
    :data:`MARKING_MIN_BORDER` of A's outline is that border, and A borders no other
    component depth-continuously (over a tenth of the A-B border). Something lying on
    or leaning against B steps in depth along its outline and stays its own candidate.
    Returns labels renumbered 1..K.
    """
    if n < 2:
        return labels, n
    m1 = n + 1
    sizes = np.bincount(labels.ravel(), minlength=m1)
    pair_keys, pair_cont = [], []
    outline = np.zeros(m1, dtype=np.int64)
    for a, b, cont in ((labels[:, :-1], labels[:, 1:], cont_x),
                       (labels[:-1, :], labels[1:, :], cont_y)):
        differ = a != b
        pa, pb, pc = a[differ].astype(np.int64), b[differ].astype(np.int64), cont[differ]
        outline += np.bincount(pa, minlength=m1) + np.bincount(pb, minlength=m1)
        both = (pa > 0) & (pb > 0)
        for p, q in ((pa, pb), (pb, pa)):
            pair_keys.append(p[both] * m1 + q[both])
            pair_cont.append(pc[both])
    if not pair_keys or not sum(len(k) for k in pair_keys):
        return labels, n
    keys = np.concatenate(pair_keys)
    cont = np.concatenate(pair_cont)
    uniq, inv = np.unique(keys, return_inverse=True)
    total = np.bincount(inv)
    continuous = np.bincount(inv, weights=cont.astype(float))
    src, dst = np.divmod(uniq, m1)
    mapping = np.arange(m1)
    for a in np.unique(src):
        rows = np.flatnonzero(src == a)
        host = rows[np.argmax(total[rows])]
        b = int(dst[host])
        if sizes[a] > MARKING_MAX_SHARE * sizes[b] or mapping[b] == a:
            continue
        log.debug("marking test %d on %d: %d / %d px, continuous %.2f, border %.2f",
                  a, b, sizes[a], sizes[b], continuous[host] / total[host],
                  total[host] / max(outline[a], 1))
        if continuous[host] < MARKING_MIN_CONTINUOUS * total[host]:
            continue
        if total[host] < MARKING_MIN_BORDER * outline[a]:
            continue
        others = rows[rows != host]
        if continuous[others].sum() > 0.1 * total[host]:
            continue
        mapping[a] = b
    if (mapping == np.arange(m1)).all():
        return labels, n
    # Follow chains (a marking on a marking) to the final host.
    for _ in range(n):
        nxt = mapping[mapping]
        if (nxt == mapping).all():
            break
        mapping = nxt
    keep = np.unique(mapping[1:])
    renum = np.zeros(m1, dtype=np.int32)
    renum[keep] = np.arange(1, len(keep) + 1, dtype=np.int32)
    log.debug("segmentation: %d surface marking(s) joined to their objects", n - len(keep))
    return renum[mapping[labels]], len(keep)


CONTACT_MIN_SHARE = 0.05
"""Supporting contact pixels must make up this share of a mask's outline (and at least
5 pixels) to set the support: a few stray pixels next to a fruit must not."""


def _support_z(m: np.ndarray, P: np.ndarray, ok: np.ndarray, ok_obj: np.ndarray,
               lab: np.ndarray, cont_x: np.ndarray, cont_y: np.ndarray, tops: dict,
               obj_low_z: float, table_z: float) -> float:
    """Base z of what the object in crop mask ``m`` rests on (see the module docstring).

    ``ok`` marks usable pixels outside the object, ``ok_obj`` inside it; ``lab`` is the
    crop of the label image and ``tops`` the top z of every label. A contact pixel
    supports the object when it is unlabelled and within 1 cm of the table height (the
    table), or belongs to a component whose top is no higher than the object's lowest
    visible point + 1 cm and at least 1 cm below the object's own top (the cube under a
    cube) - not when it belongs to a taller neighbour (a bowl's wall touching the ends
    of a fruit lying in it) or one as tall (two boxes side by side).
    """
    contact = np.zeros_like(m)
    # Neighbour q of an object pixel p, outside the object, depth-continuous with p.
    contact[:, 1:] |= m[:, :-1] & ~m[:, 1:] & cont_x
    contact[:, :-1] |= m[:, 1:] & ~m[:, :-1] & cont_x
    contact[1:, :] |= m[:-1, :] & ~m[1:, :] & cont_y
    contact[:-1, :] |= m[1:, :] & ~m[:-1, :] & cont_y
    contact &= ok
    z = P[..., 2]
    owner = lab[contact]
    cz = z[contact]
    inside = z[m & ok_obj]
    own_top = _rank(inside, 99.0) if len(inside) else obj_low_z
    low_tops = [k for k, top in tops.items()
                if top <= obj_low_z + 0.01 and top <= own_top - 0.01]
    on_table = (owner == 0) & (cz <= table_z + 0.01)
    supports = on_table | np.isin(owner, low_tops)
    cz = cz[supports & (cz <= obj_low_z + 0.005)]
    outline = int((_dilate_square(m, 1) & ~m).sum())
    if len(cz) >= max(5, CONTACT_MIN_SHARE * outline):
        est = _rank(cz, 50.0)
    else:
        ring = _dilate_square(m, 3) & ~m & ok
        rz = z[ring]
        est = _rank(rz, 25.0) if len(rz) else table_z
    return float(min(max(est, table_z), max(obj_low_z, table_z)))


# --------------------------------------------------------------------------- pipeline


def segment_frame(obs: Observation, config: Optional[SegmentationConfig] = None) -> Segmentation:
    """Segment one frame into object candidates; see the module docstring."""
    cfg = config or SegmentationConfig()
    times: dict[str, float] = {}
    t = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal t
        now = time.perf_counter()
        times[name] = (now - t) * 1e3
        t = now

    depth = np.asarray(obs.depth, dtype=np.float32)
    rgb = np.asarray(obs.rgb)
    if depth.ndim != 2 or rgb.shape != depth.shape + (3,):
        raise ValueError(f"rgb {rgb.shape} and depth {depth.shape} must be (H, W, 3) and (H, W)")
    h, w = depth.shape
    scale = w / 640.0
    valid = np.isfinite(depth) & (depth > 0)
    P = points_image(np.where(valid, depth, 0.0), obs.intrinsics.K, obs.base_T_camera)
    ok = valid & ~unsupported_pixels(depth, valid, cfg.flying_step_m, min_support=1,
                                     rel_tol=cfg.flying_rel)
    lap("points")

    gripper = _gripper_region(depth, valid, cfg.gripper_max_depth_m,
                              int(round(cfg.gripper_margin_px * scale)))
    ok &= ~gripper
    lap("gripper")

    idx = np.flatnonzero(ok)
    if len(idx) < 3:
        raise ValueError("the frame has no valid depth outside the gripper; nothing to segment")
    idx = idx[:: max(1, len(idx) // 4000)]
    plane = fit_table_plane(P.reshape(-1, 3)[idx], inlier_m=cfg.table_inlier_m,
                            iterations=cfg.table_iterations,
                            max_tilt_rad=np.deg2rad(cfg.table_max_tilt_deg), seed=cfg.seed)
    height = plane.height(P)
    thr = max(cfg.min_height_m, cfg.noise_k * plane.sigma_m)
    lap("table")

    mask = ok & (height > thr) & (height < cfg.max_height_m)
    if cfg.opening:
        mask = _open_square(mask)
    lap("mask")

    # Links between 4-neighbours: depth-continuous and of the same chromaticity.
    step2 = np.float32(cfg.edge_step_m ** 2)
    dpx = P[:, 1:] - P[:, :-1]
    cont_x = np.einsum("ijk,ijk->ij", dpx, dpx) <= step2
    dpy = P[1:, :] - P[:-1, :]
    cont_y = np.einsum("ijk,ijk->ij", dpy, dpy) <= step2
    same_x, same_y = _same_colour_links(rgb, cfg.chroma_step, cfg.chroma_min_sum)
    link_x = mask[:, 1:] & mask[:, :-1] & cont_x & same_x
    link_y = mask[1:, :] & mask[:-1, :] & cont_y & same_y
    labels, n = _label_with_cuts(mask, link_x, link_y)
    min_px = max(1, int(round(cfg.min_pixels * (h * w) / (640.0 * 480.0))))
    labels, n = _absorb_small(labels, n, min_px, mask, same_x, same_y)
    labels, n = _merge_markings(labels, n, cont_x, cont_y)
    lap("label")

    pad = 4
    # Holes a component may claim: pixels with no depth or within 1 cm of the table (a
    # container's floor: within the noise of the table, or taken off by the opening),
    # not the stray higher pixels that the opening or the flying-pixel test took from
    # the outline of an object lying inside it.
    claimable = (~valid | (ok & (height <= HOLE_MAX_HEIGHT_M))) & ~gripper
    parts = _components(labels, claimable, rgb, depth, P[..., 2], ok, pad)
    fx = float(np.asarray(obs.intrinsics.K)[0, 0])
    parts = _merge_occluded_splits(parts, labels, depth, fx, cfg.max_occluder_gap_m)
    tops = {p["label"]: p["top_z"] for p in parts}
    lap("components")

    candidates: list[Candidate] = []
    touch_gripper = _dilate_square(gripper, 2) if gripper.any() else gripper
    for part in parts:
        (r0, r1, c0, c1), m, name = part["crop"], part["mask"], part["colour"]
        ok_c = ok[r0:r1, c0:c1]
        P_c = P[r0:r1, c0:c1]
        sel = m & ok_c
        if sel.sum() < 3:
            continue
        pts = P_c[sel].astype(float)
        cols = rgb[r0:r1, c0:c1][sel]
        cx, cy = _rank(pts[::8, 0], 50.0), _rank(pts[::8, 1], 50.0)
        table_z = plane.z_at(cx, cy)
        low_z = _rank(pts[::4, 2], 2.0)
        support = _support_z_crop(m, P_c, ok_c, labels, cont_x, cont_y, tops,
                                  part["crop"], low_z, table_z)
        edge = sel & ~_erode_square(m)
        try:
            geom = object_geometry(pts, cols, table_z_m=support,
                                   outline_m=P_c[edge].astype(float))
        except ValueError:
            continue
        shape, scores = classify_shape(pts, geom)
        full = np.zeros((h, w), dtype=bool)
        full[r0:r1, c0:c1] = m
        rows = np.flatnonzero(m.any(axis=1))
        colsi = np.flatnonzero(m.any(axis=0))
        box = np.array([c0 + colsi[0], r0 + rows[0], c0 + colsi[-1] + 1, r0 + rows[-1] + 1],
                       dtype=float)
        truncated = bool(box[0] <= 0 or box[1] <= 0 or box[2] >= w or box[3] >= h)
        near_grip = m & touch_gripper[r0:r1, c0:c1]
        candidates.append(Candidate(
            mask=full, points_m=pts, rgb=cols, geometry=geom, colour=name, shape=shape,
            shape_scores=scores, box_xyxy=box, pixel_count=int(m.sum()), truncated=truncated,
            occluded=bool(near_grip.any()), support_z_m=support))
    candidates = _merge_container_parts(candidates, P, ok, rgb, touch_gripper)
    final = np.zeros((h, w), dtype=np.int32)
    candidates.sort(key=lambda c: -c.pixel_count)
    for i, c in enumerate(candidates, start=1):
        final[c.mask & (final == 0)] = i
    lap("candidates")
    times["total"] = sum(times.values())
    log.debug("segmentation: %d candidates, table sigma %.2f mm, %.1f ms",
              len(candidates), plane.sigma_m * 1e3, times["total"])
    return Segmentation(candidates, plane, final, mask, gripper, thr, times)


def _components(labels: np.ndarray, claimable: np.ndarray, rgb: np.ndarray, depth: np.ndarray,
                z: np.ndarray, ok: np.ndarray, pad: int) -> list[dict]:
    """Per label: crop box, crop mask with holes filled, colour name, median depth, top z.

    Hole pixels are taken only when no other component owns them and ``claimable``
    allows it, and are written into ``labels`` so later steps see the filled masks.
    """
    h, w = labels.shape
    parts = []
    for k, sl in enumerate(ndimage.find_objects(labels), start=1):
        if sl is None:
            continue
        r0, r1 = max(sl[0].start - pad, 0), min(sl[0].stop + pad, h)
        c0, c1 = max(sl[1].start - pad, 0), min(sl[1].stop + pad, w)
        lab_c = labels[r0:r1, c0:c1]
        m = lab_c == k
        holes = ndimage.binary_fill_holes(m) & ~m & (lab_c == 0) & claimable[r0:r1, c0:c1]
        if holes.any():
            m |= holes
            lab_c[holes] = k
        sel = m & ok[r0:r1, c0:c1]
        d = depth[r0:r1, c0:c1][sel]
        zz = z[r0:r1, c0:c1][sel]
        name, _ = dominant_colour(rgb[r0:r1, c0:c1][m])
        parts.append({"label": k, "crop": (r0, r1, c0, c1), "mask": m, "colour": name,
                      "depth": _rank(d[::4], 50.0) if len(d) else float("nan"),
                      "top_z": _rank(zz[::4], 99.0) if len(zz) else float("nan")})
    return parts


def _boundary_pixels(m: np.ndarray, limit: int = 400) -> np.ndarray:
    """(K, 2) float (row, col) of the mask's boundary pixels, at most ``limit`` (even stride)."""
    inner = m.copy()
    inner[1:, :] &= m[:-1, :]
    inner[:-1, :] &= m[1:, :]
    inner[:, 1:] &= m[:, :-1]
    inner[:, :-1] &= m[:, 1:]
    rc = np.argwhere(m & ~inner).astype(float)
    return rc[:: max(1, -(-len(rc) // limit))]


def _merge_occluded_splits(parts: list[dict], labels: np.ndarray, depth: np.ndarray,
                           fx: float, max_gap_m: float) -> list[dict]:
    """Join two same-coloured components that an object in front of them splits apart.

    Components A and B of the same colour name are one object seen on both sides of an
    occluder (a banana lying across a plate, a cube standing on a cube) when they come
    within ``max_gap_m`` (at their depth, in pixels) of each other and the straight
    image segments across their narrowest gap (every pair of boundary pixels within
    2 px of the smallest distance) run mostly (>= 50 % of their inner pixels, for at
    least half of the segments) over pixels of other components that are nearer to the
    camera than both. Two same-coloured objects *next to* each other have the table
    between them, and components that touch were cut apart on purpose (a colour or depth
    edge), so both stay apart. Transitive (union-find over the pairs).
    """
    n = len(parts)
    if n < 2 or max_gap_m <= 0:
        return parts
    h, w = labels.shape
    parent = list(range(n))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    bounds: dict[int, np.ndarray] = {}
    for i in range(n):
        for j in range(i + 1, n):
            a, b = parts[i], parts[j]
            if a["colour"] != b["colour"] or root(i) == root(j):
                continue
            d_ab = np.nanmin([a["depth"], b["depth"]])
            if not np.isfinite(d_ab) or d_ab <= 0:
                continue
            gap_px = max_gap_m * fx / d_ab
            (ar0, ar1, ac0, ac1), (br0, br1, bc0, bc1) = a["crop"], b["crop"]
            if (ar0 - gap_px >= br1 or br0 - gap_px >= ar1 or ac0 - gap_px >= bc1
                    or bc0 - gap_px >= ac1):
                continue
            for k in (i, j):
                if k not in bounds:
                    r0, _, c0, _ = parts[k]["crop"]
                    bounds[k] = _boundary_pixels(parts[k]["mask"]) + np.array([r0, c0])
            pa, pb = bounds[i], bounds[j]
            if len(pa) == 0 or len(pb) == 0:
                continue
            dist = np.sqrt(((pa[:, None, :] - pb[None, :, :]) ** 2).sum(axis=2))
            d_min = float(dist.min())
            if d_min <= 1.5 or d_min > gap_px:
                continue
            ii, jj = np.nonzero(dist <= d_min + 2.0)
            if len(ii) > 24:
                pick = np.linspace(0, len(ii) - 1, 24).astype(int)
                ii, jj = ii[pick], jj[pick]
            crossing = 0
            for p0, p1 in zip(pa[ii], pb[jj]):
                steps = int(np.ceil(np.hypot(*(p1 - p0))))
                t = np.arange(1, steps) / steps
                rr = np.rint(p0[0] + t * (p1[0] - p0[0])).astype(int)
                cc = np.rint(p0[1] + t * (p1[1] - p0[1])).astype(int)
                lab = labels[rr, cc]
                inner = (lab != a["label"]) & (lab != b["label"])
                if not inner.any():
                    continue
                dz = depth[rr, cc]
                front = inner & (lab > 0) & (dz > 0) & (dz < d_ab - 0.005)
                if front.sum() >= 0.5 * inner.sum():
                    crossing += 1
            if crossing >= 0.5 * len(ii):
                parent[root(j)] = root(i)
    groups: dict[int, list[int]] = {}
    for i in range(n):
        groups.setdefault(root(i), []).append(i)
    if all(len(g) == 1 for g in groups.values()):
        return parts
    merged = []
    for members in groups.values():
        if len(members) == 1:
            merged.append(parts[members[0]])
            continue
        keep = parts[members[0]]
        r0 = min(parts[i]["crop"][0] for i in members)
        r1 = max(parts[i]["crop"][1] for i in members)
        c0 = min(parts[i]["crop"][2] for i in members)
        c1 = max(parts[i]["crop"][3] for i in members)
        lab = labels[r0:r1, c0:c1]
        m = np.isin(lab, [parts[i]["label"] for i in members])
        lab[m] = keep["label"]
        merged.append({"label": keep["label"], "crop": (r0, r1, c0, c1), "mask": m,
                       "colour": keep["colour"],
                       "depth": float(np.nanmin([parts[i]["depth"] for i in members])),
                       "top_z": float(np.nanmax([parts[i]["top_z"] for i in members]))})
    return merged


def _support_z_crop(m, P_c, ok_c, labels, cont_x, cont_y, tops, crop, low_z, table_z) -> float:
    """:func:`_support_z` on the crop rows r0:r1, cols c0:c1 of the full-image arrays."""
    r0, r1, c0, c1 = crop
    cx = cont_x[r0:r1, c0:max(c1 - 1, c0)]
    cy = cont_y[r0:max(r1 - 1, r0), c0:c1]
    return _support_z(m, P_c, ok_c & ~m, ok_c & m, labels[r0:r1, c0:c1], cx, cy, tops,
                      low_z, table_z)


def _merge_container_parts(cands: list[Candidate], P: np.ndarray, ok: np.ndarray,
                           rgb: np.ndarray, touch_gripper: np.ndarray) -> list[Candidate]:
    """Join touching same-coloured pieces that together make an open-top container.

    A deep container's inner walls are steep, so the depth-edge cut can separate its
    floor from its walls (a basket seen from above: a brown floor and brown wall
    strips). Two pieces of one colour whose masks touch are joined when their union is
    an open-top concave shape and neither piece is one on its own.
    """
    changed = True
    while changed:
        changed = False
        for i in range(len(cands)):
            a = cands[i]
            if a.shape == "open_top_concave":
                continue
            grown = _dilate_square(a.mask, 2)
            for j in range(len(cands)):
                b = cands[j]
                if j == i or b.colour != a.colour or not (grown & b.mask).any():
                    continue
                merged = _union_candidate(a, b, P, ok, rgb, touch_gripper)
                if merged is not None and merged.shape == "open_top_concave":
                    cands = [c for k, c in enumerate(cands) if k not in (i, j)] + [merged]
                    changed = True
                    break
            if changed:
                break
    return cands


def _union_candidate(a: Candidate, b: Candidate, P: np.ndarray, ok: np.ndarray,
                     rgb: np.ndarray, touch_gripper: np.ndarray) -> Optional[Candidate]:
    m = a.mask | b.mask
    sel = m & ok
    if sel.sum() < 3:
        return None
    pts = P[sel].astype(float)
    cols = rgb[sel]
    support = min(a.support_z_m, b.support_z_m)
    edge = sel & ~_erode_square(m)
    try:
        geom = object_geometry(pts, cols, table_z_m=support, outline_m=P[edge].astype(float))
    except ValueError:
        return None
    shape, scores = classify_shape(pts, geom)
    h, w = m.shape
    box = np.array([min(a.box_xyxy[0], b.box_xyxy[0]), min(a.box_xyxy[1], b.box_xyxy[1]),
                    max(a.box_xyxy[2], b.box_xyxy[2]), max(a.box_xyxy[3], b.box_xyxy[3])])
    truncated = bool(box[0] <= 0 or box[1] <= 0 or box[2] >= w or box[3] >= h)
    return Candidate(mask=m, points_m=pts, rgb=cols, geometry=geom, colour=a.colour,
                     shape=shape, shape_scores=scores, box_xyxy=box,
                     pixel_count=int(m.sum()), truncated=truncated,
                     occluded=bool((m & touch_gripper).any()), support_z_m=support)


def segment_objects(obs: Observation,
                    config: Optional[SegmentationConfig] = None) -> list[Candidate]:
    """The object candidates of one frame, largest first (see :func:`segment_frame`)."""
    return segment_frame(obs, config).candidates
