"""Free-form text to the typed :class:`~unimanip.agent.language.ir.Command`.

::

    command  := clause ((", then" | "then" | "and then" | "after that" | "finally" | ";" |
                         "." | "and" VERB | "," VERB) clause)*
    clause   := VERB objects [destination] [", not" ref]      | objects destination (verbless:
                                                                 "i'd like the banana in the bowl")
              | VERB1 X "to" VERB2 Y                           (means and purpose: "pull the
                                                                 handle to open the drawer")
    objects  := ref ("," ref)* [("," | "and") ref]
    ref      := [quantifier] phrase [("except" | "but" | "other than" | ...) ref]
                [("with" | "of") "the same colour as" ref]
    quantifier := the | a | an | any | all | every | each | both | the N | it | them | the same
    destination := REL ref | [N cm] "to the" (left | right | top | bottom) "of" ref | REGION
                 | "in the corner" (closest | farthest) "to" ref
                 | "in the" (bowls | ...) "with matching colours" | "... with mismatched colours"

Every content word must be placed: a verb that is neither listed (:data:`VERBS`) nor
mapped by WordNet, a modifier the object vocabulary does not know ("the striped block"),
or words left over, make :class:`LanguageError` name them. Referring phrases are read
by :func:`unimanip.perception.query.parse_query` (colour, size, position, ordinals,
relations), which the compiler resolves on the SOSG.
"""

from __future__ import annotations

import re
import threading
from dataclasses import replace
from typing import Optional

from unimanip.agent.language.ir import (Action, Command, Correspondence, Destination,
                                        Quantifier, Ref, Step)
from unimanip.agent.language.normalise import clean, correct_typos, strip_wrappers
from unimanip.agent.language.verbs import (FORMS, PARTICLE_VERBS, VERBS, known_verb_words,
                                           wordnet_action)
from unimanip.errors import UniManipError
from unimanip.perception.lexicon import Lexicon, default_lexicon, get_wordnet
from unimanip.perception.query import QueryError, parse_query


