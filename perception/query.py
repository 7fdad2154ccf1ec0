"""Referring expressions: parse "the bowl next to the banana" and find the object meant.

:func:`parse_query` turns free text into a typed :class:`Query` (noun, colour, size, and
an optional :class:`Spatial` qualifier whose anchor is itself a query);
:func:`resolve` picks the object a query means among what perception has seen
(:class:`Seen` records) and answers with a :class:`Match`, an :class:`Ambiguous` (two or
more fit equally well, with a question to ask) or a :class:`NotFound` (with what was
seen instead).

Frames and words. Positions are in the robot base frame F_b, metres: +x points forward,
away from the robot; +y points to the robot's LEFT; +z up. Directions are meant from
the robot's (and its camera's) point of view, facing +x:

* "left" / "leftmost" = larger y, "right" / "rightmost" = smaller y;
* "in front of X" = between the robot and X (smaller x than X), "behind X" = larger x;
* "nearest" / "closest" (with no anchor, or "to the robot / you / me") = smallest
  horizontal distance from the base origin, "farthest" the largest; "front" means
  nearest and "back" farthest;
* "middle" = the median in y (left to right);
* "in" / "on" X = inside X's horizontal footprint and higher than X's centre;
  "under" X = X is in or on it;
* "next to" / "beside" / "near" X = within 0.15 m of X's rim.

Ordinals count along the named direction ("the second apple from the left"); an ordinal
with no direction counts from the left.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Literal, Optional, Sequence, Union

import numpy as np

from unimanip.errors import UniManipError
from unimanip.perception.candidates import AMBIGUITY_RATIO
from unimanip.perception.colour import srgb_to_lab
from unimanip.perception.hierarchy import category_group
from unimanip.perception.lexicon import Lexicon, NounMatch, default_lexicon

Relation = Literal[
    "left_of", "right_of", "in_front_of", "behind", "next_to", "in", "on", "under", "between",
    "leftmost", "rightmost", "middle", "nearest", "farthest", "topmost", "bottommost",
]
"""Spatial relations. The first eight relate the object to an anchor; the last five
order the candidates (``nearest`` / ``farthest`` to an anchor, or to the robot when
there is none)."""

BINARY_RELATIONS = ("left_of", "right_of", "in_front_of", "behind", "next_to", "in", "on", "under",
                    "between")
SUPERLATIVES = ("leftmost", "rightmost", "middle", "nearest", "farthest", "topmost", "bottommost",
                "highest", "lowest")

Size = Literal["big", "small", "medium"]


class QueryError(UniManipError):
    """A referring expression could not be parsed (empty, or no object named)."""


# --------------------------------------------------------------------------- values


@dataclass(frozen=True)
class Spatial:
    """Where the object is, relative to an anchor or among its peers."""

    relation: Relation
    """One of :data:`BINARY_RELATIONS` or :data:`SUPERLATIVES`."""
    anchor: Optional["Query"] = None
    """The other object; None for a superlative measured from the robot (or, for
    leftmost/rightmost/middle, among the candidates)."""
    rank: int = 1
    """1-based position in the superlative's order ("second from the left" = 2)."""

    def describe(self) -> str:
        """Canonical English for the qualifier."""
        words = {
            "left_of": "left of", "right_of": "right of", "in_front_of": "in front of",
            "behind": "behind", "next_to": "next to", "in": "in", "on": "on", "under": "under",
            "between": "between",
        }
        if self.relation in words:
            return f"{words[self.relation]} the {self.anchor.describe() if self.anchor else '?'}"
        nth = "" if self.rank == 1 else f"{_ORDINAL_WORDS[self.rank - 1]} "
        if self.relation in ("leftmost", "rightmost"):
            return f"{nth}from the {'left' if self.relation == 'leftmost' else 'right'}"
        if self.relation in ("topmost", "bottommost"):
            return f"{nth}from the {'top' if self.relation == 'topmost' else 'bottom'}"
        if self.relation == "middle":
            return "in the middle"
        if self.relation in ("highest", "lowest"):
            return "on top" if self.relation == "highest" else "at the bottom"
        base, prep = ("nearest", "to") if self.relation == "nearest" else ("farthest", "from")
        what = self.anchor.describe() if self.anchor else "robot"
        return f"{nth}{base} {prep} the {what}"


@dataclass(frozen=True)
class Query:
    """A parsed referring expression."""

    noun: str
    """The object noun as said ("plate", "cherry tomato"); "" for any object ("the red
    one"). Mapped to a category by :meth:`Lexicon.resolve_noun` when resolving."""
    colour: Optional[str] = None
    """Colour name as the detector reports it (aliases normalised: "gray" -> "grey")."""
    size: Optional[Size] = None
    """"big" or "small": the biggest or smallest of the candidates."""
    shade: Optional[Literal["light", "dark"]] = None
    """"lightest" / "darkest": the candidate whose mean colour is lightest / darkest."""
    neighbour: bool = False
    """"directly left of", "at its west": of several on that side, the adjacent one."""
    extent: Optional[tuple[int, bool]] = None
    """"longest" (0, True), "shortest" (0, False), "widest" (1, True), "tallest" (2, True):
    the extents axis and whether the largest is meant."""
    spatial: Optional[Spatial] = None
    """Spatial qualifier, if any."""
    text: str = field(default="", compare=False)
    """The text it was parsed from."""

    def describe(self) -> str:
        """Canonical English ("big yellow plate left of the bowl")."""
        parts = [p for p in (self.size, self.colour, self.noun or "object") if p]
        s = " ".join(parts)
        if self.spatial is not None:
            s += " " + self.spatial.describe()
        return s


@dataclass(eq=False)
class Seen:
    """One object perception has seen (an SOSG node's summary), base frame F_b."""

    id: str
    """Node id, used in answers ("yellow_plate", "obj_3")."""
    category: str
    """Category label (a lexicon category)."""
    category_confidence: float = 1.0
    """Confidence in [0, 1] of the label."""
    colour: Optional[str] = None
    """Colour name, or None when unknown."""
    position_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """(3,) centre, metres, F_b (+x forward, +y left, +z up)."""
    extents_m: np.ndarray = field(default_factory=lambda: np.full(3, 0.05))
    """(3,) full sizes: longest horizontal, narrow horizontal, height, metres."""
    rgb: Optional[np.ndarray] = None
    """(3,) mean colour seen, 0-255 (for "lightest" / "darkest"), or None."""
    candidates: tuple[str, ...] = ()
    """The categories the detector could not tell it apart from, its own label among
    them (``("apple", "tomato", "strawberry")``); empty when the label stands alone."""
    candidate_scores: tuple[float, ...] = ()
    """The detector's likelihood of each of ``candidates`` (same order), or empty when
    it gave none (then they count as equal)."""
    shape: str = ""
    """The shape class seen (``"box"``, ``"sphere"``, ...), or empty when unknown."""

    def __post_init__(self) -> None:
        self.candidates = tuple(self.candidates)
        self.candidate_scores = tuple(float(s) for s in self.candidate_scores)
        self.position_m = np.asarray(self.position_m, dtype=float).reshape(3)
        self.extents_m = np.asarray(self.extents_m, dtype=float).reshape(3)
        self.category_confidence = float(self.category_confidence)

    @property
    def unsure(self) -> bool:
        """True when the detector left more than one category open."""
        return len(self.candidates) > 1

    def likelihood(self, category: str) -> float:
        """The detector's likelihood that it is ``category``: its candidate score, 1 for
        its label when no scores were given, 0 for a category it was not left open."""
        if category in self.candidates:
            i = self.candidates.index(category)
            return self.candidate_scores[i] if i < len(self.candidate_scores) else 1.0
        return 1.0 if category == self.category else 0.0

    @property
    def xy(self) -> np.ndarray:
        """(2,) horizontal position, metres."""
        return self.position_m[:2]

    @property
    def radius_m(self) -> float:
        """Half the longest horizontal extent, metres."""
        return float(max(self.extents_m[0], self.extents_m[1]) / 2)

    @property
    def volume_m3(self) -> float:
        """Bounding-box volume, cubic metres (the size compared by "big" / "small")."""
        return float(np.prod(self.extents_m))

    def where(self) -> str:
        """``"id at (x, y)"`` with metres to 2 decimals."""
        return f"{self.id} at ({self.position_m[0]:.2f}, {self.position_m[1]:.2f})"


