"""The project's exception types.

Every error a user can cause (a bad scene file, an unknown name, an unreachable
target) is one of these, with a message that says what was wrong and what to do.
The CLI turns them into a one-line reason and exit code 2; anything else is a bug.
"""

from __future__ import annotations


class UniManipError(Exception):
    """Base class of every error the project raises on purpose."""


class ConfigError(UniManipError):
    """A configuration value or file is invalid."""


class SceneError(ConfigError):
    """A scene name is unknown or a scene file is malformed."""


class PluginError(UniManipError):
    """An entry-point plugin is missing, duplicated or failed to load."""


class RobotError(UniManipError):
    """A robot command was refused (outside limits, malformed trajectory, ...)."""


class KinematicsError(UniManipError):
    """Inverse kinematics found no acceptable solution."""