class LanguageError(UniManipError):
    """The command cannot be read. ``kind``: ``empty``, ``unknown_verb``,
    ``unknown_words``, ``unparsed`` or ``pronoun``; ``words``: the words at fault."""

    def __init__(self, kind: str, message: str, words: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.kind = kind
        self.words = tuple(words)



_NUMBERS = {"two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8,
            "nine": 9, "ten": 10}
_PRONOUNS = {"it", "them", "that", "this", "those", "these", "that one", "this one", "it all",
             "there"}
_FUNCTION = {"the", "a", "an", "and", "or", "of", "to", "in", "on", "at", "by", "with", "from",
             "into", "onto", "it", "them", "that", "this", "these", "those", "is", "are", "was",
             "were", "be", "all", "every", "each", "both", "any", "some", "one", "ones", "then",
             "after", "finally", "first", "next", "not", "but", "except", "other", "than",
             "same", "as", "like", "its", "their", "which", "who", "up", "down", "back", "off",
             "out", "over", "under", "top", "bottom", "side", "corner", "middle", "center",
             "left", "right", "front", "behind", "near", "beside", "next", "close", "closest",
             "nearest", "farthest", "furthest", "far", "cm", "mm", "m", "color", "colors",
             "matching", "mismatched", "different", "located", "previously", "everything",
             "object", "objects", "thing", "things", "item", "items", "table", "edge",
             "north", "south", "east", "west", "big", "small", "large", "little", "biggest",
             "smallest", "largest", "second", "third", "fourth", "fifth", "last", "please",
             "apart", "excluding", "besides", "inside", "there", "where", "was", "lights",
             "light", "lamp", "led", "handle", "door", "texture", "shade", "row", "half",
             "your", "my", "our", "you", "me", "us", "yourself", "i", "we", "between",
             "open", "closed", "shut", "other", "another", "find", "locate", "after", "before",
             "then", "when", "once", "second", "first", "last", "lightest", "darkest", "longest",
             "shortest", "tallest", "widest", "final", "adjacent", "directly", "immediately"}

_SEPARATOR_WORDS = r"(?:and then|and after that|after that|afterwards|afterward|then|finally|" \
                   r"and finally|lastly|next(?=\s*,))"


def _verb_alternation() -> str:
    forms = sorted(VERBS, key=len, reverse=True)
    return "|".join(re.escape(f) for f in forms)


_VERB_ALT = _verb_alternation()
_SPLIT = re.compile(
    r"\s*(?:,\s*)?\b%s\b\s*,?\s*|\s*[;.:]\s*|\s*,\s*(?=(?:%s)\b)|\s+and\s+(?=(?:%s)\b)"
    % (_SEPARATOR_WORDS, _VERB_ALT, _VERB_ALT))

# Destination relations, longest first; group "n"/"u" a distance, "d" a direction.
_DIST = r"(?:(?P<n>\d+(?:\.\d+)?)\s*(?P<u>cm|mm|m)\s+)?"
_REL_WORDS: list[tuple[str, str]] = [
    (_DIST + r"(?:to|on)\s+the\s+(?P<d>left|right|top|bottom)\s+(?:side\s+)?of", "dir"),
    (_DIST + r"(?P<d>left|right)\s+of", "dir"),
    (_DIST + r"in\s+front\s+of", "in_front_of"),
    (_DIST + r"behind", "behind"),
    (r"next\s+to|beside|close\s+to|near(?:\s+to)?|by", "near"),
    (r"on\s+top\s+of|onto|on\s+to|on", "on"),
    (r"into|inside\s+of|inside|in\s+to|in|within", "in"),
    (r"to|towards|toward", "to"),
    (r"at", "at"),
]
_REL_RES = [(re.compile(r"\s+(?:%s)\s+" % p), kind) for p, kind in _REL_WORDS]

_REGION_RE = re.compile(
    r"^(?:the\s+)?(?:(?P<v>top|upper|far|back|bottom|lower|near|front|middle|center)\s*)?"
    r"(?:(?P<h>left|right|middle|center)\s*)?(?:hand\s+)?"
    r"(?P<k>corner|side|edge|part|half|area|middle|center)"
    r"(?:\s+of\s+the\s+(?:table|workspace|board|mat))?$")
_CORNER_BY_RE = re.compile(r"^(?:the\s+)?corner\s+(?P<o>closest|nearest|farthest|furthest)\s+"
                           r"(?:to|from)\s+(?P<ref>.+)$")
_MATCH_RE = re.compile(
    r"\s+(?:with|of|that\s+have|that\s+has|having)\s+(?:the\s+|a\s+)?"
    r"(?P<k>matching|the\s+same|same|corresponding|mismatched|different|non-matching)\s+"
    r"colou?rs?$|^(?:the\s+)?(?P<k2>matching|corresponding|same-colou?red)\s+")
_SAME_AS_RE = re.compile(r"\s+(?:with|of|in|that\s+(?:has|have|are|is))\s+the\s+same\s+"
                         r"(?:colou?r|texture|shade)\s+(?:as|like)\s+(?P<ref>.+)$")
_EXCEPT_RE = re.compile(r"\s*,?\s+(?:except(?:\s+for)?|but\s+not|but|other\s+than|apart\s+from|"
                        r"excluding|besides|save\s+for|and\s+not|not)\s+")


class _Vocabulary:
    """Words the typo corrector may correct to, built once per lexicon."""

    _lock = threading.Lock()
    _cache: dict[int, set[str]] = {}

    @classmethod
    def of(cls, lex: Lexicon) -> set[str]:
        with cls._lock:
            v = cls._cache.get(id(lex))
            if v is None:
                v = set(_FUNCTION) | known_verb_words()
                for form in lex.surface_forms:
                    v |= set(form.split())
                v |= set(lex.colour_names) | {w for a in lex.colour_aliases for w in a.split()}
                v |= {"gray", "grey", "cyan", "purple", "violet", "container", "containers",
                      "fruit", "fruits", "vegetable", "vegetables", "dish", "dishes"}
                cls._cache[id(lex)] = v
            return v


def _dictionary_word(w: str) -> bool:
    """Whether WordNet knows ``w`` (a real word, not a typo: "soft" is no "sort")."""
    for pos in ("noun", "verb", "adj", "adv"):
        wn = get_wordnet(pos)
        if wn is not None and wn.lemmas(w):
            return True
    return False


def parse(text: str, lexicon: Optional[Lexicon] = None) -> Command:
    """The :class:`Command` of ``text``; :class:`LanguageError` says what could not be
    read (and, for an unknown verb, the forms understood)."""
    lex = lexicon or default_lexicon()
    raw = str(text)
    t = clean(raw)
    if not re.search(r"[a-z0-9]", t):
        raise LanguageError("empty", "the command is empty: say what to do, e.g. 'put the "
                                     "orange in the plate'")
    notes: list[str] = []
    if ":" in t:  # "prepare breakfast: put ..." -- a title is not an action
        title, rest = t.split(":", 1)
        starts_verb = _verb_at(rest.strip().split()) is not None
        if rest.strip() and not re.match(r"(?:the|a|an|this|that)\b", title.strip()) and \
                (starts_verb or _verb_at(title.strip().split()) is None):
            t = rest.strip()
        elif rest.strip() and re.match(r"(?:sort|organi[sz]e|arrange|tidy(?:\s+up)?|"
                                       r"clean\s+up)\b", title.strip()):
            t = "sort " + rest.strip()   # "sort the objects: fruit in the bowl, ..."
    t, dropped = strip_wrappers(t)
    if dropped:
        notes.append("politeness and framing left out: " + ", ".join(repr(d) for d in dropped))
    words = t.split()
    vocab = _Vocabulary.of(lex)
    words, typo_notes = correct_typos(words, vocab, known=[w for w in words if _dictionary_word(w)])
    notes += typo_notes
    t = _rewrite(" ".join(words))
    if not re.search(r"[a-z0-9]", t):
        raise LanguageError("empty", f"{raw.strip()!r} asks for nothing: say what to do, e.g. "
                                     "'put the orange in the plate'")
    parts = [p.strip(" ,") for p in _SPLIT.split(t) if p and p.strip(" ,")]
    steps: list[Step] = []
    for part in parts:
        steps += _clause(part, steps, lex)
    return Command(tuple(steps), raw, tuple(notes))


def _rewrite(t: str) -> str:
    """Fixed phrasings into the grammar's forms."""
    # "the object at its west": the neighbour on that side (VIMA's grid wording).
    t = re.sub(r"\b(the\s+)?(\w+)\s+(that\s+(?:is|was)\s+)?(?:previously\s+)?at\s+its\s+"
               r"(north|south|east|west)\b", r"\1adjacent \2 \3\4 of it", t)
    # The plan is made from the scene as first seen, so "previously" is what it reads.
    t = re.sub(r"\bpreviously\b|\boriginally\b|\binitially\b|\bat first\b", " ", t)
    t = re.sub(r"\bthat\s+(?:is|are|was|were)\s+located\b|\blocated\b", " ", t)
    t = re.sub(r"\bone\s+by\s+one\b|\bone\s+at\s+a\s+time\b", " ", t)
    t = re.sub(r"\b(on|to|at)\s+(?:your|my|our)\s+(left|right)\b", r"\1 the \2", t)
    # Numbered steps ("1. put ... 2. put ...") are a sequence.
    t = re.sub(r"(?:^|\s)\d+\s*[.)]\s+", " then ", t).strip()
    t = re.sub(r"^then\s+", "", t)
    # Order words after an object ("press the green button first and the red one
    # second"): the sentence order already says it.
    t = re.sub(r"\s+(?:first|second|third|fourth|last|next)(?=\s*(?:,|\band\b|\bthen\b|$))", "", t)
    # Temporal clauses: "after putting X, Y" / "after you put X, Y" = X then Y; "before
    # you X, Y" = Y then X; "Y after you X" = X then Y.
    t = _temporal(t)
    # Words that repeat or stress what the sentence already says.
    t = re.sub(r"\s+(?:too|as\s+well|also|again)(?=\s*(?:,|$|\.|;|\bthen\b|\band\b))", " ", t)
    t = re.sub(r"\b(?:also|then also)\s+(?=(?:%s)\b)" % _VERB_ALT, "", t)
    t = re.sub(r"\s+down(?=\s+(?:on|in|into|onto|at|next|beside|near|by|to)\b)", "", t)
    # Word order: the destination first ("into the bowl, put the orange"), the object
    # as the subject ("the apple goes on the plate"), a topic ("the carrot, put it ...").
    t = _reorder(t)
    # "take the orange out of the bowl and ...": where it is, said as a source.
    t = re.sub(r"\b(take|get|pick up|grab|lift|remove)\s+((?:the|a|an)\s+.+?)\s+(?:out\s+of|from)\s+"
               r"(?!the\s+(?:top|bottom|left|right|front|back|rear)\b)"
               r"((?:the|a|an)\s+\w+(?:\s+\w+)?)(?=\s+and\b|\s*,|\s+then\b|$)",
               r"\1 \2 that is in \3", t)
    t = re.sub(r"^slide\s+(.+?)\s+(?:to\s+the\s+)?(left|right)$", r"push \1 to the \2", t)
    t = re.sub(r"^match\s+(.+?)\s+(?:to|with)\s+(.+?)\s+by\s+colou?rs?$",
               r"put \1 in \2 with matching colors", t)
    # "put the blocks on top of each other", "pile the cubes into a tower": a stack.
    t = re.sub(r"^(?:put|place|set|stack|pile|arrange)\s+(.+?)\s+(?:on\s+top\s+of|on|onto)\s+"
               r"(?:each\s+other|one\s+another)$", r"stack \1", t)
    t = re.sub(r"^(?:put|place|set|stack|pile|arrange)\s+(.+?)\s+(?:into|in)\s+(?:a|one)\s+"
               r"(?:tower|stack|pile)$", r"stack \1", t)
    t = re.sub(r"^take\s+(.+?)\s+apart$", r"unstack \1", t)
    t = re.sub(r"\s+by\s+(?:their\s+|its\s+)?colou?rs?\b", "", t) if re.search(r"\bmatching\b", t) \
        else re.sub(r"\s+by\s+(?:their\s+|its\s+)?colou?rs?\s+into\s+(?:the\s+)?bowls?\b",
                    " into the bowls with matching colors", t)
    # "... in the bowls that match their colours" = "with matching colours".
    t = re.sub(r"\s+(?:that|which)\s+match(?:es)?\s+(?:their|its|the)\s+colou?rs?\b|"
               r"\s+matching\s+(?:their|its)\s+colou?rs?\b|\s+of\s+(?:their|its)\s+(?:own\s+)?"
               r"colou?rs?\b", " with matching colors", t)
    return " ".join(t.split())


_REL_LEAD = r"(?:into|in|inside|onto|on\s+top\s+of|on|next\s+to|beside|near|to\s+the\s+(?:left|right)\s+of|in\s+front\s+of|behind)"
_GOES = r"(?:goes|go|should\s+go|must\s+go|needs\s+to\s+go|has\s+to\s+go|belongs|should\s+be|" \
        r"must\s+be|needs\s+to\s+be|has\s+to\s+be|is\s+to\s+go|ought\s+to\s+be|will\s+go)"


def _gerund(v: str) -> str:
    """"putting" -> "put", "placing" -> "place", "pressing" -> "press"."""
    if not v.endswith("ing"):
        return v
    stem = v[:-3]
    for cand in (stem, stem + "e", stem[:-1] if len(stem) > 2 and stem[-1] == stem[-2] else stem):
        if cand in VERBS or any(f.split()[0] == cand for f in VERBS):
            return cand
    return v


def _temporal(t: str) -> str:
    m = re.fullmatch(r"(?:after|once|when)\s+(?:you(?:'ve|\s+have)?\s+)?(\w+)\s+(.+?)\s*,\s*(.+)", t)
    if m and _gerund(m.group(1)) in {f.split()[0] for f in VERBS}:
        return f"{_gerund(m.group(1))} {m.group(2)} then {m.group(3)}"
    m = re.fullmatch(r"before\s+(?:you\s+)?(\w+)\s+(.+?)\s*,\s*(.+)", t)
    if m and _gerund(m.group(1)) in {f.split()[0] for f in VERBS}:
        return f"{m.group(3)} then {_gerund(m.group(1))} {m.group(2)}"
    m = re.fullmatch(r"(.+?)\s+(?:after|once)\s+(?:you(?:'ve|\s+have)?\s+)?(\w+)\s+(.+)", t)
    if m and _gerund(m.group(2)) in {f.split()[0] for f in VERBS} and \
            re.match(r"(?:%s)\b" % _VERB_ALT, m.group(1)):
        # "close the drawer after you put the cube in it": "it" is the drawer, named in
        # the clause that now comes second.
        first = m.group(3)
        hit = _verb_at(m.group(1).split())
        if hit is not None and re.search(r"\bit\b", first):
            first = re.sub(r"\bit\b", " ".join(m.group(1).split()[hit[1]:]), first, count=1)
        return f"{_gerund(m.group(2))} {first} then {m.group(1)}"
    m = re.fullmatch(r"(.+?)\s+before\s+(?:you\s+)?(\w+)\s+(.+)", t)
    if m and _gerund(m.group(2)) in {f.split()[0] for f in VERBS} and \
            re.match(r"(?:%s)\b" % _VERB_ALT, m.group(1)):
        return f"{m.group(1)} then {_gerund(m.group(2))} {m.group(3)}"
    return t


def _reorder(t: str) -> str:
    """Other word orders into VERB OBJECT REL DESTINATION."""
    v = _VERB_ALT
    # "into the bowl, put the orange" / "in the drawer put the yellow cube"
    m = re.fullmatch(rf"({_REL_LEAD}\s+.+?)\s*,?\s+((?:{v})\b)\s+(.+)", t)
    if m and not re.match(rf"(?:{v})\b", t):
        return f"{m.group(2)} {m.group(3)} {m.group(1)}"
    # "into the blue bowl with the red block"
    m = re.fullmatch(rf"({_REL_LEAD}\s+.+?)\s+with\s+(.+)", t)
    if m and not re.match(rf"(?:{v})\b", t):
        return f"put {m.group(2)} {m.group(1)}"
    # "put in the basket the eggplant": the object after the destination
    m = re.fullmatch(rf"((?:{v}))\s+({_REL_LEAD})\s+(the\s+\w+(?:\s+\w+)?)\s+((?:the|a|an|all)\s+.+)", t)
    if m:
        return f"{m.group(1)} {m.group(4)} {m.group(2)} {m.group(3)}"
    # "the apple goes on the plate", "the pepper needs to be on the plate"
    m = re.fullmatch(rf"(.+?)\s+{_GOES}\s+({_REL_LEAD}\s+.+)", t)
    if m and not re.match(rf"(?:{v})\b", t):
        return f"put {m.group(1)} {m.group(2)}"
    # "the carrot, put it on the right plate" / "the blue cube : put it in the basket"
    m = re.fullmatch(rf"((?:the|a|an)\s+[^,:]+?)\s*[,:]\s*((?:{v}))\s+(?:it|them)\b(.*)", t)
    if m:
        return f"{m.group(2)} {m.group(1)}{m.group(3)}"
    return t


# --------------------------------------------------------------------------- clauses


def _verb_at(words: list[str]) -> Optional[tuple[str, int]]:
    """The listed verb form the words start with (longest), and its length in words."""
    for n in (5, 4, 3, 2, 1):
        form = " ".join(words[:n])
        if len(words) >= n and form in VERBS:
            return form, n
    return None


def _clause(text: str, before: list[Step], lex: Lexicon) -> list[Step]:
    words = text.split()
    if len(words) >= 3 and (words[0], words[-1]) in PARTICLE_VERBS and _verb_at(words) is None:
        # "turn the light off": the particle after the object.
        return _frame(PARTICLE_VERBS[(words[0], words[-1])], f"{words[0]} {words[-1]}",
                      " ".join(words[1:-1]), before, lex, text)
    hit = _verb_at(words)
    note = ""
    if hit is None and words:
        reading = wordnet_action(words[0])
        if reading is not None:
            hit = (words[0], 1)
            note = reading.note
            action = reading.action
    if hit is None:
        if before and before[-1].verb:
            # "..., then the apple in the bowl": the previous verb carries over.
            prev = before[-1]
            try:
                return _frame(prev.action, prev.verb, text, before, lex, text)
            except LanguageError:
                pass
        if before and before[-1].destination is not None and _objectish(text) and \
                re.match(r"(?:the|a|an|all|every|both)\b", text):
            # "put the apple in the bowl, then the banana": verb and place carry over.
            prev = before[-1]
            try:
                return [Step(prev.action, o, prev.destination, text, prev.verb)
                        for o in _refs(text, lex)]
            except LanguageError:
                pass
        split = _destination_split(text, lex)
        if split is not None:  # "the banana in the blue bowl" (after "i'd like")
            return _frame(Action.PLACE, "put", text, before, lex, text)
        first = words[0] if words else text
        raise LanguageError("unknown_verb", f"cannot read {text!r}: {first!r} is not an action "
                            f"I know; I understand {'; '.join(FORMS)}. Rephrase, or use a "
                            "model brain (--brain openai|hf)", (first,))
    verb, n = hit
    if not note:
        action = VERBS[verb]
    rest = " ".join(words[n:])
    # Means and purpose: "pull the handle to open the drawer", "press the button to turn
    # on the light": the purpose says what the means is for.
    m = re.search(r"\s+(?:in\s+order\s+)?to\s+(?=(?:%s)\b)" % _VERB_ALT, " " + rest)
    if m:
        means_rest, purpose = (" " + rest)[:m.start()].strip(), (" " + rest)[m.end():].strip()
        p_hit = _verb_at(purpose.split())
        if p_hit is not None and VERBS[p_hit[0]] in (Action.OPEN, Action.CLOSE, Action.TURN_ON,
                                                     Action.TURN_OFF, Action.PRESS):
            p_action = VERBS[p_hit[0]]
            p_rest = " ".join(purpose.split()[p_hit[1]:])
            if p_action in (Action.OPEN, Action.CLOSE):
                # The handle is the drawer's: the purpose names what to operate.
                return _frame(p_action, p_hit[0], p_rest, before, lex, text)
            if action in (Action.PRESS, Action.PUSH):
                steps = _frame(Action.PRESS, verb, means_rest, before, lex, text)
                return [replace(s, verb_note=f"to {p_action.value.replace('_', ' ')} "
                                              f"{p_rest}") for s in steps]
            return _frame(p_action, p_hit[0], p_rest, before, lex, text)
    steps = _conjoined(action, verb, rest, before, lex, text) or \
        _frame(action, verb, rest, before, lex, text)
    return [replace(s, verb_note=note) for s in steps] if note else steps


def _conjoined(action: Action, verb: str, rest: str, before: list[Step], lex: Lexicon,
               text: str) -> Optional[list[Step]]:
    """"put the apples in the bowl and the cubes in the basket": one verb, several
    object-destination pairs, split where both sides are whole placements."""
    if action not in (Action.PLACE, Action.INSERT, Action.STACK):
        return None
    for m in re.finditer(r"\s*,\s*(?:and\s+)?|\s+and\s+", rest):
        left, right = rest[:m.start()].strip(), rest[m.end():].strip()
        if not left or not right:
            continue
        try:
            if _destination_splits(left, lex) and _destination_splits(right, lex):
                head = _frame(action, verb, left, before, lex, text)
                return head + (_conjoined(action, verb, right, before + head, lex, text) or
                               _frame(action, verb, right, before + head, lex, text))
        except LanguageError:
            continue
    return None


def _particle(action: Action, verb: str, rest: str) -> tuple[Action, str]:
    """A particle after the object: "turn the light on", "put it back", "pick it up"."""
    words = rest.split()
    head = verb.split()[0]
    if words and (head, words[-1]) in PARTICLE_VERBS and \
            not (len(words) > 1 and words[-2] in ("the", "a", "its", "their")):  # "in the back"
        return PARTICLE_VERBS[(head, words[-1])], " ".join(words[:-1])
    m = re.match(r"^(.+?)\s+back(?:\s+(?:where|to where)\s+(?:it|they)\s+(?:was|were|came from)"
                 r"|\s+in\s+(?:its|their)\s+(?:place|places|spot|spots))?$", rest)
    if m and head in ("put", "set", "place", "move", "bring") and \
            not re.search(r"\b(?:the|in|at|to|on)$", m.group(1)):   # "in the back" is a place
        return Action.PUT_BACK, m.group(1)
    return action, rest


def _frame(action: Action, verb: str, rest: str, before: list[Step], lex: Lexicon,
           text: str) -> list[Step]:
    action, rest = _particle(action, verb, rest)
    rest, trailing_not = _trailing_exclusion(rest, lex)
    if action in (Action.PLACE, Action.INSERT, Action.POUR, Action.STACK) or \
            (action in (Action.PUSH, Action.PULL) and _moving(rest, lex)):
        splits = [_pour_split(rest, lex)] if action is Action.POUR else \
            _destination_splits(rest, lex)
        splits = [sp for sp in splits if sp is not None]
        there = re.fullmatch(r"(.+?)\s+(?:over\s+)?there", rest)
        if not splits and there and _objectish(there.group(1)):
            # "put the cube there": where the last thing went.
            splits = [(there.group(1), Destination("to", Ref("there", Quantifier.IT,
                                                              text="there")))]
        split = splits[0] if splits else None
        if split is None and action is Action.PLACE and verb in ("take", "get", "bring",
                                                                  "fetch", "carry", "move"):
            # "take the cube and drop it in the bowl": taking with no place is picking up.
            return _frame(Action.PICK, verb, rest, before, lex, text) if verb != "move" else \
                _raise_where(text, verb, rest)
        if split is None:
            if action is Action.STACK:
                return [Step(Action.STACK, _with_exclusion(_one_set(_refs(rest, lex), rest),
                                                           trailing_not), None, text, verb)]
            if action is Action.PLACE and not rest:
                raise LanguageError("unparsed", f"{text!r}: {verb} what, and where?", (verb,))
            raise LanguageError("unparsed", f"cannot read {text!r}: {verb} {rest!r} where? "
                                f"say e.g. '{verb} the apple in the bowl'", tuple(rest.split()[-1:]))
        readings = [_placement(action, x, dest, trailing_not, verb, text, lex)
                    for x, dest in splits]
        first = readings[0]
        others = [r for r in readings[1:] if len(r) == len(first)]
        if not others:
            return first
        # Several readings: each step carries the others' same-position step.
        return [replace(s, alternatives=tuple(r[k] for r in others))
                for k, s in enumerate(first)]
    if action in (Action.PUSH, Action.PULL, Action.PICK, Action.PRESS, Action.OPEN,
                  Action.CLOSE, Action.TURN_ON, Action.TURN_OFF, Action.UNSTACK,
                  Action.PUT_BACK, Action.FIND):
        rest = re.sub(r"\s+up$", "", re.sub(r"^up\s+", "", rest))
        rest = re.sub(r"\s+(?:open|closed|shut)$", "", rest)
        if not rest:
            raise LanguageError("unparsed", f"{text!r}: {verb} what? name the object", (verb,))
        if action in (Action.TURN_ON, Action.TURN_OFF):
            return [Step(action, Ref(rest, text=rest), None, text, verb)]
        return [Step(action, _with_exclusion(o, trailing_not), None, text, verb)
                for o in _refs(rest, lex)]
    raise LanguageError("unparsed", f"cannot read {text!r}", ())


def _moving(rest: str, lex: Lexicon) -> bool:
    """"push the block to the left of the bowl" moves it; "push the button on the left"
    names which button."""
    split = _destination_split(rest, lex)
    return split is not None and split[1].relation not in ("on", "in", "at")


def _raise_where(text: str, verb: str, rest: str):
    raise LanguageError("unparsed", f"cannot read {text!r}: {verb} {rest!r} where? say e.g. "
                        f"'{verb} the apple to the bowl'", tuple(rest.split()[-1:]))


def _placement(action: Action, x: str, dest: Destination, trailing_not: Optional[Ref],
               verb: str, text: str, lex: Lexicon) -> list[Step]:
    objs = _refs(x, lex)
    if verb == "sort":
        # Sorting is of a collection: "sort the fruit onto the plate" is all of it.
        objs = [replace(o, quantifier=Quantifier.ALL) if o.quantifier is Quantifier.THE else o
                for o in objs]
    if action is Action.STACK:
        objs = [_one_set(objs, x)]
    if action is Action.INSERT and dest.relation not in ("in",):
        action = Action.PLACE   # "stick the cube on top of the other": a placement
    if action is Action.STACK and dest.relation in ("on", "to", "in") and \
            len(objs) == 1 and not objs[0].plural:
        action = Action.PLACE
        dest = replace(dest, relation="on")
    if action is Action.STACK and dest.relation not in ("on", "to", "in", "at"):
        raise LanguageError("unparsed", f"{text!r}: a stack goes on something ('stack the "
                            "blocks on the red block')", ())
    return [Step(action, _with_exclusion(o, trailing_not), dest, text, verb) for o in objs]


def _trailing_exclusion(rest: str, lex: Lexicon) -> tuple[str, Optional[Ref]]:
    """"put the strawberry on the green plate, not the apple": the trailing exclusion;
    "put the orange, not the apple, in the bowl": the same between commas."""
    m = re.search(r"\s*,\s*(?:and\s+|but\s+)?not\s+(?P<x>(?:the|a|an|any)\s+[^,]+?)\s*,\s*", rest)
    if m and m.start() > 0:
        return (rest[:m.start()] + " " + rest[m.end():]).strip(), _ref(m.group("x"), lex)
    m = re.search(r"\s*,?\s+(?:and\s+|but\s+)?not\s+(?P<x>(?:the|a|an|any)\s+.+)$", rest)
    if m and m.start() > 0:
        return rest[:m.start()], _ref(m.group("x"), lex)
    return rest, None


def _one_set(refs: list[Ref], text: str) -> Ref:
    """Several references taken as one set (what a stack is made of)."""
    if len(refs) == 1:
        return refs[0]
    return Ref("", Quantifier.ALL, union=tuple(refs), text=text)


def _with_exclusion(ref: Ref, excluded: Optional[Ref]) -> Ref:
    return ref if excluded is None else replace(ref, exclude=ref.exclude + (excluded,))


# --------------------------------------------------------------------------- destinations


def _destination_split(rest: str, lex: Lexicon) -> Optional[tuple[str, Destination]]:
    """(objects text, destination) at the first relation word whose left side reads as
    objects and right side as a destination."""
    splits = _destination_splits(rest, lex)
    return splits[0] if splits else None


def _destination_splits(rest: str, lex: Lexicon) -> list[tuple[str, Destination]]:
    """Every (objects text, destination) reading, first relation word first."""
    out = []
    unknown: Optional[LanguageError] = None
    padded = " " + rest + " "
    found = sorted(((m.start(), -len(m.group(0)), i, m) for i, (rx, _) in enumerate(_REL_RES)
                    for m in rx.finditer(padded)), key=lambda f: f[:3])
    for _, _, i, m in found:
        x = padded[:m.start()].strip()
        y = padded[m.end():].strip()
        if not _objectish(x) or not y:
            continue
        try:
            dest = _destination(_REL_RES[i][1], m, y, lex)
            _refs(x, lex)
        except LanguageError as exc:
            unknown = unknown or (exc if exc.kind == "unknown_words" else None)
            continue
        if dest is not None and all(x != o for o, _ in out):
            out.append((x, dest))
    if not out and unknown is not None:
        raise unknown   # the words it could not place, not "where?"
    return out


def _pour_split(rest: str, lex: Lexicon) -> Optional[tuple[str, Destination]]:
    """"the water from the cup into the bowl" (the vessel is after "from"), "the cup into
    the bowl"."""
    m = re.fullmatch(r"(?:out\s+)?(?:(?P<what>.+?)\s+)?(?:from|out\s+of)\s+(?P<x>.+?)\s+"
                     r"(?:into|in|onto|on|over)\s+(?P<y>.+)", rest)
    if m and _objectish(m.group("x")) and _objectish(m.group("y")):
        return m.group("x"), Destination("in", _ref(m.group("y"), lex))
    m = re.fullmatch(r"(?P<x>.+?)\s+(?:into|in|onto|over)\s+(?P<y>.+)", rest)
    if m and _objectish(m.group("x")) and _objectish(m.group("y")):
        return m.group("x"), Destination("in", _ref(m.group("y"), lex))
    return None


def _distance(m: re.Match) -> Optional[float]:
    n, u = m.groupdict().get("n"), m.groupdict().get("u")
    if n is None:
        return None
    return float(n) * {"cm": 0.01, "mm": 0.001, "m": 1.0}[u]


def _destination(kind: str, m: re.Match, y: str, lex: Lexicon) -> Optional[Destination]:
    y, negated = _dest_exclusion(y, lex)
    if negated is not None:
        dest = _destination(kind, m, y, lex)
        if dest is None or dest.ref is None:
            return dest
        return replace(dest, ref=replace(dest.ref, exclude=dest.ref.exclude + (negated,)))
    region = _region(y) if kind in ("in", "on", "at", "to") else None
    if region is not None:
        return Destination("at", region=region)
    corner = _CORNER_BY_RE.match(y)
    if corner and kind in ("in", "on", "at", "to"):
        order = "nearest" if corner.group("o") in ("closest", "nearest") else "farthest"
        return Destination("at", ref=_ref(corner.group("ref"), lex), region=f"corner:{order}")
    if y in ("there", "over there", "in there", "the same place", "the same spot"):
        return Destination(kind if kind != "to" else "to", Ref("there", Quantifier.IT, text=y))
    if not _objectish(y):
        return None
    if kind == "dir" and re.fullmatch(r"(?:the\s+)?(?:table|workspace|mat|board)", y):
        d = next(w for w in m.group(0).split() if w in ("left", "right", "top", "bottom"))
        return Destination("at", region={"left": "middle_left", "right": "middle_right",
                                         "top": "top_center", "bottom": "bottom_center"}[d])
    if kind == "dir":
        d = m.group(0).split()
        direction = next(w for w in d if w in ("left", "right", "top", "bottom"))
        rel = {"left": "left_of", "right": "right_of", "top": "behind",
               "bottom": "in_front_of"}[direction]
        return Destination(rel, _ref(y, lex), distance_m=_distance(m))
    if kind in ("in_front_of", "behind"):
        return Destination(kind, _ref(y, lex), distance_m=_distance(m))
    corr = _MATCH_RE.search(y)
    if corr:
        k = (corr.group("k") or corr.group("k2") or "").replace(" ", "")
        base = _MATCH_RE.sub("", y).strip()
        c = Correspondence.OTHER_COLOUR if k in ("mismatched", "different", "non-matching") \
            else Correspondence.SAME_COLOUR
        ref = _ref(base, lex)
        return Destination(kind if kind != "at" else "in",
                           replace(ref, quantifier=Quantifier.ALL), correspondence=c)
    if kind == "at":
        return None
    return Destination(kind, _ref(y, lex))


def _dest_exclusion(y: str, lex: Lexicon) -> tuple[str, Optional[Ref]]:
    """"any bowl except the middle one", "the bowl, not the plate" / "not on the plate"."""
    m = re.search(r"\s*,?\s+(?:except(?:\s+for)?|but\s+not|other\s+than|not(?:\s+(?:in|on|into|"
                  r"onto|to))?)\s+(?P<x>(?:the|a|an|any)\s+.+)$", y)
    if m and m.start() > 0:
        return y[:m.start()].strip(), _ref(m.group("x"), lex)
    return y, None


def _region(y: str) -> Optional[str]:
    d = re.fullmatch(r"(?:the\s+)?(?:different|separate|distinct)\s+(corners|sides)"
                     r"(?:\s+of\s+the\s+(?:table|workspace))?", y)
    if d:
        return f"distinct:{d.group(1)}"   # one each: the compiler assigns them
    m = _REGION_RE.match(y)
    if not m:
        return None
    v, h, k = m.group("v"), m.group("h"), m.group("k")
    vert = {"top": "top", "upper": "top", "far": "top", "back": "top", "bottom": "bottom",
            "lower": "bottom", "near": "bottom", "front": "bottom", "middle": "middle",
            "center": "middle", None: None}[v]
    horiz = {"left": "left", "right": "right", "middle": "center", "center": "center",
             None: None}[h]
    if k in ("middle", "center") and vert is None and horiz is None:
        return "center"
    if k == "corner":
        if vert in ("top", "bottom") and horiz in ("left", "right"):
            return f"{vert}_{horiz}"
        return None
    if k in ("side", "edge", "half", "part", "area"):
        if vert is None and horiz in ("left", "right"):
            return f"middle_{horiz}"
        if horiz is None and vert in ("top", "bottom"):
            return f"{vert}_center"
        if vert in ("top", "bottom") and horiz in ("left", "right"):
            return f"{vert}_{horiz}"
    return None


# --------------------------------------------------------------------------- references


def _objectish(p: str) -> bool:
    words = p.split()
    return bool(words) and words[-1] not in (
        "the", "a", "an", "that", "is", "are", "of", "and", "closest", "nearest", "farthest",
        "furthest", "located", "which", "was", "were", "from", "to", "with", "same",
        "cm", "mm", "m", "not", "except", "but", "than", "next", "close", "in", "on", "into",
        "onto", "at", "by", "near")


def _refs(text: str, lex: Lexicon) -> list[Ref]:
    """A list of objects ("the banana, the orange and the apple", "the green and red
    blocks") as one reference each; a single reference otherwise."""
    text = text.strip()
    if _EXCEPT_RE.search(" " + text) or _SAME_AS_RE.search(text):
        return [_ref(text, lex)]
    parts = [p for p in re.split(r"\s*,\s*(?:and\s+)?|\s+and\s+", text) if p.strip()]
    if len(parts) > 1:
        # "the green and red blocks": adjectives before one shared noun.
        last = parts[-1]
        head = last.split()[-1]
        bare = [p for p in parts[:-1] if _adjectives_only(p, lex)]
        if len(bare) == len(parts) - 1 and _is_plural_word(head, lex):
            return [_ref(f"{p} {head}", lex) for p in parts[:-1]] + [_ref(last, lex)]
        if all(_objectish(p) for p in parts):
            return [_ref(p, lex) for p in parts]
    return [_ref(text, lex)]


def _adjectives_only(p: str, lex: Lexicon) -> bool:
    words = [w for w in p.split() if w not in ("the", "all", "a", "an")]
    return bool(words) and all(lex.normalise_colour(w) or w in ("big", "small", "large", "little")
                               for w in words)


def _is_plural_word(w: str, lex: Lexicon) -> bool:
    if w in ("ones", "objects", "things", "items", "them"):
        return True
    if not w.endswith("s") or w.endswith("ss"):
        return False
    m = lex.resolve_noun(w, use_embedder=False)
    if m.matched:
        return m.how == "plural"
    from unimanip.perception.hierarchy import category_group
    return category_group(w, lex) is not None or bool(re.search(r"[^s]s$", w))


def _ref(text: str, lex: Lexicon) -> Ref:
    """One reference: quantifier, phrase, exclusions, "of the same colour as"."""
    t = " ".join(text.split())
    exclude: tuple[Ref, ...] = ()
    same: Optional[Ref] = None
    m = _SAME_AS_RE.search(t)
    if m:
        same = _ref(m.group("ref"), lex)
        t = t[:m.start()]
    m = _EXCEPT_RE.search(" " + t)
    if m and m.start() > 0:
        head, tail = (" " + t)[:m.start()].strip(), (" " + t)[m.end():].strip()
        if head and tail:
            exclude = tuple(_ref(x, lex) for x in re.split(r"\s*,\s*(?:and\s+)?|\s+and\s+|\s+or\s+",
                                                             tail) if x.strip())
            t = head
    q, count, phrase = _quantifier(t, lex)
    if phrase and q is not Quantifier.IT:
        _check_phrase(phrase, lex, text)
    return Ref(phrase, q, count, exclude, same, text=text)


def _quantifier(t: str, lex: Lexicon) -> tuple[Quantifier, Optional[int], str]:
    if t in _PRONOUNS:
        return Quantifier.IT, None, t
    m = re.match(r"^(?:the\s+)?same\s+(.+)$", t)
    if m:
        return Quantifier.IT, None, m.group(1)
    if re.fullmatch(r"(?:all|everything|anything|all\s+(?:the\s+)?(?:objects|things|items))"
                    r"(?:\s+else)?", t):
        return Quantifier.ALL, None, ""
    m = re.match(r"^(?:all\s+(?:of\s+)?(?:the\s+)?)(two|three|four|five|six|seven|eight|nine|ten|\d+)"
                 r"\s+(.+)$", t)
    if m and m.group(2).split()[0] not in ("cm", "mm", "m"):
        return Quantifier.COUNT, _NUMBERS.get(m.group(1)) or int(m.group(1)), m.group(2)
    m = re.match(r"^(?:all|every|each)(?:\s+one)?(?:\s+of)?(?:\s+the)?\s+(.+)$", t)
    if m:
        return Quantifier.ALL, None, m.group(1)
    m = re.match(r"^both(?:\s+of)?(?:\s+the)?\s+(.+)$", t)
    if m:
        return Quantifier.COUNT, 2, m.group(1)
    m = re.match(r"^(?:the\s+|all\s+)?(two|three|four|five|six|seven|eight|nine|ten|\d+)\s+(.+)$", t)
    if m and m.group(2).split()[0] not in ("cm", "mm", "m"):
        n = _NUMBERS.get(m.group(1)) or int(m.group(1))
        return Quantifier.COUNT, n, m.group(2)
    m = re.match(r"^(?:a|an|any|one\s+of\s+the|any\s+of\s+the|some)\s+(.+)$", t)
    if m:
        return Quantifier.A, None, m.group(1)
    bare = not re.match(r"(?:the|this|that)\s+", t)
    phrase = re.sub(r"^(?:the|this|that)\s+", "", t)
    head = _head_word(phrase, lex)
    if bare and head is not None and _group_word(head, lex):
        return Quantifier.ALL, None, phrase   # "put fruit in the bowl": all of it
    if head is not None and _is_plural_word(head, lex):
        return Quantifier.ALL, None, phrase
    return Quantifier.THE, None, phrase


def _group_word(w: str, lex: Lexicon) -> bool:
    from unimanip.perception.hierarchy import category_group
    return category_group(w, lex) is not None


def _head_word(phrase: str, lex: Lexicon) -> Optional[str]:
    try:
        q = parse_query(phrase, lex)
    except QueryError:
        return None
    return q.noun.split()[-1] if q.noun else (phrase.split()[-1] if phrase.split()[-1] in
                                              ("ones", "objects", "things", "items") else None)


STATE_WORDS = {"open": "open", "opened": "open", "closed": "closed", "shut": "closed"}
"""Adjectives that say a part's state ("the open drawer"): kept in the phrase for the
compiler, which filters on what perception saw of the parts."""


def _check_phrase(phrase: str, lex: Lexicon, text: str) -> None:
    """Every word of a referring phrase is understood: the query parser reads it and each
    noun (also of an anchor) is a category, a word above categories, one unseen noun, or
    a compound WordNet knows -- never a known noun with unknown words before it."""
    phrase = " ".join(w for w in phrase.split() if w not in STATE_WORDS and w not in
                      ("other", "another"))
    if phrase in ("", "one", "ones"):
        return   # "the other one", "the open one": the compiler reads the antecedent
    try:
        q = parse_query(phrase, lex)
    except QueryError as exc:
        raise LanguageError("unparsed", str(exc), tuple(phrase.split()[-1:])) from None
    while q is not None:
        _check_noun(q.noun, lex, text)
        q = q.spatial.anchor if q.spatial is not None else None


COMPOUND_LEXNAMES = ("noun.artifact", "noun.food", "noun.plant", "noun.object", "noun.substance",
                     "noun.animal")
"""A word before a noun that WordNet files as a thing of these kinds (its most frequent
sense) makes a compound ("pen holder"), not a property the camera cannot see."""


def concrete_noun(w: str, wn) -> bool:
    senses = wn.synsets(w)
    return bool(senses) and senses[0].lexname in COMPOUND_LEXNAMES


def _check_noun(noun: str, lex: Lexicon, text: str) -> None:
    from unimanip.perception.hierarchy import category_group

    if " of " in noun:  # "the drawer of the cabinet", "the slot of the box": part and owner
        for side in noun.split(" of ", 1):
            side = re.sub(r"^(?:the|a|an)\s+", "", side.strip())
            if side:
                _check_phrase(side, lex, text)
        return
    words = noun.split()
    if len(words) <= 1 or noun in lex.surface_forms:
        return
    if re.fullmatch(r"[a-z]+ \d+", noun):   # a node id ("cube 3")
        return
    wn = get_wordnet("noun")
    if wn is not None and wn.lemmas("_".join(words)):
        return
    if lex.resolve_noun(noun, use_embedder=False).matched and \
            lex.resolve_noun(noun, use_embedder=False).how != "head":
        return
    if wn is not None and all(concrete_noun(w, wn) for w in words[:-1]):
        # "pen holder", "paper plate": a noun-noun compound names a kind of thing.
        return
    # The longest known tail; what is before it is not understood.
    for k in range(1, len(words)):
        tail = " ".join(words[k:])
        known = tail in lex.surface_forms or category_group(tail, lex) is not None or \
            (wn is not None and wn.lemmas("_".join(words[k:])) and k == len(words) - 1) or \
            lex.resolve_noun(tail, use_embedder=False).matched
        if known:
            unknown = tuple(words[:k])
            raise LanguageError("unknown_words", f"in {text!r}: I do not know what "
                                f"{' '.join(unknown)!r} means for a {tail} (I can tell objects "
                                "apart by kind, colour, size and position); rephrase without "
                                "it", unknown)
