"""perception/geometry.py: back-projection, the table plane and object boxes on synthetic data."""

from __future__ import annotations

import numpy as np
import pytest

from unimanip.embodiment import CameraIntrinsics, Observation
from unimanip.geometry import pose_from_rpy
from unimanip.perception.geometry import (
    GRASP_MIN_HEIGHT_M,
    fit_table_plane,
    masked_points,
    object_geometry,
    points_image,
    table_plane,
)

INTR = CameraIntrinsics(width=8, height=6, fx=500.0, fy=480.0, cx=3.5, cy=2.25)


def _obs(depth: np.ndarray, base_T_camera: np.ndarray, rgb=None) -> Observation:
    h, w = depth.shape
    if rgb is None:
        rgb = np.arange(h * w * 3, dtype=np.uint8).reshape(h, w, 3)
    return Observation(rgb=rgb, depth=depth.astype(np.float32), intrinsics=INTR,
                       base_T_camera=base_T_camera, joint_positions=np.zeros(6),
                       gripper_opening_m=0.05, base_T_tcp=np.eye(4))


def _camera_pose() -> np.ndarray:
    # Looking down (optical z = base -z) from 0.5 m, with a little roll and yaw.
    return pose_from_rpy((0.30, -0.05, 0.50), (np.pi + 0.1, 0.05, 0.4))


# --------------------------------------------------------------------------- back-projection


def test_pixel_backprojection_matches_hand_computation():
    T = _camera_pose()
    depth = np.zeros((6, 8), np.float32)
    u, v, d = 5, 1, 0.4375  # exact in float32, the dtype of depth images
    depth[v, u] = d
    # By hand: x = d (u - cx) / fx, y = d (v - cy) / fy, z = d in the optical frame.
    p_cam = np.array([d * (u - 3.5) / 500.0, d * (v - 2.25) / 480.0, d, 1.0])
    expected = (T @ p_cam)[:3]
    P = points_image(depth, INTR.K, T)
    np.testing.assert_allclose(P[v, u], expected, atol=1e-6)
    pts, rgb = masked_points(_obs(depth, T), np.ones((6, 8), bool))
    assert pts.shape == (1, 3) and rgb.shape == (1, 3)
    np.testing.assert_allclose(pts[0], expected, atol=1e-9)


def test_masked_points_follow_the_mask_and_skip_missing_depth():
    rng = np.random.default_rng(1)
    T = _camera_pose()
    depth = rng.uniform(0.3, 0.6, (6, 8)).astype(np.float32)
    depth[2, 3] = 0.0  # no value
    mask = rng.random((6, 8)) < 0.6
    mask[2, 3] = True
    obs = _obs(depth, T)
    pts, rgb = masked_points(obs, mask)
    sel = mask & (depth > 0)
    assert len(pts) == sel.sum()
    np.testing.assert_allclose(pts, points_image(depth, INTR.K, T)[sel], atol=1e-5)
    np.testing.assert_array_equal(rgb, obs.rgb[sel])  # same row order as the points
    with pytest.raises(ValueError):
        masked_points(obs, np.ones((5, 8), bool))


# --------------------------------------------------------------------------- object geometry


def _box_surface(centre_xy, yaw, size, step=0.001, rng=None, noise=0.0005):
    """Points a camera above sees of a box resting on z = 0: the top and two sides."""
    L, W, H = size
    s, t = np.meshgrid(np.arange(-L / 2, L / 2 + 1e-9, step), np.arange(-W / 2, W / 2 + 1e-9, step))
    top = np.stack([s.ravel(), t.ravel(), np.full(s.size, H)], 1)
    zs = np.arange(0.0, H, step)
    ss, zz = np.meshgrid(np.arange(-L / 2, L / 2 + 1e-9, step), zs)
    side1 = np.stack([ss.ravel(), np.full(ss.size, -W / 2), zz.ravel()], 1)
    tt, zz = np.meshgrid(np.arange(-W / 2, W / 2 + 1e-9, step), zs)
    side2 = np.stack([np.full(tt.size, -L / 2), tt.ravel(), zz.ravel()], 1)
    local = np.concatenate([top, side1[::3], side2[::3]])
    c, sn = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -sn, 0], [sn, c, 0], [0, 0, 1]])
    pts = local @ R.T + np.array([centre_xy[0], centre_xy[1], 0.0])
    if rng is not None:
        pts = pts + rng.normal(0, noise, pts.shape)
    return pts


def _check_rotation(R):
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-9)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-9)


