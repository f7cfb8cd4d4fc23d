"""What every front-end check needs: the spec's data, where each value is, and one list of
diagnostics that the schema and semantic checks all append to (so one run reports them all)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rigc.diagnostics import Diagnostic
from rigc.frontend.yaml_source import Path_, Positions


@dataclass
class SpecContext:
    data: Any  # the loaded YAML document (plain dicts, lists and scalars)
    positions: Positions
    shown: str  # the spec path as the user wrote it
    spec_path: Path  # absolute
    asset_root: Path  # absolute
    diags: list[Diagnostic] = field(default_factory=list)
    warnings: list[Diagnostic] = field(default_factory=list)

    def error(self, path: Path_, code: str, message: str, *, at_key: bool = False) -> None:
        """An error at the value under `path` (or at its key, for 'unknown key'-like errors)."""
        line, col = self.positions.key(path) if at_key else self.positions.value(path)
        self.diags.append(Diagnostic.error(self.shown, line, col, code, message))

    def warning(self, path: Path_, code: str, message: str) -> None:
        line, col = self.positions.value(path)
        self.warnings.append(Diagnostic.warning(self.shown, line, col, code, message))

    def section(self, key: str) -> Any:
        return self.data.get(key) if isinstance(self.data, dict) else None

    def items(self, key: str) -> list[tuple[int, dict]]:
        """(index, entry) of the mapping entries of a list section ('skeleton', 'parts')."""
        seq = self.section(key)
        if not isinstance(seq, list):
            return []
        return [(i, item) for i, item in enumerate(seq) if isinstance(item, dict)]

    def joint_names_complete(self) -> bool:
        """True if every joint has a readable name, so a name not among them is really unknown.

        (With a missing or malformed skeleton, "bone 'x' is not a joint" would be a false alarm.)
        """
        seq = self.section("skeleton")
        return (
            isinstance(seq, list)
            and bool(seq)
            and all(isinstance(item, dict) and isinstance(item.get("name"), str) for item in seq)
        )

    def where(self, path: Path_) -> str:
        """A human name for the thing a path is inside: joint 'spine', part 'belly', pose 'x'."""
        if len(path) >= 2 and path[0] in ("skeleton", "parts") and isinstance(path[1], int):
            items = self.section(str(path[0]))
            item = items[path[1]] if isinstance(items, list) and path[1] < len(items) else None
            kind = "joint" if path[0] == "skeleton" else "part"
            name = item.get("name") if isinstance(item, dict) else None
            label = f"{kind} '{name}'" if isinstance(name, str) else f"{kind} #{path[1] + 1}"
            rest = ".".join(str(p) for p in path[2:])
            return f"{label}{' ' + rest if rest else ''}"
        if len(path) >= 2 and path[0] == "poses":
            rest = ".".join(str(p) for p in path[2:])
            return f"pose '{path[1]}'{' ' + rest if rest else ''}"
        return ".".join(str(p) for p in path) if path else "the top level"
