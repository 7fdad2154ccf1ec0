"""The simulated D435: projection conventions, depth accuracy, noise model, segmentation.

Rendering tests use small images (160x120 or 320x240) and visual-only bodies in one
DIRECT pybullet client; every test removes the bodies it made.
"""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from unimanip.embodiment import CameraIntrinsics
from unimanip.errors import ConfigError
from unimanip.sim.camera import (
    DepthNoiseModel,
    Lighting,
    RGBDCamera,
    backproject,
    d435_intrinsics,
    intrinsics_from_vertical_fov,
    linearize_depth,
    look_at,
    projection_matrix,
    view_matrix,
)

SMALL = d435_intrinsics(160, 120)
MEDIUM = d435_intrinsics(320, 240)


@pytest.fixture
def bodies(client):
    """Makes visual-only bodies in ``client`` and removes them after the test."""
    made: list[int] = []

    def make(shape: int, position, quat_xyzw=(0, 0, 0, 1), rgba=(0.8, 0.8, 0.8, 1),
             **geometry) -> int:
        vs = p.createVisualShape(shape, rgbaColor=list(rgba), physicsClientId=client, **geometry)
        body = p.createMultiBody(0, -1, vs, basePosition=list(map(float, position)),
                                 baseOrientation=list(map(float, quat_xyzw)),
                                 physicsClientId=client)
        made.append(body)
        return body

    yield make
    # Tests may remove some themselves; ids can be reused, so remove what still exists.
    count = p.getNumBodies(physicsClientId=client)
    alive = {p.getBodyUniqueId(i, physicsClientId=client) for i in range(count)}
    for body in set(made) & alive:
        p.removeBody(body, physicsClientId=client)


def in_world(world_T_camera: np.ndarray, point_camera) -> np.ndarray:
    return world_T_camera[:3, :3] @ np.asarray(point_camera, dtype=float) + world_T_camera[:3, 3]


# A general camera pose, so every test also exercises the view matrix.
CAMERA_POSE = look_at(eye=(0.3, -0.2, 0.7), target=(0.6, 0.1, 0.0))


def facing_wall(make, world_T_camera, distance_m, half_m=1.5, rgba=(0.8, 0.8, 0.8, 1)) -> int:
    """A thin box whose front face is the plane z = distance_m of the camera frame."""
    thickness = 0.01
    centre = in_world(world_T_camera, [0.0, 0.0, distance_m + thickness])
    quat = Rotation.from_matrix(world_T_camera[:3, :3]).as_quat()
    return make(p.GEOM_BOX, centre, quat, rgba, halfExtents=[half_m, half_m, thickness])


# --------------------------------------------------------------------------- intrinsics


def test_d435_intrinsics_full_and_scaled():
    k = d435_intrinsics()
    assert (k.width, k.height, k.fx, k.fy, k.cx, k.cy) == (640, 480, 615.0, 615.0, 320.0, 240.0)
    half = d435_intrinsics(320, 240)
    assert half.fx == pytest.approx(307.5) and half.fy == pytest.approx(307.5)
    assert half.cx == pytest.approx(159.75) and half.cy == pytest.approx(119.75)
    assert half.vertical_fov_rad == pytest.approx(k.vertical_fov_rad, rel=1e-2)
    with pytest.raises(ConfigError):
        d435_intrinsics(0, 480)


def test_intrinsics_from_vertical_fov():
    k = intrinsics_from_vertical_fov(320, 240, 60.0)
    assert np.degrees(k.vertical_fov_rad) == pytest.approx(60.0)
    assert k.fx == k.fy and (k.cx, k.cy) == (159.5, 119.5)


# --------------------------------------------------------------------------- pure geometry


def _pixel_from_ndc(x_ndc, y_ndc, k: CameraIntrinsics):
    # TinyRenderer's sampling convention, as documented in projection_matrix.
    return (x_ndc + 1.0) * k.width / 2.0, (1.0 - y_ndc) * k.height / 2.0 - 1.0


