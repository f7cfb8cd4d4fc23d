"""Safe YAML loading that remembers where every key and value came from.

PyYAML's composer gives a node graph with marks; we convert it to plain dicts/lists ourselves so
that (a) positions survive for diagnostics, (b) no tag is accepted, standard or not (no
Python objects), (c) duplicate keys are errors rather than silently overwritten, and (d) alias
expansion is bounded, so an alias bomb is refused in milliseconds instead of eating memory.

Scalars follow YAML 1.2's core schema, as the contract says (PyYAML implements YAML 1.1): `1e-3`
and `6E2` are numbers (1.1 wants a dot), only true/false are booleans (`yes`, `on` stay strings,
so a part named `on` is a name), `017` is seventeen (1.1: octal fifteen), `0o17` is octal,
`1_000` and `1:30` are strings, and dates are strings.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rigc.diagnostics import Diagnostic, SpecError

MAX_FILE_BYTES = 16 * 1024 * 1024
MAX_NODES = 500_000  # expanded nodes; a 1000-joint rig has ~30k
MAX_DEPTH = 64

_NULL, _BOOL, _INT, _FLOAT = (f"tag:yaml.org,2002:{t}" for t in ("null", "bool", "int", "float"))
_MAP_TAG = "tag:yaml.org,2002:map"
_STR_TAG = "tag:yaml.org,2002:str"
_SEQ_TAG = "tag:yaml.org,2002:seq"
_MISSING = object()
_SCALAR, _SEQUENCE, _MAPPING = yaml.ScalarNode, yaml.SequenceNode, yaml.MappingNode

# YAML 1.2 core schema (yaml.org/spec/1.2.2, 10.3.2): tag resolution of plain scalars.
CORE_SCHEMA = (
    (_NULL, r"~|null|Null|NULL|", "~nN"),
    (_BOOL, r"true|True|TRUE|false|False|FALSE", "tTfF"),
    (_INT, r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+", "-+0123456789"),
    (
        _FLOAT,
        r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)",
        "-+0123456789.",
    ),
)


class _CoreSchemaLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """libyaml's parser (when present) with the YAML 1.2 core schema's tag resolution.

    libyaml composes the nodes in C but calls back into Python for every node's tag
    (`resolve`, `descend_resolver`, `ascend_resolver`): a spec has no path resolvers, so the
    last two do nothing, and a tag depends only on (kind, text, implicit), so `resolve` is one
    cached lookup (`_core_tag`), specs repeating the same names and numbers thousands of
    times. Measured on the 100k bench centipede (8k nodes): compose 22 -> 15 ms.
    """

    yaml_implicit_resolvers: dict = {}

    def descend_resolver(self, current_node: Any, current_index: Any) -> None:
        return None

    def ascend_resolver(self) -> None:
        return None


for _tag, _pattern, _first in CORE_SCHEMA:
    _CoreSchemaLoader.add_implicit_resolver(
        _tag, re.compile(f"^(?:{_pattern})$"), [*_first, *([""] if _tag == _NULL else [])]
    )
assert not _CoreSchemaLoader.yaml_path_resolvers, "a tag must depend on the node alone to be cached"


class _Resolved(str):
    """A tag the loader resolved (the node had none). The composer asks `resolve` only for
    nodes without a tag, so a tag of any other type was written in the file: the contract
    allows none ("no tags"), and `!!float "0.1"` would silently make a number of a string."""


_RESOLVED = {t: _Resolved(t) for t in (_NULL, _BOOL, _INT, _FLOAT, _STR_TAG, _SEQ_TAG, _MAP_TAG)}
_RESOLVED_STR = _RESOLVED[_STR_TAG]  # the fast paths' test: `node.tag is _RESOLVED_STR`


# bounded: what it holds is at most the text of the specs loaded (16 MB a file, 16k texts)
@functools.lru_cache(maxsize=1 << 14)
def _core_tag(kind: type, value: str | None, implicit: Any) -> str:
    """PyYAML's own `resolve` with the core schema's resolvers (it reads only class data)."""
    tag = yaml.resolver.BaseResolver.resolve(_CoreSchemaLoader, kind, value, implicit)
    return _RESOLVED.get(tag, tag)


_CoreSchemaLoader.resolve = staticmethod(_core_tag)  # type: ignore[assignment]


def core_scalar(tag: str, text: str) -> Any:
    """The value of a scalar by its (resolved or explicit) tag; ValueError if the text is not
    one (e.g. `!!int abc`)."""
    if tag == _NULL:
        return None
    if tag == _BOOL:
        lowered = text.lower()
        if lowered not in ("true", "false"):
            raise ValueError(f"'{text}' is not true or false")
        return lowered == "true"
    if tag == _INT:
        body = text.lstrip("+-")
        sign = -1 if text.startswith("-") else 1
        if body[:2] in ("0o", "0x"):
            return sign * int(body[2:], 8 if body[1] == "o" else 16)
        return sign * int(body, 10)
    if tag == _FLOAT:
        lowered = text.lower()
        if lowered.endswith(".inf"):
            return -math.inf if lowered.startswith("-") else math.inf
        if lowered == ".nan":
            return math.nan
        return float(text)
    raise ValueError(f"tag '{tag}' has no scalar value")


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


@contextlib.contextmanager
def paused_gc() -> Iterator[None]:
    """Pause Python's cyclic garbage collector for a block (reference counting still frees).

    Loading a spec builds ~10^5 small containers (YAML nodes, dicts, lists, position tuples) that
    all stay alive until the load ends, and every automatic collection rescans all of them: that
    made loading superlinear in the spec size (1200 joints: 520 ms, 270 ms without the rescans).
    """
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()


class _Budget(Exception):
    pass


class _Converter:
    def __init__(self, path: str):
        self.path = path
        self.positions = Positions()
        self.errors: list[Diagnostic] = []
        self.count = 0
        self.top: yaml.Node | None = None
        # (tag, text) -> value: scalars are pure functions of the text, and specs repeat the
        # same numbers and names thousands of times (a 600-joint rig has ~40k scalars)
        self.scalars: dict[tuple[str, str], Any] = {}

    def error(self, node: yaml.Node, code: str, message: str) -> None:
        mark = node.start_mark
        self.errors.append(Diagnostic.error(self.path, mark.line + 1, mark.column + 1, code, message))

    def tagged(self, node: yaml.Node) -> bool:
        """True (and an error) if the file gave the node a tag."""
        if type(node.tag) is _Resolved:
            return False
        shown = node.tag.replace("tag:yaml.org,2002:", "!!")
        self.error(
            node, "yaml-tag", f"tag '{shown}' is not allowed (a spec has no tags); write the plain value"
        )
        return True

    def scalar(self, node: yaml.ScalarNode) -> Any:
        if node.tag is _RESOLVED_STR:
            return node.value
        if self.tagged(node):
            return None
        key = (node.tag, node.value)
        value = self.scalars.get(key, _MISSING)
        if value is _MISSING:
            try:
                value = self.scalars[key] = core_scalar(node.tag, node.value)
            except ValueError as exc:
                self.error(node, "yaml-tag", f"tag '{node.tag}': {exc}")
                return None
        return value

    def convert(self, node: yaml.Node, path: Path_, depth: int) -> Any:
        self.count += 1
        if depth == 1:
            self.top = node  # the top-level value being expanded: where an alias bomb is reported
        if self.count > MAX_NODES:
            raise _Budget(
                self.top or node,
                f"the document expands to more than {MAX_NODES} values (an alias bomb?); write the values out instead of nesting aliases",
            )
        if depth > MAX_DEPTH:
            raise _Budget(node, f"the document nests deeper than {MAX_DEPTH} levels; flatten it")
        mark = node.start_mark
        self.positions.values[path] = (mark.line + 1, mark.column + 1)
        kind = type(node)
        if kind is _SCALAR:
            return node.value if node.tag is _RESOLVED_STR else self.scalar(node)
        if kind is _SEQUENCE:
            return None if self.tagged(node) else self._sequence(node, path, depth)
        if kind is _MAPPING:
            return None if self.tagged(node) else self._mapping(node, path, depth)
        raise TypeError(f"unexpected YAML node {node!r}")

    # The two containers convert their scalar children in place, the same steps as `convert`
    # (count, position, value) without a call per scalar; a child that could pass the node or
    # depth budget, or a container, goes through `convert` itself. About 40% off converting a
    # spec (100k bench centipede: 14 -> 8 ms).

    def _inline(self, depth: int) -> bool:
        """Whether scalar children at `depth` can skip `convert`'s budget checks."""
        return depth != 1 and depth <= MAX_DEPTH

    def _sequence(self, node: yaml.SequenceNode, path: Path_, depth: int) -> list:
        out: list[Any] = []
        values = self.positions.values
        inline = self._inline(depth + 1)
        for i, child in enumerate(node.value):
            if inline and type(child) is _SCALAR and self.count < MAX_NODES:
                self.count += 1
                mark = child.start_mark
                values[(*path, i)] = (mark.line + 1, mark.column + 1)
                out.append(child.value if child.tag is _RESOLVED_STR else self.scalar(child))
            else:
                out.append(self.convert(child, (*path, i), depth + 1))
        return out

    def _mapping(self, node: yaml.MappingNode, path: Path_, depth: int) -> dict:
        result: dict[Any, Any] = {}
        values, keys = self.positions.values, self.positions.keys
        inline = self._inline(depth + 1)
        for key_node, value_node in node.value:
            if type(key_node) is not _SCALAR or (key_node.value == "<<" and not key_node.style):
                self.error(
                    key_node,
                    "yaml-key",
                    "keys must be plain names; merge keys (<<) and complex keys are not supported",
                )
                continue
            if inline and self.count < MAX_NODES:
                self.count += 1  # a key is a node too (its position is never looked up)
                key = key_node.value if key_node.tag is _RESOLVED_STR else self.scalar(key_node)
            else:
                key = self.convert(key_node, (*path, "\0key"), depth + 1)
            if not isinstance(key, str):
                key = key_node.value or "null"  # a key is a name: keep its text (`1e3`, not 1000.0)
            if key in result:
                self.error(key_node, "duplicate-key", f"duplicate key '{key}'; each key may appear once")
                continue
            child = (*path, key)
            mark = key_node.start_mark
            keys[child] = (mark.line + 1, mark.column + 1)
            if inline and type(value_node) is _SCALAR and self.count < MAX_NODES:
                self.count += 1
                mark = value_node.start_mark
                values[child] = (mark.line + 1, mark.column + 1)
                result[key] = value_node.value if value_node.tag is _RESOLVED_STR else self.scalar(value_node)
            else:
                result[key] = self.convert(value_node, child, depth + 1)
        return result


