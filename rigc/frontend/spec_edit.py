"""Editing a spec file in place: make the value at a path equal a new value by changing only the
bytes of what differs.

The trick: compose the text with the front end's own YAML loader (so scalars mean what they mean
to `rigc validate`), walk the node graph to the path, and diff the old value against the new one
node by node. A scalar that already equals its new value (`1.0` against 1) is not touched; a
changed scalar has exactly its span replaced; a sequence of the same length and a mapping are
diffed member by member, so `at: [0, 1.0, 0]  # hip` becomes `at: [0, 1.05, 0]  # hip` and the
comment, the flow style, the spacing and every other byte stay. A key the file lacks is inserted
in the style of the mapping that gets it: `, key: value` before a flow mapping's `}`, or a new
line at the mapping's indentation after its last entry's line (after any comment on that line).
A removed key takes its `, key: value` (flow) or its lines (block). New values are written in
flow style (`[0, 1.05, 0]`, `{x: [-30, 60]}`), except a mapping of mappings inserted into a block
mapping (a new `poses:` entry), written as block levels down to its last mappings.

Measured against ruamel.yaml's round trip (its PyPI release here, not a dependency) (load, change `skeleton[0].at[1]`, dump): with the
examples' indentation given to it (mapping 2, sequence 4, offset 2; its default re-indents every
list entry) it changed only that line in all six examples, but it normalises spacing inside flow
collections (`[1,  2]` -> `[1, 2]`), moves a trailing comment's column, ends a CRLF file's last
line with LF, and took 50-330 ms per edit against 1-7 ms here. Span edits keep every other byte
by construction and need no style settings, so they were chosen.

Numbers are written as the shortest decimal that reads back as the same float (`repr`), with an
integral value written without `.0`; rounding is the caller's business (rigc.view rounds before
it shows a value, so what is written is what the page showed).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import yaml

from rigc.frontend.yaml_source import _CoreSchemaLoader, core_scalar

Path_ = tuple[str | int, ...]
DELETE = object()  # apply_edit(text, path, DELETE) removes the key at path


class EditError(ValueError):
    """The edit cannot be made where the path points (a missing list entry, a non-mapping)."""


@dataclass(frozen=True)
class _Span:
    start: int
    end: int
    text: str


class _Text:
    """The text with its line starts (marks give line and column; offsets index the str)."""

    def __init__(self, text: str):
        self.text = text
        self.starts = [0, *(m.end() for m in re.finditer("\n", text))]
        self.newline = "\r\n" if "\r\n" in text else "\n"

    def offset(self, mark: Any) -> int:
        return self.starts[mark.line] + mark.column

    def line_end(self, offset: int) -> int:
        """The offset just past the newline ending the line that holds `offset` (or the end)."""
        nl = self.text.find("\n", offset)
        return len(self.text) if nl < 0 else nl + 1


def apply_edit(text: str, path: Sequence[str | int], value: Any) -> str:
    """`text` with the value at `path` made equal to `value` (DELETE removes the key), changing
    only what differs. Missing mappings on the way are inserted with the rest of the value."""
    doc = _Text(text)
    root = yaml.compose(text, Loader=_CoreSchemaLoader)
    if root is None:
        raise EditError("the document is empty")
    spans = _edit(doc, root, tuple(path), value)
    out = text
    for span in sorted(spans, key=lambda s: (s.start, s.end), reverse=True):
        out = out[: span.start] + span.text + out[span.end :]
    return out


def apply_edits(text: str, edits: Sequence[tuple[Sequence[str | int], Any]]) -> str:
    """Several edits in order (each recomposes the text it gets: offsets stay right)."""
    for path, value in edits:
        text = apply_edit(text, path, value)
    return text


def _edit(doc: _Text, node: Any, path: Path_, value: Any) -> list[_Span]:
    if not path:
        return _diff(doc, node, value)
    head, rest = path[0], path[1:]
    if isinstance(node, yaml.SequenceNode):
        if not isinstance(head, int) or not 0 <= head < len(node.value):
            raise EditError(f"no list entry {head!r}")
        return _edit(doc, node.value[head], rest, value)
    if not isinstance(node, yaml.MappingNode):
        raise EditError(f"'{head}' is inside a value that is not a mapping")
    for key_node, value_node in node.value:
        if isinstance(key_node, yaml.ScalarNode) and key_node.value == head:
            if not rest and value is DELETE:
                return _delete(doc, node, key_node)
            return _edit(doc, value_node, rest, value)
    if value is DELETE:
        return []
    nested = value
    for key in reversed(rest):
        if isinstance(key, int):
            raise EditError(f"no list entry {key!r}")
        nested = {key: nested}
    return [_insert(doc, node, str(head), nested)]


# ---- the diff ---------------------------------------------------------------------------------


def _same_scalar(node: Any, value: Any) -> bool:
    if not isinstance(node, yaml.ScalarNode):
        return False
    if node.tag == "tag:yaml.org,2002:str":
        return isinstance(value, str) and node.value == value
    try:
        old = core_scalar(node.tag, node.value)
    except ValueError:
        return False
    if isinstance(old, bool) or isinstance(value, bool):
        return old is value
    if isinstance(old, (int, float)) and isinstance(value, (int, float)):
        return float(old) == float(value)
    return old == value


def _diff(doc: _Text, node: Any, value: Any) -> list[_Span]:
    if isinstance(value, dict) and isinstance(node, yaml.MappingNode):
        spans: list[_Span] = []
        present = {}
        for key_node, value_node in node.value:
            present[key_node.value] = (key_node, value_node)
        for key, (key_node, value_node) in present.items():
            if key not in value:
                spans += _delete(doc, node, key_node)
            else:
                spans += _diff(doc, value_node, value[key])
        missing = {k: v for k, v in value.items() if k not in present}
        if missing:
            spans.append(_insert_many(doc, node, missing))
        return spans
    if isinstance(value, (list, tuple)) and isinstance(node, yaml.SequenceNode):
        if len(value) == len(node.value):
            return [s for child, v in zip(node.value, value, strict=True) for s in _diff(doc, child, v)]
    elif not isinstance(value, (dict, list, tuple)) and _same_scalar(node, value):
        return []
    start, end = doc.offset(node.start_mark), _end(doc, node)
    return [_Span(start, end, flow(value))]


def _end(doc: _Text, node: Any) -> int:
    """Where a node's own text ends: a block collection's end mark lies at the next token (past
    comments and blank lines), so it ends where its last scalar or flow collection ends."""
    while isinstance(node, (yaml.MappingNode, yaml.SequenceNode)) and not node.flow_style and node.value:
        last = node.value[-1]
        node = last[1] if isinstance(last, tuple) else last
    return doc.offset(node.end_mark)


# ---- inserting and deleting keys ---------------------------------------------------------------


def _insert(doc: _Text, mapping: Any, key: str, value: Any) -> _Span:
    return _insert_many(doc, mapping, {key: value})


def _insert_many(doc: _Text, mapping: Any, items: dict[str, Any]) -> _Span:
    if mapping.flow_style or not mapping.value:
        text = ", ".join(f"{k}: {flow(v)}" for k, v in items.items())
        if not mapping.value:
            if not mapping.flow_style:
                raise EditError("cannot add to an empty block mapping")
            at = doc.offset(mapping.start_mark) + 1  # just after "{"
            return _Span(at, at, text)
        at = _end(doc, mapping.value[-1][1])
        return _Span(at, at, ", " + text)
    indent = mapping.value[0][0].start_mark.column
    nl = doc.newline
    at = doc.line_end(_end(doc, mapping.value[-1][1]))
    lead = "" if at == 0 or doc.text[at - 1] == "\n" else nl
    lines = "".join(_block_entry(k, v, indent, nl) for k, v in items.items())
    return _Span(at, at, lead + lines)


def _block_entry(key: str, value: Any, indent: int, nl: str) -> str:
    """`key: value` as block lines: a mapping whose values are all mappings opens a block level
    (two more spaces); anything else is written in flow style on the key's line."""
    pad = " " * indent
    if isinstance(value, dict) and value and all(isinstance(v, dict) for v in value.values()):
        inner = "".join(_block_entry(k, v, indent + 2, nl) for k, v in value.items())
        return f"{pad}{key}:{nl}{inner}"
    return f"{pad}{key}: {flow(value)}{nl}"


