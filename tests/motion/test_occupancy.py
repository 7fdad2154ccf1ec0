"""Conservative occupancy (motion/occupancy.py) against brute force on small grids."""

from __future__ import annotations

import dataclasses
import math
from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy import ndimage

from unimanip.errors import ConfigError, PlanningError
from unimanip.motion.grid import VoxelGrid
from unimanip.motion.occupancy import (
    ExclusionBox,
    OccupancyConfig,
    backproject,
    box_voxel_mask,
    build_occupancy,
    closing,
    fill_depth_holes,
    gravity_fill,
    observed_free,
    occupancy_from_points,
    structuring_element,
    voxelise,
)

FAST = settings(max_examples=40, deadline=None)

GRID = VoxelGrid((-0.05, 0.10, -0.02), 0.01, (5, 6, 7))


# --------------------------------------------------------------------------- helpers


def _rot_z(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _look_down(eye) -> np.ndarray:
    """Optical frame looking straight down: x_cam = -y_b, y_cam = -x_b, z_cam = -z_b."""
    T = np.eye(4)
    T[:3, :3] = np.array([[0, -1, 0], [-1, 0, 0], [0, 0, -1.0]])
    T[:3, 3] = eye
    return T


def _look_at(eye, target) -> np.ndarray:
    """Optical frame at ``eye`` with z towards ``target`` and x horizontal."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    z = (target - eye) / np.linalg.norm(target - eye)
    x = np.cross(z, (0, 0, 1.0))
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, eye
    return T


def _intrinsics(f: float, cx: float, cy: float) -> np.ndarray:
    return np.array([[f, 0, cx], [0, f, cy], [0, 0, 1.0]])


# Tiny camera over a flat table: 16x12 image, every pixel sees z = 0.017 m.
CAM_EYE = (0.3037, 0.0113, 0.505)
CAM_T = _look_down(CAM_EYE)
CAM_K = _intrinsics(16.3, 7.3, 5.6)
PLANE_DEPTH = 0.488
SMALL_CFG = OccupancyConfig(workspace_lower_m=(0.10, -0.20, -0.06),
                            workspace_upper_m=(0.50, 0.20, 0.30), resolution_m=0.02,
                            hole_fill_px=0)


def _plane_depth(h: int = 12, w: int = 16) -> np.ndarray:
    return np.full((h, w), PLANE_DEPTH, dtype=np.float32)


def _brute_free(grid: VoxelGrid, depth: np.ndarray, K, T, margin_m: float) -> np.ndarray:
    """Observed-free by projecting every centre on its own (float64, python loop)."""
    H, W = depth.shape
    R, t = T[:3, :3], T[:3, 3]
    free = np.zeros(grid.shape, dtype=bool)
    for idx in np.ndindex(*grid.shape):
        x, y, z = R.T @ (grid.centre_of(np.array(idx))[0] - t)
        if z <= 1e-6:
            continue
        u = math.floor(K[0, 0] * x / z + K[0, 1] * y / z + K[0, 2] + 0.5)
        v = math.floor(K[1, 1] * y / z + K[1, 2] + 0.5)
        if 0 <= u < W and 0 <= v < H and depth[v, u] > 0 and z < depth[v, u] - margin_m:
            free[idx] = True
    return free


# --------------------------------------------------------------------------- voxelise

point_lists = st.lists(st.tuples(st.floats(-0.08, 0.02), st.floats(0.07, 0.19),
                                 st.floats(-0.05, 0.07)), max_size=60)


def _brute_index(p) -> tuple[int, int, int]:
    return tuple(math.floor((p[a] - GRID.origin_m[a]) / GRID.resolution_m) for a in range(3))


def _in_grid(i) -> bool:
    return all(0 <= i[a] < GRID.shape[a] for a in range(3))


@FAST
@given(point_lists)
def test_voxelise_marks_exactly_the_floor_indices(points):
    pts = np.array(points, dtype=float).reshape(-1, 3)
    occ = voxelise(pts, GRID)
    expected = {i for i in map(_brute_index, points) if _in_grid(i)}
    assert {tuple(i) for i in np.argwhere(occ)} == expected
    assert occ.sum() == len(expected)


@FAST
@given(point_lists, st.integers(2, 3))
def test_voxelise_min_points_counts_points_per_voxel(points, k):
    pts = np.array(points, dtype=float).reshape(-1, 3)
    counts = Counter(i for i in map(_brute_index, points) if _in_grid(i))
    occ = voxelise(pts, GRID, min_points=k)
    assert {tuple(i) for i in np.argwhere(occ)} == {i for i, n in counts.items() if n >= k}


def test_backproject_reprojects_onto_its_pixels():
    rng = np.random.default_rng(1)
    T = np.eye(4)
    T[:3, :3] = _rot_z(0.7) @ np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0.0]])
    T[:3, 3] = (0.2, -0.1, 0.4)
    K = np.array([[50.0, 0.3, 20.1], [0, 48.0, 14.7], [0, 0, 1]])
    depth = rng.uniform(0.2, 0.9, (30, 40)).astype(np.float32)
    mask = rng.random(depth.shape) < 0.3
    pts = backproject(depth, K, T, mask)
    cam = (pts - T[:3, 3]) @ T[:3, :3]
    uvw = cam @ K.T
    v, u = np.nonzero(mask)
    np.testing.assert_allclose(uvw[:, 0] / uvw[:, 2], u, atol=1e-6)
    np.testing.assert_allclose(uvw[:, 1] / uvw[:, 2], v, atol=1e-6)
    np.testing.assert_allclose(cam[:, 2], depth[mask], atol=1e-6)


# --------------------------------------------------------------------------- closing

grids = arrays(bool, st.tuples(*[st.integers(1, 7)] * 3), elements=st.booleans())


@FAST
@given(grids, st.integers(1, 2), st.sampled_from(["cube", "ball"]))
def test_closing_is_scipy_closing_of_the_zero_padded_grid(mask, r, shape):
    K = structuring_element(r, shape)
    ours = closing(mask, r, shape)
    ref = ndimage.binary_closing(np.pad(mask, r), structure=K)[r:-r, r:-r, r:-r]
    np.testing.assert_array_equal(ours, ref)
    assert np.all(ours[mask]), "closing must keep every occupied voxel (extensive)"
    # At least r voxels in from every face it is scipy's plain binary_closing.
    plain = ndimage.binary_closing(mask, structure=K)
    inner = tuple(slice(r, n - r) for n in mask.shape)
    np.testing.assert_array_equal(ours[inner], plain[inner])


def test_closing_keeps_obstacles_on_the_grid_faces_where_scipy_erodes_them():
    mask = np.zeros((6, 6, 6), dtype=bool)
    mask[0, 2:4, 2:4] = True  # a wall patch on the x = 0 face
    K = structuring_element(1, "cube")
    assert not ndimage.binary_closing(mask, structure=K).any()  # scipy's border erosion
    np.testing.assert_array_equal(closing(mask, 1, "cube"), mask)


def test_closing_fills_a_one_voxel_hole_and_radius_zero_is_identity():
    mask = np.zeros((7, 7, 7), dtype=bool)
    mask[1:6, 1:6, 3] = True  # a thin wall with a pinhole
    mask[3, 3, 3] = False
    line = np.zeros_like(mask)
    line[1:6, 3, 3] = True  # a thin rod with a gap
    line[3, 3, 3] = False
    block = np.zeros_like(mask)
    block[1:6, 1:6, 1:6] = True  # a solid with a cavity
    block[3, 3, 3] = False
    assert closing(mask, 1, "cube")[3, 3, 3] and closing(line, 1, "cube")[3, 3, 3]
    assert closing(block, 1, "ball")[3, 3, 3]
    # The 6-cross bridges neither: why the cube is the default.
    assert not closing(mask, 1, "ball")[3, 3, 3] and not closing(line, 1, "ball")[3, 3, 3]
    np.testing.assert_array_equal(closing(mask, 0), mask)


def test_structuring_elements():
    assert structuring_element(1, "cube").sum() == 27
    np.testing.assert_array_equal(structuring_element(1, "ball"),
                                  ndimage.generate_binary_structure(3, 1))
    assert structuring_element(2, "ball").sum() == 33
    with pytest.raises(ConfigError, match="shape"):
        structuring_element(1, "sphere")


# --------------------------------------------------------------------------- gravity


@FAST
@given(grids)
def test_gravity_fill_matches_triple_loop(mask):
    nx, ny, nz = mask.shape
    expected = np.zeros_like(mask)
    for i in range(nx):
        for j in range(ny):
            for w in range(nz):
                expected[i, j, w] = any(mask[i, j, k] for k in range(w, nz))
    np.testing.assert_array_equal(gravity_fill(mask), expected)


# --------------------------------------------------------------------------- depth holes


def test_hole_fill_takes_the_closest_neighbour_and_skips_big_regions():
    depth = np.full((20, 30), 0.5, dtype=np.float32)
    depth[4, 5] = 0.3  # a near neighbour of the one-pixel hole below
    depth[5, 5] = 0.0  # one-pixel hole
    depth[10:14, 2:8] = 0.0  # 4 px wide strip: filled with radius 2
    depth[2:18, 15:25] = 0.0  # 10 x 16 region: too big, stays invalid
    valid = depth > 0
    d, ok = fill_depth_holes(depth, valid, 2)
    assert ok[5, 5] and d[5, 5] == pytest.approx(0.3)
    assert ok[10:14, 2:8].all()
    assert not ok[2:18, 15:25].any() and np.all(d[2:18, 15:25] == 0)
    np.testing.assert_array_equal(d[valid], depth[valid])
    d0, ok0 = fill_depth_holes(depth, valid, 0)
    np.testing.assert_array_equal(ok0, valid)


def test_six_pixel_wide_hole_is_not_filled_with_radius_two():
    depth = np.full((20, 20), 0.5, dtype=np.float32)
    depth[5:11, 5:11] = 0.0
    _, ok = fill_depth_holes(depth, depth > 0, 2)
    assert not ok[5:11, 5:11].any()
    _, ok3 = fill_depth_holes(depth, depth > 0, 3)
    assert ok3.all()


# --------------------------------------------------------------------------- exclusions


def _oriented_box() -> ExclusionBox:
    T = np.eye(4)
    T[:3, :3] = _rot_z(math.pi / 4)
    T[:3, 3] = (0.30, 0.013, 0.05)
    return ExclusionBox(T, (0.06, 0.03, 0.035), label="node")


def _brute_box(grid: VoxelGrid, box: ExclusionBox) -> np.ndarray:
    out = np.zeros(grid.shape, dtype=bool)
    R, t = box.pose[:3, :3], box.pose[:3, 3]
    for idx in np.ndindex(*grid.shape):
        local = R.T @ (grid.centre_of(np.array(idx))[0] - t)
        out[idx] = bool(np.all(np.abs(local) <= np.asarray(box.half_extents_m) + 1e-9))
    return out


def test_box_voxel_mask_matches_brute_force():
    grid = SMALL_CFG.grid
    box = _oriented_box()
    np.testing.assert_array_equal(box_voxel_mask(grid, box), _brute_box(grid, box))
    far = ExclusionBox.axis_aligned((5.0, 5.0, 5.0), (0.1, 0.1, 0.1))
    assert not box_voxel_mask(grid, far).any()


def _column_cloud() -> np.ndarray:
    """Points of a thin tower at (0.30, 0.01) from z = 0.0 to 0.20, 5 mm apart."""
    z = np.arange(0.001, 0.2, 0.005)
    return np.stack([np.full_like(z, 0.301), np.full_like(z, 0.011), z], axis=1)


def test_boxes_clear_exactly_their_voxels_after_gravity_and_are_not_refilled():
    grid = SMALL_CFG.grid
    rng = np.random.default_rng(3)
    pts = np.concatenate([_column_cloud(), rng.uniform(grid.lower_m, grid.upper_m, (300, 3))])
    box = _oriented_box()
    plain = occupancy_from_points(pts, SMALL_CFG)
    boxed = occupancy_from_points(pts, SMALL_CFG, exclude_boxes=[box])
    inside = _brute_box(grid, box)
    assert plain.occupied[inside].any()
    np.testing.assert_array_equal(boxed.occupied, plain.occupied & ~inside)
    np.testing.assert_array_equal(boxed.excluded, inside)
    # The tower's column below the box is still there: clearing happens after gravity.
    i, j, _ = grid.index_of([[0.301, 0.011, 0.0]])[0]
    k_below = grid.index_of([[0.3, 0.0, box.pose[2, 3] - 0.035 - 0.011]])[0, 2]
    assert boxed.occupied[i, j, :k_below + 1].all()
    assert inside[i, j, k_below + 1:k_below + 4].all()
    assert not boxed.occupied[i, j, k_below + 1:k_below + 4].any()
    np.testing.assert_array_equal(plain.with_exclusions([box]).occupied, boxed.occupied)


def test_drop_points_boxes_seed_no_gravity_column():
    grid = SMALL_CFG.grid
    hanging = np.array([[0.30, 0.0, z] for z in np.arange(0.20, 0.24, 0.004)])
    box = ExclusionBox.axis_aligned((0.30, 0.0, 0.22), (0.02, 0.02, 0.025),
                                    drop_points=True, label="fingers")
    kept = occupancy_from_points(hanging, SMALL_CFG,
                                 exclude_boxes=[dataclasses.replace(box, drop_points=False)])
    dropped = occupancy_from_points(hanging, SMALL_CFG, exclude_boxes=[box])
    i, j, k = grid.index_of([[0.30, 0.0, 0.05]])[0]
    assert kept.occupied[i, j, k], "without drop_points the column under the box remains"
    assert not dropped.occupied.any() and not dropped.initial.any()


def test_pixel_masks_remove_exactly_their_points():
    depth = _plane_depth()
    depth[3:7, 4:9] = 0.40  # a box top 8.8 cm above the table
    mask = np.zeros(depth.shape, dtype=bool)
    mask[3:7, 4:9] = True
    occ = build_occupancy(depth, CAM_K, CAM_T, SMALL_CFG, exclude_pixel_masks=[mask])
    expected = voxelise(backproject(depth, CAM_K, CAM_T, ~mask), SMALL_CFG.grid)
    np.testing.assert_array_equal(occ.initial, expected)
    assert occ.n_points == depth.size - mask.sum()
    unmasked = build_occupancy(depth, CAM_K, CAM_T, SMALL_CFG)
    top = SMALL_CFG.grid.index_of(backproject(depth, CAM_K, CAM_T, mask))
    assert unmasked.initial[tuple(top.T)].all() and not occ.initial[tuple(top.T)].any()
    # A mask removes what its pixels saw, not what they hid: along the masked rays the
    # space in front of the box top is observed free, the box's body behind it unknown
    # (and, below the 0.10 m ceiling, occupied by the default policy).
    centre = np.zeros(depth.shape, dtype=bool)
    centre[5, 6] = True
    front = backproject(np.full_like(depth, 0.30), CAM_K, CAM_T, centre)
    body = backproject(np.full_like(depth, 0.45), CAM_K, CAM_T, centre)
    i_front, i_body = SMALL_CFG.grid.index_of(np.concatenate([front, body]))
    assert not occ.unknown[tuple(i_front)] and not occ.occupied[tuple(i_front)]
    assert occ.unknown[tuple(i_body)] and occ.occupied[tuple(i_body)]


# --------------------------------------------------------------------------- unknown space


@pytest.mark.parametrize("policy", ["occupied_below", "occupied", "free"])
def test_unknown_classification_on_a_flat_table(policy):
    cfg = OccupancyConfig(workspace_lower_m=SMALL_CFG.workspace_lower_m,
                          workspace_upper_m=SMALL_CFG.workspace_upper_m,
                          resolution_m=0.02, hole_fill_px=0, unknown=policy)
    grid = cfg.grid
    depth = _plane_depth()
    depth[0:5, 0:6] = 0.0  # a dead sensor patch: its rays are unknown
    occ = build_occupancy(depth, CAM_K, CAM_T, cfg)

    free = _brute_free(grid, depth, CAM_K, CAM_T, margin_m=0.02)
    filled = gravity_fill(closing(occ.initial, 1, "cube"))
    np.testing.assert_array_equal(occ.unknown, ~free & ~filled)
    zc = grid.centres()[..., 2]
    if policy == "occupied_below":
        policy_occ = occ.unknown & (zc <= 0.10)
    elif policy == "occupied":
        policy_occ = occ.unknown
    else:
        policy_occ = np.zeros_like(occ.unknown)
    np.testing.assert_array_equal(occ.occupied, filled | policy_occ)

    def cls(p):
        i = tuple(grid.index_of([p])[0])
        return "occ" if filled[i] else ("unknown" if occ.unknown[i] else "free")

    assert cls((0.305, 0.005, 0.017)) == "occ"  # the table
    assert cls((0.305, 0.005, 0.15)) == "free"  # in front of the table, in view
    assert cls((0.305, -0.015, 0.05)) == "free"
    assert cls((0.305, 0.005, -0.05)) == "occ"  # gravity under the table
    assert cls((0.11, 0.19, 0.29)) == "unknown"  # outside the frustum
    assert cls((0.11, 0.005, 0.05)) == "unknown"  # outside the frustum, low
    # The dead patch (image top-left = +x_b, +y_b side) hides what is below it.
    dead = backproject(np.full_like(depth, 0.3), CAM_K, CAM_T,
                       np.pad(np.ones((3, 4), bool), ((1, 8), (1, 11))))
    assert all(cls(p) == "unknown" for p in dead)
    assert occ.occupied[tuple(grid.index_of([(0.11, 0.005, 0.05)])[0])] == (policy != "free")
    assert occ.occupied[tuple(grid.index_of([(0.11, 0.19, 0.29)])[0])] == (policy == "occupied")


def test_observed_free_vectorised_equals_per_voxel_projection_for_a_tilted_camera():
    T = _look_at((0.05, 0.07, 0.45), (0.35, -0.03, 0.0))
    rng = np.random.default_rng(5)
    depth = rng.uniform(0.15, 0.7, (12, 16)).astype(np.float32)
    depth[rng.random(depth.shape) < 0.2] = 0
    grid = SMALL_CFG.grid
    ours = observed_free(grid, depth, depth > 0, CAM_K, T, 0.02)
    assert ours.any() and not ours.all()
    np.testing.assert_array_equal(ours, _brute_free(grid, depth, CAM_K, T, 0.02))


# --------------------------------------------------------------------------- end to end


def test_tabletop_box_is_occupied_with_its_column_and_timings_are_reported():
    depth = _plane_depth(24, 32)
    K = _intrinsics(32.6, 15.1, 11.7)
    depth[8:14, 10:18] = 0.40  # box top at z = 0.105
    occ = build_occupancy(depth, K, CAM_T, SMALL_CFG)
    top = SMALL_CFG.grid.index_of(backproject(depth, K, CAM_T, depth < 0.45))
    for i, j, k in top:
        assert occ.occupied[i, j, :k + 1].all()
    above = top.copy()
    above[:, 2] += 3
    assert not occ.occupied[tuple(above.T)].any()
    for key in ("depth_filter", "backproject", "voxelise", "closing", "gravity", "unknown",
                "exclusions", "total"):
        assert occ.timings_ms[key] >= 0
    assert occ.n_points == depth.size and occ.n_points_in_grid <= occ.n_points
    pts = backproject(depth, K, CAM_T, depth < 0.45)
    assert occ.occupied_at(pts).all()
    assert not occ.occupied_at(np.array([[9.0, 9.0, 9.0]])).any()


# --------------------------------------------------------------------------- bad input


def test_bad_depth_images_raise_planning_errors():
    with pytest.raises(PlanningError, match="2-D"):
        build_occupancy(np.zeros((4, 4, 1), np.float32), CAM_K, CAM_T, SMALL_CFG)
    with pytest.raises(PlanningError, match="float metres"):
        build_occupancy(np.full((12, 16), 488, np.uint16), CAM_K, CAM_T, SMALL_CFG)
    with pytest.raises(PlanningError, match="depth frame has no valid pixels"):
        build_occupancy(np.zeros((12, 16), np.float32), CAM_K, CAM_T, SMALL_CFG)
    with pytest.raises(PlanningError, match="depth frame has no valid pixels"):
        build_occupancy(np.full((12, 16), 5.0, np.float32), CAM_K, CAM_T, SMALL_CFG)
    with pytest.raises(PlanningError, match="depth frame has no valid pixels"):
        build_occupancy(np.full((12, 16), np.nan, np.float32), CAM_K, CAM_T, SMALL_CFG)


def test_bad_intrinsics_and_poses_raise_planning_errors():
    d = _plane_depth()
    with pytest.raises(PlanningError, match="3x3"):
        build_occupancy(d, np.eye(4), CAM_T, SMALL_CFG)
    with pytest.raises(PlanningError, match="non-finite"):
        build_occupancy(d, np.where(np.eye(3) > 0, np.nan, 0), CAM_T, SMALL_CFG)
    with pytest.raises(PlanningError, match="fx, fy > 0"):
        build_occupancy(d, _intrinsics(-16, 7, 5), CAM_T, SMALL_CFG)
    with pytest.raises(PlanningError, match="4x4"):
        build_occupancy(d, CAM_K, CAM_T[:3], SMALL_CFG)
    bad = CAM_T.copy()
    bad[0, 3] = np.inf
    with pytest.raises(PlanningError, match="non-finite"):
        build_occupancy(d, CAM_K, bad, SMALL_CFG)
    scaled = CAM_T.copy()
    scaled[:3, :3] *= 1.1
    with pytest.raises(PlanningError, match="not rigid"):
        build_occupancy(d, CAM_K, scaled, SMALL_CFG)
    mirrored = CAM_T.copy()
    mirrored[:3, 0] *= -1
    with pytest.raises(PlanningError, match="det"):
        build_occupancy(d, CAM_K, mirrored, SMALL_CFG)
    with pytest.raises(PlanningError, match="3x3"):
        build_occupancy(d, [[1, 2], [3]], CAM_T, SMALL_CFG)


def test_bad_masks_and_boxes_raise_planning_errors():
    d = _plane_depth()
    with pytest.raises(PlanningError, match="mask has shape"):
        build_occupancy(d, CAM_K, CAM_T, SMALL_CFG, exclude_pixel_masks=[np.ones((16, 12), bool)])
    with pytest.raises(PlanningError, match="bool"):
        build_occupancy(d, CAM_K, CAM_T, SMALL_CFG,
                        exclude_pixel_masks=[np.ones((12, 16), np.float32)])
    with pytest.raises(PlanningError, match="half_extents_m"):
        ExclusionBox.axis_aligned((0, 0, 0), (0.1, -0.1, 0.1))
    with pytest.raises(PlanningError, match="not rigid"):
        ExclusionBox(np.diag([2.0, 1, 1, 1]), (0.1, 0.1, 0.1))
    with pytest.raises(PlanningError, match="ExclusionBox"):
        build_occupancy(d, CAM_K, CAM_T, SMALL_CFG, exclude_boxes=[(np.eye(4), (1, 1, 1))])
    with pytest.raises(PlanningError, match=r"\(N, 3\)"):
        occupancy_from_points(np.zeros((4, 2)), SMALL_CFG)


@pytest.mark.parametrize("kwargs, match", [
    ({"resolution_m": 0.0}, "resolution_m"),
    ({"resolution_m": 0.0005}, "voxels"),
    ({"workspace_upper_m": (0.0, 0.4, 0.5)}, "exceed"),
    ({"closing_radius_vox": -1}, "closing_radius_vox"),
    ({"closing_radius_vox": 1.5}, "closing_radius_vox"),
    ({"closing_shape": "sphere"}, "closing_shape"),
    ({"min_points_per_voxel": 0}, "min_points_per_voxel"),
    ({"min_depth_m": 0.5, "max_depth_m": 0.4}, "min_depth_m"),
    ({"unknown": "maybe"}, "unknown"),
    ({"unknown_ceiling_m": float("nan")}, "unknown_ceiling_m"),
    ({"free_margin_vox": -1.0}, "free_margin_vox"),
])
def test_bad_config_raises_config_error(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        OccupancyConfig(**kwargs)


def test_default_config_grid_is_the_workspace_at_one_centimetre():
    grid = OccupancyConfig().grid
    assert grid.shape == (60, 90, 52) and grid.resolution_m == 0.01