class Resolution:
    """What :func:`resolve` found: a :class:`Match`, :class:`Ambiguous` or :class:`NotFound`."""

    ok: bool = False

    @property
    def message(self) -> str:  # pragma: no cover - overridden
        raise NotImplementedError


@dataclass(eq=False)
class Match(Resolution):
    """The one object the query means."""

    seen: Seen
    """The object."""
    score: float
    """In [0, 1]: label confidence x noun confidence x colour fit x relation fit."""
    reason: str
    """Why this one ("the leftmost of 2 plates")."""
    ok: bool = True

    @property
    def message(self) -> str:
        return f"{self.seen.id}: {self.reason}"


@dataclass(eq=False)
class Ambiguous(Resolution):
    """Two or more objects fit equally well."""

    candidates: list[Seen]
    """The tied objects, left to right (decreasing y)."""
    why: str
    """What is ambiguous and what to say to settle it."""
    ok: bool = False

    @property
    def message(self) -> str:
        return self.why


@dataclass(eq=False)
class NotFound(Resolution):
    """Nothing seen fits the query."""

    seen: list[Seen]
    """Everything that was looked through."""
    why: str
    """What is missing, and what was seen instead."""
    ok: bool = False

    @property
    def message(self) -> str:
        return self.why


# --------------------------------------------------------------------------- parsing

_DETERMINERS = {"the", "a", "an", "that", "this", "these", "those", "some", "any", "my",
                "your", "its", "please"}
_WILDCARD_NOUNS = {"one", "ones", "thing", "things", "object", "objects", "item", "items"}
_ORDINAL_WORDS = ["first", "second", "third", "fourth", "fifth", "sixth", "seventh",
                  "eighth", "ninth", "tenth"]
_ORDINALS = {w: i + 1 for i, w in enumerate(_ORDINAL_WORDS)}
_ORDINALS.update({f"{i}{s}": i for i, s in [(1, "st"), (2, "nd"), (3, "rd")]
                  + [(k, "th") for k in range(4, 11)]})
_BIG = {"big", "bigger", "biggest", "large", "larger", "largest", "huge", "giant", "great"}
_NEIGHBOUR_WORDS = {"directly", "immediately", "just", "adjacent", "neighbouring", "neighboring"}
_EXTENTS = {"longest": (0, True), "longer": (0, True), "shortest": (0, False),
            "shorter": (0, False), "widest": (1, True), "wider": (1, True),
            "narrowest": (1, False), "narrower": (1, False), "tallest": (2, True),
            "taller": (2, True)}
_SHADES = {"lightest": "light", "lighter": "light", "palest": "light", "paler": "light",
           "darkest": "dark", "darker": "dark"}
_SMALL = {"small", "smaller", "smallest", "little", "tiny", "mini", "miniature"}
_PRE_SPATIAL = {
    "left": "leftmost", "leftmost": "leftmost", "left-most": "leftmost", "left-hand": "leftmost",
    "right": "rightmost", "rightmost": "rightmost", "right-most": "rightmost",
    "right-hand": "rightmost",
    "middle": "middle", "center": "middle", "centre": "middle", "central": "middle",
    "nearest": "nearest", "closest": "nearest", "front": "nearest",
    "farthest": "farthest", "furthest": "farthest", "back": "farthest", "rear": "farthest",
    "far": "farthest",
    # "the top block": the one on top (of a stack), highest above the table.
    "top": "highest", "uppermost": "highest", "highest": "highest",
    "bottom": "lowest", "lowest": "lowest",
}
_ROBOT_WORDS = {"robot", "you", "me", "us", "camera", "arm", "gripper", "base", "yourself"}
_FILLERS = re.compile(
    r"\b(?:that|which|who)\s+(?:is|are|was|were|sits|lies|stands)\b|\b(?:that|which)'s\b"
    r"|\b(?:sitting|lying|located|placed|standing|resting|kept|lies|sits)\b"
)

# Post-nominal qualifiers, most specific first; the earliest match in the text wins
# (at the same position, the first listed). Group "d" is a direction word when present.
_L_R = r"(?P<d>left|right)"
_PATTERNS: list[tuple[re.Pattern, str]] = [(re.compile(p), rel) for p, rel in [
    (rf"\b(?:on|to|at)\s+(?:the\s+)?{_L_R}(?:\s+hand)?(?:\s+side)?\s+of\b", "dir_of"),
    (rf"\b{_L_R}\s+of\b", "dir_of"),
    (r"\bbetween\b", "between"),
    (r"\bin\s+front\s+of\b|\b(?:to|on|at)\s+the\s+bottom\s+(?:side\s+)?of\b",
     "in_front_of"),
    (r"\b(?:to|on|at)\s+the\s+top\s+(?:side\s+)?of\b", "behind"),
    # Compass words read on a top-down view with the robot at the top (VIMA's
    # convention): north = towards the robot, east = the robot's left.
    (r"\b(?:to\s+the\s+)?north\s+of\b", "in_front_of"),
    (r"\b(?:to\s+the\s+)?south\s+of\b", "behind"),
    (r"\b(?:to\s+the\s+)?east\s+of\b", "east"),
    (r"\b(?:to\s+the\s+)?west\s+of\b", "west"),
    (r"\b(?:behind|in\s+back\s+of|at\s+the\s+back\s+of|beyond)\b", "behind"),
    (r"\b(?:closest|nearest)\s+(?:to|from)\b", "nearest"),
    (r"\b(?:farthest|furthest)\s+(?:from|to)\b|\b(?:far\s+away|far|away)\s+from\b", "farthest"),
    (r"\b(?:next\s+to|beside|besides|alongside|adjacent\s+to|close\s+to|near\s+to|near"
     r"|nearby|by)\b", "next_to"),
    (rf"\b(?:on|at|to|from|in)\s+the\s+(?:far\s+)?{_L_R}(?:\s+hand)?(?:\s+side)?\b", "dir_most"),
    # "the first block from the top": counted across the table, top = far from the robot
    # (+x), as a top-down picture of the table reads (Code-as-Policies' wording).
    (r"\bfrom\s+the\s+(?P<v>top|bottom)\b", "dir_most_v"),
    (r"\bfrom\s+the\s+front\b", "front"),
    (r"\bfrom\s+the\s+(?:back|rear)\b", "back"),
    (r"\b(?:in|at)\s+the\s+(?:middle|centre|center)\b", "middle"),
    (r"\b(?:in|at)\s+(?:the\s+)?front\b(?!\s+of)", "front"),
    (r"\b(?:in|at)\s+the\s+(?:back|rear)\b", "back"),
    (r"\b(?:inside\s+of|inside|within|into|in)\b", "in"),
    (r"\b(?:on\s+top\s+of|on\s+to|onto|upon|atop|on)\b", "on"),
    (r"\b(?:under|underneath|below|beneath)\b", "under"),
    (r"\b(?:to|from)\b", "anchor"),
]]


