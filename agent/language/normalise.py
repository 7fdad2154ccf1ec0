"""Text clean-up before parsing: case, punctuation, politeness wrappers, one-letter typos.

None of this changes what is asked: "Could you please put the Apple in the bowl?" and
"put the apple in the bowl" read the same. What was changed is returned as notes so the
trace can say it ("read 'bwol' as 'bowl'").
"""

from __future__ import annotations

import re
from typing import Iterable

# Leading wrappers, longest first; each may repeat ("please could you ...").
_LEADING = [
    r"hey robot", r"hey", r"ok(?:ay)?", r"alright", r"robot", r"now", r"so",
    r"please", r"kindly", r"pls",
    r"(?:could|can|would|will) you(?: please| kindly)?(?: go ahead and)?",
    r"(?:i'?d|i would|we'?d|we would) like (?:you to|for you to|to have you|to)?",
    r"(?:i|we) (?:want|need) (?:you to|to have you|to)?",
    r"(?:i|we) want", r"(?:i|we) need",
    r"it would be (?:great|nice) if you could", r"do me a favou?r and",
    r"go ahead and", r"try to", r"help me", r"let'?s", r"let us",
    r"make sure (?:that )?(?:you )?(?:to )?", r"be sure to", r"remember to", r"just",
]
_LEADING_RE = re.compile(r"^(?:%s)\b\s*" % "|".join(_LEADING))
_TRAILING_RE = re.compile(r"\s*\b(?:please|for me|thanks|thank you|now|right now|ok|okay|"
                          r"if you can|if you could|if possible)$")
_FIRST_RE = re.compile(r"^(?:first(?:ly)?|to start|to begin)\b[\s,]*")


def clean(text: str) -> str:
    """Lower case, typographic quotes and dashes made plain, punctuation other than
    clause marks (, ; . :) dropped, spaces squeezed."""
    t = str(text).lower()
    t = t.replace("\u2019", "'").replace("\u2018", "'").replace("\u201c", " ").replace("\u201d", " ")
    t = re.sub(r"[\u2013\u2014]", " , ", t)
    t = t.replace("colour", "color").replace("centre", "center").replace("grey", "gray")
    t = re.sub(r"(\d+(?:\.\d+)?)\s*(cm|mm|m)\b", r"\1 \2", t)
    t = re.sub(r"[!?\"()\[\]{}*]", " ", t)
    t = re.sub(r"\.(?=\s|$)", " . ", t)           # a sentence end is a clause mark
    t = re.sub(r"\s*([,;:])\s*", r" \1 ", t)
    t = " ".join(t.split())
    return t.strip(" .,;")


def strip_wrappers(text: str) -> tuple[str, list[str]]:
    """The command without politeness and framing ("could you please ... for me")."""
    dropped: list[str] = []
    t = text
    while True:
        m = _LEADING_RE.match(t) or _FIRST_RE.match(t)
        if not m or not m.group(0).strip():
            break
        dropped.append(m.group(0).strip())
        t = t[m.end():].lstrip(" ,")
    while True:
        m = _TRAILING_RE.search(t)
        if not m or not m.group(0).strip():
            break
        dropped.append(m.group(0).strip())
        t = t[:m.start()].rstrip(" ,")
    return t, dropped


def edit1(a: str, b: str) -> bool:
    """Whether ``a`` and ``b`` differ by one letter inserted, dropped, changed, or two
    neighbours swapped (Damerau's single-edit errors)."""
    if a == b or abs(len(a) - len(b)) > 1:
        return False
    if len(a) == len(b):
        diff = [i for i in range(len(a)) if a[i] != b[i]]
        if len(diff) == 1:
            return True
        return len(diff) == 2 and diff[1] == diff[0] + 1 and \
            a[diff[0]] == b[diff[1]] and a[diff[1]] == b[diff[0]]
    s, t = (a, b) if len(a) < len(b) else (b, a)
    for i in range(len(t)):
        if t[:i] + t[i + 1:] == s:
            return True
    return False


TYPO_MIN_LETTERS = 3
"""Words shorter than this are never corrected: two-letter words are one letter apart
from too many others. A three-letter word is corrected only to a word it alone is one
edit from ("bwl" -> "bowl"); real words ("bin", "pin") are never touched."""


def correct_typos(words: list[str], vocabulary: set[str],
                  known: Iterable[str] = ()) -> tuple[list[str], list[str]]:
    """Words not in ``vocabulary`` (nor ``known``, e.g. dictionary words) replaced by the
    one vocabulary word a single edit away; a word with none, or with several, stays
    as it is (the parser then names it). Returns the words and notes."""
    known = set(known)
    out, notes = [], []
    for w in words:
        if len(w) < TYPO_MIN_LETTERS or w in vocabulary or w in known or not w.isalpha():
            out.append(w)
            continue
        near = sorted(v for v in vocabulary if len(v) >= TYPO_MIN_LETTERS and edit1(w, v))
        if len(near) == 1:
            out.append(near[0])
            notes.append(f"read {w!r} as {near[0]!r}")
        else:
            out.append(w)
    return out, notes
