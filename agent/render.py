"""Pictures of the bi-level graph: the ALG's topology and a plan as an operational graph.

- :func:`alg_mermaid` / :func:`render_alg`: the compiled LangGraph's nodes and edges
  (conditional edges dashed) as mermaid text and as a PNG drawn with matplotlib (offline;
  langgraph's own PNG export calls a web service).
- :func:`render_plan`: the plan over the SOSG, the paper's operational graph: a transit
  op ``move_to`` is an edge e_ij from where the gripper is to the node it goes to, an
  ``operate`` a self-loop e_ii at the gripper's current node; edges are numbered in plan
  order and coloured by their verification outcome when the trace is given.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Optional, Sequence

from unimanip.plotting import pyplot, save_png

_LAYOUT = {"__start__": (0.0, 2.0), "perceive": (1.2, 2.0), "plan": (2.4, 2.0),
           "act": (3.6, 2.0), "verify": (4.8, 2.0), "reflect": (4.2, 0.8),
           "__end__": (6.0, 2.0)}


def alg_edges(compiled) -> list[tuple[str, str, bool]]:
    """(source, target, conditional) of the compiled graph."""
    g = compiled.get_graph()
    return [(e.source, e.target, bool(e.conditional)) for e in g.edges]


def alg_mermaid(compiled) -> str:
    return compiled.get_graph().draw_mermaid()


def render_alg(compiled, out_png: str | Path, title: str = "Agent Logic Graph") -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 3.2))
    edges = alg_edges(compiled)
    names = {n for e in edges for n in e[:2]}
    pos = {n: _LAYOUT.get(n, (len(_LAYOUT), 0.0)) for n in names}
    for src, dst, cond in edges:
        (x0, y0), (x1, y1) = pos[src], pos[dst]
        rad = 0.0
        if (dst, src) in {(a, b) for a, b, _ in edges}:
            rad = 0.35
        if src == "verify" and dst == "act":
            rad = -0.5
        if src == "plan" and dst == "__end__":
            rad = -0.3  # over the top, clear of act and verify
        ax.annotate("", xy=(x1, y1), xytext=(x0, y0),
                    arrowprops=dict(arrowstyle="-|>", lw=1.2, color="#555",
                                    linestyle="--" if cond else "-", shrinkA=30, shrinkB=30,
                                    connectionstyle=f"arc3,rad={rad}"))
    for n, (x, y) in pos.items():
        label = {"__start__": "START", "__end__": "END"}.get(n, n)
        colour = "#dddddd" if n.startswith("__") else "#9ecae1"
        ax.add_patch(plt.Circle((x, y), 0.38, color=colour, ec="#333", zorder=3))
        ax.text(x, y, label, ha="center", va="center", fontsize=9, zorder=4)
    ax.set_xlim(-0.6, 6.6)
    ax.set_ylim(0.2, 3.3)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(f"{title} (dashed: conditional edges)", fontsize=10)
    return save_png(fig, out_png)


def render_plan(plan: Sequence[dict[str, Any]], out_png: str | Path,
                trace: Optional[Sequence[dict[str, Any]]] = None, title: str = "") -> Path:
    """The plan's ops as an operational graph over the nodes they touch (see module doc)."""
    plt = pyplot()
    outcome: dict[int, bool] = {}
    for entry in trace or []:
        if entry.get("node") == "verify" and entry.get("step") is not None:
            outcome[int(entry["step"])] = bool(entry["verdict"]["success"])
    nodes = ["gripper"]
    for op in plan:
        n = op.get("args", {}).get("node")
        if n and n not in nodes:
            nodes.append(n)
    k = len(nodes)
    pos = {n: (math.cos(2 * math.pi * i / k + math.pi / 2), math.sin(2 * math.pi * i / k + math.pi / 2))
           for i, n in enumerate(nodes)}
    fig, ax = plt.subplots(figsize=(5.5, 5.0))
    here = "gripper"
    for i, op in enumerate(plan):
        step = int(op.get("step", i))
        colour = {True: "#2ca02c", False: "#d62728"}.get(outcome.get(step), "#555555")
        target = op.get("args", {}).get("node") if op.get("tool") == "move_to" else None
        label = f"{i + 1}. {_short(op)}"
        if target is None:  # a self-loop e_ii
            x, y = pos[here]
            ax.add_patch(plt.Circle((x, y + 0.16), 0.1, fill=False, ec=colour, lw=1.5))
            ax.text(x, y + 0.3 + 0.08 * i, label, ha="center", fontsize=7, color=colour)
            continue
        (x0, y0), (x1, y1) = pos[here], pos[target]
        ax.annotate("", xy=(x1, y1), xytext=(x0, y0),
                    arrowprops=dict(arrowstyle="-|>", lw=1.5, color=colour, shrinkA=18,
                                    shrinkB=18, connectionstyle="arc3,rad=0.15"))
        ax.text((x0 + x1) / 2, (y0 + y1) / 2 + 0.06 * (i % 3), label, fontsize=7,
                color=colour, ha="center")
        here = target
    for n, (x, y) in pos.items():
        ax.add_patch(plt.Circle((x, y), 0.14, color="#fdd0a2" if n != "gripper" else "#dddddd",
                                ec="#333", zorder=3))
        ax.text(x, y - 0.24, n, ha="center", fontsize=8)
    ax.set_xlim(-1.5, 1.5)
    ax.set_ylim(-1.5, 1.6)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(title or "plan as an operational graph (green: verified, red: failed)",
                 fontsize=9)
    return save_png(fig, out_png)


def _short(op: dict) -> str:
    a = op.get("args", {})
    if op.get("tool") == "move_to":
        what = "grasp" if a.get("grasp") else (f"release {a.get('relation', 'in')}"
                                                if a.get("release") else "go")
        return f"move_to {what}"
    return op.get("tool", "?")