def _clean(text: str) -> str:
    t = str(text).lower().replace("_", " ")
    t = re.sub(r"'s\b", "", t)
    t = re.sub(r"[^\w\s-]", " ", t)
    t = _FILLERS.sub(" ", t)
    return " ".join(t.split())


def parse_query(text: str, lexicon: Optional[Lexicon] = None) -> Query:
    """Parse a referring expression into a :class:`Query`.

    Handles determiners, colours (with aliases such as "light blue"), size words
    ("big", "smallest"), ordinals, pre-nominal positions ("the left plate", "the
    closest cube"), and post-nominal qualifiers ("on the left", "next to the banana",
    "in the yellow plate", "closest to the robot", "second from the right"). An anchor
    is parsed recursively ("the orange in the plate next to the bowl"). Raises
    :class:`QueryError` for empty text or text that names no object.
    """
    lex = lexicon or default_lexicon()
    cleaned = _clean(text)
    if not cleaned:
        raise QueryError(f"empty referring expression {text!r}: name an object, "
                         "e.g. 'the red cube'")
    return _parse(cleaned, lex, original=str(text))


def _parse(t: str, lex: Lexicon, original: str) -> Query:
    found = None
    for pat, rel in _PATTERNS:
        for m in pat.finditer(t):
            if m.start() == 0:
                continue  # a qualifier needs something before it to qualify
            if found is None or m.start() < found[0].start():
                found = (m, rel)
            break
    head_text, rest = (t, "") if found is None else (t[:found[0].start()], t[found[0].end():])
    head = _parse_head(head_text.split(), lex, original, qualified=found is not None)
    spatial_pre, rank = head.pop("spatial"), head.pop("rank")
    spatial: Optional[Spatial] = None
    if found is not None:
        m, rel = found
        rest = rest.strip()
        d = m.groupdict().get("d")
        if rel in ("east", "west"):
            spatial = Spatial("left_of" if rel == "east" else "right_of",
                              _anchor(rest, lex, original, m))
        elif rel == "dir_of":
            spatial = Spatial("left_of" if d == "left" else "right_of",
                              _anchor(rest, lex, original, m))
        elif rel == "between":
            spatial = Spatial("between", _anchor(re.sub(r"^(?:the\s+)?(?:two|both)\s+", "the ",
                                                        rest.strip()), lex, original, m))
        elif rel in ("in_front_of", "behind", "next_to", "in", "on", "under"):
            spatial = Spatial(rel, _anchor(rest, lex, original, m))
        elif rel in ("nearest", "farthest"):
            spatial = Spatial(rel, _anchor(rest, lex, original, m, robot_ok=True), rank)
        elif rel == "anchor":
            if spatial_pre not in ("nearest", "farthest"):
                raise QueryError(f"cannot parse {original!r}: '{m.group(0)} {rest}' qualifies "
                                 f"nothing (try 'closest to ...' or 'next to ...')")
            spatial = Spatial(spatial_pre, _anchor(rest, lex, original, m, robot_ok=True), rank)
            spatial_pre = None
        else:
            if rest:
                raise QueryError(f"cannot parse {original!r}: unexpected words after "
                                 f"'{m.group(0)}': {rest!r}")
            v = m.groupdict().get("v")
            relation = {"dir_most": "leftmost" if d == "left" else "rightmost", "middle": "middle",
                        "front": "nearest", "back": "farthest",
                        "dir_most_v": "topmost" if v == "top" else "bottommost"}[rel]
            spatial = Spatial(relation, None, rank)
        if spatial_pre is not None and spatial is not None and spatial_pre != spatial.relation:
            raise QueryError(f"cannot parse {original!r}: two positions given "
                             f"({spatial_pre} and {spatial.relation}); say one")
    elif spatial_pre is not None:
        spatial = Spatial(spatial_pre, None, rank)
    elif rank != 1:
        spatial = Spatial("leftmost", None, rank)  # "the second apple": count from the left
    return Query(noun=head["noun"], colour=head["colour"], size=head["size"], spatial=spatial,
                 shade=head["shade"], extent=head["extent"], neighbour=head["neighbour"],
                 text=original)


def _anchor(rest: str, lex: Lexicon, original: str, m: re.Match,
            robot_ok: bool = False) -> Optional[Query]:
    words = [w for w in rest.split() if w not in _DETERMINERS]
    if robot_ok and (not words or (len(words) == 1 and words[0] in _ROBOT_WORDS)):
        return None
    if not words:
        raise QueryError(f"cannot parse {original!r}: '{m.group(0)}' what? name the other object")
    if words[0] in _ROBOT_WORDS and len(words) == 1:
        raise QueryError(f"cannot parse {original!r}: '{m.group(0)} {rest}' needs an object")
    return _parse(rest, lex, original)


