"""What rigc generates once and keeps: the cache folder, and the code that Python itself would
otherwise generate again on every start (rigc's dataclass methods, compiled regular expressions).

Dataclasses: `@dataclass` writes the source of each class's __init__, __repr__, __eq__,
__hash__, __setattr__ ... and compiles it on every start (for `rigc compile` 36 classes, about
200 compiles, 20 ms of a biped's 0.45 s on Python 3.11). The dataclasses module's `exec` becomes
one that takes the code object compiled from the same text out of the cache, compiled exactly
as exec would (file "<string>", no inherited __future__ flags); the text is the key, so a
changed class simply misses. Only rigc's own classes go through it (a library user's are
compiled by exec itself). The file holds one marshalled table per module, unpacked when that
module defines its first class (`rigc --help` unpacks only rigc.diagnostics').

Regular expressions: re compiles a pattern (parse, then its _sre code) the first time a process
uses it: PyYAML's reader alone spends ~6 ms on one Unicode class, about 12 ms in all per
compile. re's compile step becomes one that hands `_sre.compile` the stored code of a pattern
seen before; a miss is compiled by re as usual, and its code is stored only if the pattern made
from it equals re's own (Pattern equality compares flags and code), so what runs is always what
re would have made.

Both files are marshal, per interpreter (`sys.implementation.cache_tag`, and the bytecode and
_sre magic numbers inside), rewritten at exit when a start compiled something new. Loading
costs ~1 ms; an unreadable or unwritable cache only means compiling again.
"""

from __future__ import annotations

import _sre
import atexit
import builtins
import dataclasses
import marshal
import os
import re
import sys
from importlib._bootstrap_external import MAGIC_NUMBER
from types import CodeType
from typing import Any

from rigc.atomic import store_cache_file

MAX_PER_MODULE = 256  # dataclass texts kept per module (past versions too), then start again
MAX_PATTERNS = 1024  # patterns kept or noted (a library user's too), then start again
_STOCK_RE_COMPILE = re._compiler.compile


def cache_folder() -> str:
    """Where rigc keeps what it generates once: $RIGC_CACHE_DIR, else $XDG_CACHE_HOME/rigc,
    else ~/.cache/rigc."""
    if os.environ.get("RIGC_CACHE_DIR"):
        return os.environ["RIGC_CACHE_DIR"]
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "rigc")


class _Stored:
    """One cache file: a dict, valid only for the interpreter and _sre that wrote it."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.path: str | None = None  # fixed at first use, so a save goes where the load came from
        self.table: dict | None = None

    def load(self) -> dict:
        if self.table is None:
            self.path = os.path.join(cache_folder(), f"{self.name}.{sys.implementation.cache_tag}.marshal")
            self.table = _read(self.path)
        return self.table

    def save(self, update: Any) -> None:
        """Write `update(the file's table as it is now)`, re-read (other processes add too)."""
        self.load()
        path = self.path
        data = marshal.dumps((MAGIC_NUMBER, _sre.MAGIC, update(_read(path))))
        from pathlib import Path  # start-up: only a start that compiled something writes

        store_cache_file(Path(path), data)


def _read(path: str | None) -> dict:
    try:
        with open(path or "", "rb") as f:
            magic, sre_magic, table = marshal.loads(f.read())
    except (OSError, ValueError, EOFError, TypeError):
        return {}
    ok = magic == MAGIC_NUMBER and sre_magic == _sre.MAGIC and isinstance(table, dict)
    return table if ok else {}


def _unpack(table: bytes | None) -> dict[str, Any]:
    try:
        codes = marshal.loads(table) if isinstance(table, bytes) else {}
    except (ValueError, EOFError, TypeError):
        return {}
    return codes if isinstance(codes, dict) else {}


class _DataclassCode:
    """The `exec` the dataclasses module calls: rigc's texts compiled once, by module."""

    def __init__(self) -> None:
        self.stored = _Stored("dataclasses")  # module -> its marshalled {text: code}
        self.codes: dict[str, dict[str, Any]] = {}  # module -> {text: code}, unpacked
        self.compiled: dict[str, dict[str, Any]] = {}  # module -> texts compiled in this process

    def __call__(self, source: Any, globals: dict | None = None, locals: dict | None = None) -> None:
        module = (globals or {}).get("__name__", "")
        if not isinstance(source, str) or not (module == "rigc" or module.startswith("rigc.")):
            return builtins.exec(source, globals, locals)
        codes = self.codes.get(module)
        if codes is None:
            codes = self.codes[module] = _unpack(self.stored.load().get(module))
        code = codes.get(source)
        if type(code) is not CodeType:
            code = codes[source] = compile(source, "<string>", "exec", dont_inherit=True)
            if not self.compiled:
                atexit.register(self.save)
            self.compiled.setdefault(module, {})[source] = code
        return builtins.exec(code, globals, locals)

    def save(self) -> None:
        def update(tables: dict) -> dict:
            for module, new in self.compiled.items():
                old = _unpack(tables.get(module))
                tables[module] = marshal.dumps({**old, **new} if len(old) < MAX_PER_MODULE else new)
            return tables

        self.stored.save(update)


