"""Reading YAML safely: a bounded read, a strict SafeLoader and one-line errors.

- :func:`read_limited` opens the file, refuses anything but a regular file
  (``/dev/zero``, a FIFO, a directory: without blocking) and reads at most
  the limit + 1 bytes, so a file is never read past its limit
  (:mod:`launchopt.reading`, shared with the flight-log reader).
- The loader refuses aliases (no alias bombs), duplicate keys, control
  characters (a NUL byte) and nesting deeper than :data:`MAX_DEPTH` levels.
- Numbers follow YAML 1.2's core schema: decimal only. The YAML 1.1 forms
  PyYAML would read as numbers (``13:20`` = 800, ``0x1F``, ``017`` = 15,
  ``1_000``) stay text, which :func:`launchopt.units.to_si` refuses by name,
  so the message names the key. A number of more than 40 digits stays text
  too (``repr``: "a 400-digit number"), refused the same way.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Callable

import yaml

from .errors import ScenarioError
from .reading import Refusals, read_bounded

__all__ = ["read_yaml", "read_limited", "MAX_FILE_BYTES", "MAX_DEPTH"]

MAX_FILE_BYTES = 1_000_000
MAX_DEPTH = 32  #: a scenario needs about 7 (study.monte_carlo.distributions.<key>.normal[i])
_MAX_NUMBER_DIGITS = 40
_INT = re.compile(r"^[-+]?(?:0|[1-9][0-9]*)$")
_FLOAT = re.compile(
    r"^[-+]?(?:(?:[0-9]+\.[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|[0-9]+[eE][-+]?[0-9]+)$|^[-+]?\.(?:inf|Inf|INF)$|^\.(?:nan|NaN|NAN)$"
)
_NOT_PRINTABLE = re.compile("[^\x09\x0a\x0d\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


class _LongNumber(str):
    """A number of more than 40 digits, kept as its text (repr: "a 400-digit number")."""

    def __repr__(self) -> str:
        return f"a {sum(c.isdigit() for c in self)}-digit number"


def _number_or_text(text: str, convert: Callable[[str], Any]) -> Any:
    if sum(c.isdigit() for c in text) > _MAX_NUMBER_DIGITS:
        return _LongNumber(text)
    return convert(text)


def _float(text: str) -> float:
    lowered = text.lower()
    if lowered.endswith(".inf"):
        return float("-inf") if lowered.startswith("-") else float("inf")
    if lowered == ".nan":
        return float("nan")
    return float(text)


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 decimal numbers that refuses aliases, duplicate keys and deep nesting."""

    yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in resolvers if tag not in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.composer.ComposerError(None, None, "aliases (*name) are not allowed in scenario files", event.start_mark)
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {MAX_DEPTH} levels", self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r} (first at line {seen[key] + 1})", key_node.start_mark
                )
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)

    def _number(self, node, pattern: re.Pattern, convert: Callable[[str], Any], what: str):
        text = self.construct_scalar(node)
        if not pattern.match(text):  # an explicit !!int / !!float tag on a YAML 1.1 form
            raise yaml.constructor.ConstructorError(None, None, f"expected a decimal {what}, got {text!r}", node.start_mark)
        return _number_or_text(text, convert)

    def construct_yaml_int(self, node):
        return self._number(node, _INT, int, "integer")

    def construct_yaml_float(self, node):
        return self._number(node, _FLOAT, _float, "number")


_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:int", _INT, list("-+0123456789"))
_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT, list("-+0123456789."))
_StrictLoader.add_constructor("tag:yaml.org,2002:int", _StrictLoader.construct_yaml_int)
_StrictLoader.add_constructor("tag:yaml.org,2002:float", _StrictLoader.construct_yaml_float)


def read_limited(path: str | Path, limit: int, what: str = "a scenario file", error: Callable[..., Exception] = ScenarioError) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes, read without ever reading more.

    The bounded reader of :mod:`launchopt.reading` (a FIFO does not hang; at
    most ``limit + 1`` bytes are read). Every failure is ``error(message, path)``.
    """
    return read_bounded(path, limit, Refusals(error, what=what, sized=what, grew="got more"))


def read_yaml(path: str | Path) -> Any:
    """Read a YAML file safely; every failure is a one-line ScenarioError naming the file."""
    path = Path(path)
    data = read_limited(path, MAX_FILE_BYTES)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"expected UTF-8 text, got byte 0x{data[exc.start]:02x} at offset {exc.start}", path) from None
    bad = _NOT_PRINTABLE.search(text)
    if bad is not None:
        line = text.count("\n", 0, bad.start()) + 1
        column = bad.start() - (text.rfind("\n", 0, bad.start()) + 1) + 1
        name = "a NUL byte" if bad.group() == "\0" else f"the control character U+{ord(bad.group()):04X}"
        raise ScenarioError(f"expected text, got {name} at line {line}, column {column}", path)
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - _StrictLoader is a SafeLoader
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = " ".join(str(exc.problem or exc.context or "invalid YAML").split())
        raise ScenarioError(f"YAML syntax error{where}: {problem}", path) from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"YAML error: {' '.join(str(exc).split())}", path) from None
    except RecursionError:  # a limit of the loader not covered by MAX_DEPTH
        raise ScenarioError(f"YAML error: nested too deeply (at most {MAX_DEPTH} levels)", path) from None
