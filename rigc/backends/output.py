"""What a writer is handed: where to write now, and where the file lands."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Output:
    """One output of a compile, staged by `atomic.staged_outputs` with all the others."""

    target: Path  # the final file the user asked for (what other files refer to)
    temp: Path  # the staged file to write (renamed to `target` once every output is written)
    companions: dict[str, Path]  # suffix -> staged file written beside the target (".mtl")
