"""A* over voxels: optimal (equals Dijkstra), C equals Python, valid paths, typed errors."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.ndimage import distance_transform_edt

from unimanip.errors import (
    GoalBlockedError,
    NoPathError,
    OutsideWorkspaceError,
    PlanningError,
    StartBlockedError,
)
from unimanip.motion import search
from unimanip.motion.grid import VoxelGrid
from unimanip.motion.search import (
    SearchResult,
    astar,
    c_backend_available,
    dijkstra,
    heapq_astar,
    plan_voxel_path,
)
from unimanip.motion.synthetic import hard_cases

RES = 0.01


def assert_valid_path(result: SearchResult, free: np.ndarray, start, goal,
                      resolution_m: float = RES) -> None:
    """Starts and ends right, 26-connected, only free voxels, cost = its length."""
    p = result.path_idx
    assert p.dtype == np.int64 and p.ndim == 2 and p.shape[1] == 3
    assert tuple(p[0]) == tuple(start) and tuple(p[-1]) == tuple(goal)
    assert free[p[:, 0], p[:, 1], p[:, 2]].all()
    steps = np.diff(p, axis=0)
    assert (np.abs(steps).max(axis=1, initial=1) == 1).all(), "not 26-connected"
    assert (np.abs(steps).sum(axis=1) > 0).all(), "repeated voxel"
    length = np.linalg.norm(steps, axis=1).sum() * resolution_m
    assert result.cost_m == pytest.approx(length, rel=1e-9, abs=1e-12)


def random_problem(seed: int, max_side: int = 10):
    """A random small grid with random free start and goal (may have no path)."""
    rng = np.random.default_rng(seed)
    shape = tuple(int(v) for v in rng.integers(1, max_side + 1, size=3))
    free = rng.random(shape) > rng.uniform(0.1, 0.8)  # fraction blocked
    cells = np.argwhere(free)
    if len(cells) == 0:
        free.flat[0] = True
        cells = np.argwhere(free)
    s, g = cells[rng.integers(len(cells), size=2)]
    return free, tuple(int(v) for v in s), tuple(int(v) for v in g)


def test_the_compiled_library_was_built_and_loads():
    # A fresh `pip install -e .` must build motion/_astar.c; without it everything would
    # still work, 50x slower, so this is the test that notices a broken build.
    assert c_backend_available(), "reinstall: pip install -c constraints.txt -e '.[dev]'"


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_astar_cost_equals_dijkstra_and_c_equals_python(seed):
    free, s, g = random_problem(seed)
    try:
        ref = dijkstra(free, s, g, resolution_m=RES)
    except NoPathError as ref_err:
        for backend in ("c", "python"):
            with pytest.raises(NoPathError) as err:
                astar(free, s, g, resolution_m=RES, backend=backend)
            assert str(err.value) == str(ref_err)  # same reachable count in the message
        return
    results = [astar(free, s, g, resolution_m=RES, backend="c"),
               astar(free, s, g, resolution_m=RES, backend="python"),
               dijkstra(free, s, g, resolution_m=RES, backend="c")]
    assert [r.backend for r in results] == ["c", "python", "c"]
    for r in results:
        assert r.cost_m == pytest.approx(ref.cost_m, rel=1e-9, abs=1e-12)
        assert_valid_path(r, free, s, g)
    # A* with a heuristic never closes more nodes than uniform-cost search, up to ties.
    assert results[1].expanded <= ref.expanded


@pytest.mark.parametrize("seed", range(4))
def test_long_paths_in_random_clutter_are_optimal(seed):
    # Larger grids than the property test, so that paths are long and tortuous.
    rng = np.random.default_rng(seed)
    free = rng.random((18, 18, 18)) > 0.55
    free[0, 0, 0] = free[17, 17, 17] = True
    try:
        ref = dijkstra(free, (0, 0, 0), (17, 17, 17), resolution_m=RES)
    except NoPathError:
        with pytest.raises(NoPathError):
            astar(free, (0, 0, 0), (17, 17, 17))
        return
    for backend in ("c", "python"):
        r = astar(free, (0, 0, 0), (17, 17, 17), resolution_m=RES, backend=backend)
        assert r.cost_m == pytest.approx(ref.cost_m, rel=1e-9)
        assert_valid_path(r, free, (0, 0, 0), (17, 17, 17))


def test_open_grid_cost_is_the_octile_distance():
    free = np.ones((20, 15, 10), dtype=bool)
    s, g = (0, 0, 0), (19, 9, 4)
    expected = (10 + 5 * math.sqrt(2) + 4 * math.sqrt(3)) * RES  # 4 xyz, 5 xy, 10 x steps
    for backend in ("c", "python"):
        r = astar(free, s, g, resolution_m=RES, backend=backend)
        assert r.cost_m == pytest.approx(expected, rel=1e-12)
        assert len(r.path_idx) == 20  # one voxel per step along the longest axis
        assert_valid_path(r, free, s, g)


@pytest.mark.parametrize("backend", ["c", "python"])
def test_start_equal_to_goal_is_a_one_voxel_path(backend):
    free = np.ones((3, 4, 5), dtype=bool)
    r = astar(free, (1, 2, 3), (1, 2, 3), backend=backend)
    assert r.path_idx.tolist() == [[1, 2, 3]] and r.cost_m == 0.0


@pytest.mark.parametrize("backend", ["c", "python"])
def test_blocked_start_and_goal_raise_typed_errors(backend):
    free = np.ones((5, 5, 5), dtype=bool)
    free[0, 0, 0] = free[4, 4, 4] = False
    with pytest.raises(StartBlockedError, match=r"start voxel \(0, 0, 0\).*r_safe"):
        astar(free, (0, 0, 0), (2, 2, 2), backend=backend)
    with pytest.raises(GoalBlockedError, match=r"goal voxel \(4, 4, 4\).*target's mask"):
        astar(free, (2, 2, 2), (4, 4, 4), backend=backend)


@pytest.mark.parametrize("backend", ["c", "python"])
def test_no_path_says_how_much_the_start_reaches(backend):
    free = np.ones((6, 7, 8), dtype=bool)
    free[:, 3, :] = False  # a full wall: 3 * 6 * 8 = 144 voxels on the start side
    with pytest.raises(NoPathError, match=r"only 144 of the grid's 288 free voxels.*r_safe"):
        astar(free, (0, 0, 0), (5, 6, 7), backend=backend)
    assert issubclass(NoPathError, PlanningError)


@pytest.mark.parametrize("start, goal, which", [
    ((-1, 0, 0), (1, 1, 1), "start"),
    ((0, 0, 0), (1, 4, 1), "goal"),
    ((0, 0, 3), (1, 1, 1), "start"),
])
def test_out_of_grid_indices_name_which_and_the_shape(start, goal, which):
    free = np.ones((2, 4, 3), dtype=bool)
    with pytest.raises(OutsideWorkspaceError, match=rf"{which} voxel .* shape \(2, 4, 3\)"):
        astar(free, start, goal)


def test_bad_arrays_are_programming_errors():
    with pytest.raises(ValueError, match="bool"):
        astar(np.ones((3, 3, 3)), (0, 0, 0), (1, 1, 1))  # Φ passed instead of Φ >= r_safe
    with pytest.raises(ValueError, match="3 integer"):
        astar(np.ones((3, 3, 3), dtype=bool), (0.0, 0.0, 0.0), (1, 1, 1))


def test_non_contiguous_free_is_handled():
    free = np.ones((8, 9, 10), dtype=bool)[:, ::-1, :].transpose(1, 0, 2)  # a strided view
    r = astar(free, (0, 0, 0), (8, 7, 9))
    assert_valid_path(r, free, (0, 0, 0), (8, 7, 9))


def test_missing_library_falls_back_to_python(monkeypatch):
    monkeypatch.setattr(search, "_library", lambda: None)
    free = np.ones((4, 4, 4), dtype=bool)
    r = astar(free, (0, 0, 0), (3, 3, 3), backend="c")
    assert r.backend == "python" and r.cost_m == pytest.approx(3 * math.sqrt(3) * RES)


def test_missing_library_is_one_warning(monkeypatch, tmp_path, caplog):
    # The real loader, pointed at a folder without the library: None and one warning.
    monkeypatch.setattr(search, "__file__", str(tmp_path / "search.py"))
    with caplog.at_level(logging.WARNING, logger=search.__name__):
        assert search._library.__wrapped__() is None
    assert len(caplog.records) == 1 and "pure-Python" in caplog.records[0].getMessage()


@pytest.mark.parametrize("name", ["wall_with_hole", "narrow_gap", "maze"])
def test_hard_cases_c_equals_heapq_and_uses_the_opening(name):
    res = 0.02  # an eighth of the full-size voxels keeps the Python search quick
    free, s, g = hard_cases(res)[name]
    c = astar(free, s, g, resolution_m=res, backend="c")
    py = heapq_astar(free, s, g, resolution_m=res)
    assert c.cost_m == pytest.approx(py.cost_m, rel=1e-9)
    assert_valid_path(c, free, s, g, res)
    # Each obstacle is a slab across y, mostly blocked: the path crosses every slab row,
    # and (being free) only where the slab is open.
    wall_rows = np.where(free.mean(axis=(0, 2)) < 0.5)[0]
    assert len(wall_rows) > 0
    assert set(wall_rows.tolist()) <= set(c.path_idx[:, 1].tolist())


def test_full_size_hard_cases_with_c():
    for name, (free, s, g) in hard_cases(0.01).items():
        r = astar(free, s, g, resolution_m=0.01)
        assert_valid_path(r, free, s, g, 0.01)
        assert r.cost_m > 1.05 * np.linalg.norm(np.subtract(g, s)) * 0.01, name  # detours


def test_wall_with_hole_goes_through_the_hole():
    free, s, g = hard_cases(0.01)["wall_with_hole"]
    r = astar(free, s, g)
    in_wall = r.path_idx[(r.path_idx[:, 1] >= 44) & (r.path_idx[:, 1] < 46)]
    assert len(in_wall) > 0
    assert ((in_wall[:, 0] >= 4) & (in_wall[:, 0] < 10)).all()  # the hole, x 4..9
    assert ((in_wall[:, 2] >= 4) & (in_wall[:, 2] < 10)).all()  # and z 4..9


# --- metric convenience over the ESDF -------------------------------------------------

@pytest.fixture
def box_scene():
    """A 0.4 x 0.3 x 0.2 m grid with a 10 cm box in the middle; Φ from the EDT."""
    grid = VoxelGrid((0.1, -0.15, 0.0), RES, (40, 30, 20))
    occ = np.zeros(grid.shape, dtype=bool)
    occ[15:25, 10:20, 0:12] = True
    phi = distance_transform_edt(~occ) * RES
    return grid, phi


def test_plan_voxel_path_keeps_the_clearance_and_exact_endpoints(box_scene):
    grid, phi = box_scene
    start, goal = np.array([0.13, 0.0, 0.05]), np.array([0.47, 0.001, 0.06])
    wp, r = plan_voxel_path(phi, grid, start, goal, r_safe_m=0.04)
    assert np.array_equal(wp[0], start) and np.array_equal(wp[-1], goal)
    assert np.allclose(wp[1:-1], grid.centre_of(r.path_idx))
    idx = grid.index_of(wp)
    assert (phi[tuple(idx.T)] >= 0.04).all()
    assert wp[:, 2].max() > 0.12 + 0.04 - RES or abs(wp[:, 1]).max() > 0.05  # went round


def test_plan_voxel_path_errors_are_metric(box_scene):
    grid, phi = box_scene
    with pytest.raises(OutsideWorkspaceError, match=r"goal \[0\.6, 0\.0, 0\.05\] m is outside"):
        plan_voxel_path(phi, grid, [0.13, 0.0, 0.05], [0.6, 0.0, 0.05])
    with pytest.raises(GoalBlockedError, match=r"Φ = 0\.0.* r_safe = 0\.050"):
        plan_voxel_path(phi, grid, [0.13, 0.0, 0.05], [0.3, 0.0, 0.14])
    nan_phi = phi.copy()
    nan_phi[tuple(grid.index_of([0.13, 0.0, 0.05])[0])] = np.nan  # unknown is not free
    with pytest.raises(StartBlockedError):
        plan_voxel_path(nan_phi, grid, [0.13, 0.0, 0.05], [0.47, 0.0, 0.05], r_safe_m=0.01)
