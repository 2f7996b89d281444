"""Exception hierarchy of launchopt.

Every error raised on purpose by the package derives from :class:`LaunchoptError`,
so a caller can catch the package's errors without catching its bugs.
"""

from __future__ import annotations

import reprlib
import unicodedata
from pathlib import Path


def _short_repr() -> reprlib.Repr:
    short = reprlib.Repr()  # keyword arguments need Python 3.12
    short.maxstring, short.maxother, short.maxlist, short.maxdict, short.maxlevel = 60, 60, 4, 4, 3
    return short


#: repr of a given value cut short for a one-line message (a 100-KB text or a long list shows its start).
brief = _short_repr().repr

#: Line and paragraph separators: not control characters to unicodedata, but line breaks on a terminal.
_SEPARATORS = frozenset("\u2028\u2029\x85")


def printable(text: str) -> str:
    """``text`` with its control and format characters shown as escapes.

    ANSI escape sequences, NUL, line breaks, tabs, bidirectional overrides and
    other characters of Unicode category C (and the line and paragraph
    separators) become their Python escapes (``\\x1b``, ``\\n``, ``\\u202e``),
    so a name or a message shown on a terminal is the text given, on one line.
    Idempotent: the escapes are printable.
    """
    if text.isprintable():  # fast path: nothing to escape (isprintable is False for every character escaped below)
        return text
    return "".join(
        c.encode("unicode_escape").decode("ascii") if c in _SEPARATORS or unicodedata.category(c)[0] == "C" else c for c in text
    )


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


class ParameterTypeError(ParameterError, TypeError):
    """A parameter is not of the type its field takes (a bool or a text for a number, a dict for a Burn).

    Both a :class:`ParameterError` (the scenario reader maps it to a key path)
    and a :class:`TypeError` (what a caller of the Python API expects).
    """


class ScenarioError(LaunchoptError, ValueError):
    """A scenario file is invalid.

    The message names the file, the key path inside it, what was expected and
    what was given, and fits on one line.
    """

    def __init__(self, message: str, file: str | Path | None = None, key_path: str | None = None):
        self.file = None if file is None else printable(str(file))
        self.key_path = None if key_path is None else printable(str(key_path))
        self.message = printable(str(message))
        where = ": ".join(part for part in (self.file, self.key_path) if part)
        super().__init__(f"{where}: {self.message}" if where else self.message)


class SolverError(LaunchoptError, RuntimeError):
    """A numerical solver failed; ``status`` keeps the solver's raw status."""

    def __init__(self, message: str, status: str | None = None):
        super().__init__(message if status is None else f"{message} (status: {status})")
        self.status = status


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C (``launchopt study`` saves its rows and says terminated)."""


#: The interrupts a signal handler of the command raised, latest last (see :func:`reraise_interrupt`).
_SIGNALLED: list[type[KeyboardInterrupt]] = []


def note_interrupt(kind: type[KeyboardInterrupt]) -> None:
    """Record that a signal handler is raising ``kind`` (:func:`reraise_interrupt` reads it)."""
    _SIGNALLED.append(kind)


def clear_interrupts() -> None:
    """Forget the interrupts noted (a command's signal handling has ended)."""
    _SIGNALLED.clear()


def raise_noted_interrupt() -> None:
    """Raise the interrupt a signal handler noted, if any.

    A signal whose handler ran inside CasADi may leave no trace at all: cvodes
    takes the failed right-hand side for a recoverable one, retries with a
    smaller step and succeeds. Call this after a CasADi call (and between a
    study's chunks) so that such a signal still ends the run.
    """
    if _SIGNALLED:
        raise _SIGNALLED[-1]()


def reraise_interrupt(exc: BaseException) -> None:
    """Raise again, as the KeyboardInterrupt (or :class:`Terminated`) it was, an interrupt CasADi reported as an error.

    A Ctrl-C or SIGTERM that arrives while CasADi evaluates (an integrator's
    right-hand side, a compiled grid) is raised inside CasADi's call; CasADi
    turns it into a RuntimeError ("... KeyboardInterrupt ..."), which a caller
    would otherwise take for a solver failure and go on. Call this first in
    every ``except RuntimeError`` around CasADi; it returns if ``exc`` is not
    an interrupt.
    """
    if _SIGNALLED or "KeyboardInterrupt" in str(exc):
        kind = _SIGNALLED[-1] if _SIGNALLED else KeyboardInterrupt
        raise kind() from exc