@settings(max_examples=60, deadline=None)
@given(
    fx=st.floats(50, 1000), fy=st.floats(50, 1000),
    cx=st.floats(0, 320), cy=st.floats(0, 240),
    x=st.floats(-1, 1), y=st.floats(-1, 1), z=st.floats(0.05, 5.0),
)
def test_projection_matrix_matches_pinhole(fx, fy, cx, cy, x, y, z):
    k = CameraIntrinsics(320, 240, fx, fy, cx, cy)
    near, far = 0.01, 10.0
    T = look_at((0.1, 0.2, 0.9), (0.5, -0.3, 0.0))
    clip = projection_matrix(k, near, far) @ view_matrix(T) @ np.append(in_world(T, [x, y, z]), 1.0)
    ndc = clip[:3] / clip[3]
    u, v = _pixel_from_ndc(ndc[0], ndc[1], k)
    assert u == pytest.approx(fx * x / z + cx, abs=1e-6)
    assert v == pytest.approx(fy * y / z + cy, abs=1e-6)
    # The depth rows round-trip through linearize_depth.
    assert linearize_depth((ndc[2] + 1.0) / 2.0, near, far) == pytest.approx(z, rel=1e-9)


def test_projection_matrix_rejects_bad_planes():
    with pytest.raises(ConfigError):
        projection_matrix(SMALL, 0.0, 1.0)
    with pytest.raises(ConfigError):
        projection_matrix(SMALL, 2.0, 1.0)


def test_backproject_inverts_the_pinhole():
    k = CameraIntrinsics(8, 6, 10.0, 12.0, 3.2, 2.1)
    depth = np.full((6, 8), 2.0, dtype=np.float32)
    depth[0, 0] = 0.0
    pts = backproject(depth, k)
    assert pts.shape == (6, 8, 3) and pts.dtype == np.float32
    assert np.allclose(pts[4, 5], [(5 - 3.2) * 2.0 / 10.0, (4 - 2.1) * 2.0 / 12.0, 2.0])
    assert np.all(pts[0, 0] == 0)
    with pytest.raises(ValueError):
        backproject(depth.T, k)


def test_look_at_frame():
    T = look_at((1.0, 0.0, 1.0), (0.0, 0.0, 0.0))
    R = T[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)
    assert np.allclose(R[:, 2], np.array([-1.0, 0.0, -1.0]) / np.sqrt(2))  # z towards target
    assert abs(R[:, 0] @ [0, 0, 1]) < 1e-12  # x (image right) is horizontal
    assert R[:, 1] @ [0, 0, 1] < 0  # y (image down) points down in the world
    assert np.allclose(T[:3, 3], [1, 0, 1])
    straight_down = look_at((0.0, 0.0, 1.0), (0.0, 0.0, 0.0))  # view parallel to up
    assert np.allclose(straight_down[:3, 2], [0, 0, -1])
    assert np.allclose(straight_down[:3, :3].T @ straight_down[:3, :3], np.eye(3))
    with pytest.raises(ConfigError):
        look_at((0.0, 0.0, 1.0), (0.0, 0.0, 1.0))


# --------------------------------------------------------------------------- rendering


