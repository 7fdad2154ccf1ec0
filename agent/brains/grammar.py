"""The ``rule`` brain's command grammar: free-form text to clauses over noun phrases.

It covers the paper's pick-and-place families and their sequences::

    command  := clause ((", then" | "then" | "and then" | "and" | ";" | ".") clause)*
    clause   := PUT X REL Y          put/place/move/set/drop/bring/transfer/stack X in/on/to Y
              | PICK X               pick up / grasp / grab / lift X
    REL      := in | into | inside | on | onto | on top of | to | next to | beside | near | by

``X`` and ``Y`` are referring expressions ("the left plate", "the red cube next to the
banana") that :func:`unimanip.perception.grounding.ground` resolves on the SOSG, so
colour and spatial qualifiers are the grounding's business, not the grammar's. A
relation word inside a phrase ("the bowl next to the banana") is told apart from the
clause's relation by trying each split and keeping the first whose two phrases both
parse as object phrases. "and" joins clauses only when a verb follows it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Optional

from unimanip.errors import UniManipError

PUT_VERBS = ("put", "place", "move", "set", "drop", "bring", "transfer", "stack", "lay", "carry",
             "take")
PICK_VERBS = ("pick up", "pick", "grasp", "grab", "lift", "hold")

RELATIONS = {
    "on top of": "on", "into": "in", "inside of": "in", "inside": "in", "in": "in",
    "onto": "on", "on": "on", "next to": "near", "beside": "near", "near": "near",
    "by": "near", "close to": "near", "to": "to",
}
"""Relation words and what they mean; ``to`` is decided by the reference's role."""

_SEP = re.compile(r"\s*(?:,?\s*and then\s+|,?\s*then\s+|;\s*|\.\s+|,\s*(?=(?:%s)\b)|\s+and\s+(?=(?:%s)\b))"
                  % ("|".join(PUT_VERBS + PICK_VERBS), "|".join(PUT_VERBS + PICK_VERBS)))

FORMS = ("put/place/move X in/on/to/next to Y", "pick up X",
         "sequences joined by 'then' or 'and'")


class CommandParseError(UniManipError):
    """The command is not in the rule brain's grammar."""


@dataclass(frozen=True)
class Clause:
    kind: str
    """``"place"`` (pick X, put it REL Y) or ``"pick"`` (pick X up and hold it)."""
    target: str
    """The object phrase X."""
    relation: Optional[str] = None
    """``in``, ``on``, ``near`` or ``to`` (for ``place``)."""
    reference: Optional[str] = None
    """The phrase Y (for ``place``)."""
    text: str = ""


def parse_command(text: str) -> list[Clause]:
    """Clauses of ``text``; CommandParseError says what could not be read and the forms."""
    cleaned = " ".join(str(text).lower().replace("please", " ").split()).strip(" .!?")
    if not cleaned:
        raise CommandParseError("the command is empty; try e.g. 'put the orange in the plate'")
    parts = [p.strip(" ,") for p in _SEP.split(cleaned) if p and p.strip(" ,")]
    clauses = []
    for part in parts:
        clause = _clause(part)
        if clause is None:
            raise CommandParseError(
                f"cannot read {part!r}: the rule brain understands {', '.join(FORMS)}; "
                "rephrase, or use a VLM brain (--brain openai|hf)")
        clauses.append(clause)
    return clauses


def _clause(text: str) -> Optional[Clause]:
    for verb in PICK_VERBS:
        m = re.fullmatch(rf"(?:can you |could you )?{verb}\s+(?:up\s+)?(.+?)(?:\s+up)?", text)
        if m and not _has_relation_split(m.group(1)):
            return Clause("pick", _phrase(m.group(1)), text=text)
    for verb in PUT_VERBS + ("pick up", "pick"):
        m = re.fullmatch(rf"(?:can you |could you )?{verb}\s+(.+)", text)
        if not m:
            continue
        rest = m.group(1)
        split = _relation_split(rest)
        if split is not None:
            x, rel, y = split
            return Clause("place", x, rel, y, text)
    return None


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


def _has_relation_split(rest: str) -> bool:
    return _relation_split(rest) is not None and not rest.startswith(("the ", "a ", "an "))


def _is_object_phrase(p: str) -> bool:
    words = p.split()
    return bool(words) and words[-1] not in ("the", "a", "an", "it", "that", "is", "of")


def _phrase(p: str) -> str:
    p = re.sub(r"\b(that is|which is|that's)\b", " ", p)
    p = re.sub(r"^(up|down)\s+", "", p.strip())
    return " ".join(p.split())
