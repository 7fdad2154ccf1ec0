"""Learned open-vocabulary detector backends, on the user's own local weights.

* :class:`~unimanip.perception.backends.yoloe.YOLOEDetector` (``"yoloe"``): an
  ultralytics YOLOE segmentation checkpoint, prompted with class text embeddings.
* :class:`~unimanip.perception.backends.gdino_sam.GroundingDinoSamDetector`
  (``"gdino-sam"``): GroundingDINO boxes from a dot-separated text prompt, each box
  turned into a mask by SAM (both as local transformers checkpoints).

Nothing here downloads anything: a missing weights path is a :class:`PluginError`
that says where to put the files. The heavy runtimes (torch, ultralytics,
transformers) are imported only when a detector is built, so importing this package
(or either module) stays cheap; install them with ``pip install unimanip[models]``.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Iterable

import numpy as np

from unimanip.errors import PluginError

if TYPE_CHECKING:  # pragma: no cover
    from unimanip.perception.backends.gdino_sam import GroundingDinoSamDetector
    from unimanip.perception.backends.yoloe import YOLOEDetector

__all__ = ["YOLOEDetector", "GroundingDinoSamDetector", "normalize_queries"]

_LAZY = {
    "YOLOEDetector": "unimanip.perception.backends.yoloe",
    "GroundingDinoSamDetector": "unimanip.perception.backends.gdino_sam",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def normalize_queries(queries: Iterable[str]) -> list[str]:
    """Lower-case, whitespace-collapsed, de-duplicated queries, in their first order."""
    out: list[str] = []
    for q in queries:
        q = re.sub(r"\s+", " ", str(q)).strip().lower()
        if q and q not in out:
            out.append(q)
    return out


def require(module: str, backend: str):
    """Import ``module`` or raise a PluginError naming the extra that provides it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise PluginError(
            f"the {backend!r} detector needs {module!r}, which is not importable ({exc}); "
            "install the model extras with `pip install unimanip[models]`"
        ) from exc


def check_rgb(rgb: np.ndarray) -> np.ndarray:
    """The observation's (H, W, 3) uint8 RGB image, validated."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.shape[0] == 0 or rgb.shape[1] == 0:
        raise ValueError(f"obs.rgb must be (H, W, 3); got shape {rgb.shape}")
    if rgb.dtype != np.uint8:
        raise ValueError(f"obs.rgb must be uint8; got {rgb.dtype}")
    return rgb


def clip_box(box, width: int, height: int) -> np.ndarray:
    """(4,) float64 xyxy box clipped to the image [0, W] x [0, H]."""
    b = np.asarray(box, dtype=np.float64).reshape(4).copy()
    b[[0, 2]] = np.clip(b[[0, 2]], 0.0, float(width))
    b[[1, 3]] = np.clip(b[[1, 3]], 0.0, float(height))
    return b


def nms(boxes: np.ndarray, scores: np.ndarray, iou: float) -> np.ndarray:
    """Indices kept by greedy non-maximum suppression, best score first."""
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    order = np.argsort(-np.asarray(scores, dtype=np.float64), kind="stable")
    area = np.clip(boxes[:, 2] - boxes[:, 0], 0, None) * np.clip(boxes[:, 3] - boxes[:, 1], 0, None)
    keep: list[int] = []
    while order.size:
        i = int(order[0])
        keep.append(i)
        rest = order[1:]
        x0 = np.maximum(boxes[i, 0], boxes[rest, 0])
        y0 = np.maximum(boxes[i, 1], boxes[rest, 1])
        x1 = np.minimum(boxes[i, 2], boxes[rest, 2])
        y1 = np.minimum(boxes[i, 3], boxes[rest, 3])
        inter = np.clip(x1 - x0, 0, None) * np.clip(y1 - y0, 0, None)
        union = area[i] + area[rest] - inter
        ov = np.where(union > 0, inter / np.where(union > 0, union, 1.0), 0.0)
        order = rest[ov <= iou]
    return np.asarray(keep, dtype=int)