def test_rejects_non_rigid_pose_and_bad_intrinsics(client):
    cam = RGBDCamera(client, SMALL, noise=None)
    with pytest.raises(ValueError):
        cam.render(np.eye(3))
    with pytest.raises(ValueError):
        cam.render(np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(ConfigError):
        RGBDCamera(client, CameraIntrinsics(160, 120, -1.0, 100.0, 80.0, 60.0))


def test_frame_types_and_background(client, bodies):
    cam = RGBDCamera(client, SMALL)
    facing_wall(bodies, CAMERA_POSE, 0.5, half_m=0.1)
    frame = cam.render(CAMERA_POSE, np.random.default_rng(0))
    assert frame.rgb.shape == (120, 160, 3) and frame.rgb.dtype == np.uint8
    assert frame.depth.shape == (120, 160) and frame.depth.dtype == np.float32
    assert frame.segmentation.shape == (120, 160) and frame.segmentation.dtype == np.int32
    assert frame.intrinsics == SMALL and np.allclose(frame.world_T_camera, CAMERA_POSE)
    background = frame.segmentation == -1
    assert background.any() and np.all(frame.depth[background] == 0)


@pytest.mark.parametrize("distance_m", [0.3, 0.5, 1.0, 2.0])
def test_wall_depth_is_exact_without_noise(client, bodies, distance_m):
    cam = RGBDCamera(client, SMALL, noise=None)
    facing_wall(bodies, CAMERA_POSE, distance_m)
    depth = cam.render(CAMERA_POSE).depth
    assert np.all(depth > 0)
    assert np.median(depth) == pytest.approx(distance_m, abs=0.002)
    # z-depth, not ray length: the corners read the same as the centre.
    assert np.abs(depth - distance_m).max() < 0.002


@pytest.mark.parametrize("distance_m, expected_sigma_m", [(0.5, 0.9e-3), (1.0, 3.8e-3)])
def test_wall_noise_matches_the_d435_figures(client, bodies, distance_m, expected_sigma_m):
    model = DepthNoiseModel()
    cam = RGBDCamera(client, SMALL, noise=model)
    facing_wall(bodies, CAMERA_POSE, distance_m)
    depth = cam.render(CAMERA_POSE, np.random.default_rng(1)).depth
    valid = depth[depth > 0]
    assert valid.size > 0.99 * depth.size  # a wall filling the view has no edges to hole
    assert np.median(valid) == pytest.approx(distance_m, abs=0.002)
    std = float(np.std(valid))
    assert std == pytest.approx(expected_sigma_m, rel=0.3)
    assert std == pytest.approx(model.sigma_m(distance_m), rel=0.15)
    # Quantised to the 1 mm depth unit.
    assert np.allclose(valid * 1000, np.round(valid * 1000), atol=1e-3)


SPHERE_CASES = [
    (MEDIUM, [0.0, 0.0, 0.6]),
    (MEDIUM, [0.12, 0.0, 0.6]),    # right of centre
    (MEDIUM, [0.0, 0.09, 0.6]),    # below centre
    (MEDIUM, [-0.1, -0.07, 0.5]),  # up and left
    # off-centre principal point, fx != fy, odd size
    (CameraIntrinsics(321, 241, 280.0, 300.0, 100.3, 170.8), [0.0, 0.0, 0.6]),
    (CameraIntrinsics(321, 241, 280.0, 300.0, 100.3, 170.8), [0.15, -0.2, 0.6]),
    (CameraIntrinsics(321, 241, 280.0, 300.0, 230.0, 60.0), [-0.2, 0.1, 0.5]),
]


@pytest.mark.parametrize("intrinsics, point_camera", SPHERE_CASES)
def test_sphere_images_at_its_pinhole_pixel(client, bodies, intrinsics, point_camera):
    cam = RGBDCamera(client, intrinsics, noise=None)
    ball = bodies(p.GEOM_SPHERE, in_world(CAMERA_POSE, point_camera), radius=0.015,
                  rgba=(1, 0, 0, 1))
    frame = cam.render(CAMERA_POSE)
    rows, cols = np.nonzero(frame.segmentation == ball)
    assert rows.size > 20
    x, y, z = point_camera
    u_expected = intrinsics.fx * x / z + intrinsics.cx
    v_expected = intrinsics.fy * y / z + intrinsics.cy
    # Well inside 1 px: an off-by-one or half-pixel convention error would fail here.
    assert abs(cols.mean() - u_expected) < 0.4
    assert abs(rows.mean() - v_expected) < 0.4
    # Nearest surface point of the ball is z - r along the axis (nearly, off-axis).
    assert frame.depth[frame.segmentation == ball].min() == pytest.approx(z - 0.015, abs=0.002)


def test_box_silhouette_edges_to_a_tenth_of_a_pixel(client, bodies):
    """A fronto-parallel square covers exactly the pixel centres inside its projection."""
    k = CameraIntrinsics(160, 120, 123.0, 131.0, 50.3, 80.7)
    cam = RGBDCamera(client, k, noise=None)
    half, z = 0.2, 1.0
    wall = facing_wall(bodies, CAMERA_POSE, z, half_m=half)
    quat = Rotation.from_matrix(CAMERA_POSE[:3, :3]).as_quat().tolist()
    checked = 0
    for shift in np.linspace(0.0, 1.0 / k.fx, 9):  # sweep the edges across one pixel
        centre = in_world(CAMERA_POSE, [shift, shift, z + 0.01])
        p.resetBasePositionAndOrientation(wall, centre.tolist(), quat, physicsClientId=client)
        u_lo, u_hi = k.fx * (shift - half) / z + k.cx, k.fx * (shift + half) / z + k.cx
        v_lo, v_hi = k.fy * (shift - half) / z + k.cy, k.fy * (shift + half) / z + k.cy
        edges = np.array([u_lo, u_hi, v_lo, v_hi])
        if np.min(np.abs(edges - np.round(edges))) < 0.1:
            continue  # an edge within 0.1 px of a pixel centre: either answer is right
        seg = cam.render(CAMERA_POSE).segmentation
        cols = np.nonzero(seg[int(k.cy)] == wall)[0]
        rows = np.nonzero(seg[:, int(k.cx)] == wall)[0]
        assert (cols.min(), cols.max()) == (int(np.ceil(u_lo)), int(np.floor(u_hi)))
        assert (rows.min(), rows.max()) == (int(np.ceil(v_lo)), int(np.floor(v_hi)))
        checked += 1
    assert checked >= 3


def _tilted_plane(bodies):
    """A large plane 0.8 m ahead, tilted 35 deg about the camera x and 20 deg about y."""
    R_cam = Rotation.from_euler("xy", [35, 20], degrees=True).as_matrix()
    world_R = CAMERA_POSE[:3, :3] @ R_cam
    point_world = in_world(CAMERA_POSE, [0.02, -0.01, 0.8])
    normal_world = world_R[:, 2]  # the box's local +z: its front face looks back at the camera
    thickness = 0.005
    body = bodies(p.GEOM_BOX, point_world + thickness * normal_world,
                  Rotation.from_matrix(world_R).as_quat(), halfExtents=[1.0, 1.0, thickness])
    return body, point_world, normal_world


def test_backprojected_tilted_plane_lies_on_the_plane(client, bodies):
    k = MEDIUM
    body, point_world, normal_world = _tilted_plane(bodies)
    frame = RGBDCamera(client, k, noise=None).render(CAMERA_POSE)
    mask = (frame.segmentation == body) & (frame.depth > 0)
    assert mask.mean() > 0.9
    pts_cam = backproject(frame.depth, k)[mask].astype(np.float64)
    pts_world = pts_cam @ CAMERA_POSE[:3, :3].T + CAMERA_POSE[:3, 3]
    # The front face is at -thickness along the normal from the box centre: point_world.
    distance = (pts_world - point_world) @ -normal_world
    assert np.abs(distance).max() < 0.002

    noisy = RGBDCamera(client, k).render(CAMERA_POSE, np.random.default_rng(3))
    good = (noisy.segmentation == body) & (noisy.depth > 0)
    pts = backproject(noisy.depth, k)[good].astype(np.float64)
    pts = pts @ CAMERA_POSE[:3, :3].T + CAMERA_POSE[:3, 3]
    centroid = pts.mean(0)
    fitted_normal = np.linalg.svd(pts - centroid, full_matrices=False)[2][-1]
    assert abs(fitted_normal @ normal_world) > np.cos(np.radians(1.0))
    assert abs((centroid - point_world) @ normal_world) < 0.003


def test_min_and_max_depth_cutoffs_read_zero(client, bodies):
    cam = RGBDCamera(client, SMALL)  # default D435 model: 0.11 m .. 3 m
    wall = facing_wall(bodies, CAMERA_POSE, 0.08, half_m=0.5)
    frame = cam.render(CAMERA_POSE, np.random.default_rng(0))
    assert np.all(frame.segmentation == wall) and np.all(frame.depth == 0)
    p.removeBody(wall, physicsClientId=client)

    near_ok = facing_wall(bodies, CAMERA_POSE, 0.15, half_m=0.5)
    assert np.all(cam.render(CAMERA_POSE, np.random.default_rng(0)).depth > 0)
    p.removeBody(near_ok, physicsClientId=client)

    far = facing_wall(bodies, CAMERA_POSE, 3.5, half_m=5.0)
    frame = cam.render(CAMERA_POSE, np.random.default_rng(0))
    assert np.all(frame.segmentation == far) and np.all(frame.depth == 0)
    ideal = RGBDCamera(client, SMALL, noise=None).render(CAMERA_POSE)
    assert np.median(ideal.depth) == pytest.approx(3.5, abs=0.002)


def test_segmentation_holds_body_ids(client, bodies):
    cam = RGBDCamera(client, SMALL, noise=None)
    left = bodies(p.GEOM_BOX, in_world(CAMERA_POSE, [-0.08, 0.0, 0.5]),
                  Rotation.from_matrix(CAMERA_POSE[:3, :3]).as_quat(),
                  halfExtents=[0.03, 0.03, 0.03])
    right = bodies(p.GEOM_SPHERE, in_world(CAMERA_POSE, [0.08, 0.02, 0.6]), radius=0.03)
    seg = cam.render(CAMERA_POSE).segmentation
    assert set(np.unique(seg)) == {-1, left, right}
    for body, (x, y, z) in ((left, (-0.08, 0.0, 0.47)), (right, (0.08, 0.02, 0.6))):
        u, v = SMALL.fx * x / z + SMALL.cx, SMALL.fy * y / z + SMALL.cy
        assert seg[int(round(v)), int(round(u))] == body


def test_noise_is_deterministic_per_seed(client, bodies):
    cam = RGBDCamera(client, SMALL)
    facing_wall(bodies, CAMERA_POSE, 0.6, half_m=0.15)  # edges, so holes and flying pixels too
    a = cam.render(CAMERA_POSE, np.random.default_rng(7)).depth
    b = cam.render(CAMERA_POSE, np.random.default_rng(7)).depth
    c = cam.render(CAMERA_POSE, np.random.default_rng(8)).depth
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    seeded = [RGBDCamera(client, SMALL, seed=5).render(CAMERA_POSE).depth for _ in range(2)]
    assert np.array_equal(*seeded)


def test_red_box_renders_red(client, bodies):
    cam = RGBDCamera(client, SMALL, noise=None)
    box = bodies(p.GEOM_BOX, in_world(CAMERA_POSE, [0.0, 0.0, 0.5]), rgba=(0.9, 0.05, 0.05, 1),
                 halfExtents=[0.05, 0.05, 0.05])
    frame = cam.render(CAMERA_POSE)
    colour = frame.rgb[frame.segmentation == box].astype(float).mean(0)
    assert colour[0] > 100 and colour[0] > 2.5 * colour[1] and colour[0] > 2.5 * colour[2]
    rgb_only = cam.render_rgb(CAMERA_POSE)
    assert rgb_only.shape == (120, 160, 3) and rgb_only.dtype == np.uint8
    assert np.abs(rgb_only.astype(int) - frame.rgb.astype(int)).mean() < 1.0


def test_shadow_darkens_the_table(client, bodies):
    """A box lit from straight above shades the table under its overhang-free footprint."""
    top_down = look_at((0.0, 0.0, 1.0), (0.0, 0.0, 0.0), up=(1, 0, 0))
    bodies(p.GEOM_BOX, (0.0, 0.0, -0.01), halfExtents=[1.0, 1.0, 0.01])
    pillar = bodies(p.GEOM_BOX, (0.0, 0.0, 0.15), rgba=(0.2, 0.2, 0.9, 1),
                    halfExtents=[0.02, 0.02, 0.15])
    lit = RGBDCamera(client, SMALL, noise=None,
                     lighting=Lighting(direction_world=(1.0, 0.0, 1.0), shadows=True))
    unlit = RGBDCamera(client, SMALL, noise=None,
                       lighting=Lighting(direction_world=(1.0, 0.0, 1.0), shadows=False))
    lit, unlit = lit.render(top_down), unlit.render(top_down)
    table = lit.segmentation != pillar
    darker = (lit.rgb.sum(-1).astype(int) < unlit.rgb.sum(-1).astype(int) - 30) & table
    assert darker.sum() > 20
    # Light towards +x: the shadow falls towards -x. With up=+x, world -x is image down.
    rows = np.nonzero(darker)[0]
    assert rows.mean() > SMALL.cy


# --------------------------------------------------------------------------- noise model


def test_noise_model_on_a_synthetic_step():
    depth = np.full((200, 300), 1.0, dtype=np.float32)
    depth[:, 150:] = 1.5
    model = DepthNoiseModel(edge_hole_fraction=0.5, subpixel_px=0.0)
    edge = model.discontinuities(depth)
    assert np.array_equal(np.nonzero(edge.any(0))[0], [149, 150]) and edge.sum() == 400
    out = model.apply(depth, np.random.default_rng(0))
    assert np.array_equal(depth[:, 0], np.ones(200, np.float32))  # the input is untouched
    changed = out != depth
    assert not changed[~edge].any()
    assert 0.35 < changed[edge].mean() < 0.65
    holes = changed & (out == 0)
    flying = changed & (out > 0)
    assert holes.any() and flying.any()
    assert np.all((out[flying] >= 1.0) & (out[flying] <= 1.5))


def test_noise_model_sigma_and_switches():
    model = DepthNoiseModel()
    assert model.sigma_m(0.5) == pytest.approx(0.9e-3, rel=0.1)
    assert model.sigma_m(1.0) == pytest.approx(3.8e-3, rel=0.01)
    depth = np.array([[0.05, 0.5, 3.2, 0.0]], dtype=np.float32)
    out = model.apply(depth, np.random.default_rng(0))
    assert out[0, 0] == 0 and out[0, 1] > 0 and out[0, 2] == 0 and out[0, 3] == 0
    off = DepthNoiseModel(enabled=False).apply(depth, np.random.default_rng(0))
    assert np.array_equal(off, depth)
    with pytest.raises(ConfigError):
        DepthNoiseModel(min_depth_m=2.0, max_depth_m=1.0)
    with pytest.raises(ConfigError):
        DepthNoiseModel(edge_hole_fraction=1.5)
