"""The brains, one registry fed by the ``unimanip.brains`` entry points: ``rule`` (the
offline default), ``openai`` (any OpenAI-compatible server), ``hf`` (a local model)."""

from __future__ import annotations

from unimanip.agent.brains.base import Brain
from unimanip.registry import Registry

BRAINS: Registry[Brain] = Registry("unimanip.brains", kind="brain")

DEFAULT_BRAIN = "rule"


def get_brain(name: str = DEFAULT_BRAIN, **kwargs) -> Brain:
    """Build the brain registered as ``name`` (keyword arguments go to its constructor)."""
    return BRAINS.get(name, **kwargs)
