"""Safe YAML loading that remembers where every key and value came from.

PyYAML's composer gives a node graph with marks; we convert it to plain dicts/lists ourselves so
that (a) positions survive for diagnostics, (b) only the standard YAML tags are accepted (no
Python objects), (c) duplicate keys are errors rather than silently overwritten, and (d) alias
expansion is bounded, so an alias bomb is refused in milliseconds instead of eating memory.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rigc.diagnostics import Diagnostic, SpecError

MAX_FILE_BYTES = 16 * 1024 * 1024
MAX_NODES = 500_000  # expanded nodes; a 1000-joint rig has ~30k
MAX_DEPTH = 64

_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_SCALAR_TAGS = {
    "tag:yaml.org,2002:null",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:timestamp",
}
_MAP_TAG = "tag:yaml.org,2002:map"
_SEQ_TAG = "tag:yaml.org,2002:seq"

Path_ = tuple[str | int, ...]


@dataclass
class Positions:
    """Line/column (1-based) of values and of mapping keys, by path from the document root."""

    values: dict[Path_, tuple[int, int]] = field(default_factory=dict)
    keys: dict[Path_, tuple[int, int]] = field(default_factory=dict)

    def value(self, path: Path_) -> tuple[int, int]:
        """Where the value at `path` starts, or its nearest known ancestor."""
        path = tuple(path)
        while path and path not in self.values:
            path = path[:-1]
        return self.values.get(path, (1, 1))

    def key(self, path: Path_) -> tuple[int, int]:
        """Where the key naming `path` is (for 'unknown key' errors); falls back to the value."""
        path = tuple(path)
        return self.keys[path] if path in self.keys else self.value(path)


class _Budget(Exception):
    pass


class _Converter:
    def __init__(self, path: str):
        self.path = path
        self.positions = Positions()
        self.errors: list[Diagnostic] = []
        self.count = 0
        self.constructor = yaml.SafeLoader("")  # only its scalar constructors are used

    def error(self, node: yaml.Node, code: str, message: str) -> None:
        mark = node.start_mark
        self.errors.append(
            Diagnostic(self.path, mark.line + 1, mark.column + 1, "error", code, message)
        )

    def convert(self, node: yaml.Node, path: Path_, depth: int) -> Any:
        self.count += 1
        if self.count > MAX_NODES or depth > MAX_DEPTH:
            raise _Budget(node)
        self.positions.values[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
        if isinstance(node, yaml.ScalarNode):
            if node.tag not in _SCALAR_TAGS:
                self.error(node, "yaml-tag", f"tag '{node.tag}' is not allowed; use plain YAML values")
                return None
            if node.tag == "tag:yaml.org,2002:timestamp":
                return node.value  # a date is not a rig value; keep the text for the error
            value = self.constructor.yaml_constructors[node.tag](self.constructor, node)
            return value
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _SEQ_TAG:
                self.error(node, "yaml-tag", f"tag '{node.tag}' is not allowed; use plain YAML values")
                return None
            return [self.convert(child, (*path, i), depth + 1) for i, child in enumerate(node.value)]
        if isinstance(node, yaml.MappingNode):
            if node.tag != _MAP_TAG:
                self.error(node, "yaml-tag", f"tag '{node.tag}' is not allowed; use plain YAML values")
                return None
            result: dict[Any, Any] = {}
            for key_node, value_node in node.value:
                if not isinstance(key_node, yaml.ScalarNode) or key_node.tag == "tag:yaml.org,2002:merge":
                    self.error(key_node, "yaml-key", "keys must be plain names; merge keys (<<) and complex keys are not supported")
                    continue
                key = self.convert(key_node, (*path, "\0key"), depth + 1)
                if not isinstance(key, str):
                    key = str(key) if key is not None else "null"
                if key in result:
                    self.error(key_node, "duplicate-key", f"duplicate key '{key}'; each key may appear once")
                    continue
                child = (*path, key)
                self.positions.keys[child] = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
                result[key] = self.convert(value_node, child, depth + 1)
            return result
        raise TypeError(f"unexpected YAML node {node!r}")


def load_yaml(path: str | Path, display_path: str | None = None) -> tuple[Any, Positions]:
    """Load one YAML document, returning plain data and where each part of it came from.

    Raises SpecError for anything unreadable: missing file, oversized file, malformed YAML,
    disallowed tags, duplicate keys, alias bombs, empty documents.
    """
    shown = display_path or str(path)

    def fail(line: int, col: int, code: str, message: str) -> SpecError:
        return SpecError([Diagnostic(shown, line, col, "error", code, message)])

    try:
        size = Path(path).stat().st_size
        if size > MAX_FILE_BYTES:
            raise fail(1, 1, "file-too-large", f"file is {size} bytes; the limit is {MAX_FILE_BYTES} bytes")
        raw = Path(path).read_bytes()
    except SpecError:
        raise
    except OSError as exc:
        raise fail(0, 0, "unreadable", f"cannot read spec: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise fail(1, 1, "encoding", f"file is not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    try:
        root = yaml.compose(text, Loader=_Loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        problem = exc.problem or exc.context or "malformed YAML"
        raise fail(line, col, "yaml-syntax", f"malformed YAML: {problem}") from None
    except yaml.YAMLError as exc:  # e.g. several documents in one file
        raise fail(1, 1, "yaml-syntax", f"malformed YAML: {exc}") from None
    if root is None:
        raise fail(1, 1, "empty", "the spec is empty; start it with 'rigc: 1'")
    conv = _Converter(shown)
    try:
        data = conv.convert(root, (), 0)
    except _Budget as budget:
        mark = budget.args[0].start_mark
        raise fail(
            mark.line + 1,
            mark.column + 1,
            "yaml-too-large",
            f"document expands to more than {MAX_NODES} values or nests deeper than {MAX_DEPTH} "
            "(alias bomb?); write the values out or simplify the file",
        ) from None
    if conv.errors:
        raise SpecError(conv.errors)
    return data, conv.positions
