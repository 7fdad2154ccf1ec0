"""Named regions of the table workspace, agent side (pure geometry, no simulation).

Everything is in the robot's base frame F_b, metres: +x away from the robot, +y to its
left, z up, the table top at z = 0. The *workspace* is an axis-aligned box on the table
(a task parameter, like Code-as-Policies' table bounds; not the ground truth of any
object). Its 3 x 3 grid of equal cells are the nine regions: the far row (high x) is
``top``, the near row ``bottom``; the column at high y is ``left``, at low y ``right``::

    top_left     top_center     top_right        (far from the robot, +x)
    middle_left  center         middle_right
    bottom_left  bottom_center  bottom_right     (near the robot)

This is the same split as ``unimanip.sim.regions.region_box`` (which the simulated judge
uses, with the sim's own region names); the agent never imports ``unimanip.sim``, so the
split is repeated here. Where the agent's workspace comes from: the tool context's
``workspace`` (:class:`unimanip.tools.base.ToolContext`; a simulated episode sets it to
the scene's ``Scene.workspace_region()``), else :func:`default_workspace`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, Optional, get_args

import numpy as np

RegionName = Literal["top_left", "top_center", "top_right",
                     "middle_left", "center", "middle_right",
                     "bottom_left", "bottom_center", "bottom_right"]
REGIONS: tuple[str, ...] = get_args(RegionName)
"""The nine region names, far row first, left column first."""

_ROW = {"top": 2, "middle": 1, "center": 1, "bottom": 0}
"""Row of a region word along x, 0 = near the robot."""
_COL = {"left": 2, "center": 1, "right": 0}
"""Column of a region word along y, 0 = low y (the robot's right)."""


@dataclass(frozen=True)
class Workspace:
    """An axis-aligned box on the table top: x and y as (low, high), F_b, metres."""

    x_m: tuple[float, float]
    y_m: tuple[float, float]
    frame: str = "F_b"

    def __post_init__(self) -> None:
        x0, x1 = (float(v) for v in self.x_m)
        y0, y1 = (float(v) for v in self.y_m)
        if not (np.isfinite([x0, x1, y0, y1]).all() and x0 < x1 and y0 < y1):
            raise ValueError(f"workspace bounds must be finite (low, high) with low < high, "
                             f"got x={self.x_m}, y={self.y_m}")
        object.__setattr__(self, "x_m", (x0, x1))
        object.__setattr__(self, "y_m", (y0, y1))

    @classmethod
    def from_box(cls, box: Any) -> "Workspace":
        """From anything with ``x`` and ``y`` (low, high) bounds (a sim ``Region``)."""
        return cls(tuple(box.x), tuple(box.y))

    def contains(self, xy) -> bool:
        return bool(self.x_m[0] <= float(xy[0]) <= self.x_m[1]
                    and self.y_m[0] <= float(xy[1]) <= self.y_m[1])


def default_workspace() -> Workspace:
    """The workspace used when the task does not give one: x 0.24-0.52 m, y +-0.24 m.

    Where it comes from, honestly: it is the default placement region of the simulated
    scenes (``unimanip.sim.scene.Region``'s defaults, copied here because the agent does
    not import the sim), i.e. the table area in front of the robot that the built-in
    A1's observation pose looks at (its camera's optical axis passes through (0.38, 0, 0))
    and that lies within its reach (0.15-0.50 m from the base axis). It is not measured
    from the scene, and for the RM65 (reach 0.38 m) its far corners are out of reach."""
    return Workspace((0.24, 0.52), (-0.24, 0.24))


def _cell(name: str) -> tuple[int, int]:
    """(row along x, column along y) of a region name, 0 = low end."""
    if name not in REGIONS:
        raise ValueError(f"unknown region {name!r}; known: {', '.join(REGIONS)}")
    if name == "center":
        return 1, 1
    row, col = name.split("_")
    return _ROW[row], _COL[col]


def region_box(name: str, ws: Optional[Workspace] = None
               ) -> tuple[tuple[float, float], tuple[float, float]]:
    """((x_lo, x_hi), (y_lo, y_hi)) of a named region of ``ws`` (default:
    :func:`default_workspace`), F_b, metres."""
    ws = ws or default_workspace()
    row, col = _cell(name)
    (x0, x1), (y0, y1) = ws.x_m, ws.y_m
    xs = (x0, x0 + (x1 - x0) / 3, x1 - (x1 - x0) / 3, x1)   # the far edges exactly
    ys = (y0, y0 + (y1 - y0) / 3, y1 - (y1 - y0) / 3, y1)
    return (xs[row], xs[row + 1]), (ys[col], ys[col + 1])


def region_centre(name: str, ws: Optional[Workspace] = None) -> np.ndarray:
    """The centre (x, y) of a named region, F_b, metres (shape (2,))."""
    (x0, x1), (y0, y1) = region_box(name, ws)
    return np.array([(x0 + x1) / 2, (y0 + y1) / 2])


def workspace_of(ctx: Any) -> Workspace:
    """The workspace a tool context carries (``ctx.workspace``), else the default."""
    ws = getattr(ctx, "workspace", None)
    return ws if isinstance(ws, Workspace) else default_workspace()


def in_region(xy, name: str, ws: Optional[Workspace] = None) -> bool:
    """Whether the point ``xy`` (F_b, metres) lies in the named region of ``ws``."""
    (x0, x1), (y0, y1) = region_box(name, ws)
    return bool(x0 <= float(xy[0]) <= x1 and y0 <= float(xy[1]) <= y1)
