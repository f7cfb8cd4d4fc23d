"""Diagnostics: compiler-style messages with a file, line and column, and rigc's exit codes.

Every front-end check reports here instead of raising at the first problem, so a user sees all
errors of a spec in one run, each pointing at the key or value that is wrong.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable
from dataclasses import asdict, dataclass

# The contract's exit codes. Anything else is a bug: a traceback, and EXIT_BUG in batch runs.
EXIT_OK = 0
EXIT_MISMATCH = 1  # `rigc check`: a golden does not match
EXIT_INVALID = 2  # invalid spec, bad usage or unreadable input
EXIT_BUG = 70  # EX_SOFTWARE: an unexpected exception inside rigc (one spec of a batch)
EXIT_INTERRUPTED = 130  # Ctrl-C, as shells report SIGINT


@dataclass(frozen=True, order=True)
class Diagnostic:
    """One message about an input file. Lines and columns are 1-based; 0 means unknown."""

    path: str  # the file as the user named it
    line: int
    column: int
    severity: str  # "error" or "warning"
    code: str  # stable machine-readable identifier, e.g. "unknown-key"
    message: str

    @classmethod
    def error(cls, path: str, line: int, column: int, code: str, message: str) -> Diagnostic:
        return cls(path, line, column, "error", code, message)

    @classmethod
    def warning(cls, path: str, line: int, column: int, code: str, message: str) -> Diagnostic:
        return cls(path, line, column, "warning", code, message)

    def format_text(self) -> str:
        return one_line(f"{self.path}:{self.line}:{self.column}: {self.severity}: {self.message}")

    def format_json(self) -> str:
        import json  # start-up: only `--format json` needs it

        # "file" is the name CI tools expect; "path" is kept as the same value for scripts.
        return json.dumps({**asdict(self), "file": self.path}, sort_keys=True)


# Line breaks and other control characters, as escapes: a name written with a line break
# (`name: "a\nb"`) split its diagnostic in two, and could forge a line that reads as another.
_ESCAPES = {c: f"\\x{c:02x}" for c in (*range(0x20), 0x7F) if c != 0x09}
_ESCAPES.update({0x0A: "\\n", 0x0D: "\\r", 0x85: "\\x85", 0x2028: "\\u2028", 0x2029: "\\u2029"})


def one_line(text: str) -> str:
    """The text with its line breaks and control characters escaped: one line of a terminal."""
    return text.translate(_ESCAPES)


class SpecError(Exception):
    """Raised when an input is invalid; carries every diagnostic found (exit code 2)."""

    def __init__(self, diagnostics: Iterable[Diagnostic]):
        self.diagnostics = sorted(diagnostics, key=lambda d: (d.path, d.line, d.column))
        super().__init__("\n".join(d.format_text() for d in self.diagnostics))


class UsageError(Exception):
    """Bad command-line usage or an unusable output path: one message, exit code 2."""


def did_you_mean(word: object, candidates: Iterable[str]) -> str:
    """A ' did you mean ...?' suffix for a misspelt key or name, or '' if nothing is close."""
    if not isinstance(word, str):
        return ""
    import difflib  # start-up (3 ms with heapq): only a misspelt word needs it

    matches = difflib.get_close_matches(word, sorted(set(candidates)), n=1, cutoff=0.6)
    return f"; did you mean '{matches[0]}'?" if matches else ""


def format_note(
    message: str, fmt: str = "text", path: str = "", severity: str = "info", code: str = "summary"
) -> str:
    """A stderr line that is about no place in a spec (a summary, a usage error): as written,
    or with `--format json` a JSON line with the diagnostics' keys (line and column 0), so that
    stderr stays JSON lines throughout."""
    if fmt != "json":
        return one_line(message if severity != "error" else f"error: {message}")
    return Diagnostic(path, 0, 0, severity, code, message).format_json()


def format_diagnostics(diagnostics: Iterable[Diagnostic], fmt: str = "text") -> str:
    """All diagnostics, one per line, as text or JSON lines."""
    render = Diagnostic.format_json if fmt == "json" else Diagnostic.format_text
    return "\n".join(render(d) for d in diagnostics)


def print_diagnostics(diagnostics: Iterable[Diagnostic], fmt: str = "text") -> None:
    """Print diagnostics to stderr (nothing if there are none)."""
    text = format_diagnostics(diagnostics, fmt)
    if text:
        print(text, file=sys.stderr)
