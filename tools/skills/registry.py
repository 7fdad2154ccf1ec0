"""The skill library, one registry fed by the ``unimanip.skills`` entry points, and the
expansion of a plan's skill calls into tool ops.

The built-ins are registered in pyproject.toml exactly as a third-party package
registers its own. A plan op whose ``tool`` is a skill's name is replaced by the ops the
skill compiles (:func:`expand`); ``move_to``, ``operate`` and every other tool op stay
as they are, for the tools' own validation afterwards.
"""

from __future__ import annotations

import logging
from typing import Iterable, Optional, Sequence

from unimanip.agent.brains.base import ToolSpec
from unimanip.agent.ops import Op
from unimanip.errors import PluginError
from unimanip.registry import Registry
from unimanip.tools.skills.base import Skill, SkillContext, SkillError
from unimanip.tools.skills.ops import holding_after

log = logging.getLogger(__name__)

SKILLS: Registry[Skill] = Registry("unimanip.skills", kind="skill")


def get_skill(name: str) -> Skill:
    """The skill registered as ``name`` (PluginError listing the known ones)."""
    skill = SKILLS.get(name)
    if not isinstance(skill, Skill):
        raise PluginError(f"skill plugin {name!r} built a {type(skill).__name__}, not a "
                          "unimanip.tools.skills.base.Skill subclass")
    return skill


def skills(names: Optional[Iterable[str]] = None) -> dict[str, Skill]:
    """The registered skills by name; a plugin that fails is skipped with a warning (it
    must not take the built-ins down with it)."""
    out: dict[str, Skill] = {}
    for name in names or SKILLS.names():
        try:
            out[name] = get_skill(name)
        except PluginError as exc:
            log.warning("%s", exc)
    return out


def skill_specs(names: Optional[Iterable[str]] = None) -> list[ToolSpec]:
    """What a brain is told about the skills: one :class:`ToolSpec` each."""
    return [s.spec() for s in skills(names).values()]


def expand_indexed(plan_ops: Sequence[Op], ctx: SkillContext,
                   library: Optional[dict[str, Skill]] = None) -> list[tuple[int, Op]]:
    """Every op of ``plan_ops`` with skill calls replaced by their compiled ops, each
    paired with the index of the plan op it came from. What the hand holds is followed
    from op to op (``ctx.holding`` at the start), so a skill grasps only what is not in
    the hand already. A skill call's own ``expect`` entries are added to its last op.
    Raises SkillError naming the op index for a call that does not compile."""
    library = skills() if library is None else library
    holding = ctx.holding
    out: list[tuple[int, Op]] = []
    for i, raw in enumerate(plan_ops):
        op = raw if isinstance(raw, Op) else Op.model_validate(raw)
        skill = library.get(op.tool)
        if skill is None:
            compiled = [op]
        else:
            try:
                compiled = skill.compile(op.args, ctx.holding_now(holding))
            except SkillError as exc:
                raise SkillError(f"op {i}: {exc}") from None
            if compiled and op.expect:
                last = compiled[-1]
                last.expect = last.expect + [e for e in op.expect if e not in last.expect]
        for c in compiled:
            holding = holding_after(c, holding)
            out.append((i, c))
    return out


def expand(plan_ops: Sequence[Op], ctx: SkillContext,
           library: Optional[dict[str, Skill]] = None) -> list[Op]:
    """``plan_ops`` with every skill call replaced by the ops it compiles to for the
    robot of ``ctx.limits`` (see :func:`expand_indexed`); SkillError names the op."""
    return [op for _, op in expand_indexed(plan_ops, ctx, library)]
