"""The op builders every skill (and the ``rule`` brain's repairs) composes: a grasp, a
release, a carry over a node, and the small geometric helpers they share.

Each returns :class:`~unimanip.agent.ops.Op` values with the post-conditions the
verifier checks afterwards. Node positions are in the base frame F_b, metres.
"""

from __future__ import annotations

import math
from typing import Optional

from unimanip.agent.ops import Expect, ExpectKind, Op
from unimanip.memory.sosg import Node, Role

GRASP_CALL_ARGS = ("node", "grasp", "release")
"""move_to arguments that say what a call does, not how (see :func:`extra_args`)."""


def grasp_op(node: Node, why: str = "", **extra) -> Op:
    """``move_to(node, grasp)``, expecting the node held; ``extra`` shapes the grasp
    (``lean_rad``, ``yaw_rad``, ``lower_m``, ``aperture_m``, ``offset_m``)."""
    return Op(tool="move_to", args={"node": node.id, "grasp": True, **extra},
              expect=[Expect(kind=ExpectKind.HOLDING, subject=node.id)], why=why)


def release_op(obj: Node, ref: Node, relation: str, why: str = "", **extra) -> Op:
    """``move_to(ref, release, relation)`` with ``obj`` in hand, expecting ``obj``
    ``relation`` ``ref`` and the hand empty; ``extra`` e.g. ``offset_m`` (the spot)."""
    return Op(tool="move_to", args={"node": ref.id, "release": True, "relation": relation,
                                    **extra},
              expect=[Expect(kind=ExpectKind(relation), subject=obj.id, reference=ref.id),
                      Expect(kind=ExpectKind.RELEASED)], why=why)


def carry_op(obj: Node, ref: Node) -> Op:
    """Over ``ref`` with ``obj`` in hand (still held on arrival: a slip shows here)."""
    return Op(tool="move_to", args={"node": ref.id},
              expect=[Expect(kind=ExpectKind.HOLDING, subject=obj.id)], why=f"above {ref.id}")


def extra_args(args: dict) -> dict:
    """A move_to call's shaping arguments: all but node, grasp and release."""
    return {k: v for k, v in args.items() if k not in GRASP_CALL_ARGS}


def resolve_relation(word: str, ref: Node) -> str:
    """The release relation for a relation word and the reference it is about: ``to``
    means ``in`` a container (or a drawer: an articulated node with a handle) and
    ``near`` anything else; ``in`` something that holds nothing (a cube) means ``on`` it."""
    holds = ref.role is Role.CONTAINER or (ref.role is Role.ARTICULATED and any(
        "drawer" in p.name.lower() or "handle" in p.name.lower() for p in ref.parts))
    if word == "to":
        return "in" if holds else "near"
    if word == "in" and not holds:
        return "on"
    return word


def radial_rad(node: Node) -> float:
    """Direction from the base's axis to ``node`` in the horizontal plane, radians."""
    return math.atan2(float(node.position_m[1]), float(node.position_m[0]))


def holding_after(op: Op, holding: Optional[str]) -> Optional[str]:
    """What the hand holds after ``op`` if it works, given it held ``holding`` before
    (a node id or None): a grasp takes its node (a handle grasp holds nothing that
    moves with the hand afterwards, but the op after it lets go), a release or an
    opening gripper lets go."""
    a = op.args
    if op.tool == "move_to" and a.get("grasp"):
        return a.get("node")
    if op.tool == "move_to" and a.get("release"):
        return None
    if op.tool == "operate" and a.get("gripper") == "open":
        return None
    return holding
