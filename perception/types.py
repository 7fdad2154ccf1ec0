"""The values that cross perception's module boundaries.

A detector backend turns one wrist frame and text queries into :class:`Proposal` s (a
label, a confidence, a box and, when it can, a pixel mask). The pipeline refines each
kept proposal into a mask, lifts it to 3-D with the depth (:class:`ObjectGeometry`,
base frame F_b, metres) and inserts or updates a node of the Semantic-Operational State
Graph. Perception sees only the Observation (RGB, depth, intrinsics, camera pose) and the
text; it never imports the simulator (the ``oracle`` backend lives in ``unimanip.sim``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Protocol, Sequence, runtime_checkable

import numpy as np

from unimanip.embodiment import Observation


@dataclass
class Proposal:
    """One candidate region for a query, in image coordinates of the wrist frame."""

    label: str
    """Category the backend assigns, lower case (``"orange"``, ``"plate"``)."""
    score: float
    """Confidence in [0, 1] that the region is ``label``."""
    box_xyxy: np.ndarray
    """(4,) float pixel box [x0, y0, x1, y1] (x right, y down, exclusive max)."""
    mask: Optional[np.ndarray] = None
    """(H, W) bool pixel mask, or None when the backend gives boxes only."""
    query: str = ""
    """The text query this proposal answers (empty for an unprompted scan)."""
    backend: str = ""
    """Name of the detector that produced it (``"classic"``, ``"oracle"``, ...)."""
    attributes: dict = field(default_factory=dict)
    """Backend extras: colour name, shape class, the category scores, ..."""


@dataclass(frozen=True)
class LabelCandidates:
    """The categories one object's evidence does not tell apart, best first.

    A detector that scores every category (the classic one) keeps the runners-up whose
    likelihood is within its stated ratio of the best: a red 5 cm sphere is an apple, a
    tomato or a strawberry as far as shape, size and one colour name go. Grounding a
    phrase that names one of them then answers "ambiguous" with the objects it could
    be, rather than trusting the label's tie order.
    """

    scores: tuple[tuple[str, float], ...]
    """``(category, likelihood)`` pairs, best first; the first is the object's label."""
    ratio: float
    """The runners-up kept have at least this share of the best likelihood."""

    @property
    def categories(self) -> tuple[str, ...]:
        """The candidate category names, best first."""
        return tuple(c for c, _ in self.scores)

    @property
    def ambiguous(self) -> bool:
        """True when the evidence leaves more than one category."""
        return len(self.scores) > 1

    def text(self) -> str:
        """``"apple 0.82 / tomato 0.80"``."""
        return " / ".join(f"{c} {s:.2f}" for c, s in self.scores)


@runtime_checkable
class Detector(Protocol):
    """An open-vocabulary detector backend (registered under ``unimanip.detectors``)."""

    name: str
    """Registry name; ``"oracle"`` marks evaluation-only ground truth."""
    ground_truth: bool
    """True only for the oracle: every output that used it must say so."""

    def detect(self, obs: Observation, queries: Sequence[str] = ()) -> list[Proposal]:
        """Proposals in ``obs`` for the text ``queries`` (all it can see when empty)."""
        ...


@dataclass
class ObjectGeometry:
    """An object's 3-D estimate from its masked depth, base frame F_b, metres."""

    centroid_m: np.ndarray
    """(3,) centre: in xy the middle of the robust footprint box, in z the middle of
    [support, top] (a top-down view sees no bottom)."""
    extents_m: np.ndarray
    """(3,) full side lengths along ``axes`` (x = longest horizontal, z = up)."""
    axes: np.ndarray
    """(3, 3) columns: the object's principal horizontal axis, the other horizontal
    axis, and base +z (a right-handed rotation)."""
    grasp_T: np.ndarray
    """(4, 4) top-down tcp grasp pose: approach (+z) down, fingers closing across the
    narrow horizontal axis, at the height of the object's middle."""
    aperture_m: float
    """Width the fingers must close over (the narrow horizontal extent), metres."""
    top_z_m: float
    """Height of the highest inlier point, metres."""
    n_points: int
    """Inlier points used."""
    mean_rgb: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """(3,) mean colour of the masked pixels, 0-255."""
    footprint_fill: float = float("nan")
    """Convex-hull area of the footprint over its box's area: ~1 for a rectangular
    outline, ~0.785 for a round or elliptical one; meaningful only for a view that saw
    the object whole (:func:`unimanip.perception.geometry.footprint_fill`)."""
    footprint_solidity: float = float("nan")
    """Share of the footprint's convex hull its points cover: ~1 for solid things, about
    half for a bar on posts (:func:`unimanip.perception.geometry.footprint_solidity`)."""

    @property
    def pose(self) -> np.ndarray:
        """(4, 4) object pose: ``axes`` at ``centroid_m``."""
        T = np.eye(4)
        T[:3, :3] = self.axes
        T[:3, 3] = self.centroid_m
        return T
