"""The error hierarchy: one root, specific subclasses.

Every error a user can cause by bad input is a :class:`ConfigError` that names the offending
field and the allowed values, so the command line can print it as one clear line.
"""

from __future__ import annotations


class FreegaitError(Exception):
    """Root of every error raised by freegait."""


class ConfigError(FreegaitError, ValueError):
    """Invalid configuration or input: names the field and what is allowed."""

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}")

    def __reduce__(self) -> tuple[type[ConfigError], tuple[str, str]]:
        # Rebuilt from its two fields, so it crosses process boundaries (sweep workers).
        return (type(self), (self.field, self.message))


class RobotModelError(ConfigError):
    """A robot description that describes an impossible robot."""


class ScenarioError(ConfigError):
    """A malformed or contradictory scenario file."""


class KinematicsError(FreegaitError):
    """A foot target that the leg cannot reach."""


class SimulationError(FreegaitError):
    """A simulator was used in a way it does not support."""
