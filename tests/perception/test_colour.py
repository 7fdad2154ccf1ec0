"""perception/colour.py: CIELAB conversion, colour names of swatches and of rendered objects."""

from __future__ import annotations

import numpy as np
import pytest

from unimanip.perception.colour import (
    COLOUR_NAMES,
    COLOUR_WORDS,
    FOCAL,
    NEAR_COLOUR_SIMILARITY,
    NEIGHBOURS,
    PALETTE,
    SIMILARITY_HALF_DE,
    chromaticity,
    colour_name,
    colour_votes,
    delta_e_2000,
    dominant_colour,
    name_pixels,
    name_similarity,
    near_names,
    srgb_to_lab,
    swatch_name,
    word_name,
)
from unimanip.perception.colour_names import CSS_NAMED_COLOURS, XKCD_SURVEY

# --------------------------------------------------------------------------- sRGB -> Lab


@pytest.mark.parametrize("rgb, lab", [
    ((255, 0, 0), (53.2408, 80.0925, 67.2032)),
    ((0, 255, 0), (87.7347, -86.1827, 83.1793)),
    ((0, 0, 255), (32.2970, 79.1875, -107.8602)),
    ((255, 255, 255), (100.0, 0.0, 0.0)),
    ((0, 0, 0), (0.0, 0.0, 0.0)),
    ((128, 128, 128), (53.5850, 0.0, 0.0)),
])
def test_srgb_to_lab_reference_values(rgb, lab):
    np.testing.assert_allclose(srgb_to_lab(np.array(rgb, np.uint8)), lab, atol=2e-3)
    np.testing.assert_allclose(srgb_to_lab(np.array(rgb, float)), lab, atol=2e-3)


def test_lab_of_an_image_keeps_its_shape():
    img = np.random.default_rng(0).integers(0, 256, (4, 5, 3)).astype(np.uint8)
    lab = srgb_to_lab(img)
    assert lab.shape == (4, 5, 3)
    np.testing.assert_allclose(lab[2, 3], srgb_to_lab(img[2, 3]))
    with pytest.raises(ValueError):
        srgb_to_lab(np.zeros((4, 2)))


def test_chromaticity_ignores_shading():
    c = np.array([200, 100, 20], np.uint8)
    np.testing.assert_allclose(chromaticity(c), chromaticity((c * 0.6).astype(np.uint8)), atol=0.01)
    np.testing.assert_allclose(chromaticity(np.zeros(3, np.uint8)), [1 / 3] * 3)


# --------------------------------------------------------------------------- CIEDE2000


@pytest.mark.parametrize("lab1, lab2, de", [
    # Sharma, Wu and Dalal (2005), Table 1: pairs 1, 7, 13, 17, 19, 25 and 34.
    ((50.0, 2.6772, -79.7751), (50.0, 0.0, -82.7485), 2.0425),
    ((50.0, 0.0, 0.0), (50.0, -1.0, 2.0), 2.3669),
    ((50.0, 2.4900, -0.0010), (50.0, -2.4900, 0.0009), 7.1792),
    ((50.0, 2.5, 0.0), (73.0, 25.0, -18.0), 27.1492),
    ((50.0, 2.5, 0.0), (50.0, 0.0, -2.5), 4.3065),
    ((60.2574, -34.0099, 36.2677), (60.4626, -34.1751, 39.4387), 1.2644),
    ((2.0776, 0.0795, -1.1350), (0.9033, -0.0636, -0.5514), 0.9082),
])
def test_ciede2000_matches_the_published_test_pairs(lab1, lab2, de):
    assert delta_e_2000(lab1, lab2) == pytest.approx(de, abs=1e-4)
    assert delta_e_2000(lab2, lab1) == pytest.approx(de, abs=1e-4)   # symmetric


# --------------------------------------------------------------------------- the standard


def test_the_survey_is_reproduced_whole():
    assert len(XKCD_SURVEY) == 949 and len(CSS_NAMED_COLOURS) == 148
    survey = dict(XKCD_SURVEY)
    assert survey["teal"] == (2, 147, 134) and survey["purple"] == (126, 30, 156)
    assert dict(CSS_NAMED_COLOURS)["teal"] == (0, 128, 128)


