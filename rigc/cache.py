"""What rigc generates once and keeps: the cache folder, and the code of its dataclasses' methods.

`@dataclass` writes the source of each class's __init__, __repr__, __eq__, __hash__,
__setattr__ ... and compiles it on every start: for `rigc compile` 36 classes, about 200
compiles, 20 ms of a biped's 0.45 s (Python 3.11). `install()` gives the dataclasses module an
`exec` that takes the code object compiled from the same text out of a cache (marshal, one file
per interpreter version, `sys.implementation.cache_tag`), so only a text never seen before is
compiled, exactly as exec would compile it (file "<string>", no inherited __future__ flags).
The text is the key: a changed class simply misses, and nothing else decides what runs. Only
rigc's own classes are stored (a library user's are compiled as usual); the file is rewritten at
exit when a start compiled something new. Loading it costs ~1 ms; an unreadable or unwritable
cache only means compiling again.
"""

from __future__ import annotations

import atexit
import builtins
import dataclasses
import marshal
import os
import sys
from pathlib import Path
from typing import Any

from rigc.atomic import write_atomic

MAX_ENTRIES = 4096  # more: texts of many past versions; start again from this process's own


def cache_dir() -> Path:
    """Where rigc keeps what it generates once: $RIGC_CACHE_DIR, else $XDG_CACHE_HOME/rigc,
    else ~/.cache/rigc."""
    if os.environ.get("RIGC_CACHE_DIR"):
        return Path(os.environ["RIGC_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "rigc"


def dataclass_cache_file() -> Path:
    return cache_dir() / f"dataclasses.{sys.implementation.cache_tag}.marshal"


class _DataclassCode:
    """The `exec` the dataclasses module calls: code objects by source text, filled lazily."""

    def __init__(self) -> None:
        self.codes: dict[str, Any] | None = None  # text -> code object; None until first use
        self.path: Path | None = None  # the file they came from, and are saved to
        self.used: dict[str, Any] = {}  # this process's rigc texts
        self.compiled = 0  # rigc texts compiled here (missing from the cache)

    def __call__(self, source: Any, globals: dict | None = None, locals: dict | None = None) -> None:
        if not isinstance(source, str):
            return builtins.exec(source, globals, locals)
        if self.codes is None:
            self.path = dataclass_cache_file()
            self.codes = _load(self.path)
        code = self.codes.get(source)
        if code is None:
            code = compile(source, "<string>", "exec", dont_inherit=True)
            if _is_rigc(globals):
                self.codes[source] = code
                self.compiled += 1
                if self.compiled == 1:
                    atexit.register(self.save)
        if _is_rigc(globals):
            self.used[source] = code
        return builtins.exec(code, globals, locals)

    def save(self) -> None:
        """Merge what this process compiled into the file (other processes may have added)."""
        path = self.path or dataclass_cache_file()
        merged = _load(path)
        if len(merged) > MAX_ENTRIES:
            merged = {}
        merged.update(self.used)
        data = marshal.dumps(merged)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(path, lambda tmp: Path(tmp).write_bytes(data))
        except OSError:
            pass


def _is_rigc(globals: dict | None) -> bool:
    name = (globals or {}).get("__name__", "")
    return name == "rigc" or name.startswith("rigc.")


def _load(path: Path) -> dict[str, Any]:
    try:
        codes = marshal.loads(path.read_bytes())
    except (OSError, ValueError, EOFError, TypeError):
        return {}
    return codes if isinstance(codes, dict) else {}


def install() -> None:
    """Route the dataclasses module's exec through the cache (once per process)."""
    if not isinstance(getattr(dataclasses, "exec", None), _DataclassCode):
        dataclasses.exec = _DataclassCode()  # type: ignore[attr-defined]
