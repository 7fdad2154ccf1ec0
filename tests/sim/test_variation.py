"""Seeded variation of the simulated world (``SimConfig.variation``, sim/variation.py)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from unimanip.perception.colour import srgb_to_lab
from unimanip.sim import variation as V
from unimanip.sim.camera import ColourResponse, daylight_xy, white_balance_gains
from unimanip.sim.config import SimConfig
from unimanip.sim.embodiment import SimEmbodiment
from unimanip.sim.evaluation import VARIATION_LEVELS, EvalSpec, build_jobs, sim_config_for
from unimanip.sim.judge import judge
from unimanip.sim.objects import MAX_GRASP_WIDTH_M, library_for
from unimanip.sim.scene import load_scene
from unimanip.sim.world import SimWorld

EXE = Path(sys.executable).parent / "unimanip"
BOWL_SCENE = "clutter01_put_orange_in_blue_bowl"
SMALL = dict(wrist_width=96, wrist_height=72, depth_noise=False)
EXTERNAL_LIBS = tuple(sorted((Path(V.__file__).parent / "external" / "data").glob("*.yaml")))


def _library():
    """Every object a scene can name: the packaged tables and the rebuilt benchmarks'."""
    return library_for(EXTERNAL_LIBS)


LIBRARY = _library()
NAMES = sorted(LIBRARY)


# -- the draw ---------------------------------------------------------------------------


def test_draws_are_seeded_per_object_and_scaled_by_level():
    a = V.draw_variation("standard", 5, "scene_a", ["x", "y"])
    assert a == V.draw_variation("standard", 5, "scene_a", ["x", "y"])
    b = V.draw_variation("standard", 6, "scene_a", ["x", "y"])
    assert a.objects["x"] != b.objects["x"] and a.exposure_ev != b.exposure_ev
    assert V.draw_variation("standard", 5, "scene_b", ["x"]).objects["x"] != a.objects["x"]
    # Another object (or another order) leaves each object's own draw alone.
    c = V.draw_variation("standard", 5, "scene_a", ["z", "y", "x"])
    assert c.objects["x"] == a.objects["x"] and c.objects["y"] == a.objects["y"]
    assert c.light_azimuth_shift_deg == a.light_azimuth_shift_deg
    # wide is the standard draw magnified; none is all identities.
    w = V.draw_variation("wide", 5, "scene_a", ["x"])
    rs, rw = V.ranges("standard"), V.ranges("wide")
    assert (w.objects["x"].scale - 1) / rw.scale == pytest.approx((a.objects["x"].scale - 1) / rs.scale)
    assert w.exposure_ev / rw.exposure_ev == pytest.approx(a.exposure_ev / rs.exposure_ev)
    for field in ("scale", "hue_deg", "lightness", "exposure_ev", "white_balance_k"):
        assert 1.5 <= getattr(rw, field) / getattr(rs, field) <= 2.0, field
    n = V.draw_variation("none", 5, "scene_a", ["x"])
    assert n.objects["x"] == V.ObjectDraw(1.0, 0.0, 1.0)
    assert n.camera_response().is_identity and n.lighting() == V.Lighting()
    with pytest.raises(ValueError, match="none, standard, wide"):
        V.draw_variation("bogus", 0, "s", [])


def test_levels_agree_everywhere():
    from typing import get_args

    assert tuple(VARIATION_LEVELS) == V.VARIATION_LEVELS == tuple(V.LEVELS)
    assert get_args(SimConfig.model_fields["variation"].annotation) == V.VARIATION_LEVELS
    assert SimConfig().variation == "none"


# -- sizes ------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(NAMES), seed=st.integers(0, 10_000),
       level=st.sampled_from(["standard", "wide"]))
def test_scale_stays_in_range_and_graspable(name, seed, level):
    base = LIBRARY[name]
    drawn = V.draw_variation(level, seed, "prop", [name]).objects[name]
    r = V.ranges(level)
    assert 1 - r.scale <= drawn.scale <= 1 + r.scale
    out = V.apply_object_draw(base, drawn)
    spec, k = out.spec, out.scale
    assert 1 - r.scale - 1e-12 <= k <= 1 + r.scale + 1e-12
    kept = base.is_fixture or base.shape in V.UNSCALED_SHAPES
    # A cap only ever shrinks the factor; kept-size objects (fixtures, mating shapes) stay 1.
    assert k == 1.0 if kept else k <= drawn.scale + 1e-12
    np.testing.assert_allclose(spec.extents_m, np.asarray(base.extents_m) * k, rtol=1e-12)
    assert spec.mass_kg == pytest.approx(base.mass_kg * k ** 3, rel=1e-12)
    if base.is_graspable:
        assert spec.grasp_width_m <= MAX_GRASP_WIDTH_M + 1e-12
        assert spec.grasp_width_m == pytest.approx(base.grasp_width_m * k, rel=1e-12)
    if kept:
        assert spec.extents_m == base.extents_m
    if k != 1.0:
        # Derived sizes come from the scaled geometry, not the library's cache.
        assert spec.footprint_radius_m == pytest.approx(base.footprint_radius_m * k, rel=1e-6)
        if base.interior_half_extents_m is not None:
            np.testing.assert_allclose(spec.interior_half_extents_m,
                                       np.asarray(base.interior_half_extents_m) * k, rtol=1e-6)
        lo, hi = spec.body_geometry().collision_aabb(np.eye(4))
        blo, bhi = base.body_geometry().collision_aabb(np.eye(4))
        np.testing.assert_allclose(hi - lo, (bhi - blo) * k, rtol=1e-6, atol=1e-9)