def _parse_head(tokens: list[str], lex: Lexicon, original: str, qualified: bool = False) -> dict:
    colour = size = spatial = shade = extent = None
    rank = 1
    is_last = False
    neighbour = False
    nouns: list[str] = []
    colour_tokens: list[str] = []
    i = 0
    while i < len(tokens):
        w = tokens[i]
        two = " ".join(tokens[i:i + 2])
        if len(tokens) - i >= 2 and two in lex.colour_aliases:
            colour = lex.colour_aliases[two]
            colour_tokens.append(two)
            i += 2
            continue
        if w in _DETERMINERS:
            pass
        elif w in _ORDINALS:
            rank = _ORDINALS[w]
        elif w in ("last", "final", "end"):
            is_last = True
        elif w in _NEIGHBOUR_WORDS:
            neighbour = True
        elif w in _SHADES:
            shade = _SHADES[w]
        elif w in _EXTENTS:
            extent = _EXTENTS[w]
        elif w in _BIG:
            size = "big"
        elif w in _SMALL:
            size = "small"
        elif w in ("medium", "medium-sized", "mid-sized", "middle-sized", "midsize"):
            size = "medium"
        elif w in _PRE_SPATIAL and not nouns:
            spatial = _PRE_SPATIAL[w]
        elif lex.normalise_colour(w) and not nouns:
            colour = lex.normalise_colour(w)
            colour_tokens.append(w)
        elif w in ("most",):
            pass
        else:
            nouns.append(w)
        i += 1
    noun = " ".join(nouns)
    if noun in _WILDCARD_NOUNS:
        noun = ""
    if not nouns and colour_tokens:
        # "the orange": a lone colour word that names a category is the noun.
        last = colour_tokens[-1]
        if lex.resolve_noun(last, use_embedder=False).matched:
            noun = last
            colour_tokens.pop()
            colour = lex.normalise_colour(colour_tokens[-1]) if colour_tokens else None
    if not noun and colour is None and size is None and spatial is None and shade is None and \
            extent is None and \
            not (qualified and any(t in _WILDCARD_NOUNS for t in tokens)):
        raise QueryError(f"cannot parse {original!r}: no object named "
                         f"(say what it is, e.g. 'the plate' or 'the red one')")
    if is_last and spatial is None:
        spatial = "rightmost"   # "the last block": counted from the left, the end one
    return {"noun": noun, "colour": colour, "size": size, "spatial": spatial, "rank": rank,
            "shade": shade, "extent": extent, "neighbour": neighbour}


# --------------------------------------------------------------------------- resolving

_NUMBER_WORDS = ["no", "one", "two", "three", "four", "five", "six", "seven", "eight",
                 "nine", "ten"]
_TIE_M = 0.03
"""Two candidates closer than this along a superlative's axis are a tie, metres."""
_NEXT_TO_GAP_M = 0.15
"""Largest rim-to-rim gap still "next to", metres."""
_DIRECTION_MIN_M = 0.02
"""Smallest offset along the axis that counts as left/right/front/behind, metres."""
_SCORE_TIE = 0.75
"""A runner-up scoring at least this fraction of the best is a tie."""
SIDE_AXES = {"left_of": (0.0, 1.0), "right_of": (0.0, -1.0), "behind": (1.0, 0.0),
             "in_front_of": (-1.0, 0.0)}
"""Unit direction (x, y) in F_b of each side of an object: +y the robot's left, +x away."""
_BETWEEN_SPAN = (0.2, 0.8)
"""Where along the segment between two anchors "between" lies (their middle 60 %)."""
_BETWEEN_OFF_M = 0.05
"""Largest distance off that segment still "between", metres."""
_NEIGHBOUR_RATIO = 0.7
"""Of several objects on the asked side, the nearest is "the one" when it is at most this
fraction of the next one's distance (a grid neighbour is half as far as the one after)."""
_SIZE_TIE = 0.15
"""Volumes within this fraction of each other are a tie for big/small."""


def _plural(noun: str) -> str:
    if re.search(r"(s|x|z|ch|sh|o)$", noun):
        return noun + "es"
    if re.search(r"[^aeiou]y$", noun):
        return noun[:-1] + "ies"
    return noun + "s"


def _singular(word: str) -> str:
    w = word.strip().lower().replace("_", " ")
    for suffix, repl in (("ies", "y"), ("ches", "ch"), ("shes", "sh"), ("oes", "o"), ("s", "")):
        if w.endswith(suffix) and len(w) > len(suffix) + 2 and not w.endswith("ss"):
            return w[: -len(suffix)] + repl
    return w


def _seen_category(noun: str, cands: Sequence["Seen"]) -> Optional[str]:
    """The category of the seen objects that ``noun`` names directly: the same words
    (singular or plural), else the one category whose last word it is ("holder" for a
    "pen holder"); None if none or several."""
    n = " ".join(_singular(w) for w in noun.split())
    cats = {c.category for c in cands}
    exact = [c for c in cats if " ".join(_singular(w) for w in c.split()) == n]
    if len(exact) == 1:
        return exact[0]
    tail = [c for c in cats if _singular(c.split()[-1]) == n.split()[-1]] if n else []
    return tail[0] if len(tail) == 1 else None


def _seen_list(cands: Sequence[Seen]) -> str:
    return ", ".join(c.id for c in cands) if cands else "nothing"


def _left_to_right(cands: Sequence[Seen]) -> list[Seen]:
    return sorted(cands, key=lambda c: -c.position_m[1])


def resolve(
    query: Union[Query, str],
    candidates: Sequence[Seen],
    lexicon: Optional[Lexicon] = None,
    use_embedder: bool = True,
) -> Resolution:
    """The object among ``candidates`` that ``query`` means.

    Candidates of the query's category (its noun through the lexicon; the embedder's
    alternatives when nothing of the best category is seen) are filtered by colour
    (exact, else a close colour such as azure for blue), then by the spatial
    qualifier and size; see the module docstring for what each word means in F_b.
    Returns :class:`Match` with a score in [0, 1] and the reason, :class:`Ambiguous`
    when two or more fit equally well (with what to say to settle it), or
    :class:`NotFound` listing what was seen.
    """
    lex = lexicon or default_lexicon()
    q = parse_query(query, lex) if isinstance(query, str) else query
    cands = list(candidates)
    return _Resolver(lex, use_embedder).resolve(q, cands)


@dataclass
class _Pool:
    items: list[Seen]
    scores: dict[int, float]
    noun: str           # "plate" (a category) or "object"
    noun_conf: float
    notes: list[str]
    adj: str = ""       # "big yellow"
    qual: str = ""      # "next to the banana"
    unsure: frozenset = frozenset()   # ids of items that only may be of the category

    def score(self, c: Seen) -> float:
        return self.scores[id(c)]

    @property
    def label(self) -> str:
        """"big yellow plate next to the banana"."""
        return " ".join(p for p in (self.adj, self.noun, self.qual) if p)

    def count(self, n: int) -> str:
        """"two yellow plates next to the banana"."""
        word = _NUMBER_WORDS[n] if n < len(_NUMBER_WORDS) else str(n)
        noun = self.noun if n == 1 else _plural(self.noun)
        return " ".join(p for p in (word, self.adj, noun, self.qual) if p)

    def plural(self) -> str:
        """"yellow plates"."""
        return " ".join(p for p in (self.adj, _plural(self.noun)) if p)

    def but(self, **kw) -> "_Pool":
        d = dict(self.__dict__)
        d.update(kw)
        return _Pool(**d)


