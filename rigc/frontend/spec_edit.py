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


_BREAK = re.compile("\r\n|[\r\n\x85\u2028\u2029]")  # what the YAML parser counts as line breaks
_BREAKS = "\r\n\x85\u2028\u2029"


class _Text:
    """The text and where its lines start and end. Offsets come from the marks' `index` (the
    parser's count of characters), never from line and column: a lone CR (or NEL, LS, PS)
    ends a line for the parser, so counting only "\n" put edits on the wrong line."""

    def __init__(self, text: str):
        self.text = text
        self.newline = "\r\n" if "\r\n" in text else "\r" if "\r" in text and "\n" not in text else "\n"

    def offset(self, mark: Any) -> int:
        return mark.index

    def line_start(self, offset: int) -> int:
        """The offset where the line that holds `offset` starts."""
        return max(self.text.rfind(ch, 0, offset) for ch in _BREAKS) + 1

    def line_end(self, offset: int) -> int:
        """The offset just past the line break ending the line that holds `offset` (or the end)."""
        found = _BREAK.search(self.text, offset)
        return len(self.text) if found is None else found.end()

    def starts_line(self, offset: int) -> bool:
        return offset == 0 or self.text[offset - 1] in _BREAKS


def apply_edit(text: str, path: Sequence[str | int], value: Any) -> str:
    """`text` with the value at `path` made equal to `value` (DELETE removes the key), changing
    only what differs. Missing mappings on the way are inserted with the rest of the value."""
    if text.startswith("\ufeff"):  # the parser's marks do not count a leading BOM
        return "\ufeff" + apply_edit(text[1:], path, value)
    doc = _Text(text)
    root = _compose(text)
    if root is None:
        raise EditError("the document is empty")
    spans = _edit(doc, root, tuple(path), value)
    out = text
    for span in sorted(spans, key=lambda s: (s.start, s.end), reverse=True):
        out = out[: span.start] + span.text + out[span.end :]
    return out