@pytest.mark.parametrize("label, name", [
    ("dull teal", "cyan"), ("greyish teal", "cyan"), ("turquoise", "cyan"),
    ("dusty lavender", "purple"), ("faded purple", "purple"), ("bright magenta", "magenta"),
    ("pale sky blue", "azure"), ("muted blue", "blue"), ("purpley grey", "grey"),
    ("pinkish tan", "beige"), ("blue/green", None), ("grapefruit", None), ("mauve", None),
])
def test_survey_labels_belong_to_the_name_their_head_gives(label, name):
    assert swatch_name(label) == name


def test_every_name_has_survey_swatches_and_its_focal_colour_is_named_after_it():
    assert set(COLOUR_NAMES) >= {"red", "orange", "yellow", "green", "blue", "purple", "pink",
                                 "beige", "azure", "brown", "white", "black", "grey", "cyan",
                                 "magenta"}
    for n in COLOUR_NAMES:
        assert sum(s.name == n for s in PALETTE) >= 2, n
        assert colour_name(FOCAL[n]) == (n, pytest.approx(0.0, abs=1e-3)), n
    assert all(swatch_name(s.label) == s.name for s in PALETTE)


def _leave_one_out(k):
    """Share of the survey's swatches, darkened by each shading factor, that the other
    swatches name after their own name (the criterion NEIGHBOURS was chosen by)."""
    import unimanip.perception.colour as colour

    rgb = np.array([s.rgb for s in PALETTE], float)
    shares = []
    for shade in colour.SHADE_FACTORS:
        pen, _ = colour._swatch_distances(srgb_to_lab(rgb * shade))
        np.fill_diagonal(pen, np.inf)
        near = np.argsort(pen, axis=1)[:, :k]
        w = 1.0 / (np.take_along_axis(pen, near, 1) + colour.VOTE_SOFTENING_DE) ** 2
        votes = np.zeros((len(PALETTE), len(COLOUR_NAMES)))
        for j in range(k):
            votes[np.arange(len(PALETTE)), colour._SWATCH_NAME_INDEX[near[:, j]]] += w[:, j]
        shares.append(np.mean(votes.argmax(1) == colour._SWATCH_NAME_INDEX))
    return float(np.mean(shares))


def test_the_number_of_voters_names_held_out_survey_swatches_better_than_one():
    assert _leave_one_out(NEIGHBOURS) > _leave_one_out(1) > 0.8


def test_css_named_colours_held_out_get_their_name_or_a_near_one():
    """CSS Color 4 keywords that are colour words, named by the survey-calibrated namer."""
    rows = [(kw, rgb, COLOUR_WORDS[kw]) for kw, rgb in CSS_NAMED_COLOURS if kw in COLOUR_WORDS]
    assert len(rows) >= 25
    right = [colour_name(rgb)[0] == want or name_similarity(colour_name(rgb)[0], want)
             >= NEAR_COLOUR_SIMILARITY for _, rgb, want in rows]
    # Measured 27 of 30; the misses: CSS brown #a52a2a (red), lavender #e6e6fa (grey),
    # violet #ee82ee (pink) -- X11 names far from what the survey calls those words.
    assert np.mean(right) >= 0.85
    exact = [colour_name(rgb)[0] == want for kw, rgb, want in rows
             if kw in ("red", "green", "blue", "yellow", "orange", "purple", "pink", "cyan",
                       "teal", "turquoise", "navy", "silver", "gray", "tan", "khaki", "black")]
    assert all(exact)


# --------------------------------------------------------------------------- near names


def test_name_similarity_is_derived_from_the_survey_geometry():
    import unimanip.perception.colour as colour

    assert 15.0 < SIMILARITY_HALF_DE < 30.0
    pairs = [(a, b) for i, a in enumerate(COLOUR_NAMES) for b in COLOUR_NAMES[i + 1:]]
    for a, b in pairs:
        s = name_similarity(a, b)
        assert 0.0 <= s < 1.0 and s == name_similarity(b, a)
        d = colour._relit_distance(FOCAL[a], FOCAL[b])
        assert s == pytest.approx(np.exp(-np.log(2) * (d / SIMILARITY_HALF_DE) ** 2))
    assert all(name_similarity(n, n) == 1.0 for n in COLOUR_NAMES)
    with pytest.raises(ValueError):
        name_similarity("red", "plaid")