class _Resolver:
    def __init__(self, lex: Lexicon, use_embedder: bool) -> None:
        self.lex = lex
        self.use_embedder = use_embedder

    # -- entry
    def resolve(self, q: Query, cands: list[Seen], exclude: Sequence[Seen] = ()) -> Resolution:
        pool = self._pool(q, cands, exclude)
        if not isinstance(pool, _Pool):
            return pool
        if q.spatial is not None and q.spatial.relation in BINARY_RELATIONS:
            pool = self._relate(q, pool, cands)
            if not isinstance(pool, _Pool):
                return pool
        if q.size is not None:
            pool = self._size(q, pool)
            if not isinstance(pool, _Pool):
                return pool
        if q.shade is not None:
            return self._shade(q, pool, cands)
        if q.extent is not None:
            return self._extent(q, pool)
        if q.spatial is not None and q.spatial.relation in SUPERLATIVES:
            return self._superlative(q, pool, cands)
        return self._single(q, pool)

    # -- category and colour
    def _pool(self, q: Query, cands: list[Seen],
              exclude: Sequence[Seen]) -> Union[_Pool, Resolution]:
        pool = self._category_pool(q, cands, exclude)
        shape = _singular(q.noun) if q.noun else ""
        if isinstance(pool, NotFound) and shape in self.lex.shape_names:
            # A noun that is also a shape class ("the blue box": a closed packing box
            # looks like a block from outside) takes the objects of that shape when
            # nothing of its category fits; the answer says it was read so.
            excluded = {id(c) for c in exclude}
            shaped = [c for c in cands if c.shape == shape and id(c) not in excluded]
            if shaped:
                notes = [f"no {q.noun} of its own kind fits; '{q.noun}' read as the shape: "
                         f"an object of {shape} shape"]
                alt = self._colour(q, shaped, {id(c): c.category_confidence for c in shaped},
                                   shape, 1.0, notes, cands)
                if isinstance(alt, _Pool):
                    return alt
        return pool

    def _category_pool(self, q: Query, cands: list[Seen],
                       exclude: Sequence[Seen]) -> Union[_Pool, Resolution]:
        excluded = {id(c) for c in exclude}
        others = [c for c in cands if id(c) not in excluded]
        notes: list[str] = []
        by_id = [c for c in others if q.noun and c.id == q.noun.replace(" ", "_")]
        if by_id:
            # A node id ("bowl_2", or a pronoun the command language bound to one).
            return _Pool(by_id, {id(by_id[0]): 1.0}, by_id[0].category, 1.0, notes)
        if q.noun:
            seen_cat = _seen_category(q.noun, others)
            group = category_group(q.noun, self.lex) if seen_cat is None else None
            if group is not None:
                # "fruit", "containers": every category under the word, not the one the
                # embedder likes best ("the red fruit" must see the strawberry too).
                items = [c for c in others if c.category in group
                         or any(k in group for k in c.candidates)]
                if not items:
                    return NotFound(cands, f"no {q.noun} (that is: {', '.join(sorted(group))}) "
                                           f"among: {_seen_list(cands)}")
                scores = {id(c): c.category_confidence for c in items}
                return self._colour(q, items, scores, _singular(q.noun), 1.0, notes, cands)
            m = self.lex.resolve_noun(q.noun, use_embedder=self.use_embedder)
            if seen_cat is not None and (not m.matched or seen_cat == _singular(q.noun) or
                                         all(c.category != m.category for c in others)):
                # A class the graph already holds (a learned detector's "pen holder", a
                # "button" from a scene) is its own vocabulary, lexicon or not.
                m = NounMatch(q.noun, seen_cat, 1.0, "seen")
            if not m.matched:
                return NotFound(cands, f"{q.noun!r} is not a kind of object I know; "
                                       f"seen: {_seen_list(cands)}")
            cat, conf = m.category, m.confidence
            # Only the best category is searched: the embedder's runners-up are too often
            # wrong to act on ("tangerine" must not become the banana); they are named.
            # A seen label that is a form of the category ("block" for cube) is it too.
            items = [c for c in others if c.category == cat or (seen_cat is None and
                     self.lex.resolve_noun(c.category, use_embedder=False).category == cat)]
            # Where the detector could not tell the category from a look-alike, every
            # object that may be one is a candidate (a node labelled apple that may be
            # the tomato too); one it is sure of wins over them (below, after the colour
            # filter), and picking one of several such is ambiguous (see _match), never
            # the label's tie order.
            maybe = [c for c in others if c not in items and cat in c.candidates]
            items = items + maybe
            unsure = frozenset(id(c) for c in items if c.unsure or c in maybe)
            read = f"'{q.noun}' read as {cat}" if m.how == "embedding" else ""
            if not items:
                also = ""
                if m.alternatives:
                    also = "; also close: " + ", ".join(a for a, _ in m.alternatives)
                what = q.noun if not read else f"{q.noun} ({read}{also})"
                return NotFound(cands, f"no {what} among: {_seen_list(cands)}")
            if read:
                notes.append(f"{read}, confidence {conf:.2f}")
            label = cat
        else:
            items, conf, label = list(others), 1.0, "object"
            unsure = frozenset()
            if not items:
                return NotFound(cands, f"nothing seen{' else' if excluded else ''}: "
                                       f"{_seen_list(cands)}")
        scores = {id(c): c.category_confidence * conf for c in items}
        # A clearly better label beats a doubtful one of the same category (not among
        # objects that only may be of it: their confidences are all doubtful).
        best = max(c.category_confidence for c in items)
        if not unsure:
            items = [c for c in items if c.category_confidence >= 0.5 * best]
        pool = self._colour(q, items, scores, label, conf, notes, cands)
        if not isinstance(pool, _Pool) or not unsure:
            return pool
        sure = [c for c in pool.items if id(c) not in unsure]
        if sure:
            return pool.but(items=sure)
        # Which of them is the one asked for is decided by the same ratio that decided
        # what each could be: a yellow carambola that may be a (yellow) tomato at 0.6
        # is not as likely the tomato as a red sphere with a calyx at 1.0.
        lik = {id(c): c.likelihood(label) for c in pool.items}
        top = max(lik.values())
        kept = [c for c in pool.items if lik[id(c)] >= AMBIGUITY_RATIO * top]
        return pool.but(items=kept, unsure=unsure)

    def _colour(self, q: Query, items: list[Seen], scores: dict[int, float], label: str,
                conf: float, notes: list[str], cands: list[Seen]) -> Union[_Pool, Resolution]:
        """The pool of ``items`` that fit the query's colour: the exact colour, else the
        nearest near name (similarity at least ``NEAR_COLOUR_SIMILARITY``: "magenta" takes
        a pink object when no magenta one is seen, before a purple one). Objects equally
        near all stay, so that a single reference is asked about, not guessed."""
        if q.colour is not None:
            from unimanip.perception.colour import NEAR_COLOUR_SIMILARITY

            sims = {id(c): self.lex.colour_similarity(q.colour, c.colour) for c in items}
            exact = [c for c in items if sims[id(c)] >= 1.0]
            near = [c for c in items if NEAR_COLOUR_SIMILARITY <= sims[id(c)] < 1.0]
            if exact:
                items = exact
            elif near:
                best = max(sims[id(c)] for c in near)
                items = [c for c in near if sims[id(c)] >= best - 1e-9]
                farther = [c for c in near if sims[id(c)] < best - 1e-9]
                also = ", ".join(f"{c.id} ({c.colour})" for c in farther)
                notes.append(f"no {q.colour} {label}; closest colour: "
                             + ", ".join(f"{c.id} ({c.colour})" for c in items)
                             + (f" (also near: {also})" if farther else ""))
            else:
                have = ", ".join(f"{c.id} ({c.colour or 'colour unknown'})" for c in items)
                return NotFound(cands, f"no {q.colour} {label}; {_plural(label)} seen: {have}")
            for c in items:
                scores[id(c)] *= sims[id(c)]
        return _Pool(items, scores, label, conf, notes, adj=q.colour or "")

    # -- relations to an anchor
    def _anchors(self, anchor: Query, cands: list[Seen],
                 pool: _Pool) -> Union[list[Seen], Resolution]:
        res = self.resolve(anchor, cands)
        if isinstance(res, Match):
            return [res.seen]
        if isinstance(res, Ambiguous):
            return res.candidates
        return NotFound(cands, f"no {anchor.describe()} to relate the {pool.label} to "
                               f"({res.why})")

    def _relate(self, q: Query, pool: _Pool, cands: list[Seen]) -> Union[_Pool, Resolution]:
        sp = q.spatial
        if sp.relation == "between":
            return self._between(q, pool, cands)
        anchors = self._anchors(sp.anchor, cands, pool)
        if isinstance(anchors, Resolution):
            return anchors
        scored: list[tuple[float, Seen, Seen]] = []
        for t in pool.items:
            best = (0.0, None)
            for a in anchors:
                if a is t:
                    continue
                s = _relation_score(sp.relation, t, a)
                if s > best[0]:
                    best = (s, a)
            if best[1] is not None:
                scored.append((best[0], t, best[1]))
        if not scored:
            where = ", ".join(c.where() for c in _left_to_right(pool.items))
            return NotFound(cands, f"no {pool.label} {sp.describe()}; {pool.plural()} "
                                   f"seen: {where}")
        scored.sort(key=lambda s: -s[0])
        top = scored[0][0]
        kept = [s for s in scored if s[0] >= _SCORE_TIE * top]
        if q.neighbour and sp.relation in ("left_of", "right_of", "in_front_of", "behind") \
                and len(kept) > 1:
            # "the object at its west": of several on that side, the neighbour -- the
            # nearest, when it is clearly nearer than the next.
            # On a grid the neighbour is in line with it (within 25 degrees of the axis),
            # and the nearest of those in line.
            axis = SIDE_AXES[sp.relation]
            def aligned(t, a):
                d = t.xy - a.xy
                return float(np.dot(d, axis)) >= math.cos(math.radians(25)) * float(np.linalg.norm(d))
            line = [k for k in kept if aligned(k[1], k[2])] or kept
            by_dist = sorted(line, key=lambda s: float(np.linalg.norm(s[1].xy - s[2].xy)))
            if len(by_dist) == 1:
                kept = by_dist
            else:
                d0 = float(np.linalg.norm(by_dist[0][1].xy - by_dist[0][2].xy))
                d1 = float(np.linalg.norm(by_dist[1][1].xy - by_dist[1][2].xy))
                if d0 < _NEIGHBOUR_RATIO * d1:
                    kept = by_dist[:1]
        scores = dict(pool.scores)
        for s, t, _ in scored:
            scores[id(t)] *= min(1.0, s / top)
        notes = list(pool.notes)
        if len(anchors) > 1:
            notes.append(f"{len(anchors)} possible anchors for {sp.anchor.describe()}")
        return pool.but(items=[t for _, t, _ in kept], scores=scores, notes=notes,
                        qual=sp.describe())

    def _between(self, q: Query, pool: _Pool, cands: list[Seen]) -> Union[_Pool, Resolution]:
        """Between two anchors: projected into the middle of the segment joining them
        (:data:`_BETWEEN_SPAN`) and at most :data:`_BETWEEN_OFF_M` off it."""
        sp = q.spatial
        two = select(sp.anchor, cands, self.lex, self.use_embedder)
        if not isinstance(two, Selection) or len(two.items) != 2:
            n = len(two.items) if isinstance(two, Selection) else 0
            return NotFound(cands, f"'between' needs two {sp.anchor.describe()}s; {n} seen")
        a, b = two.items
        ab = b.xy - a.xy
        L = float(np.linalg.norm(ab))
        kept = []
        for t in pool.items:
            if t is a or t is b or L < 1e-6:
                continue
            u = float(np.dot(t.xy - a.xy, ab)) / L ** 2
            d = t.xy - a.xy
            off = abs(float(ab[0] * d[1] - ab[1] * d[0])) / L   # distance off the line
            if _BETWEEN_SPAN[0] <= u <= _BETWEEN_SPAN[1] and off <= _BETWEEN_OFF_M:
                kept.append(t)
        if not kept:
            return NotFound(cands, f"no {pool.label} between {a.id} and {b.id}")
        return pool.but(items=kept, qual=f"between {a.id} and {b.id}")

    # -- size
    def _size(self, q: Query, pool: _Pool) -> Union[_Pool, Resolution]:
        if len(pool.items) == 1:
            return pool
        if q.size == "medium":
            # "the medium block": the one between the others in size (an odd count).
            ordered = sorted(pool.items, key=lambda c: c.volume_m3)
            if len(ordered) % 2 == 0:
                return Ambiguous(_left_to_right(ordered), f"{pool.count(len(ordered))} and no "
                                 "single medium-sized one; say big or small")
            mid = ordered[len(ordered) // 2]
            return pool.but(items=[mid], notes=pool.notes + [f"the medium-sized of "
                                                               f"{pool.count(len(ordered))}"],
                            adj=" ".join(p for p in ("medium", pool.adj) if p))
        big = q.size == "big"
        ordered = sorted(pool.items, key=lambda c: -c.volume_m3 if big else c.volume_m3)
        best = ordered[0].volume_m3
        def close(c: Seen) -> bool:
            v = c.volume_m3
            return abs(v - best) <= _SIZE_TIE * max(v, best)
        kept = [c for c in ordered if close(c)]
        if q.spatial is not None and q.spatial.relation in SUPERLATIVES:
            # "the big bowl on the left": keep the big class, then order by position.
            kept = [c for c in ordered
                    if (c.volume_m3 >= 0.7 * best if big else c.volume_m3 <= 1.4 * best)]
        word = "biggest" if big else "smallest"
        notes = pool.notes + ([f"the {word} of {pool.count(len(pool.items))}"]
                              if len(kept) == 1 else [])
        return pool.but(items=kept, notes=notes, adj=" ".join(p for p in (q.size, pool.adj) if p))

    # -- one dimension
    def _extent(self, q: Query, pool: _Pool) -> Resolution:
        axis, most = q.extent
        ordered = sorted(pool.items, key=lambda c: -c.extents_m[axis] if most else c.extents_m[axis])
        pick = ordered[0]
        ties = [c for c in ordered[1:] if abs(c.extents_m[axis] - pick.extents_m[axis])
                <= _SIZE_TIE * pick.extents_m[axis]]
        word = {(0, True): "longest", (0, False): "shortest", (1, True): "widest",
                (1, False): "narrowest", (2, True): "tallest", (2, False): "lowest"}[q.extent]
        if ties:
            tied = _left_to_right([pick] + ties)
            return Ambiguous(tied, f"{pool.count(len(tied))} are about as {word[:-3]}: "
                                   + _join(c.where() for c in tied))
        return self._match(pick, pool, f"the {word} of {pool.count(len(pool.items))} "
                                       f"({pick.extents_m[axis] * 100:.0f} cm)")

    # -- shade
    def _shade(self, q: Query, pool: _Pool, cands: list[Seen]) -> Resolution:
        """The lightest or darkest of the pool by CIE L* of its mean colour."""
        items = [c for c in pool.items if c.rgb is not None]
        if not items:
            return NotFound(cands, f"no colour measured for the {pool.plural()} to tell "
                                   "light from dark")
        light = q.shade == "light"
        ordered = sorted(items, key=lambda c: -_lightness(c.rgb) if light else _lightness(c.rgb))
        pick = ordered[0]
        ties = [c for c in ordered[1:] if abs(_lightness(c.rgb) - _lightness(pick.rgb)) < _SHADE_TIE]
        word = "lightest" if light else "darkest"
        if ties:
            tied = _left_to_right([pick] + ties)
            return Ambiguous(tied, f"{pool.count(len(tied))} are about as {word.rstrip('est')}: "
                                   + _join(c.where() for c in tied) + f"; {_hint(tied, self.lex)}")
        return self._match(pick, pool, f"the {word} of {pool.count(len(items))} "
                                       f"(L* {_lightness(pick.rgb):.0f})")

    # -- ordering
    def _superlative(self, q: Query, pool: _Pool, cands: list[Seen]) -> Resolution:
        sp = q.spatial
        rel = sp.relation
        items = pool.items
        origin, anchor_txt = np.zeros(2), "the robot"
        if rel in ("nearest", "farthest") and sp.anchor is not None:
            anchors = self._anchors(sp.anchor, cands, pool)
            if isinstance(anchors, Resolution):
                return anchors
            if len(anchors) > 1:
                return Ambiguous(_left_to_right(anchors),
                                 f"{rel} {'to' if rel == 'nearest' else 'from'} which "
                                 f"{sp.anchor.describe()}? {len(anchors)} fit: "
                                 + _join(a.where() for a in _left_to_right(anchors)))
            origin, anchor_txt = anchors[0].xy, anchors[0].id
            items = [c for c in items if c is not anchors[0]]
            if not items:
                return NotFound(cands, f"no other {pool.label} than {anchors[0].id}")
        if rel == "leftmost":
            key = lambda c: -c.position_m[1]  # noqa: E731
        elif rel == "rightmost":
            key = lambda c: c.position_m[1]  # noqa: E731
        elif rel == "nearest":
            key = lambda c: float(np.linalg.norm(c.xy - origin))  # noqa: E731
        elif rel == "farthest":
            key = lambda c: -float(np.linalg.norm(c.xy - origin))  # noqa: E731
        elif rel == "highest":
            key = lambda c: -c.position_m[2]  # noqa: E731
        elif rel == "lowest":
            key = lambda c: c.position_m[2]  # noqa: E731
        elif rel == "topmost":
            key = lambda c: -c.position_m[0]  # noqa: E731
        elif rel == "bottommost":
            key = lambda c: c.position_m[0]  # noqa: E731
        else:
            # middle: left to right, or near to far when they stand in a row that way
            ys = [c.position_m[1] for c in items]
            xs = [c.position_m[0] for c in items]
            if max(ys) - min(ys) < _TIE_M and max(xs) - min(xs) >= _TIE_M * len(items):
                key = lambda c: c.position_m[0]  # noqa: E731
            else:
                key = lambda c: -c.position_m[1]  # noqa: E731
        ordered = sorted(items, key=key)
        n = len(ordered)
        if rel == "middle":
            if n == 1:
                return self._match(ordered[0], pool, f"the only {pool.label}")
            if n % 2 == 0:
                return Ambiguous(ordered, f"{pool.count(n)} and no single middle one: "
                                          + ", ".join(c.where() for c in ordered)
                                          + "; say which from the left or right")
            idx = n // 2
        else:
            idx = sp.rank - 1
            if idx >= n:
                return NotFound(cands, f"only {pool.count(n)}, so there is no "
                                       f"{sp.describe()}; seen: {_seen_list(cands)}")
        pick = ordered[idx]
        ties = [c for j, c in enumerate(ordered)
                if j != idx and abs(key(c) - key(pick)) < _TIE_M]
        if ties:
            tied = _left_to_right([pick] + ties)
            return Ambiguous(tied, f"{pool.count(len(tied))} are about as "
                                   f"{_axis_word(rel)}: " + _join(c.where() for c in tied)
                                   + f"; {_hint(tied, self.lex)}")
        if n == 1:
            reason = f"the only {pool.label}"
        elif rel in ("leftmost", "rightmost", "topmost", "bottommost"):
            side = {"leftmost": "left", "rightmost": "right", "topmost": "top",
                    "bottommost": "bottom"}[rel]
            which = rel if sp.rank == 1 else f"{_ORDINAL_WORDS[sp.rank - 1]} from the {side}"
            reason = f"the {which} of {pool.count(n)} (y = {pick.position_m[1]:+.2f} m)"
        elif rel == "middle":
            reason = f"the middle one of {pool.count(n)} (y = {pick.position_m[1]:+.2f} m)"
        elif rel in ("highest", "lowest"):
            reason = f"the {rel} of {pool.count(n)} (z = {pick.position_m[2]:.2f} m)"
        else:
            dist = float(np.linalg.norm(pick.xy - origin))
            nth = "" if sp.rank == 1 else f"{_ORDINAL_WORDS[sp.rank - 1]} "
            prep = "to" if rel == "nearest" else "from"
            reason = f"the {nth}{rel} of {pool.count(n)} {prep} {anchor_txt} ({dist:.2f} m)"
        return self._match(pick, pool, reason)

    # -- no qualifier left
    def _single(self, q: Query, pool: _Pool) -> Resolution:
        items = pool.items
        if len(items) == 1:
            c = items[0]
            if q.spatial is not None:
                reason = f"the {pool.label}"
            elif q.size is not None and any("biggest" in n or "smallest" in n for n in pool.notes):
                reason = next(n for n in pool.notes if "biggest" in n or "smallest" in n)
            else:
                reason = f"the only {pool.label}"
            if id(c) in pool.unsure:
                reason = (f"the only object that may be the {pool.label} (the detector "
                          f"could not tell {' from '.join(c.candidates)})")
            return self._match(c, pool, reason)
        tied = _left_to_right(items)
        if pool.unsure:
            return self._could_be(pool)
        return Ambiguous(tied, f"{pool.count(len(tied))}: "
                               + _join(c.where() for c in tied) + f"; {_hint(tied, self.lex)}")

    def _could_be(self, pool: _Pool) -> Ambiguous:
        """Several objects may be the pool's category and the detector cannot say which."""
        tied = _left_to_right(pool.items)
        what = _join(f"{c.where()} ({' or '.join(c.candidates or (c.category,))})"
                     for c in tied)
        return Ambiguous(tied, f"{len(tied)} objects could be the {pool.label}: {what}; "
                               "they look alike to the detector: point out which one")

    def _match(self, c: Seen, pool: _Pool, reason: str) -> Resolution:
        if id(c) in pool.unsure and len(pool.items) > 1:
            # Picked by position or size among objects that each only may be the one
            # asked for: the pick is a guess.
            return self._could_be(pool)
        notes = [n for n in pool.notes if not n.startswith(("the biggest", "the smallest"))]
        text = reason + (f" ({'; '.join(notes)})" if notes else "")
        return Match(seen=c, score=round(float(min(1.0, pool.score(c))), 4), reason=text)


_SHADE_TIE = 5.0
"""Lightnesses within this many CIE L* units are a tie: about the just-noticeable
difference of side-by-side colours (CIE L* is built so that 1 unit is roughly one;
a few units under uneven light)."""


def _lightness(rgb) -> float:
    """CIE L* (0 black .. 100 white) of an sRGB colour, 0-255 channels."""
    return float(srgb_to_lab(np.asarray(rgb, dtype=float))[0])


def _join(parts) -> str:
    """"a", "a and b", "a, b and c"."""
    parts = list(parts)
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def _axis_word(rel: str) -> str:
    return {"leftmost": "far left", "rightmost": "far right", "nearest": "near",
            "farthest": "far", "middle": "central", "topmost": "far up the table",
            "bottommost": "far down the table", "highest": "high", "lowest": "low"}[rel]


def _hint(tied: Sequence[Seen], lex: Lexicon) -> str:
    """What the user could say to tell ``tied`` apart."""
    hints = []
    colours = {c.colour for c in tied}
    if len(colours) == len(tied) and None not in colours:
        hints.append("which colour")
    ys = sorted(c.position_m[1] for c in tied)
    if all(b - a >= 0.05 for a, b in zip(ys, ys[1:])):
        hints.append("side")
    vols = sorted(c.volume_m3 for c in tied)
    if all(b > a * (1 + 2 * _SIZE_TIE) for a, b in zip(vols, vols[1:])):
        hints.append("size")
    if not hints:
        xs = [c.position_m[0] for c in tied]
        if max(xs) - min(xs) >= 0.05:
            hints.append("which is nearer")
    return ("say " + " or ".join(hints)) if hints else "point out which one"


def _relation_score(rel: str, t: Seen, a: Seen) -> float:
    """How well target ``t`` stands in ``rel`` to anchor ``a``, in [0, 1] (0 = not at all)."""
    d = t.xy - a.xy
    dist = float(np.linalg.norm(d))
    if rel in ("left_of", "right_of", "in_front_of", "behind"):
        along = float(np.dot(d, SIDE_AXES[rel]))
        if along < _DIRECTION_MIN_M or dist <= 0:
            return 0.0
        return float((along / dist) * math.exp(-dist / 0.3))
    if rel == "next_to":
        gap = dist - a.radius_m - t.radius_m
        if gap > _NEXT_TO_GAP_M:
            return 0.0
        return float(math.exp(-max(gap, 0.0) / 0.08))
    if rel in ("in", "on"):
        return _inside(t, a)
    if rel == "under":
        return _inside(a, t)
    raise ValueError(f"not a binary relation: {rel}")


TALL_ANCHOR_M = 0.08
"""An anchor at least this tall (a cabinet, a shelf unit) can hold things below its
centre: "the block in the drawer" lies inside the cabinet's box, low down, metres."""


def _inside(t: Seen, a: Seen) -> float:
    """Target ``t`` in or on anchor ``a``: within its footprint and above its centre."""
    dist = float(np.linalg.norm(t.xy - a.xy))
    r = a.radius_m + 0.01
    top = a.position_m[2] + a.extents_m[2] / 2
    # Above the anchor's centre (a bowl's contents), or inside a tall anchor's box below
    # its top (a cabinet's drawer holds things lower than the cabinet's centre).
    inside_tall = a.extents_m[2] >= TALL_ANCHOR_M and t.position_m[2] < top
    if dist > r or (t.position_m[2] <= a.position_m[2] and not inside_tall):
        return 0.0
    return float(1.0 - 0.5 * dist / r)


# --------------------------------------------------------------------------- sets


@dataclass(eq=False)
class Selection(Resolution):
    """Every object a description fits, for a plural or quantified reference."""

    items: list[Seen]
    """The objects, left to right (decreasing y)."""
    why: str
    """What was selected and from what ("3 cubes", "2 cubes left of the green bowl")."""
    ok: bool = True

    @property
    def message(self) -> str:
        return self.why


def select(
    query: Union[Query, str],
    candidates: Sequence[Seen],
    lexicon: Optional[Lexicon] = None,
    use_embedder: bool = True,
) -> Union[Selection, NotFound, Ambiguous]:
    """Every candidate ``query`` describes ("the blocks left of the green bowl", "the red
    fruit"): the category and colour filter of :func:`resolve`, a relation to an anchor
    kept for every object that stands in it at all (not only the best), a size word as
    a class (the big ones: within 70 % of the biggest's volume). A superlative or an
    ordinal names one object, so the answer is then :func:`resolve`'s single match (as
    a one-item selection) or its ambiguity. :class:`NotFound` when nothing fits."""
    lex = lexicon or default_lexicon()
    q = parse_query(query, lex) if isinstance(query, str) else query
    cands = list(candidates)
    if q.spatial is not None and q.spatial.relation in SUPERLATIVES:
        res = resolve(q, cands, lex, use_embedder)
        if isinstance(res, Match):
            return Selection([res.seen], res.reason)
        return res
    r = _Resolver(lex, use_embedder)
    pool = r._pool(q, cands, ())
    if not isinstance(pool, _Pool):
        return pool
    items = list(pool.items)
    qual = ""
    if q.spatial is not None and q.spatial.relation == "between":
        pool = r._between(q, pool, cands)
        if not isinstance(pool, _Pool):
            return pool
        items, qual = list(pool.items), " " + pool.qual
    elif q.spatial is not None:
        anchors = r._anchors(q.spatial.anchor, cands, pool)
        if isinstance(anchors, Resolution):
            return anchors
        items = [t for t in items
                 if any(a is not t and _relation_score(q.spatial.relation, t, a) > 0
                        for a in anchors)]
        qual = " " + q.spatial.describe()
        if not items:
            where = ", ".join(c.where() for c in _left_to_right(pool.items))
            return NotFound(cands, f"no {pool.label}{qual}; {pool.plural()} seen: {where}")
    if q.size is not None and len(items) > 1:
        vols = [c.volume_m3 for c in items]
        if q.size == "big":
            items = [c for c in items if c.volume_m3 >= 0.7 * max(vols)]
        else:
            items = [c for c in items if c.volume_m3 <= 1.4 * min(vols)]
    items = _left_to_right(items)
    return Selection(items, f"{pool.but(qual=qual.strip()).count(len(items))}: "
                            + _join([c.id for c in items]))
