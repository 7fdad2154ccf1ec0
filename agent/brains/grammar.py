"""The ``rule`` brain's command grammar: free-form text to clauses over noun phrases.

It covers the paper's command families and their sequences::

    command  := [TITLE ":"] clause ((", then" | "then" | "and then" | "and" | ";" | ".") clause)*
    clause   := PUT X REL Y          put/place/move/set/drop/bring/stack/sort X in/on/to Y
              | PICK X               pick up / grasp / grab / lift X
              | INSERT X into Y      insert / slide X into Y
              | POUR X into Y        pour / empty / tip X into Y; pour W from X into Y (X the
                                     vessel)
              | PRESS X              press / push X            (a button)
              | OPEN X | CLOSE X     open / pull X open, close / shut / push X closed
    X        := phrase ("," phrase)* [("," | "and") phrase]      (a list: one clause each)
    REL      := in | into | inside | on | onto | on top of | to | next to | beside | near | by

After the first clause of a sequence the verb may be left out ("put the bread on the
plate, then the apple in the bowl"; "put A in X and B in Y"); "it" refers to the
previous clause's object ("pick up the banana and put it in the bowl"); a leading title
("prepare breakfast: ...") is dropped.

``X`` and ``Y`` are referring expressions ("the left plate", "the red cube next to the
banana") that :func:`unimanip.perception.grounding.ground` resolves on the SOSG, so
colour and spatial qualifiers are the grounding's business, not the grammar's. A
relation word inside a phrase ("the bowl next to the banana") is told apart from the
clause's relation by trying each split and keeping the first whose two phrases both
parse as object phrases.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from typing import Optional

from unimanip.errors import UniManipError

PUT_VERBS = ("put", "place", "move", "set", "drop", "bring", "transfer", "stack", "lay", "carry",
             "take", "sort")
PICK_VERBS = ("pick up", "pick", "grasp", "grab", "lift", "hold")
INSERT_VERBS = ("insert", "slide")
POUR_VERBS = ("pour", "empty", "tip")
PRESS_VERBS = ("press", "push")
OPEN_VERBS = ("open", "pull open")
CLOSE_VERBS = ("close", "shut", "push closed")
ALL_VERBS = PUT_VERBS + PICK_VERBS + INSERT_VERBS + POUR_VERBS + PRESS_VERBS + ("open", "close",
                                                                               "shut", "pull")

RELATIONS = {
    "on top of": "on", "into": "in", "inside of": "in", "inside": "in", "in": "in",
    "onto": "on", "on": "on", "next to": "near", "beside": "near", "near": "near",
    "by": "near", "close to": "near", "to": "to",
}
"""Relation words and what they mean; ``to`` is decided by the reference's role."""

_VERB_ALT = "|".join(sorted(ALL_VERBS, key=len, reverse=True))
_SEP = re.compile(r"\s*(?:,?\s*and then\s+|,?\s*then\s+|;\s*|\.\s+|,\s*(?=(?:%s)\b)|"
                  r"\s+and\s+(?=(?:%s)\b))" % (_VERB_ALT, _VERB_ALT))
_PRONOUNS = ("it", "that", "this", "them")

FORMS = ("put/place/move X in/on/to/next to Y", "pick up X", "insert X into Y",
         "pour X (or the water from X) into Y", "press X", "open/close X",
         "sequences joined by 'then' or 'and'")


class CommandParseError(UniManipError):
    """The command is not in the rule brain's grammar."""


@dataclass(frozen=True)
class Clause:
    kind: str
    """``place`` (pick X, put it REL Y), ``pick`` (pick X up and hold it), ``insert``,
    ``pour`` (X into Y), ``press`` (X), ``open`` / ``close`` (X, a drawer)."""
    target: str
    """The object phrase X."""
    relation: Optional[str] = None
    """``in``, ``on``, ``near`` or ``to`` (for ``place``)."""
    reference: Optional[str] = None
    """The phrase Y (for ``place``, ``insert``, ``pour``)."""
    text: str = ""
    verb: str = ""