class _RegexCode:
    """re's compile step (re._compiler.compile): the _sre code of patterns seen before.

    A pattern's code is stored the second time a start meets it: a pattern built anew by every
    process (tokenize's, from a set of string prefixes in hash order) is only noted, never
    compiled twice."""

    def __init__(self) -> None:
        self.stored = _Stored("regex")  # (pattern, flags) -> _sre.compile's arguments, or None: seen once
        self.new: dict[tuple, tuple | None] = {}
        self.used: set[tuple] = set()
        self.compiled = 0  # patterns re compiled in this process (the rest came from the cache)

    def __call__(self, pattern: Any, flags: int = 0) -> re.Pattern:
        if type(pattern) not in (str, bytes) or type(flags) is not int or flags & re.DEBUG:
            return _STOCK_RE_COMPILE(pattern, flags)
        key = (pattern, flags)
        table = self.stored.load()
        args = table.get(key, ())
        if args:
            try:
                self.used.add(key)
                return _sre.compile(pattern, *args)
            except (TypeError, ValueError, RuntimeError):  # not valid _sre code: compile it
                pass
        compiled = _STOCK_RE_COMPILE(pattern, flags)
        self.compiled += 1
        if args == ():  # never met: note it
            self._note(key, None)
        else:  # met before: keep its code if it makes the very pattern re made
            args = _sre_arguments(pattern, flags)
            if args is not None and _sre.compile(pattern, *args) == compiled:
                self._note(key, args)
        return compiled

    def _note(self, key: tuple, args: tuple | None) -> None:
        if not self.new:
            atexit.register(self.save)
        self.new[key] = args
        self.used.add(key)

    def save(self) -> None:
        def update(table: dict) -> dict:
            if len(table) + len(self.new) > MAX_PATTERNS:  # start again from this process's own
                table = {k: v for k, v in table.items() if k in self.used}
            for key, args in self.new.items():
                if args is not None or not table.get(key):
                    table[key] = args
            return table

        self.stored.save(update)


def _sre_arguments(pattern: str | bytes, flags: int) -> tuple | None:
    """What re._compiler.compile passes to _sre.compile after `pattern`, or None if this
    Python's re works otherwise (then nothing is stored)."""
    try:
        parsed = re._parser.parse(pattern, flags)
        code = re._compiler._code(parsed, flags)
        groupindex = dict(parsed.state.groupdict)
        indexgroup = [None] * parsed.state.groups
        for name, i in groupindex.items():
            indexgroup[i] = name
        code = [int(op) for op in code]  # opcodes are int subclasses, which marshal refuses
        return (int(flags | parsed.state.flags), code, parsed.state.groups - 1, groupindex, tuple(indexgroup))
    except Exception:  # private API of re: any change means no cache, never a wrong pattern
        return None


def install() -> None:
    """Route dataclasses' exec and re's compile step through the caches (once per process)."""
    if not isinstance(getattr(dataclasses, "exec", None), _DataclassCode):
        dataclasses.exec = _DataclassCode()  # type: ignore[attr-defined]
    if not isinstance(re._compiler.compile, _RegexCode):
        re._compiler.compile = _RegexCode()