def test_object_geometry_of_a_box_at_a_known_pose():
    rng = np.random.default_rng(0)
    yaw = np.deg2rad(30.0)
    pts = _box_surface((0.40, -0.10), yaw, (0.10, 0.04, 0.05), rng=rng)
    # A few flying pixels far from the object must not move anything.
    pts = np.concatenate([pts, [[0.60, 0.10, 0.03], [0.20, -0.30, 0.01], [0.41, -0.09, 0.20]]])
    g = object_geometry(pts, table_z_m=0.0)

    np.testing.assert_allclose(g.centroid_m[:2], [0.40, -0.10], atol=0.002)
    assert g.centroid_m[2] == pytest.approx(0.025, abs=0.002)  # middle of [table, top]
    assert g.top_z_m == pytest.approx(0.05, abs=0.002)
    # Robust (2-98 %) spans: within 5 % of the true sides.
    np.testing.assert_allclose(g.extents_m, [0.10, 0.04, 0.05], rtol=0.05)
    _check_rotation(g.axes)
    long_axis = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    assert abs(g.axes[:, 0] @ long_axis) == pytest.approx(1.0, abs=1e-3)
    np.testing.assert_allclose(g.axes[:, 2], [0, 0, 1])
    np.testing.assert_allclose(g.pose[:3, 3], g.centroid_m)

    G = g.grasp_T
    _check_rotation(G[:3, :3])
    np.testing.assert_allclose(G[:3, 2], [0, 0, -1], atol=1e-12)  # approach down
    assert abs(G[:3, 0] @ long_axis) == pytest.approx(1.0, abs=1e-3)  # x along the long side
    narrow = np.array([-np.sin(yaw), np.cos(yaw), 0.0])
    assert abs(G[:3, 1] @ narrow) == pytest.approx(1.0, abs=1e-3)  # fingers close across it
    np.testing.assert_allclose(G[:3, 3], [0.40, -0.10, 0.025], atol=0.002)
    assert g.aperture_m == pytest.approx(0.04, rel=0.06)
    assert g.n_points >= len(pts) - 10


def test_cube_axes_follow_its_faces_not_a_diagonal():
    yaw = np.deg2rad(20.0)
    g = object_geometry(_box_surface((0.35, 0.05), yaw, (0.04, 0.04, 0.04),
                                     rng=np.random.default_rng(2)))
    angle = np.rad2deg(np.arctan2(g.axes[1, 0], g.axes[0, 0])) % 90.0
    assert min(abs(angle - 20.0), 90 - abs(angle - 20.0)) < 3.0
    np.testing.assert_allclose(g.extents_m[:2], [0.04, 0.04], rtol=0.06)
    assert g.aperture_m < 0.043


def test_object_geometry_uses_the_support_height_and_a_minimum_grasp_height():
    pts = _box_surface((0.3, 0.0), 0.0, (0.05, 0.05, 0.04)) + [0, 0, 0.04]  # on a 4 cm cube
    g = object_geometry(pts, table_z_m=0.04)
    assert g.extents_m[2] == pytest.approx(0.04, abs=0.002)
    assert g.centroid_m[2] == pytest.approx(0.06, abs=0.002)
    flat = object_geometry(_box_surface((0.3, 0.0), 0.0, (0.12, 0.10, 0.01)))
    assert flat.grasp_T[2, 3] == pytest.approx(GRASP_MIN_HEIGHT_M)
    with pytest.raises(ValueError):
        object_geometry(np.zeros((2, 3)))


def test_object_geometry_mean_colour_and_determinism():
    pts = _box_surface((0.3, 0.1), 0.3, (0.06, 0.03, 0.03), rng=np.random.default_rng(3))
    rgb = np.tile(np.array([[200, 100, 10]], np.uint8), (len(pts), 1))
    a, b = object_geometry(pts, rgb), object_geometry(pts, rgb)
    np.testing.assert_allclose(a.mean_rgb, [200, 100, 10])
    np.testing.assert_array_equal(a.grasp_T, b.grasp_T)
    with pytest.raises(ValueError):
        object_geometry(pts, rgb[:-1])


def test_outline_points_give_the_full_footprint_of_a_round_object():
    # The top of a 50 mm sphere on a 1 mm grid, and the points of its silhouette.
    R = 0.025
    s, t = np.meshgrid(np.arange(-R, R, 0.001), np.arange(-R, R, 0.001))
    inside = s * s + t * t < R * R
    top = np.column_stack([0.4 + s[inside], t[inside],
                           R + np.sqrt(R * R - s[inside] ** 2 - t[inside] ** 2)])
    ang = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    outline = np.column_stack([0.4 + R * np.cos(ang), R * np.sin(ang), np.full(200, R)])
    plain = object_geometry(top)
    full = object_geometry(top, outline_m=outline)
    # The 2-98 % span of a disc's points is ~12 % short of its diameter; its outline's is not.
    assert plain.extents_m[0] == pytest.approx(0.88 * 2 * R, abs=0.002)
    np.testing.assert_allclose(full.extents_m, [2 * R, 2 * R, 2 * R], atol=0.001)
    np.testing.assert_allclose(full.centroid_m, [0.4, 0.0, R], atol=0.001)
    assert full.aperture_m == pytest.approx(2 * R, abs=0.001)


# --------------------------------------------------------------------------- table plane


