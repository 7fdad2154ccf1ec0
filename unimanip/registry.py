"""One registry per extension point, fed lazily by an entry-point group.

Each entry point names a zero-argument factory (or a class). Loading happens on first
use; a plugin that fails to import or raises is reported with its name and the
entry point, not as a traceback, and does not hide the other plugins.
"""

from __future__ import annotations

import logging
from importlib.metadata import entry_points
from typing import Callable, Generic, TypeVar

from unimanip.errors import PluginError

log = logging.getLogger(__name__)
T = TypeVar("T")


class Registry(Generic[T]):
    """Named factories of one kind, from ``importlib.metadata`` entry points plus code."""

    def __init__(self, group: str, kind: str) -> None:
        self.group = group
        self.kind = kind
        self._factories: dict[str, Callable[[], T]] = {}
        self._origins: dict[str, str] = {}
        self._loaded = False

    def register(self, name: str, factory: Callable[[], T], origin: str = "code") -> None:
        """Add a factory; a duplicate name is refused, never silently replaced."""
        self._load()
        if name in self._factories:
            raise PluginError(
                f"{self.kind} {name!r} is registered twice ({self._origins[name]} and {origin}); "
                "rename one of them"
            )
        self._factories[name] = factory
        self._origins[name] = origin

    def names(self) -> list[str]:
        self._load()
        return sorted(self._factories)

    def origin(self, name: str) -> str:
        self._load()
        return self._origins[name]

    def factory(self, name: str) -> Callable[..., T]:
        """The factory (class or function) registered as ``name``, imported but not called."""
        self._load()
        if name not in self._factories:
            known = ", ".join(self.names()) or "none"
            raise PluginError(f"unknown {self.kind} {name!r}; known {self.kind}s: {known}")
        f = self._factories[name]
        return getattr(f, "target", lambda: f)()

    def get(self, name: str, **kwargs) -> T:
        """Build the plugin registered as ``name`` (keyword arguments go to its factory)."""
        self._load()
        if name not in self._factories:
            known = ", ".join(self.names()) or "none"
            raise PluginError(f"unknown {self.kind} {name!r}; known {self.kind}s: {known}")
        try:
            return self._factories[name](**kwargs)
        except PluginError:
            raise
        except Exception as exc:  # a plugin's own bug must not crash the caller
            raise PluginError(
                f"{self.kind} plugin {name!r} ({self._origins[name]}) failed: "
                f"{type(exc).__name__}: {exc}"
            ) from exc

    def _load(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        for ep in entry_points(group=self.group):
            if ep.name in self._factories:
                log.warning("%s %r declared twice in %s; keeping %s", self.kind, ep.name,
                            self.group, self._origins[ep.name])
                continue
            self._factories[ep.name] = _lazy(ep, self.kind)
            self._origins[ep.name] = f"entry point {ep.value}"


def _lazy(ep, kind: str) -> Callable:
    def target():
        try:
            return ep.load()
        except Exception as exc:
            raise PluginError(
                f"{kind} plugin {ep.name!r} could not be imported from {ep.value}: "
                f"{type(exc).__name__}: {exc}"
            ) from exc

    def build(**kwargs):
        return target()(**kwargs)

    build.target = target
    return build
