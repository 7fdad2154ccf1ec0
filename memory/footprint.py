"""Top-down footprints of boxes in the base frame: the geometry behind SOSG relations.

Pure functions on (4, 4) poses, (3,) box extents and 2-D convex polygons in the base
frame's xy plane (metres): footprints, vertical spans, containment, overlap and gaps.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np


def box_corners_m(pose: np.ndarray, extents_m: np.ndarray) -> np.ndarray:
    """(8, 3) corners in F_b of the box of side lengths ``extents_m`` centred at ``pose``."""
    half = np.asarray(extents_m, dtype=float) / 2.0
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    local = signs * half
    return local @ np.asarray(pose)[:3, :3].T + np.asarray(pose)[:3, 3]


def convex_hull_xy(points: np.ndarray) -> np.ndarray:
    """(M, 2) counter-clockwise convex hull of 2-D points (Andrew's monotone chain); a
    degenerate input gives 1 or 2 points."""
    pts = sorted({(float(x), float(y)) for x, y in np.asarray(points)[:, :2]})
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-15:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-15:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def footprint_xy(pose: np.ndarray, extents_m: np.ndarray) -> np.ndarray:
    """(M, 2) convex footprint of the box in the base xy plane (its top-down shadow)."""
    return convex_hull_xy(box_corners_m(pose, extents_m))


def vertical_span_m(pose: np.ndarray, extents_m: np.ndarray) -> tuple[float, float]:
    """(bottom, top) heights of the box in F_b, metres."""
    z = box_corners_m(pose, extents_m)[:, 2]
    return float(z.min()), float(z.max())


def polygon_area_m2(poly: np.ndarray) -> float:
    """Area of a simple polygon (shoelace), square metres."""
    if len(poly) < 3:
        return 0.0
    x, y = poly[:, 0], poly[:, 1]
    return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def point_in_convex_xy(point: Sequence[float], poly: np.ndarray, eps: float = 1e-9) -> bool:
    """True if the 2-D ``point`` lies in (or on the boundary of) a CCW convex polygon."""
    p = np.asarray(point, dtype=float)[:2]
    if len(poly) < 3:
        return _point_segment_distance(p, poly[0], poly[-1]) <= eps
    a, b = poly, np.roll(poly, -1, axis=0)
    cross = (b[:, 0] - a[:, 0]) * (p[1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (p[0] - a[:, 0])
    return bool(np.all(cross >= -eps))


def _edges_of(poly: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    if len(poly) == 1:
        return [(poly[0], poly[0])]
    if len(poly) == 2:
        return [(poly[0], poly[1])]
    return [(poly[i], poly[(i + 1) % len(poly)]) for i in range(len(poly))]


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    denom = float(ab @ ab)
    t = 0.0 if denom == 0.0 else float(np.clip((p - a) @ ab / denom, 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


def polygons_overlap_xy(P: np.ndarray, Q: np.ndarray, eps: float = 1e-9) -> bool:
    """True if two convex polygons intersect (touching counts), by separating axes."""
    axes = []
    for poly in (P, Q):
        for a, b in _edges_of(poly):
            d = b - a
            if np.hypot(*d) > 0:
                axes.append(np.array([-d[1], d[0]]))
                axes.append(d)  # the edge direction separates degenerate segments
    if not axes:  # both single points
        return bool(np.linalg.norm(P[0] - Q[0]) <= eps)
    for n in axes:
        n = n / np.hypot(*n)
        p, q = P @ n, Q @ n
        if p.max() < q.min() - eps or q.max() < p.min() - eps:
            return False
    return True


def polygon_gap_m(P: np.ndarray, Q: np.ndarray) -> float:
    """Shortest distance (metres) between two convex polygons; 0 when they overlap."""
    if polygons_overlap_xy(P, Q):
        return 0.0
    # Separated convex sets: the closest pair always involves a vertex of one of them.
    best = math.inf
    for A, B in ((P, Q), (Q, P)):
        for v in A:
            for a, b in _edges_of(B):
                best = min(best, _point_segment_distance(v, a, b))
    return float(best)
