"""The occupancy and ESDF pictures are written as PNGs with the path on them."""

import numpy as np

from unimanip.motion.esdf import compute_esdf
from unimanip.motion.occupancy import occupancy_from_points
from unimanip.motion.viz import plot_esdf_slice, plot_occupancy, surface_voxels

PNG = b"\x89PNG\r\n\x1a\n"


def _map():
    g = np.mgrid[0.30:0.40:0.005, -0.05:0.05:0.005, 0.0:0.10:0.005].reshape(3, -1).T
    return occupancy_from_points(g)


def test_surface_voxels_are_the_shell_of_a_solid_block():
    occ = np.zeros((6, 6, 6), bool)
    occ[1:5, 1:5, 1:5] = True
    shell = surface_voxels(occ)
    assert len(shell) == 4 ** 3 - 2 ** 3  # everything but the 2x2x2 core


def test_pictures_are_pngs(tmp_path):
    occ = _map()
    path = np.array([[0.35, 0.15, 0.08], [0.35, 0.0, 0.18], [0.35, -0.15, 0.08]])
    a = plot_occupancy(occ, tmp_path / "occ.png", path_m=path)
    b = plot_esdf_slice(compute_esdf(occ), occ.grid, tmp_path / "sub" / "esdf.png", 0.05,
                        path_m=path)
    for f in (a, b):
        assert f.read_bytes()[:8] == PNG and f.stat().st_size > 10_000
