"""``insert``: a held object straight down into an opening (a peg into a slot)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from unimanip.agent.ops import Expect, ExpectKind, Op
from unimanip.memory.sosg import Node
from unimanip.tools.skills.base import Skill, SkillContext, distinct, node_of
from unimanip.tools.skills.ops import carry_op
from unimanip.tools.skills.pick_place import take

INSERT_DEPTH_M = 0.08
"""How far the object goes straight down from over the opening before it is let go,
metres (the slot guides it the rest of the way)."""


def insert_ops(obj: Node, ref: Node) -> list[Op]:
    """Insert: above the opening, straight down :data:`INSERT_DEPTH_M`, let go."""
    return [carry_op(obj, ref),
            Op(tool="operate", args={"frame": "base", "t": [0.0, 0.0, -INSERT_DEPTH_M],
                                     "gripper": "open"},
               expect=[Expect(kind=ExpectKind.IN, subject=obj.id, reference=ref.id)],
               why=f"lower {obj.id} into {ref.id} and let go")]


class InsertArgs(BaseModel):
    model_config = ConfigDict(extra="forbid")

    node: str = Field(description="Id of the object to insert, e.g. 'peg_1' (picked up "
                      "first unless already held).")
    into: str = Field(description="Id of the node with the opening (a slotted box, a holder).")


class Insert(Skill):
    name = "insert"
    description = ("Insert an object into an opening: grasp it (unless held), carry it over "
                   "the opening, lower it straight down 8 cm and let go.")
    Args = InsertArgs

    def compile(self, args, ctx: SkillContext) -> list[Op]:
        a = self.parse(args)
        distinct(self.name, a.node, a.into)
        obj, ref = node_of(ctx, a.node, self.name), node_of(ctx, a.into, self.name)
        return take(obj, ctx, self.name) + insert_ops(obj, ref)