def _too_large(root: yaml.Node) -> yaml.Node | None:
    """The top-level value whose alias expansion passes MAX_NODES, found without expanding it.

    Aliases make the node graph a DAG; sizes are memoized per node, so an alias bomb costs one
    visit per distinct node (milliseconds), not one per expanded value.
    """
    sizes: dict[int, int] = {}

    def size(node: yaml.Node, depth: int) -> int:
        if id(node) in sizes:
            return sizes[id(node)]
        total = 1
        if depth <= MAX_DEPTH and isinstance(node, (yaml.SequenceNode, yaml.MappingNode)):
            children = (
                node.value if isinstance(node, yaml.SequenceNode) else [n for kv in node.value for n in kv]
            )
            for child in children:
                total += size(child, depth + 1)
                if total > MAX_NODES:
                    break
        sizes[id(node)] = total
        return total

    if size(root, 0) <= MAX_NODES:
        return None
    if isinstance(root, yaml.MappingNode):  # report the top-level value that passes the limit
        total = 1
        for key, value in root.value:
            total += size(key, 1) + size(value, 1)
            if total > MAX_NODES:
                return value
    return root


def _yaml_problem(exc: yaml.YAMLError, text: str) -> tuple[int, int, str]:
    """(line, column, message) of what PyYAML refused, in rigc's words."""
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        problem = exc.problem or exc.context or "malformed YAML"
        if "another document" in problem:
            return line, col, "the file holds several YAML documents ('---'); a spec is one document"
        if "tab character" in problem:
            return line, col, "malformed YAML: a tab character is used for indentation; indent with spaces"
        message = f"malformed YAML: {problem}"
        ctx = exc.context_mark
        if (
            exc.context
            and exc.context.startswith("while parsing")
            and exc.problem
            and ctx
            and (ctx.line, ctx.column) != (mark.line, mark.column)
        ):
            # e.g. an unclosed bracket: say where the construct began, not only where it broke
            message += f" ({exc.context} started at line {ctx.line + 1}, column {ctx.column + 1})"
        return line, col, message
    if isinstance(exc, yaml.reader.ReaderError):  # a character YAML refuses: at its place
        before = text[: exc.position]  # YAML's line breaks: CR LF, CR, LF, NEL, LS, PS
        breaks = list(_LINE_BREAK.finditer(before))
        line, col = len(breaks) + 1, exc.position - (breaks[-1].end() if breaks else 0) + 1
        what = f"#x{exc.character:04x}" if isinstance(exc.character, int) else repr(exc.character)
        return line, col, f"malformed YAML: character {what} is not allowed in YAML ({exc.reason}); remove it"
    return 1, 1, f"malformed YAML: {' '.join(str(exc).split())}"  # e.g. several documents in one file