def _delete(doc: _Text, mapping: Any, key_node: Any) -> list[_Span]:
    entries = mapping.value
    k = next(i for i, (kn, _) in enumerate(entries) if kn is key_node)
    value_node = entries[k][1]
    start, end = doc.offset(key_node.start_mark), _end(doc, value_node)
    if mapping.flow_style:
        if k + 1 < len(entries):
            return [_Span(start, doc.offset(entries[k + 1][0].start_mark), "")]
        if k > 0:
            return [_Span(_end(doc, entries[k - 1][1]), end, "")]
        return [_Span(start, end, "")]
    if len(entries) == 1:
        raise EditError(f"cannot remove '{key_node.value}', the only key of a block mapping")
    line_start = doc.starts[key_node.start_mark.line]
    return [_Span(line_start, doc.line_end(end), "")]


# ---- writing values ----------------------------------------------------------------------------


def number(value: float | int) -> str:
    """The shortest decimal that reads back as the same float; integral values without '.0'."""
    value = float(value)
    if not math.isfinite(value):
        raise EditError(f"cannot write {value} into a spec")
    if value == 0.0:
        return "0"
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def flow(value: Any) -> str:
    """A value in YAML flow style."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return number(value)
    if isinstance(value, str):
        return value if _plain(value) else '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(flow(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {flow(v)}" for k, v in value.items()) + "}"
    if value is None:
        return "null"
    raise EditError(f"cannot write a {type(value).__name__} into a spec")


def _plain(text: str) -> bool:
    """A string that reads back as the same string when written plain (names, '#rrggbb' is not)."""
    if not text or not (text[0].isalpha() or text[0] == "_"):
        return False
    if not all(ch.isalnum() or ch in "_-." for ch in text):
        return False
    node = yaml.compose(text, Loader=_CoreSchemaLoader)
    return isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:str"
