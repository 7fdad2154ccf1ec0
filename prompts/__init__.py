"""Prompt templates of the chat-model brains (``plan``, ``verify``, ``reflect``).

A template is a Markdown file shipped as package data. Its text before the line
``<!-- user -->`` is the system message, the rest the user message. Placeholders are
``{{name}}``; a section ``{{#name}}...{{/name}}`` is kept only when ``name`` is non-empty
(the refused-answer feedback, the retrieved experience). Single braces are left alone,
so the templates can show JSON examples verbatim.
"""

from __future__ import annotations

import re
from importlib import resources
from typing import Mapping

from unimanip.errors import ConfigError

USER_MARKER = "<!-- user -->"
TEMPLATES = ("plan", "verify", "reflect")

_SECTION = re.compile(r"\{\{#(\w+)\}\}\n?(.*?)\{\{/\1\}\}\n?", re.DOTALL)
_PLACEHOLDER = re.compile(r"\{\{(\w+)\}\}")
_COMMENT = re.compile(r"<!--(?!\s*user\s*-->).*?-->\n?", re.DOTALL)


class PromptError(ConfigError):
    """A prompt template is missing, malformed, or was rendered without a value."""


def load_template(name: str) -> str:
    """The raw text of template ``name`` (``"plan"``, ``"verify"``, ``"reflect"``)."""
    try:
        return resources.files(__name__).joinpath(f"{name}.md").read_text(encoding="utf-8")
    except (FileNotFoundError, OSError) as e:
        raise PromptError(f"no prompt template {name!r} in unimanip.prompts "
                          f"(known: {', '.join(TEMPLATES)}); reinstall the package") from e


def _strip_comments(template: str) -> str:
    """The template without its ``<!-- ... -->`` comments (the user marker stays)."""
    return _COMMENT.sub("", template)


def placeholders(template: str) -> set[str]:
    """Every name a template needs (placeholders and section names), comments excluded."""
    text = _strip_comments(template)
    return set(_PLACEHOLDER.findall(text)) | {m.group(1) for m in _SECTION.finditer(text)}


def render(template: str, values: Mapping[str, object]) -> str:
    """Fill ``{{name}}`` placeholders and keep ``{{#name}}`` sections whose value is non-empty.

    Raises :class:`PromptError` naming the placeholders that have no value.
    """
    missing = sorted(placeholders(template) - set(values))
    if missing:
        raise PromptError(f"prompt template needs values for {', '.join(missing)}")
    text = _strip_comments(template)
    text = _SECTION.sub(lambda m: m.group(2) if str(values[m.group(1)]).strip() else "", text)
    return _PLACEHOLDER.sub(lambda m: str(values[m.group(1)]), text)


def split_messages(text: str) -> tuple[str, str]:
    """(system, user) parts of a rendered template, split at ``<!-- user -->``."""
    if USER_MARKER not in text:
        raise PromptError(f"a prompt template needs a line {USER_MARKER!r} before the "
                          "user message")
    system, user = text.split(USER_MARKER, 1)
    return system.strip(), user.strip()


def render_messages(name: str, values: Mapping[str, object]) -> tuple[str, str]:
    """Load template ``name``, render it with ``values`` and split it: (system, user)."""
    return split_messages(render(load_template(name), values))