def test_the_widest_graspable_is_capped_not_dropped():
    widest = max((s for s in LIBRARY.values() if s.is_graspable), key=lambda s: s.grasp_width_m)
    out = V.apply_object_draw(widest, V.ObjectDraw(1.2, 0.0, 1.0))
    assert out.scale == pytest.approx(min(1.2, MAX_GRASP_WIDTH_M / widest.grasp_width_m))
    assert out.spec.grasp_width_m <= MAX_GRASP_WIDTH_M + 1e-12
    if out.scale < 1.2:
        assert out.capped_by == "grasp_width"


# -- colour -----------------------------------------------------------------------------


def _lch(rgba):
    L, a, b = srgb_to_lab(np.asarray(rgba[:3]) * 255.0)
    return L, math.hypot(a, b), math.degrees(math.atan2(b, a))


@settings(max_examples=200, deadline=None)
@given(rgb=st.tuples(*[st.floats(0, 1)] * 3), seed=st.integers(0, 10_000),
       level=st.sampled_from(["standard", "wide"]))
def test_colour_jitter_stays_within_its_bounds_in_lab(rgb, seed, level):
    r = V.ranges(level)
    d = V.draw_variation(level, seed, "colour", ["o"]).objects["o"]
    out = V.jitter_rgba((*rgb, 1.0), d.hue_shift_deg, d.lightness_factor)
    assert all(0.0 <= c <= 1.0 for c in out) and out[3] == 1.0
    L0, C0, h0 = _lch(rgb)
    L1, C1, h1 = _lch(out)
    # Lightness: the drawn factor exactly, unless L* hit 0 or 100.
    assert L1 == pytest.approx(min(100.0, L0 * d.lightness_factor), abs=0.05)
    assert abs(L1 - L0) <= r.lightness * L0 + 0.05
    if C0 > 2.0 and C1 > 2.0:   # hue is meaningful only for a colour with some chroma
        dh = (h1 - h0 + 180.0) % 360.0 - 180.0
        assert abs(dh) <= r.hue_deg + 0.5
        assert dh == pytest.approx(d.hue_shift_deg, abs=0.5)
    assert C1 <= C0 + 0.05   # gamut mapping only ever takes chroma away


def test_lab_inverse_round_trips():
    rgb = np.random.default_rng(0).uniform(0, 255, (500, 3))
    np.testing.assert_allclose(V.lab_to_srgb(srgb_to_lab(rgb)), rgb, atol=1e-6)


# -- camera response ----------------------------------------------------------------------


def test_white_balance_and_exposure_in_linear_light():
    assert daylight_xy(6504) == pytest.approx((0.3127, 0.3290), abs=2e-4)   # D65, CIE 15:2004
    assert white_balance_gains(6504) == (1.0, 1.0, 1.0)
    cold, warm = white_balance_gains(7304), white_balance_gains(5704)
    assert cold[2] > 1 > cold[0] and warm[0] > 1 > warm[2]
    luma = np.array([0.2126729, 0.7151522, 0.0721750])
    assert luma @ np.array(cold) == pytest.approx(1.0, abs=1e-6)   # white keeps its luminance
    grey = np.full((4, 4, 3), 100, np.uint8)
    assert ColourResponse().apply(grey) is grey
    lin = lambda v: ((v / 255 + 0.055) / 1.055) ** 2.4   # noqa: E731  (sRGB decode)
    brighter = ColourResponse(exposure_ev=1.0).apply(grey)
    assert lin(float(brighter[0, 0, 0])) == pytest.approx(2 * lin(100.0), rel=0.01)
    blue = ColourResponse(white_balance_gains=cold).apply(grey)[0, 0]
    assert blue[2] > 100 > blue[0]
    assert ColourResponse(exposure_ev=3).apply(np.full((1, 1, 3), 250, np.uint8)).max() == 255


# -- the world ----------------------------------------------------------------------------


def _snapshot(config: SimConfig, seed: int = 3):
    with SimWorld(load_scene(BOWL_SCENE), seed=seed, config=config) as world:
        frame = SimEmbodiment(world).observe()
        poses = {k: world.object_pose(k) for k in world.objects}
        return frame.rgb, frame.depth, poses, dict(world.perturbation_log)


