"""sim/textures.py and sim/surface_detail.py: procedural surface detail on library objects.

Rendered checks spawn each object with ``spawn_object`` on a plain table and look at it
straight down from 0.45 m with the simulated D435 (640x480, ideal depth), the wrist
camera's working distance; the object's pixels come from the simulator's segmentation.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pybullet as p
import pytest

from unimanip.perception.colour import chromaticity, dominant_colour
from unimanip.sim import surface_detail as sd
from unimanip.sim import textures
from unimanip.sim.camera import RGBDCamera, d435_intrinsics, look_at
from unimanip.sim.objects import load_object_library, spawn_object

LIB = load_object_library()
FRUIT = sorted(n for n, s in LIB.items() if s.material == "organic")
TABLE_RGBA = (0.55, 0.45, 0.35, 1.0)


@pytest.fixture(scope="module")
def scene(client):
    """(client, camera): a table top at z = 0 under a camera pointing down at the origin."""
    p.resetSimulation(physicsClientId=client)
    half = [0.4, 0.4, 0.01]
    p.createMultiBody(0, p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client),
                      p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=TABLE_RGBA,
                                          physicsClientId=client),
                      [0, 0, -0.01], physicsClientId=client)
    return client, RGBDCamera(client, d435_intrinsics(), noise=None)


@pytest.fixture(scope="module")
def small_scene(scene):
    """The same table under a 320x240 camera (colour names need no fine detail)."""
    client, _ = scene
    return client, RGBDCamera(client, d435_intrinsics(320, 240), noise=None)


def _render(scene, name: str, eye=(0.0, 0.0, 0.45), yaw: float = 0.0, spec=None):
    """(rgb pixels (N, 3), rows, cols, heights (N,)) of the object alone on the table."""
    client, cam = scene
    spec = spec or LIB[name]
    body = spawn_object(client, spec, (0.0, 0.0), yaw=yaw)
    try:
        frame = cam.render(look_at(eye, (0.0, 0.0, 0.0), up=(1.0, 0.0, 0.0)))
    finally:
        p.removeBody(body, physicsClientId=client)
    mask = frame.segmentation == body
    rows, cols = np.nonzero(mask)
    # Camera straight down: height above the table = camera height - depth.
    heights = eye[2] - frame.depth[mask] if eye[:2] == (0.0, 0.0) else None
    return frame.rgb[mask], rows, cols, heights


def _is(rgb: np.ndarray, target, tol: float = 0.06) -> np.ndarray:
    """Pixels whose chromaticity is within ``tol`` of the colour ``target`` (0-1 sRGB)."""
    t = np.asarray(target, dtype=float)
    return np.linalg.norm(chromaticity(rgb) - t / t.sum(), axis=1) < tol


# --------------------------------------------------------------------------- the textures


def test_same_spec_gives_the_same_texture_and_the_name_seeds_it():
    spec = LIB["strawberry"]
    kind = sd.detail_kind(spec.category, spec.shape, spec.material)
    mesh = spec.body_geometry().visual
    a = sd.textured_mesh(mesh, kind, spec.rgba[:3], spec.extents_m, spec.name)
    b = sd.textured_mesh(mesh, kind, spec.rgba[:3], spec.extents_m, spec.name)
    assert np.array_equal(a.image, b.image) and np.array_equal(a.uvs, b.uvs)
    other = sd.textured_mesh(mesh, kind, spec.rgba[:3], spec.extents_m, "strawberry_2")
    assert not np.array_equal(a.image, other.image)        # seeded from the name
    assert textures.texture_file(a.image) == textures.texture_file(b.image)


def test_a_recoloured_spec_recolours_the_body_but_not_the_calyx():
    spec = LIB["tomato"]
    pinkish = dataclasses.replace(spec, rgba=(0.95, 0.30, 0.30, 1.0))
    a, b = textures.object_texture(spec), textures.object_texture(pinkish)
    # The body follows rgba: the median texel is the base colour (detail is a minority).
    for tm, s in ((a, spec), (b, pinkish)):
        med = np.median(tm.image.reshape(-1, 3), axis=0) / 255.0
        assert np.allclose(med, s.rgba[:3], atol=0.08), (s.rgba, med)
    # The calyx is another tissue: the same green on both.
    green_a = _is(a.image.reshape(-1, 3), sd.CALYX_GREEN, 0.04)
    green_b = _is(b.image.reshape(-1, 3), sd.CALYX_GREEN, 0.04)
    assert green_a.mean() > 0.02 and green_b.mean() == pytest.approx(green_a.mean(), abs=0.005)


def test_unwrapping_keeps_the_surface_and_crosses_the_seam_on_one_branch():
    spec = LIB["orange"]
    mesh = spec.body_geometry().visual
    tm = textures.object_texture(spec)
    lo, hi = tm.vertices.min(axis=0), tm.vertices.max(axis=0)
    assert np.allclose(lo, mesh.vertices.min(axis=0)) and np.allclose(hi, mesh.vertices.max(axis=0))
    u = tm.uvs[:, 0].reshape(-1, 3)
    v = 1.0 - tm.uvs[:, 1].reshape(-1, 3)
    away = (v > 0.15).all(axis=1) & (v < 0.85).all(axis=1)   # not a pole triangle
    assert (np.ptp(u[away], axis=1) < 0.25).all()
    assert np.allclose(np.linalg.norm(tm.normals, axis=1), 1.0)


def test_objects_without_detail_keep_their_flat_colour(client):
    p.resetSimulation(physicsClientId=client)
    plate = LIB["yellow_plate"]
    assert textures.object_texture(plate) is None
    body = spawn_object(client, plate, (0.0, 0.0))
    assert p.getVisualShapeData(body, physicsClientId=client)[0][7] == pytest.approx(plate.rgba)
    tomato = spawn_object(client, LIB["tomato"], (0.3, 0.0))
    # Textured: white, because TinyRenderer multiplies rgbaColor into the texture.
    assert p.getVisualShapeData(tomato, physicsClientId=client)[0][7] == pytest.approx(textures.WHITE)


# --------------------------------------------------------------------------- rendered detail


def test_tomato_from_above_shows_a_green_calyx_on_top(scene):
    rgb, rows, cols, heights = _render(scene, "tomato")
    green = _is(rgb, sd.CALYX_GREEN)
    assert 0.03 < green.mean() < 0.25                       # present, and a minority
    assert dominant_colour(rgb)[0] == "red"
    # On top: the green pixels are the highest part and near the middle of the disc.
    assert np.median(heights[green]) > np.percentile(heights, 75)
    centre = np.array([rows.mean(), cols.mean()])
    radius = np.sqrt(len(rows) / np.pi)
    g_off = np.hypot(rows[green] - centre[0], cols[green] - centre[1])
    assert np.median(g_off) < 0.5 * radius


def test_strawberry_has_seeds_all_over_and_leaves_at_its_wide_end(scene):
    rgb, rows, cols, _ = _render(scene, "strawberry")
    seeds = _is(rgb, sd.ACHENE_YELLOW, 0.05)
    leaves = _is(rgb, sd.CALYX_GREEN)
    assert seeds.mean() > 0.005 and leaves.mean() > 0.03
    assert dominant_colour(rgb)[0] == "red"
    # Camera up is world +x (the wide end): image rows grow towards -x. The leaves are
    # in the +x (top) part, the seeds on both halves.
    mid = rows.mean()
    assert np.median(rows[leaves]) < mid - 0.25 * np.ptp(rows) / 2
    assert (rows[seeds] < mid).any() and (rows[seeds] > mid).any()


@pytest.mark.parametrize("name", ["banana", "carrot", "eggplant"])
def test_end_detail_of_elongated_fruit_sits_at_its_end(scene, name):
    """Banana tips, the carrot's green crown (+x), the eggplant's calyx (-x)."""
    spec = LIB[name]
    rgb, rows, _, _ = _render(scene, name)
    base = np.asarray(spec.rgba[:3])
    other = np.linalg.norm(chromaticity(rgb) - base / base.sum(), axis=1) > 0.08
    assert other.mean() > 0.005
    # Long axis along world x = image rows: detail within the outer quarter of the length.
    half = np.ptp(rows) / 2
    off = np.abs(rows[other] - (rows.min() + half))
    assert np.median(off) > 0.5 * half


@pytest.mark.parametrize("name", sorted(LIB))
def test_every_library_object_keeps_its_colour_name(small_scene, name):
    spec = LIB[name]
    for eye, yaw in (((0.0, 0.0, 0.45), 0.0), ((0.22, 0.05, 0.40), 1.0)):
        rgb, *_ = _render(small_scene, name, eye=eye, yaw=yaw)
        assert len(rgb) > 100
        assert dominant_colour(rgb)[0] == spec.colour, (name, eye)


# --------------------------------------------------------------------------- the table


def test_table_texture_is_subtle_and_centred_on_its_base_colour():
    base = np.array([150, 120, 90], dtype=np.uint8)
    img = textures.table_texture(base, np.random.default_rng(3))
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    mean = img.reshape(-1, 3).mean(axis=0)
    assert np.allclose(mean, base, atol=1.5)
    spread = img.reshape(-1, 3).astype(float).std(axis=0)
    assert (spread > 0.5).all() and (spread < 0.06 * base).all()
    same = textures.table_texture(base, np.random.default_rng(3))
    assert np.array_equal(img, same)
    assert not np.array_equal(img, textures.table_texture(base, np.random.default_rng(4)))
    # Brightness only: chromaticity stays the base's.
    assert np.abs(chromaticity(img.reshape(-1, 3)) - base / base.sum()).max() < 0.01


def test_apply_texture_puts_the_image_on_a_body(client):
    p.resetSimulation(physicsClientId=client)
    half = [0.1, 0.1, 0.01]
    body = p.createMultiBody(0, -1, p.createVisualShape(p.GEOM_BOX, halfExtents=half,
                                                        rgbaColor=[0.2, 0.2, 0.2, 1],
                                                        physicsClientId=client),
                             [0, 0, 0], physicsClientId=client)
    img = np.zeros((32, 32, 3), np.uint8)
    img[:] = (30, 160, 60)
    tex = textures.apply_texture(client, body, -1, img)
    assert tex >= 0
    cam = RGBDCamera(client, d435_intrinsics(160, 120), noise=None)
    frame = cam.render(look_at((0.0, 0.0, 0.4), (0.0, 0.0, 0.0), up=(1.0, 0.0, 0.0)))
    px = frame.rgb[frame.segmentation == body]
    assert _is(px, np.array([30, 160, 60]) / 255.0, 0.03).mean() > 0.9
