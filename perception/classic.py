"""The ``classic`` detector: offline, no weights, from one RGB-D frame.

Depth segmentation finds the object candidates (table plane removed, the gripper's own
fingers ignored, objects split at depth and colour edges:
:mod:`unimanip.perception.segmentation`); each candidate's colour (CIELAB naming), shape
class and size (from its points) are scored against the lexicon's category priors
(:mod:`unimanip.perception.lexicon`), and the best category becomes its label. The
score is how well the best category fits, discounted when the runner-up fits almost as
well: an orange-coloured sphere is an orange with confidence, a brownish disc could be
a beige plate or a basket's floor and says so in its score. The categories the evidence
does not separate (likelihoods within :data:`~unimanip.perception.candidates.
AMBIGUITY_RATIO` of the best) travel with the proposal as ``attributes["candidates"]``
(:class:`~unimanip.perception.types.LabelCandidates`): the size priors cover real and
toy produce alike, so a red 5 cm sphere is an apple, a tomato or a strawberry, and
grounding is told so. What still tells look-alikes apart is scored too: shape, aspect,
colour, and the surface detail of a view that saw the object whole (its minority
colours and where they sit, :mod:`unimanip.perception.surface_cues`, against the
lexicon's ``accents``: a tomato's green calyx on top, a strawberry's seeds all over).

With queries, only candidates of the queried categories are proposed (the noun through
the lexicon, unseen nouns through its sentence embedder); without, everything seen is.
"""

from __future__ import annotations

import logging
from typing import Optional, Sequence

from unimanip.embodiment import Observation
from unimanip.perception.candidates import AMBIGUITY_RATIO, from_ranked
from unimanip.perception.lexicon import Lexicon, default_lexicon
from unimanip.perception.query import QueryError, parse_query
from unimanip.perception.segmentation import Candidate, SegmentationConfig, segment_objects
from unimanip.perception.surface_cues import SurfaceCues, surface_cues
from unimanip.perception.types import Proposal

log = logging.getLogger(__name__)


class ClassicDetector:
    """Depth segmentation + colour/shape/size against the lexicon's priors."""

    name = "classic"
    ground_truth = False

    def __init__(self, lexicon: Optional[Lexicon] = None,
                 segmentation: Optional[SegmentationConfig] = None,
                 min_fit: float = 0.02, ambiguity_ratio: float = AMBIGUITY_RATIO) -> None:
        self.lexicon = lexicon or default_lexicon()
        self.segmentation = segmentation or SegmentationConfig()
        self.min_fit = min_fit
        """Candidates whose best category fits worse than this are not proposed at all."""
        self.ambiguity_ratio = ambiguity_ratio
        """Runners-up with at least this share of the best fit are carried as candidates."""

    def detect(self, obs: Observation, queries: Sequence[str] = ()) -> list[Proposal]:
        wanted = self._wanted(queries)
        out = []
        for cand in segment_objects(obs, self.segmentation):
            ranked = self._rank(cand)
            if not ranked or ranked[0][1] < self.min_fit:
                continue
            if wanted is not None:
                ranked = [(c, s) for c, s in ranked if c in wanted] + \
                         [(c, s) for c, s in ranked if c not in wanted]
                if ranked[0][0] not in wanted or ranked[0][1] < 0.3 * self._best(cand):
                    continue
            label, fit = ranked[0]
            runner = ranked[1][1] if len(ranked) > 1 else 0.0
            score = fit * fit / (fit + runner) if fit + runner > 0 else 0.0
            prop = self._proposal(cand, label, score, ranked[:3], " ".join(queries))
            prop.attributes["candidates"] = from_ranked(ranked, self.ambiguity_ratio)
            out.append(prop)
        return out

    def _rank(self, cand: Candidate) -> list[tuple[str, float]]:
        # The outline says round or rectangular only when the view saw all of it, and so
        # does the surface detail (a cut view may have lost the calyx at its end).
        whole = not (cand.truncated or cand.occluded)
        fill = cand.geometry.footprint_fill if whole else None
        surface = self._surface(cand) if whole else None
        return self.lexicon.rank_categories(cand.shape, cand.geometry.extents_m, cand.colour,
                                            fill, surface)

    @staticmethod
    def _surface(cand: Candidate) -> Optional[SurfaceCues]:
        """The segment's minority surface colours and where they sit (a calyx on top,
        seeds all over), or None when its pixels give none."""
        if len(cand.rgb) == 0 or len(cand.rgb) != len(cand.points_m):
            return None
        try:
            return surface_cues(cand.rgb, cand.points_m[:, 2] - cand.support_z_m, cand.points_m)
        except ValueError as exc:   # malformed pixels: no cue, not no object
            log.debug("no surface cues for a segment: %s", exc)
            return None

    def _best(self, cand: Candidate) -> float:
        ranked = self._rank(cand)
        return ranked[0][1] if ranked else 0.0

    def _wanted(self, queries: Sequence[str]) -> Optional[set[str]]:
        if not queries:
            return None
        wanted: set[str] = set()
        for q in queries:
            try:
                noun = parse_query(q, self.lexicon).noun
            except QueryError:
                continue
            if not noun:
                return None  # "the red one": any category
            m = self.lexicon.resolve_noun(noun)
            if m.category:
                wanted.add(m.category)
                wanted.update(a for a, _ in (m.alternatives or [])[:2] if isinstance(a, str))
        return wanted or None

    def _proposal(self, cand: Candidate, label: str, score: float, top, query: str) -> Proposal:
        g = cand.geometry
        return Proposal(
            label=label, score=float(min(1.0, score)), box_xyxy=cand.box_xyxy, mask=cand.mask,
            query=query, backend=self.name,
            attributes={"colour": cand.colour, "rgb": g.mean_rgb, "shape": cand.shape,
                        "shape_scores": cand.shape_scores, "geometry": g,
                        "category_scores": {c: round(float(s), 3) for c, s in top},
                        "role": self.lexicon.get(label).role, "truncated": cand.truncated,
                        "occluded": cand.occluded,
                        "material": self.lexicon.get(label).material
                        if hasattr(self.lexicon.get(label), "material") else ""})
