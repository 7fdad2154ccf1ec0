"""Grounding a referring expression on the SOSG: one node, an ambiguity, or an absence.

``ground("the left plate", sosg)`` parses the phrase (:mod:`unimanip.perception.query`),
resolves it against the graph's present nodes and answers with a :class:`Grounding`:
``unique`` (the node, with why), ``ambiguous`` (the tied nodes and what to say to tell
them apart), ``not_found`` (what was seen instead) or ``unparsed`` (the phrase names no
object). Never a guess: where the detector could not tell an object's category from a
look-alike's (its node carries both, :mod:`unimanip.perception.candidates`), a phrase
naming one of them is ambiguous among every object that may be it, unless only one may.

*Confident-wrong* is the failure that matters: a phrase resolved ``unique`` to an object
it does not name (the robot would act on it). Ambiguous and not-found answers are
*hedged*: safe, but a failure to ground. :func:`verdict` says which a grounding is,
given the objects the phrase truly names (known only in evaluation).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Literal, Optional

from unimanip.memory.sosg import SOSG, Node
from unimanip.perception.candidates import of_node
from unimanip.perception.query import Ambiguous, Match, QueryError, Seen, resolve


@dataclass
class Grounding:
    phrase: str
    kind: str
    """"unique", "ambiguous", "not_found" or "unparsed"."""
    node: Optional[Node] = None
    """The node, when ``kind == "unique"``."""
    candidates: list[Node] = field(default_factory=list)
    """The tied nodes (ambiguous) or everything seen (not found)."""
    score: float = 0.0
    message: str = ""

    @property
    def found(self) -> bool:
        return self.kind == "unique"

    def text(self) -> str:
        if self.found:
            return f"{self.node.id} ({self.message})"
        return f"{self.kind.replace('_', ' ')}: {self.message}"

    def to_dict(self) -> dict:
        return {"phrase": self.phrase, "kind": self.kind,
                "node": self.node.id if self.node is not None else None,
                "candidates": [n.id for n in self.candidates], "score": self.score,
                "message": self.message}


def seen_of(node: Node) -> Seen:
    """The query resolver's view of a node (id, label, colour, position, extents, and the
    categories the detector could not tell its label from)."""
    colour = node.physical.colour if node.physical.colour not in ("", "unknown") else None
    cands = of_node(node)
    return Seen(node.id, node.category, node.confidence, colour, node.position_m,
                node.kinematic.extents_m, rgb=node.physical.rgb, shape=node.physical.shape or "",
                candidates=cands.categories if cands is not None and cands.ambiguous else (),
                candidate_scores=tuple(s for _, s in cands.scores)
                if cands is not None and cands.ambiguous else ())


def ground(phrase: str, sosg: SOSG) -> Grounding:
    """Resolve ``phrase`` on the present nodes of ``sosg`` (see the module docstring)."""
    nodes = {n.id: n for n in sosg.nodes()}
    try:
        res = resolve(phrase, [seen_of(n) for n in nodes.values()])
    except QueryError as exc:
        return Grounding(phrase, "unparsed", message=str(exc))
    if isinstance(res, Match):
        return Grounding(phrase, "unique", nodes[res.seen.id], score=res.score,
                         message=res.reason)
    if isinstance(res, Ambiguous):
        return Grounding(phrase, "ambiguous", candidates=[nodes[s.id] for s in res.candidates],
                         message=res.why)
    return Grounding(phrase, "not_found", candidates=list(nodes.values()), message=res.message)


Verdict = Literal["right", "confident_wrong", "hedged"]


def verdict(g: Grounding, names: Callable[[Node], bool], referents: int = 1) -> Verdict:
    """How a grounding of a phrase did, given ``names(node)``: whether ``node`` is one of
    the ``referents`` objects the phrase truly names (evaluation only).

    ``right``: ``unique`` to a node the phrase names when it names one object, or
    ``ambiguous`` when it names several; ``confident_wrong``: ``unique`` to a node it
    does not name, or to one of several equal referents (a guess the robot would act
    on); ``hedged``: anything else (ambiguous or not found where one object was meant).
    """
    if g.found:
        return "right" if referents == 1 and names(g.node) else "confident_wrong"
    if referents > 1 and g.kind == "ambiguous":
        return "right"
    return "hedged"
