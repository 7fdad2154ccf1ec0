"""Coarse shape class of an object from its points and its box (no learned model).

Classes (:data:`SHAPES`):

- ``flat_disc`` - wide and low: height <= 3 cm and the narrow side at least 2.5 times
  the height, with a rim or a dip in the middle (plates, saucers, trays, pans; a
  frame, whose open middle shows the support).
- ``open_top_concave`` - an open container: the middle of the footprint is clearly
  lower than its rim (bowls, baskets, boxes without a lid).
- ``elongated`` - long and thin: long / narrow horizontal extent >= 1.8 (carrots,
  bananas, cucumbers, the toy sweet pepper).
- ``box`` - a flat top and vertical sides: most points lie at the top height (a cube, a
  closed box, and a flat slab: a pallet, a board, a lying book).
- ``sphere`` - round fruit, balls: the height profile is a dome.

Features, all from F_b points (metres) and the :class:`ObjectGeometry` of the same
points (so its ``extents_m[2]`` runs from the support to the top):

- ``height_m`` = extents z, ``narrow_m`` = extents y, ``ratio`` = extents x / extents y.
- Normalised height ``h = (z - support) / height`` in [0, 1] and normalised elliptical
  radius ``r = sqrt((s / (L/2))^2 + (t / (W/2))^2)`` of each point, with ``s, t`` its
  coordinates along the object's horizontal axes from the centre.
- ``depression`` = (95th percentile of h in the outer band) - (median h for r < 0.35),
  the outer band being the points with ``0.6 <= max(|s|/(L/2), |t|/(W/2)) <= 1`` (a
  square band, so a box-shaped basket's thin walls along its sides are in it): about 0.9
  for a bowl or basket (floor low, rim high), ~0 for a box, negative for a dome. With
  no point in the middle and at least 90 in the band, the middle counts as at the
  support (h = 0): the view sees through it.
- ``dome`` = (median h for r < 0.35) - (median h for 0.6 <= r < 0.95): a sphere's profile
  ``h = (1 + sqrt(1 - r^2)) / 2`` gives ~0.2, a flat top ~0.
- ``top_fraction`` = share of points with ``h >= 0.9`` (within a tenth of the height of
  the top): a box's top face covers most of its footprint (0.7-0.9 seen by the wrist
  camera), a sphere's cap above 0.9 is the disc r < 0.6, a third of it, a cylinder
  lying down about half.

Decision, in this order (the first that holds wins); each class also gets a soft score
in [0, 1] from linear ramps around the same thresholds (``scores``), for callers that
combine shape with other evidence:

1. ``open_top_concave`` if it is deep for its width (height >= 0.2 narrow) and
   concave (rule 3): a bowl 12 cm across and 3 cm deep is a bowl, not a plate, though
   under 3 cm tall. Typical dinnerware (retail catalogue sizes; no standard):
   dinner plates 25-30 cm across and 2-3 cm tall
   (height / width 0.07-0.12), deep pasta plates 0.15-0.2; cereal and soup bowls 15-18
   cm and 6-7 cm deep (0.35-0.45), shallow serving bowls about 0.25. 0.2 lies between
   (the renders measured 0.11 for an 18 cm plate, 0.23 for a 12 x 3 cm bowl).
2. ``flat_disc`` if height <= 0.03 m and narrow >= 2.5 height, unless its top is flat
   and full (no rim: depression < 0.25, top_fraction >= 0.6, dome < 0.05): a slab is a
   ``box`` (a pallet's or a board's top, 0.87-1.0 of its points at the top, a plate's
   0.07-0.1 on the renders).
3. ``open_top_concave`` if depression >= 0.25 and depression * height >= 0.01 m.
4. ``elongated`` if ratio >= 1.8. The usual rule of thumb is 2; 1.8 (midway between
   the two closest library objects) keeps the 90 x 48 mm sweet pepper (1.88; measured
   1.82-1.91 by the wrist camera at 160x120 to 640x480) and leaves out the 90 x 52 mm
   carambola (1.73; measured 1.66-1.76) and the mango (1.54; measured 1.48-1.53). The
   margin is thin on both sides, so ``scores["elongated"]`` ramps from 0 at 1.6 to 1
   at 1.8 for callers that weigh shape against other evidence.
5. ``box`` if top_fraction >= 0.6 and dome < 0.05 (a flat top), else ``sphere`` (a
   round or irregular top: fruit, a short cylinder lying down).
"""

from __future__ import annotations

import numpy as np

from unimanip.perception.types import ObjectGeometry

__all__ = ["SHAPES", "ShapeThresholds", "THRESHOLDS", "classify_shape", "shape_features"]

SHAPES: tuple[str, ...] = ("sphere", "elongated", "flat_disc", "open_top_concave", "box")


class ShapeThresholds:
    """The decision thresholds (see the module docstring); metres or dimensionless."""

    flat_max_height_m = 0.03
    flat_min_width_over_height = 2.5
    concave_min_height_over_width = 0.2
    concave_min_depression = 0.25
    concave_min_depth_m = 0.01
    elongated_min_ratio = 1.8
    box_min_top_fraction = 0.6
    box_max_dome = 0.05
    centre_radius = 0.35
    outer_radius = (0.6, 1.0)
    top_band = 0.9


THRESHOLDS = ShapeThresholds()
_OPEN_MIDDLE_MIN_BAND = 30
"""An empty middle is open (seen through) only with at least 3 x this many points in the
band around it (set by hand, not tuned: three times the 30 raised points the ring check
of :mod:`unimanip.perception.rings` needs; fewer is a sliver, not an outline)."""
_MAX_POINTS = 4096
"""Features use at most this many points (an even stride over the given ones)."""