def parse_command(text: str) -> list[Clause]:
    """Clauses of ``text``; CommandParseError says what could not be read and the forms."""
    cleaned = " ".join(str(text).lower().replace("please", " ").split()).strip(" .!?")
    cleaned = re.sub(r"^(first|now|then)\s+", "", cleaned)
    if ":" in cleaned:  # "prepare breakfast: put ..." -- the title is not an action
        title, rest = cleaned.split(":", 1)
        if rest.strip() and not any(re.match(rf"{v}\b", title.strip()) for v in ALL_VERBS
                                    if v not in ("set", "lay")):
            cleaned = rest.strip()
    if not cleaned:
        raise CommandParseError("the command is empty; try e.g. 'put the orange in the plate'")
    parts = [p.strip(" ,") for p in _SEP.split(cleaned) if p and p.strip(" ,")]
    clauses: list[Clause] = []
    for part in parts:
        found = _clauses(part)
        if found is None and clauses and clauses[-1].verb:
            # "..., then the apple in the bowl": the previous verb carries over.
            found = _clauses(f"{clauses[-1].verb} {part}")
        if found is None:
            raise CommandParseError(
                f"cannot read {part!r}: the rule brain understands {', '.join(FORMS)}; "
                "rephrase, or use a VLM brain (--brain openai|hf)")
        for c in found:
            if c.target in _PRONOUNS:
                if not clauses:
                    raise CommandParseError(f"{c.text!r}: '{c.target}' refers to nothing before it")
                c = replace(c, target=clauses[-1].target)
            clauses.append(c)
    return clauses


def _clauses(text: str) -> Optional[list[Clause]]:
    """One part of the command as one or more clauses (lists and "and" continuations)."""
    m = re.fullmatch(r"(?:can you |could you )?(.+)", text)
    text = m.group(1) if m else text
    for verbs, kind in ((OPEN_VERBS, "open"), (CLOSE_VERBS, "close")):
        for verb in verbs:
            mm = re.fullmatch(rf"{verb}\s+(.+?)(?:\s+(?:open|closed|shut))?", text)
            if mm and _is_object_phrase(mm.group(1)):
                return [Clause(kind, _phrase(mm.group(1)), text=text, verb=verb)]
    mm = re.fullmatch(r"pull\s+(.+?)\s+open", text)
    if mm:
        return [Clause("open", _phrase(mm.group(1)), text=text, verb="pull")]
    for verb in PRESS_VERBS:
        mm = re.fullmatch(rf"{verb}\s+(.+)", text)
        if mm and _is_object_phrase(mm.group(1)) and _relation_split(mm.group(1)) is None:
            return [Clause("press", _phrase(mm.group(1)), text=text, verb=verb)]
    for verb in POUR_VERBS:
        # "pour the water from the bottle into the bowl": what is poured is the vessel's
        # contents; the vessel (the thing picked up and tipped) is the phrase after "from".
        mm = re.fullmatch(rf"{verb}\s+(?:out\s+)?(?:(.+?)\s+)?(?:from|out of)\s+(.+)", text)
        split = _pour_split(mm.group(2)) if mm else None
        if split is not None and (mm.group(1) is None or _is_object_phrase(mm.group(1))):
            x, _, y = split
            return [Clause("pour", t, "in", y, text, verb) for t in _items(x)]
    for verbs, kind in ((INSERT_VERBS, "insert"), (POUR_VERBS, "pour")):
        for verb in verbs:
            mm = re.fullmatch(rf"{verb}\s+(.+)", text)
            split = (_pour_split if kind == "pour" else _relation_split)(mm.group(1)) \
                if mm else None
            if split is not None:
                x, _, y = split
                return [Clause(kind, t, "in", y, text, verb) for t in _items(x)]
    for verb in PICK_VERBS:
        mm = re.fullmatch(rf"{verb}\s+(?:up\s+)?(.+?)(?:\s+up)?", text)
        if mm and not _has_relation_split(mm.group(1)):
            return [Clause("pick", t, text=text, verb=verb) for t in _items(mm.group(1))]
    for verb in PUT_VERBS + ("pick up", "pick"):
        mm = re.fullmatch(rf"{verb}\s+(.+)", text)
        if not mm:
            continue
        out = _place_chain(mm.group(1), verb, text)
        if out:
            return out
    return None


