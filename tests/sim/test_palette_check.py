"""sim/palette_check.py: the benchmarks' palettes named under the simulator's light."""

from __future__ import annotations

import numpy as np
import pytest

from unimanip.sim.palette_check import (
    PaletteObject,
    RenderedObject,
    lighting_variations,
    palette_accuracy,
    palette_objects,
    score_palette,
)


def test_the_palettes_are_read_from_the_suites_libraries():
    objs = palette_objects()
    words = {(o.suite, o.word) for o in objs}
    assert ("cliport", "cyan") in words and ("vima", "olive") in words
    assert ("calvin", "pink") in words and ("cap", "gray") in words
    cyan = next(o for o in objs if o.key == "cliport_cyan_bowl")
    assert cyan.rgb == (118, 183, 178) and cyan.kind == "bowl"   # cliport/utils/utils.py COLORS
    assert len(objs) == 2 * 11 + 2 * 10 + 2 * 9 + 3


def _obj(word, rgb):
    return RenderedObject(PaletteObject("test", word, "block", f"test_{word}_block", rgb),
                          np.tile(np.array(rgb, np.uint8), (50, 1)))


def test_a_near_name_counts_as_right_and_a_far_one_as_a_miss():
    res = score_palette([_obj("olive", (110, 117, 14)),     # XKCD olive: named green
                         _obj("magenta", (255, 120, 190)),  # a pink: near magenta
                         _obj("cyan", (230, 20, 20))])      # red: far from cyan
    assert res["n"] == 3 and res["accuracy"] == pytest.approx(2 / 3)
    assert res["exact"] == pytest.approx(1 / 3)
    assert [m["word"] for m in res["misses"]] == ["cyan"] and res["misses"][0]["named"] == "red"


def test_lighting_variations_include_exposure_and_white_balance():
    v = lighting_variations()
    assert v["default"] == (0.0, (1.0, 1.0, 1.0))
    assert v["exposure +0.3 EV"][0] == 0.3
    r, g, b = v["daylight 4000 K"][1]
    assert r > 1.0 > b   # a warm light on a camera balanced for D65


def test_the_palettes_are_named_right_under_the_default_light():
    dim = "exposure -0.3 EV"
    res = palette_accuracy(responses={dim: lighting_variations()[dim]})
    # Target of the issue: >= 95 % of the CLIPort / CaP / VIMA (and CALVIN) palettes.
    assert res["accuracy"] >= 0.95, res["misses"]
    assert set(res["per_palette"]) == {"cliport", "cap", "vima", "calvin"}
    assert res["variations"][dim]["accuracy"] >= 0.9