def test_ransac_table_plane_on_noisy_cluttered_points():
    rng = np.random.default_rng(4)
    n_true = np.array([0.02, -0.01, 1.0])
    n_true /= np.linalg.norm(n_true)
    off_true = 0.003

    def on_plane(xy, lift=0.0):
        z = (off_true - n_true[0] * xy[:, 0] - n_true[1] * xy[:, 1]) / n_true[2] + lift
        return np.column_stack([xy, z])

    table = on_plane(rng.uniform([0.1, -0.3], [0.7, 0.3], (6000, 2)))
    table[:, 2] += rng.normal(0, 0.001, len(table))
    # A plate floor 5 mm above the table (a parallel surface that must not tilt the fit),
    # objects on top, and a vertical wall.
    floor = on_plane(rng.uniform([0.45, 0.05], [0.6, 0.2], (1500, 2)), 0.005)
    objects = np.column_stack([rng.uniform(0.2, 0.6, (2500, 2)), rng.uniform(0.01, 0.09, 2500)])
    wall = np.column_stack([np.full(800, 0.75), rng.uniform(-0.3, 0.3, 800),
                            rng.uniform(0, 0.3, 800)])
    pts = rng.permutation(np.concatenate([table, floor, objects, wall]))

    plane = fit_table_plane(pts)
    angle = np.degrees(np.arccos(min(1.0, plane.normal @ n_true)))
    assert angle < 0.3
    assert plane.offset_m == pytest.approx(off_true, abs=0.0005)
    assert plane.sigma_m == pytest.approx(0.001, rel=0.3)
    assert plane.height(np.array([[0.4, 0.0, plane.z_at(0.4, 0.0) + 0.02]]))[0] == \
        pytest.approx(0.02, abs=1e-4)
    n, off = table_plane(pts)  # deterministic: the same answer every call
    np.testing.assert_array_equal(n, plane.normal)
    assert off == plane.offset_m


def test_table_plane_refuses_points_without_a_horizontal_plane():
    rng = np.random.default_rng(5)
    wall = np.column_stack([np.full(500, 0.5), rng.uniform(-0.3, 0.3, 500),
                            rng.uniform(0, 0.3, 500)])
    with pytest.raises(ValueError):
        fit_table_plane(wall)
    with pytest.raises(ValueError):
        fit_table_plane(np.zeros((2, 3)))


# --------------------------------------------------------------------------- outlines


def _grid(xmin, xmax, ymin, ymax, step=0.002):
    xs, ys = np.meshgrid(np.arange(xmin, xmax + 1e-9, step), np.arange(ymin, ymax + 1e-9, step))
    return np.column_stack([xs.ravel(), ys.ravel()])


@pytest.mark.parametrize("yaw", [0.0, 0.4, 1.2])
def test_footprint_fill_tells_a_rectangle_from_a_disc(yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s], [s, c]])
    rect = _grid(-0.10, 0.10, -0.06, 0.06)
    rect_edge = rect[(np.abs(rect[:, 0]) > 0.099) | (np.abs(rect[:, 1]) > 0.059)]
    disc = _grid(-0.08, 0.08, -0.08, 0.08)
    disc_edge = disc[np.abs(np.hypot(*disc.T) - 0.079) < 0.001]
    disc = disc[np.hypot(*disc.T) <= 0.08]
    # as segmentation passes it: the mask's outline gives the footprint's extent
    for xy, edge, lo, hi in ((rect, rect_edge, 0.97, 1.0001), (disc, disc_edge, 0.75, 0.83)):
        P, O = (np.column_stack([a @ R.T + [0.4, 0.1], np.full(len(a), 0.05)]) for a in (xy, edge))
        g = object_geometry(P, outline_m=O)
        assert lo <= g.footprint_fill <= hi, (g.footprint_fill, lo, hi)


def test_footprint_solidity_of_a_bar_on_posts_and_of_a_solid_block():
    bar = _grid(0.38, 0.40, -0.05, 0.05)                 # 2 cm x 10 cm bar
    posts = np.vstack([_grid(0.40, 0.45, -0.05, -0.038), _grid(0.40, 0.45, 0.038, 0.05)])
    handle = np.vstack([bar, posts])
    block = _grid(0.38, 0.45, -0.05, 0.05)
    for xy, lo, hi in ((handle, 0.35, 0.6), (block, 0.9, 1.0)):
        P = np.column_stack([xy, np.full(len(xy), 0.07)])
        assert lo <= object_geometry(P).footprint_solidity <= hi


def test_table_plane_is_the_lowest_big_plane_not_a_top_filling_the_view():
    rng = np.random.default_rng(3)
    table = np.column_stack([rng.uniform(0.2, 0.6, 1500), rng.uniform(-0.2, 0.2, 1500),
                             rng.normal(0.0, 0.001, 1500)])
    top = np.column_stack([rng.uniform(0.3, 0.6, 4000), rng.uniform(-0.15, 0.15, 4000),
                           rng.normal(0.13, 0.001, 4000)])   # a cabinet top, most of the view
    plane = fit_table_plane(np.vstack([table, top]))
    assert abs(plane.offset_m) < 0.003 and plane.normal[2] > 0.99
    # without the table in view the top is all there is
    assert abs(fit_table_plane(top).offset_m - 0.13) < 0.003
