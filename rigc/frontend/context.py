"""What every front-end check needs: the spec's data, where each value is, and one list of
diagnostics that the schema and semantic checks all append to (so one run reports them all)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rigc.diagnostics import Diagnostic
from rigc.frontend.yaml_source import Path_, Positions
from rigc.model import Generated


@dataclass
class SpecContext:
    """One spec being checked: its data, where each value was written, and the diagnostics so far."""

    data: Any  # the loaded YAML document (plain dicts, lists and scalars)
    positions: Positions
    shown: str  # the spec path as the user wrote it
    spec_path: Path  # absolute
    asset_root: Path  # absolute
    diags: list[Diagnostic] = field(default_factory=list)
    warnings: list[Diagnostic] = field(default_factory=list)
    # Entries the expansion pass generated (rigc.frontend.expand): how, by path prefix
    # (("skeleton", k), ("parts", k), ("poses", name[, joint])), and their model records.
    notes: dict[Path_, str] = field(default_factory=dict)
    generated: dict[tuple[str, int], Generated] = field(default_factory=dict)
    written: dict[tuple[str, int], int] = field(default_factory=dict)  # expanded entry -> written index
    _reported: set = field(default_factory=set)  # (line, column, code) of errors so far
    error_sections: set = field(default_factory=set)  # top-level keys with an error ("" the document)
    chains: tuple[str, ...] = ()  # names of repeated joints (each stands for all its links)
    _expansion_errors: set = field(default_factory=set)  # (line, column) of the expansion's errors
    _ordinals: tuple[list, list[int]] | None = None  # (parts list, `_bone_ordinals` of it)
    said_of_files: set = field(default_factory=set)  # (mesh file, warning) said once per compile

    def error(self, path: Path_, code: str, message: str, *, at_key: bool = False) -> None:
        """An error at the value under `path` (or at its key, for 'unknown key'-like errors).

        On a generated entry the message says how it was generated, and an error that its
        written entry (or an earlier twin or link of it) already has at that place is not
        repeated."""
        line, col = self.positions.key(path) if at_key else self.positions.value(path)
        note = self._note(path)
        if (line, col) in self._expansion_errors:
            return  # a follow-on of what the expansion already said there
        if note is not None:
            if (line, col, code) in self._reported:
                return
            message = f"{message} ({note})"
        self._reported.add((line, col, code))
        self.error_sections.add(str(path[0]) if path else "")
        self.diags.append(Diagnostic.error(self.shown, line, col, code, message))

    def warning(self, path: Path_, code: str, message: str) -> None:
        line, col = self.positions.value(path)
        note = self._note(path)
        message = f"{message} ({note})" if note is not None else message
        self.warnings.append(Diagnostic.warning(self.shown, line, col, code, message))

    def _note(self, path: Path_) -> str | None:
        if not self.notes:
            return None
        found = [self.notes[p] for p in (tuple(path[:2]), tuple(path[:3])) if p in self.notes]
        return "; ".join(dict.fromkeys(found)) if found else None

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
        """A human name for the thing a path is inside, as the spec names it: joint 'spine',
        part 'belly' capsule.radius, part 'arm_0' at[1] (a part's default name), pose 'x'."""
        if len(path) >= 2 and path[0] in ("skeleton", "parts") and isinstance(path[1], int):
            kind = "joint" if path[0] == "skeleton" else "part"
            name = self.entry_name(str(path[0]), path[1])
            number = self.written.get((str(path[0]), path[1]), path[1]) + 1  # as the file counts them
            label = f"{kind} '{name}'" if name is not None else f"{kind} #{number}"
            rest = _subpath(path[2:])
            return f"{label}{' ' + rest if rest else ''}"
        if len(path) >= 2 and path[0] == "poses":
            rest = _subpath(path[2:])
            return f"pose '{path[1]}'{' ' + rest if rest else ''}"
        return _subpath(path) if path else "the top level"

    def entry_name(self, section: str, index: int) -> str | None:
        """The name of a joint or part entry: its `name`, or a part's default "<bone>_<n>" (n
        counts that bone's parts from 0, named or not); None if it has neither."""
        entries = self.section(section)
        item = entries[index] if isinstance(entries, list) and index < len(entries) else None
        if not isinstance(item, dict):
            return None
        if isinstance(item.get("name"), str):
            return item["name"]
        bone = item.get("bone")
        if section != "parts" or not isinstance(bone, str):
            return None
        return f"{bone}_{self._bone_ordinals(entries)[index]}"

    def _bone_ordinals(self, entries: list) -> list[int]:
        """Per part entry: how many entries before it name the same bone, all in one pass and
        kept for this list (the checks do not edit the data they read). Counting afresh for
        each name made naming every part quadratic: 9 ms of a 200-part rig's load, now 0.1."""
        cached = self._ordinals
        if cached is not None and cached[0] is entries and len(cached[1]) == len(entries):
            return cached[1]
        seen: dict[str, int] = {}
        out = []
        for other in entries:
            bone = other.get("bone") if isinstance(other, dict) else None
            if isinstance(bone, str):
                out.append(seen.get(bone, 0))
                seen[bone] = out[-1] + 1
            else:
                out.append(0)
        self._ordinals = (entries, out)
        return out


def _subpath(path: Path_) -> str:
    """('at', 1) -> 'at[1]'; ('dof', 'x', 0) -> 'dof.x[0]'; ('capsule', 'radius') -> 'capsule.radius'."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out
