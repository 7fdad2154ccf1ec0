"""The command language's typed intermediate form: what a command asks, before grounding.

Text -> :class:`Command` (this module's values, built by :mod:`.parser`) -> ops over the
SOSG (:mod:`.compiler`). Nothing here knows node ids: a :class:`Ref` is a set
expression over what perception will have seen (a referring phrase the query resolver
reads, a quantifier that says how many it must name, exclusions), and a
:class:`Destination` says where the objects go.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Optional


class Action(str, Enum):
    """What a step does. Each compiles to skills (move_to / operate ops)."""

    PICK = "pick"              # pick X up and hold it
    PLACE = "place"            # put X REL Y (in, on, near, left of, ..., at a region)
    STACK = "stack"            # stack X (a set, bottom-up) [on Y]
    UNSTACK = "unstack"        # take X off what it rests on, top first
    INSERT = "insert"          # insert X into Y
    POUR = "pour"              # pour X into Y
    PRESS = "press"            # press X (a button)
    PUSH = "push"              # push X (a button: press it)
    PULL = "pull"              # pull X (a drawer's handle: open it)
    OPEN = "open"              # open X (a drawer)
    CLOSE = "close"            # close X (a drawer)
    TURN_ON = "turn_on"        # switch X on (a light: press the button that switches it)
    TURN_OFF = "turn_off"
    PUT_BACK = "put_back"      # put X back where it was picked up
    FIND = "find"              # find X: say where it is (and make it "it" for what follows)


class Quantifier(str, Enum):
    """How many objects a reference must name."""

    THE = "the"      # exactly one ("the apple", a bare "red block")
    A = "a"          # any one of them: choose one and say which ("a bowl", "any cube")
    ALL = "all"      # every one (plurals, "all", "every", "each"); at least one
    COUNT = "count"  # exactly ``count`` of them ("both", "the two", "the 3 blocks")
    IT = "it"        # the previous mention ("it", "them", "the same bowl")


class Correspondence(str, Enum):
    """A destination that depends on each object ("the bowls with matching colours")."""

    SAME_COLOUR = "same_colour"
    OTHER_COLOUR = "other_colour"   # "mismatched colours": a different colour each


@dataclass(frozen=True)
class Ref:
    """A set expression over the SOSG's objects."""

    phrase: str
    """The referring phrase the query resolver reads, quantifier words removed ("red
    block left of the bowl"); "" for "everything"."""
    quantifier: Quantifier = Quantifier.THE
    count: Optional[int] = None
    """With ``COUNT``: how many."""
    exclude: tuple["Ref", ...] = ()
    """Objects taken out of the set ("except the red ones", "not the apple")."""
    same_colour_as: Optional["Ref"] = None
    """Keep the objects of this one's colour ("of the same colour as the bowl")."""
    text: str = ""
    """The words it was read from."""
    union: tuple["Ref", ...] = ()
    """A list taken as one set ("stack the red, blue and pink blocks"): the objects of
    each, in order (``phrase`` is then unused)."""

    @property
    def plural(self) -> bool:
        return self.quantifier in (Quantifier.ALL, Quantifier.COUNT) or len(self.union) > 1


@dataclass(frozen=True)
class Destination:
    """Where a step's objects go."""

    relation: str
    """``in``, ``on``, ``near``, ``left_of``, ``right_of``, ``in_front_of``, ``behind``,
    ``to`` (in a container, else near: decided on the node) or ``at`` (a region)."""
    ref: Optional[Ref] = None
    region: Optional[str] = None
    """With ``at``: a workspace cell (``top_left`` ... ``bottom_right``, ``center``)."""
    correspondence: Optional[Correspondence] = None
    """With a plural ``ref``: each object goes to the one its colour picks."""
    distance_m: Optional[float] = None
    """"10 cm to the left of": the gap asked for, metres."""


@dataclass(frozen=True)
class Step:
    """One action over a set of objects."""

    action: Action
    objects: Ref
    destination: Optional[Destination] = None
    text: str = ""
    """The clause it was read from."""
    verb: str = ""
    """The verb as said (after synonym mapping: ``verb_note`` says how)."""
    verb_note: str = ""
    """How an unlisted verb was read ("'relocate' read as place (WordNet: ...)")."""
    alternatives: tuple["Step", ...] = ()
    """Other readings of the same words ("put the fruit on the plate in the bowl": the
    fruit on the plate goes in the bowl, or the fruit goes on the plate in the bowl).
    The compiler keeps the one reading the scene allows, and asks when several do."""


@dataclass(frozen=True)
class Command:
    """A whole command: its steps in order, and what the reading noted."""

    steps: tuple[Step, ...]
    text: str
    notes: tuple[str, ...] = field(default=())
    """What normalisation did (typos corrected, wrappers dropped), for the trace."""
