"""Colour words in commands: near names ("teal" is cyan), nearest-colour fallback, refusals."""

from __future__ import annotations

import numpy as np
import pytest

from unimanip.perception.colour import NEAR_COLOUR_SIMILARITY
from unimanip.perception.lexicon import Lexicon
from unimanip.perception.query import Ambiguous, Match, NotFound, Seen, parse_query, resolve


@pytest.fixture(scope="module")
def lex() -> Lexicon:
    return Lexicon.load()


def _seen(id_, category, colour, x, y):
    return Seen(id_, category, 0.9, colour, np.array([x, y, 0.03]), np.array([0.05, 0.05, 0.05]))


@pytest.mark.parametrize("text, colour", [
    ("the teal block", "cyan"), ("the turquoise block", "cyan"), ("the cyan block", "cyan"),
    ("the violet bowl", "purple"), ("the magenta bowl", "magenta"), ("the fuchsia bowl", "magenta"),
    ("the tan box", "beige"), ("the silver cube", "grey"), ("the gray cube", "grey"),
    ("the navy cube", "blue"), ("the olive cube", "green"), ("the light blue plate", "azure"),
])
def test_colour_words_parse_to_names(lex, text, colour):
    assert parse_query(text, lex).colour == colour


def test_a_colour_word_takes_its_own_name_first(lex):
    scene = [_seen("c", "cube", "cyan", 0.4, 0.1), _seen("b", "cube", "blue", 0.4, -0.1),
             _seen("g", "cube", "green", 0.5, 0.0)]
    for text in ("the teal block", "the turquoise cube", "the cyan cube"):
        r = resolve(text, scene, lex, use_embedder=False)
        assert isinstance(r, Match) and r.seen.id == "c", r.message


def test_with_no_exact_colour_the_nearest_near_name_is_taken(lex):
    # magenta's near names are pink (nearer) and purple: the pink bowl, with a note.
    assert lex.colour_similarity("magenta", "pink") > lex.colour_similarity("magenta", "purple") \
        >= NEAR_COLOUR_SIMILARITY
    scene = [_seen("p", "bowl", "pink", 0.4, 0.1), _seen("v", "bowl", "purple", 0.4, -0.1),
             _seen("y", "bowl", "yellow", 0.5, 0.0)]
    r = resolve("the magenta bowl", scene, lex, use_embedder=False)
    assert isinstance(r, Match) and r.seen.id == "p", r.message
    assert r.score < 0.9   # a near colour costs confidence


def test_equally_near_candidates_are_asked_about_not_guessed(lex):
    scene = [_seen("a1", "plate", "azure", 0.4, 0.1), _seen("a2", "plate", "azure", 0.4, -0.1),
             _seen("g", "plate", "green", 0.5, 0.0)]
    r = resolve("the blue plate", scene, lex, use_embedder=False)
    assert isinstance(r, Ambiguous)
    assert {c.id for c in r.candidates} == {"a1", "a2"}


def test_no_near_colour_is_not_found_with_what_was_seen(lex):
    scene = [_seen("r", "cube", "red", 0.4, 0.1), _seen("y", "cube", "yellow", 0.4, -0.1)]
    r = resolve("the teal cube", scene, lex, use_embedder=False)
    assert isinstance(r, NotFound)
    assert "no cyan cube" in r.message and "r (red)" in r.message
