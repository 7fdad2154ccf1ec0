"""The detector backends, one registry fed by the ``unimanip.detectors`` entry points.

The built-ins are registered in pyproject.toml exactly as a third-party package would
register its own: ``classic`` (the offline default), ``yoloe`` and ``gdino-sam`` (user
weights), and ``oracle`` (simulator segmentation; evaluation upper bound only).
"""

from __future__ import annotations

from unimanip.perception.types import Detector
from unimanip.registry import Registry

DETECTORS: Registry[Detector] = Registry("unimanip.detectors", kind="detector")

DEFAULT_DETECTOR = "classic"


def get_detector(name: str = DEFAULT_DETECTOR, **kwargs) -> Detector:
    """Build the detector registered as ``name`` (keyword arguments go to its constructor)."""
    return DETECTORS.get(name, **kwargs)
