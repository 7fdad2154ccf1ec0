"""The lexicon's size priors come from the world, not from our own object table.

The check reads the simulator's object tables (sim/data/objects*.yaml and the external
suites' sim/external/data/*.yaml) only to compare against them: a category's size range
that sits on one of its entries' extents (the old "toy size +-10 %" ranges) is a prior
fitted to our objects, and a prior fitted to our objects fails once evaluation varies
their sizes.

*Fitted*, precisely: for a dimension d (length = the longer horizontal extent, width =
the shorter, height) with an entry's extent e_d, the range [lo, hi] is fitted when
0.85 * e_d <= lo and hi <= 1.15 * e_d, i.e. the whole range lies within e_d +- 15 %.
"e +- 10 %" lies inside that, as does any narrower range placed on e; a range of real and
toy sizes (a factor of 2 or more from lo to hi) never does, because no range with
hi / lo > 1.15 / 0.85 = 1.35 fits inside +-15 %. One fitted dimension fails the test.
The aspect ratio is not checked: round things are round (aspect ~1) in the world too.
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from unimanip.perception.lexicon import DEFAULT_LEXICON_PATH, Lexicon, default_lexicon

FIT_TOLERANCE = 0.15
"""A range inside an extent +- this share is fitted to it (see the module docstring)."""
DIMENSIONS = ("length", "width", "height")


def _object_entries() -> list[tuple[str, str, list[str], tuple[float, float, float]]]:
    """(entry name, category, aliases, (length, width, height) metres) of every entry of
    the object tables the scenes draw from."""
    from unimanip.sim import external
    from unimanip.sim.objects import library_for, load_object_library

    lib = dict(load_object_library(extensions=True))
    for path in sorted((Path(external.__file__).parent / "data").glob("*.yaml")):
        for name, spec in library_for((path,)).items():
            lib.setdefault(name, spec)
    out = []
    for name, spec in lib.items():
        x, y, z = (float(v) for v in spec.extents_m)
        out.append((name, spec.category, list(getattr(spec, "aliases", ()) or ()),
                    (max(x, y), min(x, y), z)))
    return out


def _lexicon_category(lex: Lexicon, category: str, aliases: list[str]) -> str | None:
    """The lexicon category an object-table entry is of: its category name, else the
    first alias the lexicon lists (the external suites' "block" is a cube)."""
    for word in (category.replace("_", " "), *aliases):
        m = lex.resolve_noun(word, use_embedder=False)
        if m.matched and m.how in ("exact", "synonym", "plural"):
            return m.category
    return None


def fitted_ranges(lex: Lexicon, entries) -> list[str]:
    """Every (category, dimension, entry) whose range lies within the entry's extent
    +- :data:`FIT_TOLERANCE`, as readable lines."""
    bad = []
    for name, category, aliases, extents in entries:
        cat = _lexicon_category(lex, category, aliases)
        if cat is None:
            continue
        for dim, (lo, hi), e in zip(DIMENSIONS, lex.get(cat).size.ranges(), extents):
            if e > 0 and (1 - FIT_TOLERANCE) * e <= lo and hi <= (1 + FIT_TOLERANCE) * e:
                bad.append(f"{cat}.{dim} [{lo}, {hi}] m sits on {name}'s {e:.3f} m "
                           f"(+-{FIT_TOLERANCE:.0%})")
    return bad


@pytest.fixture(scope="module")
def entries():
    return _object_entries()


def test_the_object_tables_are_read(entries):
    # The check below means nothing if it compares against no entries of our categories.
    lex = default_lexicon()
    covered = {_lexicon_category(lex, c, a) for _, c, a, _ in entries} - {None}
    for cat in ("orange", "apple", "tomato", "strawberry", "grape", "mango", "carambola",
                "pepper", "cube", "plate", "bowl"):
        assert cat in covered, f"no object-table entry of {cat} found"


def test_no_size_range_is_an_object_extent_plus_minus_ten_percent(entries):
    bad = fitted_ranges(default_lexicon(), entries)
    assert not bad, "size priors fitted to the object table:\n  " + "\n  ".join(bad)


def test_the_check_catches_a_range_fitted_to_an_entry(entries):
    # The old lexicon's orange: the table's 5 cm orange +- 10 %.
    data = yaml.safe_load(DEFAULT_LEXICON_PATH.read_text(encoding="utf-8"))
    fitted = copy.deepcopy(data)
    fitted["categories"]["orange"]["size_m"] = {
        "length": [0.045, 0.055], "width": [0.045, 0.055], "height": [0.043, 0.057],
        "aspect": [1.0, 1.3]}
    bad = fitted_ranges(Lexicon.from_dict(fitted), entries)
    assert any(b.startswith("orange.length") for b in bad)
    assert all(b.startswith("orange.") for b in bad)


def test_every_category_names_its_source():
    lex = default_lexicon()
    missing = [c for c, cat in lex.categories.items() if len(cat.source.split()) < 4]
    assert not missing, f"categories without a source for their sizes: {missing}"


@pytest.mark.parametrize("category, extents_m", [
    ("orange", (0.075, 0.075, 0.072)),      # a real 7.5 cm orange (size code 5-6)
    ("orange", (0.05, 0.05, 0.05)),         # a toy one
    ("apple", (0.08, 0.08, 0.07)),          # a real apple, 80 mm
    ("tomato", (0.028, 0.028, 0.024)),      # a cherry tomato
    ("tomato", (0.085, 0.085, 0.06)),       # a beefsteak tomato
    ("strawberry", (0.045, 0.035, 0.033)),  # a Class I berry lying on its side
    ("mango", (0.13, 0.09, 0.08)),          # a Tommy Atkins-sized mango
    ("banana", (0.19, 0.06, 0.035)),        # a 20 cm banana (chord 19 cm)
    ("plate", (0.27, 0.27, 0.02)),          # a 10.5 in dinner plate
    ("bowl", (0.16, 0.16, 0.07)),           # a cereal bowl
])
def test_real_and_toy_sizes_fit_their_own_category(category, extents_m):
    lex = default_lexicon()
    assert lex._size_factor(lex.get(category), extents_m) == pytest.approx(1.0)


def test_sizes_no_longer_tell_the_red_round_fruit_apart():
    # A 5 cm red sphere is as much an apple as a tomato or a strawberry by size alone.
    lex = default_lexicon()
    e = (0.05, 0.05, 0.045)
    factors = {c: lex._size_factor(lex.get(c), e) for c in ("apple", "tomato", "strawberry")}
    assert min(factors.values()) == pytest.approx(1.0), factors