def _place_chain(rest: str, verb: str, text: str) -> Optional[list[Clause]]:
    """"X REL Y" or "X REL Y and Z REL W", X and Z possibly lists."""
    split = _relation_split(rest)
    if split is None:
        return None
    x, rel, y = split
    out = [Clause("place", t, rel, None, text, verb) for t in _items(x)]
    # "... in the blue bin and the batteries in the red bin": the reference ends where a
    # new "object REL object" begins.
    tail = None
    for m in re.finditer(r"\s+and\s+", y):
        right = y[m.end():]
        if _relation_split(right) is not None:
            tail = _place_chain(right, verb, text)
            if tail:
                y = y[:m.start()]
                break
    out = [replace(c, reference=_phrase(y)) for c in out]
    return out + (tail or [])


def _items(x: str) -> list[str]:
    """A list phrase ("the banana, the orange and the apple") as its items."""
    parts = re.split(r"\s*,\s*(?:and\s+)?|\s+and\s+", x)
    items = [_phrase(p) for p in parts if p.strip()]
    if len(items) > 1 and all(_is_object_phrase(i) for i in items):
        return items
    return [_phrase(x)]


_REL_PATTERN = re.compile(r"\s+(%s)\s+" % "|".join(sorted((re.escape(k) for k in RELATIONS),
                                                           key=len, reverse=True)))


def _relation_split(rest: str) -> Optional[tuple[str, str, str]]:
    """(X, relation, Y) for the first relation word whose sides are both object phrases.

    Tried left to right: in "the apple next to the bowl in the basket" the first split
    ("the apple" / "the bowl in the basket") is taken, which is the usual reading for
    commands (the qualifier attaches to the destination); a qualified target reads
    "the apple that is next to the bowl" and is split after "that is ...".
    """
    for m in _REL_PATTERN.finditer(" " + rest + " "):
        x = (" " + rest + " ")[:m.start()].strip()
        y = (" " + rest + " ")[m.end():].strip()
        if x.endswith(("that is", "which is", "that's")):
            continue
        if _is_object_phrase(x) and _is_object_phrase(y):
            return _phrase(x), RELATIONS[m.group(1)], _phrase(y)
    return None


def _pour_split(rest: str) -> Optional[tuple[str, str, str]]:
    """(X, "in", Y) of a pour's "X into Y", split at "into" when there is one: the
    vessel's phrase may hold a relation word of its own ("the cup on the left into the
    plate"); else as :func:`_relation_split`."""
    for m in re.finditer(r"\s+into\s+", rest):
        x, y = rest[:m.start()].strip(), rest[m.end():].strip()
        if _is_object_phrase(x) and _is_object_phrase(y):
            return _phrase(x), "in", _phrase(y)
    return _relation_split(rest)


def _has_relation_split(rest: str) -> bool:
    return _relation_split(rest) is not None and not rest.startswith(("the ", "a ", "an "))


def _is_object_phrase(p: str) -> bool:
    words = p.split()
    return bool(words) and words[-1] not in ("the", "a", "an", "that", "is", "of", "and")


def _phrase(p: str) -> str:
    p = re.sub(r"\b(that is|which is|that's)\b", " ", p)
    p = re.sub(r"^(up|down)\s+", "", p.strip())
    return " ".join(p.split())
