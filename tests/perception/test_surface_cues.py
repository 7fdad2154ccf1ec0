"""perception/surface_cues.py: a segment's colour distribution and where its minority
colours sit -- on synthetic pixels, and on rendered textured fruit (the simulator is
used by the test only, for the pixels and their ground-truth mask)."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from unimanip.perception.surface_cues import SurfaceCues, surface_cues


def _disc(n_side=60, radius=25):
    """Pixel grid of a disc: (rows, cols) of its pixels, and their radius."""
    r, c = np.mgrid[:n_side, :n_side] - n_side / 2
    inside = np.hypot(r, c) <= radius
    return r[inside], c[inside], np.hypot(r[inside], c[inside])


def test_a_dome_with_a_green_cap_reports_green_on_top_and_shading_apart():
    r, c, rad = _disc()
    height = np.sqrt(np.maximum(25.0 ** 2 - rad ** 2, 0.0)) * 0.001     # a dome, metres
    rgb = np.tile(np.array([[220, 40, 20]], np.uint8), (len(r), 1))
    # The far half in shade (same chromaticity, darker): shading, not a surface colour.
    dark = c > 12
    rgb[dark] = (rgb[dark] * 0.55).astype(np.uint8)
    cap = rad < 7
    rgb[cap] = (50, 110, 30)
    cues = surface_cues(rgb, heights_m=height, positions_m=np.stack([c, r], 1) * 0.001)
    assert isinstance(cues, SurfaceCues) and cues.dominant == "red"
    green = next(pt for pt in cues.secondary if pt.name == "green")
    assert green.share == pytest.approx(cap.mean(), abs=0.01)
    assert green.where == "top" and green.height_frac > 0.9
    assert all(pt.name != "red" for pt in cues.secondary)
    # Nothing but the cap is a surface colour: the shaded half is not reported as one.
    assert sum(pt.share for pt in cues.secondary) == pytest.approx(cap.mean(), abs=0.01)


def test_dots_all_over_are_spread_and_an_end_patch_is_at_the_end():
    rng = np.random.default_rng(0)
    xs, ys = np.meshgrid(np.arange(-40, 40), np.arange(-12, 12))
    xy = np.stack([xs.ravel(), ys.ravel()], 1) * 0.001           # a 80 x 24 mm body
    rgb = np.tile(np.array([[215, 30, 45]], np.uint8), (len(xy), 1))
    dots = rng.random(len(xy)) < 0.04
    rgb[dots] = (235, 205, 90)
    end = xy[:, 0] > 0.032
    rgb[end] = (60, 115, 35)
    cues = surface_cues(rgb, positions_m=xy)
    where = {pt.name: pt.where for pt in cues.secondary}
    assert cues.dominant == "red" and where["green"] == "end" and where["yellow"] == "spread"
    assert cues.share_of("red") == pytest.approx(cues.dominant_share)


def test_plain_pixels_give_no_secondary_and_bad_input_is_refused():
    cues = surface_cues(np.tile(np.array([[30, 60, 200]], np.uint8), (500, 1)))
    assert cues.dominant == "blue" and cues.dominant_share == 1.0 and cues.secondary == ()
    with pytest.raises(ValueError):
        surface_cues(np.zeros((0, 3), np.uint8))
    with pytest.raises(ValueError):
        surface_cues(np.zeros((10, 3), np.uint8), heights_m=np.zeros(9))


# --------------------------------------------------------------------------- rendered


@pytest.fixture(scope="module")
def rendered():
    """{name: SurfaceCues} of textured fruit rendered alone, straight down from 0.45 m."""
    from unimanip.sim.camera import RGBDCamera, d435_intrinsics, look_at
    from unimanip.sim.objects import load_object_library, spawn_object

    lib = load_object_library()
    cid = p.connect(p.DIRECT)
    try:
        half = [0.3, 0.3, 0.01]
        p.createMultiBody(0, -1, p.createVisualShape(p.GEOM_BOX, halfExtents=half,
                                                     rgbaColor=[0.55, 0.45, 0.35, 1],
                                                     physicsClientId=cid),
                          [0, 0, -0.01], physicsClientId=cid)
        cam = RGBDCamera(cid, d435_intrinsics(), noise=None)
        T = look_at((0.0, 0.0, 0.45), (0.0, 0.0, 0.0), up=(1.0, 0.0, 0.0))
        out = {}
        for name in ("tomato", "strawberry", "apple", "orange"):
            body = spawn_object(cid, lib[name], (0.0, 0.0))
            f = cam.render(T)
            p.removeBody(body, physicsClientId=cid)
            m = f.segmentation == body
            v, u = np.nonzero(m)
            xy = np.stack([u, v], 1) * (f.depth[m].mean() / 615.0)       # metres, roughly
            out[name] = surface_cues(f.rgb[m], heights_m=0.45 - f.depth[m], positions_m=xy)
        return out
    finally:
        p.disconnect(cid)


def test_rendered_tomato_is_red_with_a_green_cap_on_top(rendered):
    t = rendered["tomato"]
    assert t.dominant == "red"
    green = next(pt for pt in t.secondary if pt.name == "green")
    assert green.share > 0.05 and green.where == "top"


def test_rendered_fruit_differ_in_their_cues(rendered):
    s, a, o = rendered["strawberry"], rendered["apple"], rendered["orange"]
    assert s.dominant == a.dominant == "red" and o.dominant == "orange"
    assert s.share_of("green") > 0.05                 # the calyx at its wide end
    green_s = next(pt for pt in s.secondary if pt.name == "green")
    assert green_s.where in ("end", "top") and green_s.where != "spread"
    assert a.share_of("green") < 0.01                 # an apple shows no green
    assert rendered["tomato"].share_of("green") > 5 * max(a.share_of("green"), 0.002)