def test_none_is_bit_identical_and_standard_is_not(monkeypatch):
    rgb0, depth0, poses0, log0 = _snapshot(SimConfig(**SMALL))
    assert "variation" not in log0
    rgb1, depth1, poses1, log1 = _snapshot(SimConfig(variation="standard", **SMALL))
    assert not np.array_equal(rgb0, rgb1)
    assert any(not np.array_equal(poses0[k], poses1[k]) for k in poses0)
    assert log1["variation"]["level"] == "standard"
    # The whole variation path with every range at zero changes nothing, bit for bit:
    # no extra placement draw, no rounded light, no recolouring, no camera gain.
    monkeypatch.setitem(V.LEVELS, "standard", V.VariationRanges())
    rgb2, depth2, poses2, log2 = _snapshot(SimConfig(variation="standard", **SMALL))
    assert np.array_equal(rgb0, rgb2) and np.array_equal(depth0, depth2)
    assert all(np.array_equal(poses0[k], poses2[k]) for k in poses0)
    assert all(o["scale"] == 1.0 for o in log2["variation"]["objects"].values())
    assert log2["variation"]["table"]["texture"] == "none"


def _seed_with_small_bowl() -> tuple[int, float]:
    for seed in range(200):
        k = V.draw_variation("standard", seed, BOWL_SCENE, ["blue_bowl"]).objects["blue_bowl"].scale
        if k < 0.88:
            return seed, k
    raise AssertionError("no seed in 0..199 draws a bowl below 0.88")


def test_the_judge_judges_the_varied_bowl():
    import pybullet as p

    seed, k = _seed_with_small_bowl()
    scene = load_scene(BOWL_SCENE)
    lib_bowl = scene.library()["blue_bowl"]
    with SimWorld(scene, seed=seed, config=SimConfig(variation="standard", **SMALL)) as world:
        bowl = world.objects["blue_bowl"].spec
        assert bowl.extents_m[0] == pytest.approx(lib_bowl.extents_m[0] * k)
        r_var, r_lib = bowl.interior_radius_m, lib_bowl.interior_radius_m
        assert r_var == pytest.approx(r_lib * k, rel=1e-6)
        logged = world.perturbation_log["variation"]["objects"]["blue_bowl"]
        assert logged["scale"] == pytest.approx(k) and logged["extents_m"][0] == pytest.approx(
            bowl.extents_m[0], abs=1e-6)
        T = world.object_pose("blue_bowl")
        orange = world.objects["orange"]
        half_h = orange.spec.height_m / 2
        floor_z = T[2, 3] + bowl.floor_top_m
        # Between the varied rim and the library's: inside only for the library's bowl.
        r = 0.5 * (r_var + r_lib)
        xy = T[:2, 3] + T[:2, 0] * r
        assert lib_bowl.contains_xy((r, 0.0)) and not bowl.contains_xy((r, 0.0))
        p.resetBasePositionAndOrientation(orange.body_id, [*xy, floor_z + half_h + 0.02],
                                          [0, 0, 0, 1], physicsClientId=world.client)
        verdict = judge(world)
        assert verdict.checks["target_inside_container_footprint"] is False
        assert verdict.measures["offset_from_container_centre_m"] == pytest.approx(r, abs=1e-6)
        # In the middle of the small bowl, resting on its floor: success.
        p.resetBasePositionAndOrientation(orange.body_id, [*T[:2, 3], floor_z + half_h + 0.002],
                                          [0, 0, 0, 1], physicsClientId=world.client)
        world.settle(0.5)
        verdict = judge(world)
        assert verdict.checks["target_inside_container_footprint"], verdict.reason
        assert verdict.checks["target_resting_on_container_floor"], verdict.reason


def test_the_draw_reaches_the_episode_record():
    from unimanip.sim.episode import run_oracle_episode

    res = run_oracle_episode(load_scene("vla12_put_orange_in_yellow_plate"), seed=0,
                             config=SimConfig(variation="wide", **SMALL))
    rec = json.loads(json.dumps(res.to_dict()))
    v = rec["perturbation_log"]["variation"]
    assert v["level"] == "wide" and v["seed"] == 0
    assert set(v) >= {"objects", "light", "table", "exposure_ev", "white_balance"}
    assert set(v["objects"]) == {o.instance_id for o in load_scene(
        "vla12_put_orange_in_yellow_plate").objects}
    assert v["table"]["rgba"] != v["table"]["base_rgba"]
    if V.table_texture_available():
        assert v["table"]["texture"].startswith("procedural")
    one = next(iter(v["objects"].values()))
    assert set(one) >= {"scale", "scale_drawn", "rgba", "base_rgba", "extents_m", "mass_kg"}
    # The eval's job carries the level into each episode's SimConfig and record.
    jobs, _ = build_jobs(EvalSpec(suites=["vla"], trials=1, tasks=["vla12"], faults="none"))
    assert jobs[0]["variation"] == "standard" and sim_config_for(jobs[0]).variation == "standard"
    off, _ = build_jobs(EvalSpec(suites=["vla"], trials=1, tasks=["vla12"], faults="none",
                              variation="none"))
    assert sim_config_for(off[0]).variation == "none" and off[0]["key"] != jobs[0]["key"]


def test_eval_rejects_a_bad_variation_through_the_entry_point(tmp_path):
    proc = subprocess.run([str(EXE), "eval", "--variation", "bogus", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "none, standard, wide" in proc.stderr and "bogus" in proc.stderr
