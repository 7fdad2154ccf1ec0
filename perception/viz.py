"""Pictures of what perception found: masks, labels and confidences over the wrist frames."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from unimanip.embodiment import Observation
from unimanip.perception.pipeline import PerceptionResult
from unimanip.plotting import pyplot, save_png


def draw_detections(frames: Sequence[Observation], result: PerceptionResult,
                    out_png: str | Path, title: str = "") -> Path:
    """One panel per frame: the wrist RGB, each kept mask tinted, its box, node id,
    category and confidence; rejected proposals dashed. Oracle output is labelled."""
    from matplotlib.patches import Rectangle

    plt = pyplot()

    n = max(1, len(frames))
    fig, axes = plt.subplots(1, n, figsize=(5.2 * n, 4.4), dpi=110, squeeze=False)
    per_frame = _split_by_frame(frames, result)
    cmap = plt.get_cmap("tab10")
    for i, (ax, obs) in enumerate(zip(axes[0], frames)):
        img = obs.rgb.astype(float) / 255.0
        dets, rejected = per_frame[i]
        for k, d in enumerate(dets):
            colour = np.array(cmap(k % 10)[:3])
            m = d.proposal.mask
            if m is not None:
                img[m] = 0.55 * img[m] + 0.45 * colour
        ax.imshow(img)
        for k, d in enumerate(dets):
            colour = cmap(k % 10)
            x0, y0, x1, y1 = d.proposal.box_xyxy
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1.5, ec=colour))
            label = f"{d.node_id} {d.proposal.score:.2f}" + (" (cut)" if d.truncated else "")
            ax.text(x0, max(0, y0 - 3), label, color="white", fontsize=7,
                    bbox=dict(facecolor=colour, alpha=0.8, pad=1, lw=0))
        for p in rejected:
            x0, y0, x1, y1 = p.box_xyxy
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1, ec="white",
                                   ls="--"))
            ax.text(x0, y1 + 8, f"{p.label}? {p.score:.2f}", color="white", fontsize=6)
        ax.set_axis_off()
        ax.set_title(f"view {i + 1}", fontsize=8)
    head = title or f"perception: {result.backend}"
    if result.ground_truth:
        head += "  [ORACLE: simulator ground truth, evaluation only]"
    fig.suptitle(head, fontsize=9)
    return save_png(fig, out_png)


def _split_by_frame(frames, result):
    """Detections and rejections per frame, by the order the pipeline produced them."""
    out = [([], []) for _ in frames]
    if not frames:
        return out
    # The pipeline tags each proposal with the frame it came from.
    for d in result.detections:
        out[min(d.proposal.attributes.get("frame", 0), len(frames) - 1)][0].append(d)
    for p in result.rejected:
        out[min(p.attributes.get("frame", 0), len(frames) - 1)][1].append(p)
    return out
