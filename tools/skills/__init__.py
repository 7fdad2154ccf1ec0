"""The skill library: pick, place, stack, insert, pour, press, open/close a drawer, push,
pull -- calls that compile into ``move_to`` / ``operate`` ops with the robot's own limits,
for every brain (see :mod:`unimanip.tools.skills.base`)."""

from unimanip.tools.skills.base import Skill, SkillContext, SkillError
from unimanip.tools.skills.limits import RobotLimits
from unimanip.tools.skills.registry import (SKILLS, expand, expand_indexed, get_skill,
                                            skill_specs, skills)

__all__ = ["SKILLS", "RobotLimits", "Skill", "SkillContext", "SkillError", "expand",
           "expand_indexed", "get_skill", "skill_specs", "skills"]
