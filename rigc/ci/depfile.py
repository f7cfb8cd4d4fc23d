"""Make/Ninja depfiles for `rigc compile --depfile`: outputs depend on each spec and on every
mesh file it reads, so a build system rebuilds exactly when one of them changes."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Dependencies:
    """One compile's rule: the files it wrote and the files it read (the spec first)."""

    targets: tuple[str, ...]
    deps: tuple[str, ...]


def depfile_text(rules: list[Dependencies]) -> str:
    """`targets: deps` per spec, plus an empty rule per dependency so a deleted mesh file makes
    make rebuild instead of failing (like gcc -MP)."""
    out = []
    deps_seen: list[str] = []
    for rule in rules:
        out.append(" ".join(map(_escape, rule.targets)) + ": " + " ".join(map(_escape, rule.deps)) + "\n")
        deps_seen.extend(d for d in rule.deps[1:] if d not in deps_seen)  # the spec itself needs none
    out.extend(f"{_escape(d)}:\n" for d in deps_seen)
    return "".join(out)


def _escape(path: str) -> str:
    shown = _display_path(path)
    return shown.replace("\\", "\\\\").replace(" ", "\\ ").replace("#", "\\#").replace("$", "$$")


def _display_path(path: str) -> str:
    """Relative to the working folder when inside it (as build files name them), else absolute."""
    p = Path(path).absolute()
    try:
        return str(p.relative_to(Path.cwd()))
    except ValueError:
        return str(p)