_LINE_BREAK = re.compile("\r\n|[\r\n\x85\u2028\u2029]")


@paused_gc()
def load_yaml(path: str | Path, shown: str, source: bytes | None = None) -> tuple[Any, Positions]:
    """Load one YAML document, returning plain data and where each part of it came from.

    `shown` is the path as the user wrote it, for diagnostics; `source`, when given, is the
    file's content as an editor holds it (rigc view's unsaved edits), read instead of the file. Raises SpecError for anything
    unreadable: missing file, oversized file, malformed YAML, disallowed tags, duplicate keys,
    alias bombs, empty documents.
    """

    def fail(line: int, col: int, code: str, message: str) -> SpecError:
        return SpecError([Diagnostic.error(shown, line, col, code, message)])

    try:
        size = Path(path).stat().st_size if source is None else len(source)
        if size > MAX_FILE_BYTES:
            raise fail(1, 1, "file-too-large", f"file is {size} bytes; the limit is {MAX_FILE_BYTES} bytes")
        raw = Path(path).read_bytes() if source is None else source
    except SpecError:
        raise
    except OSError as exc:
        raise fail(0, 0, "unreadable", f"cannot read spec: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        col = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise fail(
            line,
            col,
            "encoding",
            f"file is not UTF-8 text ({exc.reason} at byte {exc.start}); save it as UTF-8",
        ) from None
    try:
        root = yaml.compose(text, Loader=_CoreSchemaLoader)
    except yaml.YAMLError as exc:
        line, col, message = _yaml_problem(exc, text)
        raise fail(line, col, "yaml-syntax", message) from None
    if root is None:
        raise fail(1, 1, "empty", "the spec is empty; start it with 'rigc: 1'")
    # Without an anchor ('&') there are no aliases, so the node count is what the text holds
    # (bounded by the file size) and the converter's own budget suffices.
    big = _too_large(root) if "&" in text else None
    if big is not None:
        mark = big.start_mark
        raise fail(
            mark.line + 1,
            mark.column + 1,
            "yaml-too-large",
            f"the document expands to more than {MAX_NODES} values (an alias bomb?); write the values out instead of nesting aliases",
        )
    conv = _Converter(shown)
    try:
        data = conv.convert(root, (), 0)
    except _Budget as budget:
        node, message = budget.args
        mark = node.start_mark
        raise fail(mark.line + 1, mark.column + 1, "yaml-too-large", message) from None
    if conv.errors:
        raise SpecError(conv.errors)
    return data, conv.positions
