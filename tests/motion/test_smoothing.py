"""Shortcutting and resampling: same endpoints, never longer, never out of free space."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from unimanip.errors import ConfigError
from unimanip.motion.grid import VoxelGrid
from unimanip.motion.search import astar
from unimanip.motion.smoothing import (
    path_length,
    resample_path,
    segment_is_free,
    segment_voxels,
    shortcut_path,
)
from unimanip.motion.synthetic import hard_cases

RES = 0.01


def grid_for(free: np.ndarray, res: float = RES, origin=(0.2, -0.3, 0.05)) -> VoxelGrid:
    return VoxelGrid(tuple(origin), res, free.shape)


def dense_points(points_m: np.ndarray, spacing_m: float) -> np.ndarray:
    """Points along the polyline at most ``spacing_m`` apart, vertices included."""
    return resample_path(points_m, spacing_m)


def in_free_closure(points_m: np.ndarray, free: np.ndarray, grid: VoxelGrid) -> np.ndarray:
    """(N,) bool: each point lies in the closed cube of at least one free voxel.

    Independent of smoothing.py's traversal: a point on a voxel boundary counts for every
    voxel sharing that boundary.
    """
    q = (np.asarray(points_m) - grid.origin) / grid.resolution_m
    near = np.round(q).astype(int)
    on_face = np.abs(q - near) < 1e-7
    base = np.floor(q).astype(int)
    ok = np.zeros(len(q), dtype=bool)
    for shift in itertools.product((0, 1), repeat=3):
        # on a face, the voxels on both sides of it; elsewhere, the one voxel holding it
        cand = np.where(on_face, near - np.array(shift), base)
        inside = grid.in_bounds(cand)
        ok[inside] |= free[tuple(cand[inside].T)]
    return ok


def astar_points(free: np.ndarray, grid: VoxelGrid, s, g) -> np.ndarray:
    return grid.centre_of(astar(free, s, g, resolution_m=grid.resolution_m).path_idx)


# --- segment checks --------------------------------------------------------------------

def test_segment_voxels_of_axis_and_diagonal_steps():
    grid = VoxelGrid((0.0, 0.0, 0.0), 1.0, (4, 4, 4))
    straight = segment_voxels([0.5, 0.5, 0.5], [3.5, 0.5, 0.5], grid)
    assert straight.tolist() == [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]
    # Centre to centre across an edge / a corner grazes the voxels around it at one point
    # only: like an A* step, it is in the two voxels it joins.
    assert segment_voxels([0.5, 0.5, 0.5], [1.5, 1.5, 0.5], grid).tolist() == [[0, 0, 0], [1, 1, 0]]
    assert segment_voxels([1.5, 1.5, 1.5], [0.5, 0.5, 0.5], grid).tolist() == [[1, 1, 1], [0, 0, 0]]
    assert segment_voxels([0.2, 0.3, 0.4], [0.2, 0.3, 0.4], grid).tolist() == [[0, 0, 0]]


def test_a_corner_sliver_is_caught():
    # The segment cuts the corner of blocked voxel (1, 1, 0) for 0.07 voxels, less than the
    # res/2 spacing of a sampled check.
    free = np.ones((3, 3, 1), dtype=bool)
    free[1, 1, 0] = False
    grid = VoxelGrid((0.0, 0.0, 0.0), 1.0, free.shape)
    a, b = np.array([0.5, 1.55, 0.5]), np.array([1.55, 0.5, 0.5])
    assert [1, 1, 0] in segment_voxels(a, b, grid).tolist()
    assert not segment_is_free(a, b, free, grid)
    # Samples at most res/2 apart that happen to straddle the sliver (t in 0.476..0.524):
    d = 0.5 / np.linalg.norm(b - a)
    t = np.array([0.0, 0.1, 0.1 + d, 0.1 + 2 * d, 1.0])
    assert np.diff(t).max() * np.linalg.norm(b - a) <= 0.5 + 1e-12
    samples = a + t[:, None] * (b - a)
    assert free[tuple(np.floor(samples).astype(int).T)].all()  # sampling would miss it


def test_segment_voxels_match_dense_sampling_on_random_segments():
    rng = np.random.default_rng(7)
    grid = VoxelGrid((-0.13, 0.07, 0.2), 0.01, (12, 12, 12))
    for _ in range(80):
        a, b = rng.uniform(grid.lower_m, grid.upper_m, size=(2, 3))
        t = np.linspace(0, 1, 10001)[1:-1]
        pts = a + t[:, None] * (b - a)
        q = (pts - grid.origin) / grid.resolution_m
        away = (np.abs(q - np.round(q)) > 1e-6).all(axis=1)  # off the voxel faces
        sampled = {tuple(v) for v in grid.index_of(pts[away]).tolist()}
        exact = {tuple(v) for v in segment_voxels(a, b, grid).tolist()}
        assert sampled <= exact
        assert len(exact - sampled) <= 1  # at most a sliver shorter than the sample spacing


def test_segments_leaving_the_grid_are_not_free():
    free = np.ones((5, 5, 5), dtype=bool)
    grid = grid_for(free)
    inside = grid.centre_of([[2, 2, 2]])[0]
    assert segment_is_free(inside, grid.centre_of([[4, 4, 4]])[0], free, grid)
    assert not segment_is_free(inside, grid.upper_m + 0.001, free, grid)


# --- shortcutting ------------------------------------------------------------------------

def check_smoothed(raw: np.ndarray, out: np.ndarray, free: np.ndarray, grid: VoxelGrid) -> None:
    assert np.array_equal(out[0], raw[0]) and np.array_equal(out[-1], raw[-1])
    assert len(out) <= len(raw)
    assert path_length(out) <= path_length(raw) + 1e-12
    for a, b in zip(out[:-1], out[1:]):
        assert segment_is_free(a, b, free, grid)
    dense = dense_points(out, grid.resolution_m / 20)
    assert in_free_closure(dense, free, grid).all()


@pytest.mark.parametrize("name", ["wall_with_hole", "narrow_gap", "maze"])
def test_shortcut_hard_cases(name):
    res = 0.02
    free, s, g = hard_cases(res)[name]
    grid = grid_for(free, res)
    raw = astar_points(free, grid, s, g)
    out = shortcut_path(raw, free, grid)
    check_smoothed(raw, out, free, grid)
    assert path_length(out) < 0.99 * path_length(raw)  # the staircase is gone
    assert len(out) < len(raw) / 3


def test_shortcut_through_the_hole_stays_in_it():
    res = 0.01
    free, s, g = hard_cases(res)["wall_with_hole"]
    grid = grid_for(free, res, origin=(0.0, 0.0, 0.0))
    out = shortcut_path(astar_points(free, grid, s, g), free, grid)
    dense = dense_points(out, res / 10)
    in_wall = dense[(dense[:, 1] > 0.44) & (dense[:, 1] < 0.46)]
    assert len(in_wall) > 0
    assert ((in_wall[:, 0] >= 0.04) & (in_wall[:, 0] <= 0.10)).all()
    assert ((in_wall[:, 2] >= 0.04) & (in_wall[:, 2] <= 0.10)).all()


def test_shortcut_random_clutter():
    rng = np.random.default_rng(3)
    done = 0
    for _ in range(30):
        free = rng.random((16, 16, 16)) > 0.35
        free[1, 1, 1] = free[14, 14, 14] = True
        grid = grid_for(free)
        try:
            raw = astar_points(free, grid, (1, 1, 1), (14, 14, 14))
        except Exception:
            continue
        # exact start and goal points off the voxel centres, as plan_voxel_path gives
        raw = np.vstack([raw[0] + 0.003, raw, raw[-1] - 0.004])
        check_smoothed(raw, shortcut_path(raw, free, grid), free, grid)
        done += 1
    assert done >= 10


def test_shortcut_of_an_open_space_path_is_a_straight_line():
    free = np.ones((20, 20, 20), dtype=bool)
    grid = grid_for(free)
    raw = astar_points(free, grid, (0, 0, 0), (19, 7, 3))
    out = shortcut_path(raw, free, grid)
    assert len(out) == 2
    assert path_length(out) == pytest.approx(np.linalg.norm(raw[-1] - raw[0]))


def test_short_paths_are_returned_as_they_are():
    free = np.ones((3, 3, 3), dtype=bool)
    grid = grid_for(free)
    p = grid.centre_of([[0, 0, 0], [1, 1, 1]])
    assert np.array_equal(shortcut_path(p[:1], free, grid), p[:1])
    assert np.array_equal(shortcut_path(p, free, grid), p)


# --- resampling -----------------------------------------------------------------------------

def test_resample_keeps_vertices_and_bounds_the_step():
    p = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.1, 0.0, 0.0], [0.1, 0.25, 0.0]])
    out = resample_path(p, 0.03)
    steps = np.linalg.norm(np.diff(out, axis=0), axis=1)
    assert steps.max() <= 0.03 + 1e-12
    for v in p:
        assert (np.abs(out - v).max(axis=1) == 0).any()
    assert np.array_equal(out[0], p[0]) and np.array_equal(out[-1], p[-1])
    assert path_length(out) == pytest.approx(path_length(p))
    assert len(out) == 1 + 4 + 1 + 9  # ceil(0.1/0.03), the repeated point, ceil(0.25/0.03)


def test_resample_exact_multiples_and_single_points():
    p = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]])
    assert len(resample_path(p, 0.1)) == 4  # 0, 0.1, 0.2, 0.3: no sliver segment
    assert resample_path(p[:1], 0.1).shape == (1, 3)


def test_bad_inputs():
    with pytest.raises(ConfigError, match="max_step_m"):
        resample_path(np.zeros((2, 3)), 0.0)
    with pytest.raises(ValueError, match=r"\(M, 3\)"):
        path_length(np.zeros((3, 2)))
    free = np.ones((3, 3, 3), dtype=bool)
    with pytest.raises(ValueError, match="grid's shape"):
        shortcut_path(np.zeros((3, 3)), free[:2], grid_for(free))
    assert path_length(np.zeros((1, 3))) == 0.0
    assert math.isclose(path_length([[0, 0, 0], [3, 4, 0]]), 5.0)
