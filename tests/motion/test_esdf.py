"""Distance field (motion/esdf.py) against brute-force nearest-occupied distances."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from unimanip.errors import OutsideWorkspaceError, PlanningError
from unimanip.motion.esdf import compute_esdf, esdf_at, free_space, has_edt
from unimanip.motion.grid import VoxelGrid
from unimanip.motion.occupancy import OccupancyConfig, occupancy_from_points

FAST = settings(max_examples=40, deadline=None)
BACKENDS = ["scipy", pytest.param("edt", marks=pytest.mark.skipif(not has_edt(),
                                                                  reason="edt not installed"))]


def _brute_esdf(occ: np.ndarray, r: float, outside: str) -> np.ndarray:
    """O(n^2): distance from every centre to every occupied centre (and the outer shell)."""
    idx = np.argwhere(np.ones(occ.shape, dtype=bool)).astype(float)
    occupied = np.argwhere(occ).astype(float)
    best = np.full(len(idx), np.inf)
    if len(occupied):
        d = np.linalg.norm(idx[:, None, :] - occupied[None, :, :], axis=2)
        best = d.min(axis=1)
    if outside == "occupied":
        n = np.asarray(occ.shape, dtype=float)
        # Nearest centre beyond a face: one coordinate moved to -1 or n.
        best = np.minimum(best, np.minimum(idx + 1, n - idx).min(axis=1))
    return (best * r).reshape(occ.shape)


grids = arrays(bool, st.tuples(*[st.integers(1, 6)] * 3),
               elements=st.sampled_from([False, False, False, True]))


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("outside", ["free", "occupied"])
@FAST
@given(occ=grids, r=st.sampled_from([0.01, 0.02, 0.005]))
def test_esdf_matches_brute_force(backend, outside, occ, r):
    phi = compute_esdf(occ, r, outside=outside, backend=backend)
    assert phi.dtype == np.float32 and phi.shape == occ.shape
    np.testing.assert_allclose(phi, _brute_esdf(occ, r, outside), atol=1e-6, rtol=0)
    assert np.all(phi[occ] == 0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_empty_map_is_inf_when_outside_is_free_and_finite_when_occupied(backend):
    empty = np.zeros((4, 5, 3), dtype=bool)
    assert np.all(np.isinf(compute_esdf(empty, 0.01, backend=backend)))
    phi = compute_esdf(empty, 0.01, outside="occupied", backend=backend)
    np.testing.assert_allclose(phi, _brute_esdf(empty, 0.01, "occupied"), atol=1e-6)


def test_backends_agree_on_a_workspace_sized_grid():
    if not has_edt():
        pytest.skip("edt not installed")
    rng = np.random.default_rng(0)
    occ = rng.random((60, 90, 52)) < 0.01
    occ[:, :, :3] = True
    np.testing.assert_allclose(compute_esdf(occ, 0.01, backend="edt"),
                               compute_esdf(occ, 0.01, backend="scipy"), atol=1e-6)


def _map():
    cfg = OccupancyConfig(workspace_lower_m=(0.0, 0.0, 0.0), workspace_upper_m=(0.1, 0.08, 0.06),
                          resolution_m=0.01, closing_radius_vox=0)
    return occupancy_from_points(np.array([[0.055, 0.035, 0.005]]), cfg)


def test_occupancy_map_input_uses_its_grid_and_records_a_timing():
    occ = _map()
    timings: dict = {}
    phi = compute_esdf(occ, timings_ms=timings)
    np.testing.assert_allclose(phi, _brute_esdf(occ.occupied, 0.01, "free"), atol=1e-6)
    assert timings["esdf"] >= 0
    with pytest.raises(PlanningError, match="disagrees"):
        compute_esdf(occ, 0.02)


def test_bad_esdf_inputs_raise_planning_errors():
    with pytest.raises(PlanningError, match="resolution_m"):
        compute_esdf(np.zeros((2, 2, 2), dtype=bool))
    with pytest.raises(PlanningError, match="bool"):
        compute_esdf(np.zeros((2, 2, 2)), 0.01)
    with pytest.raises(PlanningError, match="3-D"):
        compute_esdf(np.zeros((2, 2), dtype=bool), 0.01)
    with pytest.raises(PlanningError, match="outside"):
        compute_esdf(np.zeros((2, 2, 2), dtype=bool), 0.01, outside="wall")
    with pytest.raises(PlanningError, match="backend"):
        compute_esdf(np.zeros((2, 2, 2), dtype=bool), 0.01, backend="gpu")


GRID = VoxelGrid((0.1, -0.2, 0.0), 0.02, (4, 5, 3))


def _linear_phi() -> np.ndarray:
    """A field linear in the voxel centres, which trilinear interpolation reproduces."""
    c = GRID.centres()
    return (1.0 + 2.0 * c[..., 0] - 3.0 * c[..., 1] + 0.5 * c[..., 2]).astype(np.float32)


def test_esdf_at_reproduces_centres_and_interpolates_linearly():
    phi = _linear_phi()
    centres = GRID.centres().reshape(-1, 3)
    np.testing.assert_allclose(esdf_at(phi, GRID, centres), phi.ravel(), atol=1e-6)
    np.testing.assert_allclose(esdf_at(phi, GRID, centres, method="nearest"), phi.ravel())
    rng = np.random.default_rng(2)
    lo = GRID.origin + 0.5 * GRID.resolution_m
    hi = GRID.upper_m - 0.5 * GRID.resolution_m
    q = rng.uniform(lo, hi, (50, 3))
    expected = 1.0 + 2.0 * q[:, 0] - 3.0 * q[:, 1] + 0.5 * q[:, 2]
    np.testing.assert_allclose(esdf_at(phi, GRID, q), expected, atol=1e-5)
    # In the half voxel along a face the value is clamped to the outermost centre.
    edge = np.array([[GRID.origin[0] + 0.001, centres[0, 1], centres[0, 2]]])
    np.testing.assert_allclose(esdf_at(phi, GRID, edge), phi[0, 0, 0], atol=1e-6)


def test_esdf_at_outside_points_and_infinite_fields():
    phi = _linear_phi()
    far = np.array([[0.0, 0.0, 0.0], [0.11, -0.19, 0.01]])
    with pytest.raises(OutsideWorkspaceError, match="1 of 2 query points"):
        esdf_at(phi, GRID, far)
    out = esdf_at(phi, GRID, far, fill_value=-1.0)
    assert out[0] == -1.0 and np.isfinite(out[1])
    inf = np.full(GRID.shape, np.inf, dtype=np.float32)
    assert np.all(np.isinf(esdf_at(inf, GRID, GRID.centres().reshape(-1, 3)[:5] + 0.003)))
    with pytest.raises(PlanningError, match="does not match"):
        esdf_at(phi[:2], GRID, far[1:])
    with pytest.raises(PlanningError, match="method"):
        esdf_at(phi, GRID, far[1:], method="cubic")


def test_free_space_is_the_clearance_threshold():
    occ = _map()
    phi = compute_esdf(occ)
    V = free_space(phi, 0.03)
    np.testing.assert_array_equal(V, _brute_esdf(occ.occupied, 0.01, "free") >= 0.03 - 1e-9)
    assert free_space(phi, 0.0).all()
    assert not free_space(phi, 0.05)[5, 3, 0]
    with pytest.raises(PlanningError, match="r_safe_m"):
        free_space(phi, -0.01)
