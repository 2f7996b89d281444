"""Reading YAML safely: a strict SafeLoader (no aliases, no duplicate keys) and clear errors."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import ScenarioError

__all__ = ["read_yaml"]

_MAX_FILE_BYTES = 1_000_000


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys and aliases (no alias bombs)."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.composer.ComposerError(None, None, "aliases (*name) are not allowed in scenario files", event.start_mark)
        return super().compose_node(parent, index)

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


def read_yaml(path: str | Path) -> Any:
    """Read a YAML file safely; every failure is a ScenarioError naming the file."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ScenarioError("file not found", path) from None
    except IsADirectoryError:
        raise ScenarioError("expected a YAML file, got a directory", path) from None
    except OSError as exc:
        raise ScenarioError(f"cannot read the file: {exc.strerror}", path) from exc
    if len(data) > _MAX_FILE_BYTES:
        raise ScenarioError(f"expected a scenario file under {_MAX_FILE_BYTES} bytes, got {len(data)} bytes", path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"expected UTF-8 text, got byte 0x{data[exc.start]:02x} at offset {exc.start}", path) from None
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - _StrictLoader is a SafeLoader
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = exc.problem or exc.context or "invalid YAML"
        raise ScenarioError(f"YAML syntax error{where}: {problem}", path) from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"YAML error: {exc}", path) from None


