"""Grounding a referring expression on the SOSG: one node, an ambiguity, or an absence.

``ground("the left plate", sosg)`` parses the phrase (:mod:`unimanip.perception.query`),
resolves it against the graph's present nodes and answers with a :class:`Grounding`:
``unique`` (the node, with why), ``ambiguous`` (the tied nodes and what to say to tell
them apart), ``not_found`` (what was seen instead) or ``unparsed`` (the phrase names no
object). Never a guess.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

from unimanip.memory.sosg import SOSG, Node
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
    """The query resolver's view of a node (id, label, colour, position, extents)."""
    colour = node.physical.colour if node.physical.colour not in ("", "unknown") else None
    return Seen(node.id, node.category, node.confidence, colour, node.position_m,
                node.kinematic.extents_m, rgb=node.physical.rgb)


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