def test_near_names_are_the_neighbours_people_confuse():
    assert {"pink", "purple"} <= set(near_names("magenta"))
    assert "blue" in near_names("azure") and "azure" in near_names("blue")
    assert "grey" in near_names("white") and "orange" in near_names("red")
    assert "brown" in near_names("orange") and "beige" in near_names("yellow")
    for far in [("cyan", "red"), ("yellow", "blue"), ("green", "purple"), ("black", "white")]:
        assert name_similarity(*far) < 0.1, far


@pytest.mark.parametrize("word, name", [
    ("teal", "cyan"), ("turquoise", "cyan"), ("aqua", "cyan"), ("violet", "purple"),
    ("lavender", "purple"), ("fuchsia", "magenta"), ("tan", "beige"), ("silver", "grey"),
    ("gray", "grey"), ("navy", "blue"), ("olive", "green"), ("maroon", "red"), ("plaid", None),
])
def test_colour_words_map_to_names(word, name):
    assert word_name(word) == name


def test_lexicon_aliases_are_the_names_the_survey_gives_their_words():
    from unimanip.perception.lexicon import default_lexicon

    lex = default_lexicon()
    assert set(lex.colour_names) == set(COLOUR_NAMES)
    for word, target in lex.colour_aliases.items():
        assert word_name(word) in (target, None), word
        if word_name(word) is None:   # no survey swatch: a darker or lighter variant
            assert word.split()[-1] in COLOUR_WORDS and COLOUR_WORDS[word.split()[-1]] == target


# --------------------------------------------------------------------------- naming


@pytest.mark.parametrize("rgb, name", [
    ((255, 0, 0), "red"), ((255, 128, 0), "orange"), ((255, 230, 0), "yellow"),
    ((0, 160, 0), "green"), ((0, 60, 230), "blue"), ((40, 160, 250), "azure"),
    ((130, 30, 160), "purple"), ((250, 130, 190), "pink"), ((110, 60, 10), "brown"),
    ((235, 220, 170), "beige"), ((255, 255, 255), "white"), ((10, 10, 10), "black"),
    ((140, 140, 140), "grey"), ((0, 200, 200), "cyan"), ((240, 20, 200), "magenta"),
])
def test_pure_colours_and_their_shaded_variants(rgb, name):
    assert colour_name(rgb)[0] == name
    for shade in (0.6, 0.7, 0.85):
        # A lone shaded pixel may take a near name (the survey calls a dark orange
        # "orangish brown"); an object is named by its lit pixels (below).
        got = colour_name(np.array(rgb) * shade)[0]
        assert got == name or name_similarity(got, name) >= NEAR_COLOUR_SIMILARITY, shade


def _shaded_object(rgb, rng):
    """Pixels of a cube seen from above under a table-top light: a lit top and two
    darker sides (fractions of the albedo), with a little noise."""
    albedo = np.asarray(rgb, float)
    parts = [(0.92, 600), (0.72, 250), (0.6, 150)]
    px = np.concatenate([np.tile(albedo * k, (n, 1)) + rng.normal(0, 2, (n, 3)) for k, n in parts])
    return px.clip(0, 255).astype(np.uint8)


def test_library_albedos_keep_their_names_in_shade_and_light():
    from unimanip.sim.objects import load_object_library

    rng = np.random.default_rng(0)
    exact = []
    for spec in load_object_library().values():
        albedo = np.array(spec.rgba[:3]) * 255.0
        got = dominant_colour(_shaded_object(albedo, rng))[0]
        assert got == spec.colour or \
            name_similarity(got, spec.colour) >= NEAR_COLOUR_SIMILARITY, spec.name
        exact.append(got == spec.colour)
        for shade in (0.8, 0.9, 1.0):
            # Darker lone pixels may leave the near names: mango x 0.7 is the survey's
            # "mustard brown"; the object as a whole is named above.
            got = colour_name(albedo * shade)[0]
            assert got == spec.colour or \
                name_similarity(got, spec.colour) >= NEAR_COLOUR_SIMILARITY, (spec.name, shade)
    # Lightness is part of some names (light blue / blue, orange / brown): the azure
    # plate's sides (0.72, 0.6) and some of its noisy top are the survey's blue.
    assert np.mean(exact) >= 0.9


