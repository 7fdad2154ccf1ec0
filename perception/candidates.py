"""Which categories an object could be: kept from the detector to the graph to grounding.

The classic detector scores every lexicon category against what it sees; where the
evidence does not separate the best from a runner-up (the likelihoods within
:data:`AMBIGUITY_RATIO` of each other), :func:`from_ranked` keeps both as a
:class:`~unimanip.perception.types.LabelCandidates`. The pipeline attaches it to the
SOSG node the observation folds into (:func:`attach`; several views of one object keep
what every view left open, :func:`merge`), and grounding reads it back
(:func:`of_node`) so that "the tomato" among two objects that could each be a tomato is
ambiguous, never the one whose label the tie happened to favour.

Where it is kept: in the node's own ``semantic.candidates`` (the SOSG's field for what
else an entity could be), so copies of the graph and its JSON form carry it.
"""

from __future__ import annotations

import logging
from typing import Any, Optional, Sequence

from unimanip.perception.types import LabelCandidates

log = logging.getLogger(__name__)

AMBIGUITY_RATIO = 0.7
"""Runners-up with at least this share of the best likelihood are not told apart.

Set from the lexicon's own scale of evidence, not tuned on any scene: the weakest cue
the lexicon counts against a category is a colour it only sometimes has (factor 0.6,
see :meth:`Lexicon.category_likelihood`), an extent 30 % outside its range is 0.6 too,
and a merely similar shape 0.35 or less. A ratio above 0.6 lets each of those separate
two categories on its own, while a second-listed shape (0.85) or a size a few per cent
outside a range does not."""

MAX_CANDIDATES = 4
"""At most this many categories are carried per object."""

def from_ranked(ranked: Sequence[tuple[str, float]],
                ratio: float = AMBIGUITY_RATIO) -> Optional[LabelCandidates]:
    """The candidates of a best-first ``[(category, likelihood), ...]`` list: the best
    and every runner-up with at least ``ratio`` of its likelihood (at most
    :data:`MAX_CANDIDATES`); None for an empty list or a best of 0."""
    if not ranked or ranked[0][1] <= 0:
        return None
    best = float(ranked[0][1])
    kept = tuple((str(c), round(float(s), 4)) for c, s in ranked[:MAX_CANDIDATES]
                 if float(s) >= ratio * best)
    return LabelCandidates(kept, float(ratio))


def merge(before: Optional[LabelCandidates], now: LabelCandidates,
          label: Optional[str] = None) -> LabelCandidates:
    """What two views of one object labelled ``label`` (default: ``now``'s best) left
    open: the categories both kept, ``label`` first, with ``now``'s scores; ``now``
    (``label`` first) when the earlier view did not keep ``label`` (the object was
    relabelled: that view was of something else)."""
    label = label or now.scores[0][0]
    scores = tuple(sorted(now.scores, key=lambda cs: cs[0] != label))   # label first
    if before is not None and label in before.categories:
        scores = tuple((c, s) for c, s in scores if c in before.categories)
    return LabelCandidates(scores, now.ratio)


def attach(node: Any, candidates: Optional[LabelCandidates]) -> None:
    """Record what SOSG ``node`` could be (None forgets it): the latest observation's
    candidates replace earlier ones, as its label does."""
    node.semantic.candidates = () if candidates is None else tuple(candidates.scores)


def of_node(node: Any) -> Optional[LabelCandidates]:
    """The candidates recorded for SOSG ``node``, if they still fit its label (a later
    view relabelled it without scores: the label alone stands); None otherwise."""
    scores = tuple(getattr(getattr(node, "semantic", None), "candidates", ()) or ())
    if not scores or node.category not in (c for c, _ in scores):
        return None
    return LabelCandidates(scores, AMBIGUITY_RATIO)
