"""perception/shape.py: shape classes of synthetic top-down point clouds."""

from __future__ import annotations

import numpy as np
import pytest

from unimanip.perception.geometry import object_geometry
from unimanip.perception.shape import SHAPES, classify_shape, shape_features

STEP = 0.001  # 1 mm grid: a top-down view of the table at ~0.45 m sees ~0.7 mm pixels


def _height_map(height_fn, half_x, half_y, centre=(0.4, 0.0), yaw=0.0, noise=0.0008, seed=0):
    """F_b points of the surface ``z = height_fn(s, t)`` (NaN = nothing) seen from above.

    ``s, t`` are local coordinates along the object's axes (rotated by ``yaw``).
    """
    s, t = np.meshgrid(np.arange(-half_x, half_x + 1e-9, STEP),
                       np.arange(-half_y, half_y + 1e-9, STEP))
    z = height_fn(s, t)
    keep = np.isfinite(z)
    s, t, z = s[keep], t[keep], z[keep]
    c, sn = np.cos(yaw), np.sin(yaw)
    x = centre[0] + c * s - sn * t
    y = centre[1] + sn * s + c * t
    pts = np.column_stack([x, y, z])
    return pts + np.random.default_rng(seed).normal(0.0, noise, pts.shape)


def _sphere(r=0.025):
    def f(s, t):
        q = r * r - s * s - t * t
        return np.where(q >= 0, r + np.sqrt(np.maximum(q, 0)), np.nan)
    return _height_map(f, r, r)


def _ellipsoid(a=0.026, b=0.026, c=0.023):
    def f(s, t):
        q = 1 - (s / a) ** 2 - (t / b) ** 2
        return np.where(q >= 0, c + c * np.sqrt(np.maximum(q, 0)), np.nan)
    return _height_map(f, a, b, yaw=0.7)


def _lying_cylinder(length=0.13, r=0.02, yaw=0.5):
    def f(s, t):
        q = r * r - t * t
        return np.where(q >= 0, r + np.sqrt(np.maximum(q, 0)), np.nan)
    return _height_map(f, length / 2, r, yaw=yaw)


def _plate(rim_r=0.09, floor_r=0.065, floor_z=0.005, top=0.02):
    def f(s, t):
        r = np.hypot(s, t)
        z = np.where(r <= floor_r, floor_z,
                     floor_z + (top - floor_z) * (r - floor_r) / (rim_r - 0.005 - floor_r))
        z = np.minimum(z, top)
        return np.where(r <= rim_r, z, np.nan)
    return _height_map(f, rim_r, rim_r)


def _bowl(rim_r=0.08, floor_r=0.05, floor_z=0.006, top=0.06):
    def f(s, t):
        r = np.hypot(s, t)
        z = np.where(r <= floor_r, floor_z,
                     floor_z + (top - floor_z) * (r - floor_r) / (rim_r - 0.005 - floor_r))
        return np.where(r <= rim_r, np.minimum(z, top), np.nan)
    return _height_map(f, rim_r, rim_r)


def _basket(L=0.24, W=0.18, H=0.09, wall=0.006, floor_z=0.008):
    def f(s, t):
        inside = (np.abs(s) < L / 2 - wall) & (np.abs(t) < W / 2 - wall)
        return np.where(inside, floor_z, H)
    pts = _height_map(f, L / 2, W / 2, yaw=0.2)
    return pts


def _cube(a=0.04, yaw=0.3):
    top = _height_map(lambda s, t: np.full(s.shape, a), a / 2, a / 2, yaw=yaw)
    # One side facing the camera, seen obliquely (a strip of points at the face's xy).
    zs = np.arange(0.002, a, 0.002)
    ss, zz = np.meshgrid(np.arange(-a / 2, a / 2, STEP), zs)
    c, sn = np.cos(yaw), np.sin(yaw)
    x = 0.4 + c * ss.ravel() - sn * (-a / 2)
    y = 0.0 + sn * ss.ravel() + c * (-a / 2)
    side = np.column_stack([x, y, zz.ravel()])
    return np.concatenate([top, side])