def _ramp(x: float, a: float, b: float) -> float:
    """0 at ``a``, 1 at ``b``, linear between (``a > b`` for a falling ramp)."""
    if not np.isfinite(x):
        return 0.0
    return float(np.clip((x - a) / (b - a), 0.0, 1.0))


def _rank(x: np.ndarray, q: float) -> float:
    """The order statistic of 1-D ``x`` nearest to percentile ``q`` (a fast percentile)."""
    k = int(round(q / 100.0 * (len(x) - 1)))
    return float(np.partition(x, k)[k])


def shape_features(points_m: np.ndarray, geometry: ObjectGeometry) -> dict[str, float]:
    """The features of the module docstring for F_b points (N, 3) and their geometry."""
    th = THRESHOLDS
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) > _MAX_POINTS:
        pts = pts[:: -(-len(pts) // _MAX_POINTS)]
    L, W, H = (float(v) for v in geometry.extents_m)
    support = float(geometry.centroid_m[2] - 0.5 * H)
    feats = {"height_m": H, "long_m": L, "narrow_m": W,
             "ratio": L / W if W > 1e-6 else float("inf"),
             "depression": float("nan"), "dome": float("nan"), "top_fraction": float("nan")}
    if len(pts) < 3 or H <= 1e-6:
        return feats
    d = pts[:, :2] - geometry.centroid_m[:2]
    s = d @ geometry.axes[:2, 0] / max(0.5 * L, 1e-6)
    t = d @ geometry.axes[:2, 1] / max(0.5 * W, 1e-6)
    r = np.hypot(s, t)
    h = (pts[:, 2] - support) / H
    centre = h[r < th.centre_radius]
    r_sq = np.maximum(np.abs(s), np.abs(t))
    outer = h[(r_sq >= th.outer_radius[0]) & (r_sq <= th.outer_radius[1])]
    ring = h[(r >= th.outer_radius[0]) & (r < 0.95)]
    # Nothing of the object in the middle while its band holds points: the view sees
    # through it to below its lowest point (a box whose thin floor the table plane took,
    # a frame): its middle is as low as its support.
    open_middle = len(centre) < 3 and len(outer) >= 3 * _OPEN_MIDDLE_MIN_BAND
    h_centre = _rank(centre, 50.0) if len(centre) >= 3 else 0.0 if open_middle else float("nan")
    if len(outer) >= 3 and np.isfinite(h_centre):
        feats["depression"] = _rank(outer, 95.0) - h_centre
    if len(ring) >= 3 and np.isfinite(h_centre):
        feats["dome"] = h_centre - _rank(ring, 50.0)
    feats["top_fraction"] = float(np.mean(h >= th.top_band))
    return feats


def classify_shape(points_m: np.ndarray, geometry: ObjectGeometry) -> tuple[str, dict]:
    """``(shape, scores)``: the class of :data:`SHAPES` and a soft score for each.

    ``points_m`` (N, 3) are the object's F_b points (metres) and ``geometry`` their
    :func:`unimanip.perception.geometry.object_geometry`. Deterministic; see the module
    docstring for the features and the thresholds (:func:`shape_features` gives the
    raw features).
    """
    th = THRESHOLDS
    f = shape_features(points_m, geometry)
    H, W, ratio = f["height_m"], f["narrow_m"], f["ratio"]
    dep, dome, top = f["depression"], f["dome"], f["top_fraction"]
    wide = W / H if H > 1e-6 else float("inf")

    flat_s = min(_ramp(H, th.flat_max_height_m + 0.01, th.flat_max_height_m),
                 _ramp(wide, th.flat_min_width_over_height - 0.5, th.flat_min_width_over_height))
    dep_abs = dep * H if np.isfinite(dep) else float("nan")
    concave_s = min(_ramp(dep, th.concave_min_depression - 0.1, th.concave_min_depression),
                    _ramp(dep_abs, th.concave_min_depth_m - 0.005, th.concave_min_depth_m))
    elong_s = _ramp(ratio, th.elongated_min_ratio - 0.2, th.elongated_min_ratio)
    roundish = 1.0 - elong_s
    flat_top = min(_ramp(top, th.box_min_top_fraction - 0.15, th.box_min_top_fraction),
                   _ramp(dome if np.isfinite(dome) else 0.0, th.box_max_dome + 0.03,
                         th.box_max_dome))
    box_s = min(flat_top, roundish)
    sphere_s = min(1.0 - flat_top, roundish)
    rimless = min(flat_top, 1.0 - concave_s)       # a slab: a full flat top, no rim
    deep_s = _ramp(H / W if W > 1e-6 else 0.0, th.concave_min_height_over_width - 0.05,
                   th.concave_min_height_over_width)
    scores = {"sphere": sphere_s, "elongated": elong_s,
              "flat_disc": min(flat_s, 1.0 - rimless, 1.0 - min(concave_s, deep_s)),
              "open_top_concave": concave_s, "box": max(box_s, min(flat_s, rimless))}

    flat = H <= th.flat_max_height_m and wide >= th.flat_min_width_over_height
    concave = (np.isfinite(dep) and dep >= th.concave_min_depression
               and dep_abs >= th.concave_min_depth_m)
    full_top = bool(np.isfinite(top) and top >= th.box_min_top_fraction
                    and not (np.isfinite(dome) and dome >= th.box_max_dome))
    deep = W > 1e-6 and H / W >= th.concave_min_height_over_width
    if concave and deep:
        shape = "open_top_concave"
    elif flat and full_top and not concave:
        shape = "box"
    elif flat:
        shape = "flat_disc"
    elif concave:
        shape = "open_top_concave"
    elif ratio >= th.elongated_min_ratio:
        shape = "elongated"
    elif full_top:
        shape = "box"
    else:
        shape = "sphere"
    return shape, scores
