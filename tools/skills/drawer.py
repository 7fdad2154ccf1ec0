"""``open`` and ``close``: a drawer pulled or pushed by its handle (a node's part whose
name says "handle"; move_to grasps the handle of a node that has one)."""

from __future__ import annotations

from typing import Optional

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from unimanip.agent.ops import Expect, ExpectKind, Op
from unimanip.memory.sosg import Node, Part
from unimanip.tools.skills.base import Skill, SkillContext, SkillError, hand_free, node_of

DRAWER_PLAY_M = 0.006
"""Extra push when closing a drawer, metres (see :func:`drawer_ops`)."""
DRAWER_STROKE_M = 0.12
"""How far a drawer's handle is pulled to open it (pushed to close it when perception
did not measure how far it is out), metres."""


def handle_of(node: Node) -> Optional[Part]:
    """The node's first part named as a handle, or None."""
    return next((p for p in node.parts if "handle" in p.name.lower()), None)


def drawer_ops(node: Node, action: str) -> list[Op]:
    """Grasp the handle of ``node`` and pull it (``action="open"``) or push it
    (``"close"``) along the drawer's opening direction, letting go at the end.

    The opening direction is the handle's grasp frame's y when perception measured it,
    else -x (a cabinet facing the robot). Without a handle part the move is the same
    and only the pose is checked (the ``rule`` brain's fallback; the skills refuse).
    """
    state = "open" if action == "open" else "closed"
    handle = handle_of(node)
    opening = np.array([-1.0, 0.0, 0.0]) if handle is None or handle.pose is None else \
        np.asarray(handle.pose[:3, 1], dtype=float)
    if action == "open":
        stroke = DRAWER_STROKE_M
    elif handle is not None and handle.travel_m is not None:
        # Push back as far as perception measured it out, and a little more for the
        # bar's play between the force-limited pads; much more drives the hand into
        # the cabinet's front.
        stroke = -(handle.travel_m + DRAWER_PLAY_M)
    else:
        stroke = -DRAWER_STROKE_M
    t = stroke * opening
    expect = [Expect(kind=ExpectKind.PART_STATE, subject=node.id, part=handle.name, state=state)] \
        if handle else [Expect(kind=ExpectKind.POSE_REACHED)]
    return [Op(tool="move_to", args={"node": node.id, "grasp": True},
               why=f"grasp the handle of {node.id}"),
            Op(tool="operate", args={"frame": "base", "t": [round(float(v), 3) for v in t],
                                     "gripper": "open"},
               expect=expect, why=f"{action} {node.id}")]


class DrawerArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    node: str = Field(description="Id of the node with the drawer (a cabinet), e.g. "
                      "'cabinet_1'; it must have a drawer handle part.")


class _Drawer(Skill):
    Args = DrawerArgs

    def compile(self, args, ctx: SkillContext) -> list[Op]:
        a = self.parse(args)
        node = node_of(ctx, a.node, self.name)
        if handle_of(node) is None:
            parts = ", ".join(p.name for p in node.parts) or "none"
            raise SkillError(f"{self.name}: {node.id} has no handle part to {self.name} it by "
                             f"(its parts: {parts}); look at it again, or choose the node "
                             "with the drawer")
        hand_free(ctx, self.name, "the fingers grasp the handle")
        return drawer_ops(node, self.name)


class OpenDrawer(_Drawer):
    name = "open"
    description = ("Open a drawer: grasp its handle, pull it 12 cm along the drawer's "
                   "opening direction, let go.")


class CloseDrawer(_Drawer):
    name = "close"
    description = ("Close a drawer: grasp its handle, push it back in (as far as it was "
                   "seen out, else 12 cm), let go.")
