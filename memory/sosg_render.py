"""A top-down picture of the SOSG: nodes as their rotated footprints, edges as labelled arrows.

The map is drawn in the robot base frame F_b as the robot sees it: +x (forward) up the
page, +y (the robot's left) to the left of the page, metres on both axes, the base at the
origin. Each present node is its extents' rectangle rotated by its yaw, filled with its
colour and labelled with its id; gone nodes are faint dotted outlines at their last pose;
nodes from the evaluation-only oracle backend have a dashed red outline and "(oracle GT)".
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from unimanip.memory.sosg import ROBOT_ID, SOSG, Node, Relation, SYMMETRIC

log = logging.getLogger(__name__)

_ORACLE_COLOUR = "#d62728"


def _page(xy_b: np.ndarray) -> np.ndarray:
    """F_b (x, y) points -> page (horizontal, vertical) = (y, x); the horizontal axis is
    inverted when drawn so that +y (robot's left) is on the left."""
    xy_b = np.asarray(xy_b, dtype=float).reshape(-1, 2)
    return xy_b[:, ::-1]


def footprint_rectangle_xy(node: Node) -> np.ndarray:
    """(4, 2) corners in F_b (x, y) of the node's x-y extents rotated by its yaw."""
    k = node.kinematic
    c, s = np.cos(k.yaw_rad), np.sin(k.yaw_rad)
    hx, hy = k.extents_m[0] / 2.0, k.extents_m[1] / 2.0
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    R = np.array([[c, -s], [s, c]])
    return local @ R.T + k.pose[:2, 3]


def render_sosg(sosg: SOSG, out_png: str | Path, title: str = "") -> Path:
    """Write a top-down PNG map of ``sosg`` to ``out_png`` (parents created); return its path."""
    from matplotlib.patches import Polygon

    from unimanip.plotting import pyplot, save_png

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 6.4), dpi=110)
    try:
        everything = list(sosg)
        # Largest first so that a table or tray does not hide what stands on it, and lower
        # first so that the top of a stack is what shows.
        order = sorted(everything, key=lambda n: (-float(np.prod(n.kinematic.extents_m[:2])),
                                                  float(n.kinematic.pose[2, 3])))
        pts = [np.zeros((1, 2))]  # the base, so the robot's position is always in view
        placed: list[np.ndarray] = []
        for z, n in enumerate(order):
            corners = _page(footprint_rectangle_xy(n))
            pts.append(corners)
            style = dict(facecolor=np.clip(n.physical.rgb / 255.0, 0, 1), alpha=0.85,
                         edgecolor="black", linewidth=1.0, linestyle="-")
            label = n.id
            if n.ground_truth:
                style.update(edgecolor=_ORACLE_COLOUR, linewidth=2.0, linestyle="--")
                label += " (oracle GT)"
            if not n.present:
                style.update(alpha=0.15, linestyle=":")
                label += " (gone)"
            ax.add_patch(Polygon(corners, closed=True, zorder=1 + z, **style))
            cx, cy = _page(n.kinematic.pose[:2, 3])[0]
            # Stacked or touching objects share a spot: step their labels down a line each.
            crowd = sum(np.hypot(cx - q[0], cy - q[1]) < 0.03 for q in placed)
            placed.append(np.array([cx, cy]))
            ax.annotate(label, (cx, cy), xytext=(0, -10 - 11 * crowd), textcoords="offset points",
                        ha="center", va="top", fontsize=7, zorder=100,
                        color=_ORACLE_COLOUR if n.ground_truth else "black",
                        bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none",
                                  alpha=0.7))

        def centre(node_id: str) -> np.ndarray:
            if node_id == ROBOT_ID:
                return np.zeros(2)
            return _page(sosg.get(node_id).kinematic.pose[:2, 3])[0]

        for e in sosg.edges():
            a, b = centre(e.source_id), centre(e.target_id)
            arrow = "<->" if e.relation in SYMMETRIC else "->"
            colour = {Relation.IN: "tab:blue", Relation.ON: "tab:green",
                      Relation.HOLDING: "tab:purple"}.get(e.relation, "0.35")
            ax.annotate("", xy=b, xytext=a, zorder=90,
                        arrowprops=dict(arrowstyle=arrow, color=colour, lw=1.2,
                                        shrinkA=4, shrinkB=4,
                                        connectionstyle="arc3,rad=0.25"))
            mid = (a + b) / 2.0
            ax.annotate(e.relation.value, mid, xytext=(4, 4), textcoords="offset points",
                        fontsize=7, color=colour, zorder=95)

        ax.plot([0.0], [0.0], marker="^", color="black", markersize=9, zorder=99)
        ax.annotate("robot base", (0.0, 0.0), xytext=(6, -4), textcoords="offset points",
                    fontsize=7)
        allp = np.vstack(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        pad = 0.05 + 0.05 * float(np.max(hi - lo))
        ax.set_xlim(hi[0] + pad, lo[0] - pad)  # inverted: +y (robot's left) on the left
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal")
        ax.grid(True, linewidth=0.3, alpha=0.5)
        ax.set_xlabel("y in F_b (m), +y = robot's left")
        ax.set_ylabel("x in F_b (m), forward")
        head = f"{title} — " if title else ""
        ax.set_title(f"{head}SOSG top-down: {len(sosg.nodes())} nodes, "
                     f"{len(sosg.edges())} edges", fontsize=9)
        if any(n.ground_truth for n in everything):
            fig.text(0.01, 0.01, "dashed red = oracle ground truth (evaluation only)",
                     fontsize=7, color=_ORACLE_COLOUR)
    except BaseException:
        plt.close(fig)
        raise
    out = save_png(fig, out_png)
    log.debug("SOSG picture written to %s", out)
    return out


__all__ = ["footprint_rectangle_xy", "render_sosg"]
