"""The held object's clearance field, against brute force."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from unimanip.motion.esdf import compute_esdf, esdf_at
from unimanip.motion.grid import VoxelGrid
from unimanip.motion.held import (box_sample_points, carry_phi, headings_between, held_phi,
                                  voxel_offsets)

GRID = VoxelGrid(origin_m=(0.0, 0.0, 0.0), resolution_m=0.01, shape=(30, 26, 20))


def _rz(psi):
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _random_phi(seed):
    rng = np.random.default_rng(seed)
    occ = rng.random(GRID.shape) < 0.01
    return compute_esdf(occ, resolution_m=GRID.resolution_m)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 6), turn=st.floats(-3.0, 3.0))
def test_held_phi_is_the_least_phi_over_the_turned_points(seed, n, turn):
    rng = np.random.default_rng(seed)
    phi = _random_phi(seed).astype(np.float32)
    offsets = rng.uniform(-0.06, 0.06, (n, 3))
    headings = headings_between(0.3, 0.3 + turn)
    out = held_phi(phi, GRID, offsets, headings)
    centres = GRID.origin + (np.argwhere(np.ones(GRID.shape, bool)) + 0.5) * GRID.resolution_m
    pick = rng.choice(len(centres), 60, replace=False)
    for c in centres[pick]:
        best = math.inf
        for psi in headings:
            shifted = np.rint(offsets @ _rz(psi).T / GRID.resolution_m) * GRID.resolution_m
            vals = esdf_at(phi, GRID, c + shifted, method="nearest", fill_value=math.inf)
            best = min(best, float(vals.min()))
        i = GRID.index_of(c[None])[0]
        assert out[tuple(i)] == pytest.approx(best)


def test_carry_phi_keeps_the_tcp_r_safe_and_the_held_points_their_clearance():
    phi = _random_phi(7).astype(np.float32)
    offsets = np.array([[0.07, 0.0, -0.02], [-0.07, 0.0, -0.02]])
    headings = headings_between(0.0, 1.2)
    r_safe, clear = 0.05, 0.02
    comb = carry_phi(phi, GRID, offsets, headings, r_safe, clear)
    held = held_phi(phi, GRID, offsets, headings)
    free = comb >= np.float32(r_safe)
    # Away from the float32 rounding at the boundary, free = both clearances hold.
    sure = np.abs(held - clear) > 1e-5
    np.testing.assert_array_equal(free[sure], ((phi >= np.float32(r_safe)) & (held >= clear))[sure])
    assert (comb <= phi).all()


def test_a_post_beside_the_path_blocks_the_tcp_only_with_a_long_object_in_hand():
    occ = np.zeros(GRID.shape, bool)
    occ[15, 13, :] = True   # a thin post, full height
    phi = compute_esdf(occ, resolution_m=0.01)
    at = (15, 13 + 6, 10)   # 6 cm beside it: clear for a bare tcp with r_safe 5 cm
    assert phi[at] >= 0.05
    long_across = np.array([[0.0, dy, 0.0] for dy in np.linspace(-0.07, 0.07, 5)])
    comb = carry_phi(phi, GRID, long_across, [0.0], 0.05, 0.02)
    assert comb[at] < 0.05   # its end reaches within 2 cm of the post
    turned = carry_phi(phi, GRID, long_across, [math.pi / 2], 0.05, 0.02)
    assert turned[at] >= 0.05   # lengthwise along the post's side it passes


def test_box_sample_points_cover_the_box_at_the_spacing():
    T = np.eye(4)
    T[:3, :3] = _rz(0.4)
    T[:3, 3] = [0.3, -0.1, 0.2]
    pts = box_sample_points(T, (0.15, 0.044, 0.044), spacing_m=0.04)
    local = (pts - T[:3, 3]) @ T[:3, :3]
    np.testing.assert_allclose(local.min(axis=0), [-0.075, -0.022, -0.022])
    np.testing.assert_allclose(local.max(axis=0), [0.075, 0.022, 0.022])
    xs = np.unique(np.round(local[:, 0], 6))
    assert len(xs) == 5 and np.diff(xs).max() <= 0.04 + 1e-9


def test_headings_between_take_the_short_way_round():
    h = headings_between(3.0, -3.0)
    assert h[0] == 0.0 and h[-1] == pytest.approx(2 * math.pi - 6.0)
    assert np.all(np.abs(np.diff(h)) <= 0.35 + 1e-9)
    assert len(headings_between(1.0, 1.0)) == 2
    assert len(voxel_offsets(np.zeros((3, 3)), [0.0, 1.0], 0.01)) == 1
