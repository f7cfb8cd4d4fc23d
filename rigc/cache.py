"""What rigc generates once and keeps: the cache folder, and the code of its dataclasses' methods.

`@dataclass` writes the source of each class's __init__, __repr__, __eq__, __hash__,
__setattr__ ... and compiles it on every start: for `rigc compile` 36 classes, about 200
compiles, 20 ms of a biped's 0.45 s (Python 3.11). `install()` gives the dataclasses module an
`exec` that takes the code object compiled from the same text out of a cache (marshal, one file
per interpreter version, `sys.implementation.cache_tag`), so only a text never seen before is
compiled, exactly as exec would compile it (file "<string>", no inherited __future__ flags).
The text is the key: a changed class simply misses, and nothing else decides what runs. Only
rigc's own classes go through it (a library user's are compiled as usual, by exec itself). The
file holds one marshalled table per module, unpacked when that module defines its first class
(`rigc --help` unpacks only rigc.diagnostics'), and is rewritten at exit when a start compiled
something new. Loading costs ~1 ms for a compile; an unreadable or unwritable cache only means
compiling again.
"""

from __future__ import annotations

import atexit
import builtins
import dataclasses
import marshal
import os
import sys
from types import CodeType
from typing import Any

from rigc.atomic import write_atomic

MAX_PER_MODULE = 256  # texts kept per module (past versions of its classes too), then start again


def cache_folder() -> str:
    """Where rigc keeps what it generates once: $RIGC_CACHE_DIR, else $XDG_CACHE_HOME/rigc,
    else ~/.cache/rigc."""
    if os.environ.get("RIGC_CACHE_DIR"):
        return os.environ["RIGC_CACHE_DIR"]
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "rigc")


def dataclass_cache_file() -> str:
    return os.path.join(cache_folder(), f"dataclasses.{sys.implementation.cache_tag}.marshal")


class _DataclassCode:
    """The `exec` the dataclasses module calls: rigc's texts compiled once, by module."""

    def __init__(self) -> None:
        self.path: str | None = None  # the cache file, fixed at first use
        self.tables: dict[str, bytes] | None = None  # module -> its marshalled {text: code}
        self.codes: dict[str, dict[str, Any]] = {}  # module -> {text: code}, unpacked
        self.compiled: dict[str, dict[str, Any]] = {}  # module -> texts compiled in this process

    def __call__(self, source: Any, globals: dict | None = None, locals: dict | None = None) -> None:
        module = (globals or {}).get("__name__", "")
        if not isinstance(source, str) or not (module == "rigc" or module.startswith("rigc.")):
            return builtins.exec(source, globals, locals)
        codes = self.codes.get(module)
        if codes is None:
            codes = self.codes[module] = _unpack(self._tables().get(module))
        code = codes.get(source)
        if type(code) is not CodeType:
            code = codes[source] = compile(source, "<string>", "exec", dont_inherit=True)
            if not self.compiled:
                atexit.register(self.save)
            self.compiled.setdefault(module, {})[source] = code
        return builtins.exec(code, globals, locals)

    def _tables(self) -> dict[str, bytes]:
        if self.tables is None:
            self.path = dataclass_cache_file()
            self.tables = _read(self.path)
        return self.tables

    def save(self) -> None:
        """Add what this process compiled to the file (re-read: other processes may have
        added to it meanwhile)."""
        path = self.path or dataclass_cache_file()
        tables = _read(path)
        for module, new in self.compiled.items():
            old = _unpack(tables.get(module))
            merged = {**old, **new} if len(old) < MAX_PER_MODULE else new
            tables[module] = marshal.dumps(merged)
        data = marshal.dumps(tables)
        from pathlib import Path  # start-up: only a start that compiled something writes

        try:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            write_atomic(Path(path), lambda tmp: tmp.write_bytes(data))
        except OSError:
            pass


def _read(path: str) -> dict[str, bytes]:
    try:
        with open(path, "rb") as f:
            tables = marshal.load(f)
    except (OSError, ValueError, EOFError, TypeError):
        return {}
    return tables if isinstance(tables, dict) else {}


def _unpack(table: bytes | None) -> dict[str, Any]:
    try:
        codes = marshal.loads(table) if isinstance(table, bytes) else {}
    except (ValueError, EOFError, TypeError):
        return {}
    return codes if isinstance(codes, dict) else {}


def install() -> None:
    """Route the dataclasses module's exec through the cache (once per process)."""
    if not isinstance(getattr(dataclasses, "exec", None), _DataclassCode):
        dataclasses.exec = _DataclassCode()  # type: ignore[attr-defined]