def _compose(text: str) -> Any:
    """The node graph; EditError when the text is not YAML (another editor left it half-written)."""
    try:
        return yaml.compose(text, Loader=_CoreSchemaLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "malformed YAML"
        raise EditError(f"the spec is not valid YAML{where} ({problem}); fix the file first") from None


def apply_edits(text: str, edits: Sequence[tuple[Sequence[str | int], Any]]) -> str:
    """Several edits in order (each recomposes the text it gets: offsets stay right)."""
    for path, value in edits:
        text = apply_edit(text, path, value)
    return text


def _edit(
    doc: _Text, node: Any, path: Path_, value: Any, alias: tuple[int, int] | None = None
) -> list[_Span]:
    if alias is not None:  # this occurrence is an alias (`*name`): only it changes, spelled out
        new = _with(_data(node), path, value)
        return [] if _equal(node, new) else [_Span(*alias, flow(new))]
    if not path:
        return _diff(doc, node, value)
    head, rest = path[0], path[1:]
    if isinstance(node, yaml.SequenceNode):
        if not isinstance(head, int) or not 0 <= head < len(node.value):
            raise EditError(f"no list entry {head!r}")
        _, child, span = _items(doc, node)[head]
        return _edit(doc, child, rest, value, span)
    if not isinstance(node, yaml.MappingNode):
        raise EditError(f"'{head}' is inside a value that is not a mapping")
    for key_node, value_node, span in _items(doc, node):
        if isinstance(key_node, yaml.ScalarNode) and key_node.value == head:
            if not rest and value is DELETE:
                return _delete(doc, node, key_node)
            return _edit(doc, value_node, rest, value, span)
    if value is DELETE:
        return []
    nested = value
    for key in reversed(rest):
        if isinstance(key, int):
            raise EditError(f"no list entry {key!r}")
        nested = {key: nested}
    return [_insert(doc, node, str(head), nested)]


# ---- anchors and aliases -----------------------------------------------------------------------
# The composer gives an alias (`*lim`) the very node of its anchor (`&lim {...}`), marks and all,
# so a node whose text starts before the place where it occurs is an alias there. Editing
# through an alias spells the new value out in the alias's place (the anchor's other users keep
# theirs); a value replaced where it is anchored keeps its `&name`.

_ANCHOR = re.compile(r"&[^\s,\[\]{}]+\s*")
# an alias, or a comment to skip (a `*` in `# see *_l` is no alias): the first alias group found
_ALIAS = re.compile(r"(?:^|(?<=\s))#[^\r\n\x85\u2028\u2029]*|(\*[^\s,\[\]{}]+)", re.MULTILINE)


def _items(doc: _Text, node: Any) -> list[tuple[Any, Any, tuple[int, int] | None]]:
    """A collection's (key node or index, child node, span of the alias standing for it there)."""
    out: list[tuple[Any, Any, tuple[int, int] | None]] = []
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            out.append((key_node, value_node, _alias_at(doc, value_node, key_node.end_mark.index)))
        return out
    cursor = node.start_mark.index
    for i, child in enumerate(node.value):
        span = _alias_at(doc, child, cursor)
        out.append((i, child, span))
        cursor = span[1] if span else _end(doc, child)
    return out


def _alias_at(doc: _Text, node: Any, floor: int) -> tuple[int, int] | None:
    if node.start_mark.index >= floor:
        return None
    for found in _ALIAS.finditer(doc.text, floor):
        if found.group(1):
            return found.start(1), found.end(1)
    raise EditError("a value's alias could not be found in the text")


def _start(doc: _Text, node: Any) -> int:
    """Where a node's value begins: past its anchor (`&name`), which a replaced value keeps."""
    at = doc.offset(node.start_mark)
    anchor = _ANCHOR.match(doc.text, at)
    return anchor.end() if anchor else at


def _data(node: Any) -> Any:
    """A node's value as plain data (what the front end's loader makes of it)."""
    if isinstance(node, yaml.ScalarNode):
        return node.value if node.tag == "tag:yaml.org,2002:str" else core_scalar(node.tag, node.value)
    if isinstance(node, yaml.SequenceNode):
        return [_data(child) for child in node.value]
    return {key.value: _data(child) for key, child in node.value}


def _with(data: Any, path: Path_, value: Any) -> Any:
    """`data` with the value at `path` set (DELETE: removed), as `_edit` would write it."""
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(data, list) and isinstance(head, int) and 0 <= head < len(data):
        return [_with(v, rest, value) if k == head else v for k, v in enumerate(data)]
    if not isinstance(data, dict):
        raise EditError(f"'{head}' is inside a value that is not a mapping")
    out = dict(data)
    if value is DELETE and not rest:
        out.pop(head, None)
    else:
        out[head] = _with(out.get(head, {}), rest, value)
    return out


def _equal(node: Any, value: Any) -> bool:
    if isinstance(node, yaml.MappingNode):
        return (
            isinstance(value, dict)
            and len(value) == len(node.value)
            and all(
                isinstance(k, yaml.ScalarNode) and k.value in value and _equal(v, value[k.value])
                for k, v in node.value
            )
        )
    if isinstance(node, yaml.SequenceNode):
        return (
            isinstance(value, (list, tuple))
            and len(value) == len(node.value)
            and all(_equal(c, v) for c, v in zip(node.value, value, strict=True))
        )
    return not isinstance(value, (dict, list, tuple)) and _same_scalar(node, value)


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


def _diff(doc: _Text, node: Any, value: Any, alias: tuple[int, int] | None = None) -> list[_Span]:
    if alias is not None:
        return [] if _equal(node, value) else [_Span(*alias, flow(value))]
    if isinstance(value, dict) and isinstance(node, yaml.MappingNode):
        items = {
            key_node.value: (key_node, value_node, span) for key_node, value_node, span in _items(doc, node)
        }
        if items and not node.flow_style and not any(key in value for key in items):
            return [_Span(_start(doc, node), _end(doc, node), flow(value))]  # nothing kept: anew
        spans: list[_Span] = []
        kept = [key in value for key in items]
        for k, (key, (key_node, value_node, span)) in enumerate(items.items()):
            if key not in value:
                spans += _delete(doc, node, key_node, kept_after=any(kept[k + 1 :]))
            else:
                spans += _diff(doc, value_node, value[key], span)
        missing = {k: v for k, v in value.items() if k not in items}
        if missing:
            spans.append(_insert_many(doc, node, missing))
        return spans
    if isinstance(value, (list, tuple)) and isinstance(node, yaml.SequenceNode):
        if len(value) == len(node.value):
            items = _items(doc, node)
            return [
                s
                for (_, child, span), v in zip(items, value, strict=True)
                for s in _diff(doc, child, v, span)
            ]
    elif not isinstance(value, (dict, list, tuple)) and _same_scalar(node, value):
        return []
    return [_Span(_start(doc, node), _end(doc, node), flow(value))]


def _end(doc: _Text, node: Any) -> int:
    """Where a node's own text ends: a block collection's end mark lies at the next token (past
    comments and blank lines), so it ends where its last scalar, flow collection or alias ends."""
    while isinstance(node, (yaml.MappingNode, yaml.SequenceNode)) and not node.flow_style and node.value:
        _, node, span = _items(doc, node)[-1]
        if span is not None:
            return span[1]
    end = doc.offset(node.end_mark)
    if isinstance(node, yaml.ScalarNode) and node.style in ("|", ">"):
        while end > 0 and doc.text[end - 1] in _BREAKS:  # a block scalar's mark ends past its breaks
            end -= 1
    return end


def _value_end(doc: _Text, key_node: Any, value_node: Any) -> int:
    """Where a mapping entry's value ends in the text (its alias, if it is one)."""
    span = _alias_at(doc, value_node, key_node.end_mark.index)
    return span[1] if span is not None else _end(doc, value_node)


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
        at = _value_end(doc, *mapping.value[-1])
        return _Span(at, at, ", " + text)
    indent = mapping.value[0][0].start_mark.column
    nl = doc.newline
    at = doc.line_end(_value_end(doc, *mapping.value[-1]))
    lead = "" if doc.starts_line(at) else nl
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


def _delete(doc: _Text, mapping: Any, key_node: Any, kept_after: bool | None = None) -> list[_Span]:
    """Spans removing one key. In a flow mapping, `kept_after` says whether an entry after it
    stays: then `key: value, ` goes, else `, key: value` (so removing the last two of
    `{x: 5, y: 6, z: 20}` together leaves `{x: 5}`, not spans that overlap)."""
    entries = mapping.value
    k = next(i for i, (kn, _) in enumerate(entries) if kn is key_node)
    start, end = doc.offset(key_node.start_mark), _value_end(doc, *entries[k])
    if mapping.flow_style:
        if kept_after if kept_after is not None else k + 1 < len(entries):
            return [_Span(start, doc.offset(entries[k + 1][0].start_mark), "")]
        if k > 0:
            return [_Span(_value_end(doc, *entries[k - 1]), end, "")]
        return [_Span(start, end, "")]
    if len(entries) == 1:  # a block mapping cannot be empty: it becomes `{}`
        return [_Span(_start(doc, mapping), _end(doc, mapping), "{}")]
    return [_Span(doc.line_start(start), doc.line_end(end), "")]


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


_LINE_ENDERS = re.compile("[\x00-\x1f\x7f\x85\u2028\u2029]")


def comment_text(text: str) -> str:
    """Text made safe for a `# ...` comment: a line break in it (LF, CR, or NEL, LS, PS, which
    the parser also counts) would end the comment and put the rest into the YAML."""
    return _LINE_ENDERS.sub(
        lambda m: f"\\x{ord(m.group()):02x}" if ord(m.group()) < 256 else f"\\u{ord(m.group()):04x}", text
    )


def _plain(text: str) -> bool:
    """A string that reads back as the same string when written plain (names, '#rrggbb' is not)."""
    if not text or not (text[0].isalpha() or text[0] == "_"):
        return False
    if not all(ch.isalnum() or ch in "_-." for ch in text):
        return False
    node = yaml.compose(text, Loader=_CoreSchemaLoader)
    return isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:str"
