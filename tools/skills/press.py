"""``press``: close the fingers into a pad over a button, press it down, let it back up."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from unimanip.agent.ops import Op
from unimanip.memory.sosg import Node
from unimanip.tools.skills.base import Skill, SkillContext, hand_free, node_of
from unimanip.tools.skills.limits import RobotLimits

PRESS_DEPTH_M = 0.014
"""How far below a button's seen top the fingertips press, metres: a push button's
travel is about a centimetre, and 4 mm more still reaches the end of it when the
camera's calibration puts the top a few millimetres high (the cap stops at its
housing; 9.5 mm missed 3 of 8 presses under a 5 mm hand-eye error)."""
ABOVE_TRANSIT_Z_M = 0.20
"""move_to without grasp stops with the tcp this high (its ``TRANSIT_Z_M``), metres ..."""
ABOVE_TOP_M = 0.10
"""... or this far over the node's top when that is higher, metres."""


def press_ops(node: Node, limits: RobotLimits = RobotLimits()) -> list[Op]:
    """Above the button, fingers closed into one flat pad (its face
    ``fingertip_past_tcp_m`` past the tcp), straight down to :data:`PRESS_DEPTH_M`
    below the cap's top, straight back up."""
    top = float(node.position_m[2] + node.kinematic.extents_m[2] / 2)
    above = max(ABOVE_TRANSIT_Z_M, top + ABOVE_TOP_M)
    dz = round(above - (top - PRESS_DEPTH_M + limits.fingertip_past_tcp_m), 3)
    return [Op(tool="move_to", args={"node": node.id}, why=f"above {node.id}"),
            Op(tool="operate", args={"gripper": "close"}, why="close the fingers into a pad"),
            Op(tool="operate", args={"frame": "base", "t": [0.0, 0.0, -dz]}, why="press down"),
            Op(tool="operate", args={"frame": "base", "t": [0.0, 0.0, dz]},
               why="let it spring back")]


class PressArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    node: str = Field(description="Id of the button (or switch) to press, e.g. 'button_1'.")


class Press(Skill):
    name = "press"
    description = ("Press a button: over it, close the fingers into a pad, press straight "
                   "down 1.4 cm past its top, come back up. The hand must be empty.")
    Args = PressArgs

    def compile(self, args, ctx: SkillContext) -> list[Op]:
        a = self.parse(args)
        node = node_of(ctx, a.node, self.name)
        hand_free(ctx, self.name, "the fingers close into a pad to press")
        return press_ops(node, ctx.limits)