@pytest.mark.parametrize("make, expected", [
    (_sphere, "sphere"),
    (_ellipsoid, "sphere"),
    (_lying_cylinder, "elongated"),
    (_plate, "flat_disc"),
    (_bowl, "open_top_concave"),
    (_basket, "open_top_concave"),
    (_cube, "box"),
])
def test_shape_of_synthetic_objects(make, expected):
    pts = make()
    geom = object_geometry(pts, table_z_m=0.0)
    shape, scores = classify_shape(pts, geom)
    assert shape == expected, (shape, scores, shape_features(pts, geom))
    assert set(scores) == set(SHAPES)
    assert all(0.0 <= v <= 1.0 for v in scores.values())
    assert scores[expected] == max(scores.values())


def test_a_cylinder_standing_upright_is_not_elongated():
    # 4 cm across, 9 cm tall: a flat round top like a box's, not long in plan view.
    pts = _height_map(lambda s, t: np.where(np.hypot(s, t) <= 0.02, 0.09, np.nan), 0.02, 0.02)
    shape, _ = classify_shape(pts, object_geometry(pts))
    assert shape == "box"


def test_elongation_threshold_and_determinism():
    short = _lying_cylinder(length=0.06, r=0.02)   # 6 x 4 cm: ratio 1.5 -> round
    long = _lying_cylinder(length=0.09, r=0.02)    # 9 x 4 cm: ratio 2.25
    assert classify_shape(short, object_geometry(short))[0] == "sphere"
    assert classify_shape(long, object_geometry(long))[0] == "elongated"
    a = classify_shape(long, object_geometry(long))
    b = classify_shape(long, object_geometry(long))
    assert a == b


def test_too_few_points_fall_back_to_sphere_without_crashing():
    pts = np.array([[0.4, 0.0, 0.01], [0.41, 0.0, 0.02], [0.4, 0.01, 0.015]])
    shape, scores = classify_shape(pts, object_geometry(pts))
    assert shape in SHAPES and set(scores) == set(SHAPES)


# --------------------------------------------------------------------------- containers

@pytest.mark.parametrize("what, make, expected", [
    ("a 12 cm bowl 3 cm deep (CLIPort's): deep for its width, not a plate",
     lambda: _bowl(rim_r=0.06, floor_r=0.04, floor_z=0.004, top=0.03), "open_top_concave"),
    ("a 10 cm bowl 3.5 cm deep", lambda: _bowl(rim_r=0.05, floor_r=0.035, floor_z=0.004,
                                              top=0.035), "open_top_concave"),
    ("a 25 cm bowl 8 cm deep", lambda: _bowl(rim_r=0.125, floor_r=0.07, top=0.08),
     "open_top_concave"),
    ("a 26 cm dinner plate 2.5 cm tall", lambda: _plate(rim_r=0.13, floor_r=0.095, top=0.025),
     "flat_disc"),
    ("a 26 x 18 cm tray with a 2.5 cm rim", lambda: _basket(L=0.26, W=0.18, H=0.025, wall=0.004,
                                                           floor_z=0.004), "flat_disc"),
])
def test_shallow_containers(what, make, expected):
    pts = make()
    geom = object_geometry(pts, table_z_m=0.0)
    shape, scores = classify_shape(pts, geom)
    assert shape == expected, (what, shape, shape_features(pts, geom))
    assert scores[expected] == max(scores.values()), (what, scores)


def _slab(L=0.19, W=0.16, H=0.025, yaw=0.3):
    return _height_map(lambda s, t: np.full(s.shape, H), L / 2, W / 2, yaw=yaw)


def test_a_flat_slab_is_a_box_and_a_plate_stays_a_disc():
    """A pallet's top is flat and full (no rim): a flat box, not a plate-like disc."""
    pts = _slab()
    geom = object_geometry(pts, table_z_m=0.0)
    shape, scores = classify_shape(pts, geom)
    assert shape == "box", shape_features(pts, geom)
    assert scores["box"] > scores["flat_disc"]


def test_an_open_box_whose_floor_is_not_seen_is_open_top():
    """A brown box's thin floor taken with the table: only its walls are left, and the
    view sees through its middle to the support -- open on top, not an unknown middle."""
    box = _basket(L=0.21, W=0.15, H=0.05, wall=0.004, floor_z=0.004)
    walls = box[box[:, 2] > 0.01]
    geom = object_geometry(walls, table_z_m=0.0)
    assert classify_shape(walls, geom)[0] == "open_top_concave", shape_features(walls, geom)
    cube = _cube()
    assert classify_shape(cube, object_geometry(cube, table_z_m=0.0))[0] == "box"
