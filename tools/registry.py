"""The tool plugins, one registry fed by the ``unimanip.tools`` entry points.

The built-ins (``move_to``, ``operate``) are registered in pyproject.toml exactly as a
third-party package registers its own. :func:`toolset` gives the tools an embodiment
can use (|T_fixed| = 2 for a fixed arm).
"""

from __future__ import annotations

import logging

from unimanip.embodiment import Embodiment
from unimanip.errors import PluginError
from unimanip.registry import Registry
from unimanip.tools.base import Tool

log = logging.getLogger(__name__)

TOOLS: Registry[Tool] = Registry("unimanip.tools", kind="tool")


def get_tool(name: str) -> Tool:
    tool = TOOLS.get(name)
    if not isinstance(tool, Tool):
        raise PluginError(f"tool plugin {name!r} built a {type(tool).__name__}, not a "
                          "unimanip.tools.base.Tool subclass")
    return tool


def toolset(body: Embodiment, names: list[str] | None = None) -> dict[str, Tool]:
    """The registered tools ``body`` can use, by name. A plugin that fails is skipped
    with a warning (it must not take the built-ins down with it)."""
    out: dict[str, Tool] = {}
    for name in names or TOOLS.names():
        try:
            tool = get_tool(name)
        except PluginError as exc:
            log.warning("%s", exc)
            continue
        if tool.available(body):
            out[name] = tool
    return out
