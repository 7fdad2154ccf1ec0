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


class PlanningError(UniManipError):
    """Motion planning refused its input or found no acceptable motion."""


class StartBlockedError(PlanningError):
    """The start of a path search lies in an obstacle or within the safety clearance."""


class GoalBlockedError(PlanningError):
    """The goal of a path search lies in an obstacle or within the safety clearance."""


class NoPathError(PlanningError):
    """Start and goal are free but no path with the required clearance joins them."""


class OutsideWorkspaceError(PlanningError):
    """A start or goal lies outside the occupancy workspace box."""


class UnreachableError(PlanningError):
    """Inverse kinematics found no configuration for a pose on the planned path."""


class TrajectoryCheckError(PlanningError):
    """A planned trajectory failed its final check against the occupancy."""
