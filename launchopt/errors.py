"""Exception hierarchy of launchopt.

Every error raised on purpose by the package derives from :class:`LaunchoptError`,
so a caller can catch the package's errors without catching its bugs.
"""

from __future__ import annotations

from pathlib import Path


class LaunchoptError(Exception):
    """Base class of every error launchopt raises on purpose."""


class ParameterError(LaunchoptError, ValueError):
    """A physical parameter is out of its valid range.

    Parameters
    ----------
    field : str
        Name of the offending dataclass field (e.g. ``"envelope_volume"``).
    message : str
        What was expected and what was given.
    """

    def __init__(self, field: str, message: str):
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


class ScenarioError(LaunchoptError, ValueError):
    """A scenario file is invalid.

    The message names the file, the key path inside it, what was expected and
    what was given, and fits on one line.
    """

    def __init__(self, message: str, file: str | Path | None = None, key_path: str | None = None):
        self.file = None if file is None else str(file)
        self.key_path = key_path
        self.message = message
        where = ": ".join(part for part in (self.file, key_path) if part)
        super().__init__(f"{where}: {message}" if where else message)


class SolverError(LaunchoptError, RuntimeError):
    """A numerical solver failed; ``status`` keeps the solver's raw status."""

    def __init__(self, message: str, status: str | None = None):
        super().__init__(message if status is None else f"{message} (status: {status})")
        self.status = status