def test_colour_votes_report_a_split_between_names():
    rng = np.random.default_rng(2)
    cyan, grey = np.array([0, 180, 170]), np.array([175, 175, 175])   # both lit
    px = np.concatenate([np.tile(cyan, (550, 1)), np.tile(grey, (450, 1))])
    px = (px + rng.integers(-3, 4, px.shape)).clip(0, 255).astype(np.uint8)
    votes = colour_votes(px)
    assert [n for n, _ in votes[:2]] == ["cyan", "grey"]
    assert votes[0][1] == pytest.approx(0.55, abs=0.03) and sum(v for _, v in votes) == \
        pytest.approx(1.0)
    assert dominant_colour(px)[0] == "cyan"


def test_dominant_colour_is_robust_to_sides_shadows_and_highlights():
    lit = np.array([215, 105, 10])
    rng = np.random.default_rng(1)
    px = np.concatenate([
        np.tile(lit, (700, 1)) + rng.integers(-6, 7, (700, 3)),  # the lit top
        np.tile(lit * 0.62, (200, 1)),                             # the side away from the light
        np.tile([250, 240, 230], (60, 1)),                         # a specular highlight
        np.tile([40, 35, 30], (40, 1)),                            # a dark rim
    ]).clip(0, 255).astype(np.uint8)
    name, mean = dominant_colour(px)
    assert name == "orange"
    assert np.all(np.abs(mean - lit * 0.92) < 25)  # lit and shaded orange only, no highlight
    idx, de = name_pixels(px[:5])
    assert [COLOUR_NAMES[i] for i in idx] == ["orange"] * 5 and np.all(de < 20)
    with pytest.raises(ValueError):
        dominant_colour(np.zeros((0, 3)))


# --------------------------------------------------------------------------- rendered objects

from layouts import LIBRARY_LAYOUT, layout_task  # noqa: E402


def render_layout(objects, config):
    """(Observation, {instance id: (spec, GT pixel mask)}) of one fixed layout."""
    from unimanip.motion.trajectory import smoothstep_move
    from unimanip.sim.embodiment import SimEmbodiment
    from unimanip.sim.scene import parse_scene
    from unimanip.sim.world import SimWorld

    ids = [o for o, _ in objects]
    scene = parse_scene({
        "name": "library_view", "command": "look",
        "task": layout_task(ids),
        "placement": {"min_gap_m": 0.01},
        "objects": [{"object": o, "xy": list(xy), "yaw": 0.0} for o, xy in objects],
    })
    with SimWorld(scene, seed=0, config=config) as world:
        body = SimEmbodiment(world)
        spec = world.spec
        body.follow_joint_trajectory(smoothstep_move(world.arm_q(), spec.observe_q,
                                                     spec.velocity_limits))
        obs = body.observe()
        seg = body.last_segmentation
        truth = {k: (o.spec, seg == o.body_id) for k, o in world.objects.items()}
    return obs, truth


@pytest.fixture(scope="module")
def library_views():
    from unimanip.sim.config import SimConfig

    config = SimConfig(wrist_width=160, wrist_height=120, video_width=96, video_height=72)
    return [render_layout(objs, config) for objs in LIBRARY_LAYOUT]


def test_rendered_library_objects_get_their_library_colour(library_views):
    seen = set()
    for obs, truth in library_views:
        for key, (spec, mask) in truth.items():
            if mask.sum() < 20:
                continue
            name, mean = dominant_colour(obs.rgb[mask])
            assert name == spec.colour, (key, mean)
            seen.add(spec.name)
    from unimanip.sim.objects import load_object_library

    assert seen == set(load_object_library())  # every library object was checked
