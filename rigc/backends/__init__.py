"""The back ends: an output file's extension picks its writer; all files of a compile are staged.

Every writer has the signature `write(compiled, out: Output, pose)`. `Output` names the final
target (what other files refer to, e.g. an OBJ's `mtllib`) apart from the temporary file the
writer fills, so every file of a compile, companions such as the `.mtl` included, goes through
one `atomic.staged_outputs` and lands together or not at all.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from rigc.atomic import staged_outputs
from rigc.backends import gltf, obj, usd
from rigc.backends.output import Output
from rigc.compiler import CompiledRig


@dataclass(frozen=True)
class Backend:
    """One output format: its writer and the files it writes beside the target."""

    write: Callable[[CompiledRig, Output, str | None], None]
    companions: tuple[str, ...] = ()  # suffixes of files written beside the target


BACKENDS = {
    ".usda": Backend(usd.write_usd),
    ".usdc": Backend(usd.write_usd),
    ".usd": Backend(usd.write_usd),
    ".usdz": Backend(usd.write_usd),
    ".obj": Backend(obj.write_obj, companions=(".mtl",)),
    ".glb": Backend(gltf.write_gltf),
    ".gltf": Backend(gltf.write_gltf),
}
EXTENSIONS = tuple(BACKENDS)
DEFAULT_FORMAT = "usda"  # what `rigc compile` writes without -o or --out-format


def files_written(targets: list[Path]) -> list[Path]:
    """Every file a compile to `targets` writes: the targets, then their companions."""
    extra = [t.with_suffix(s) for t in targets for s in BACKENDS[t.suffix.lower()].companions]
    return [*targets, *extra]


def write_outputs(compiled: CompiledRig, targets: list[Path], pose: str | None = None) -> dict[str, float]:
    """Write every output (all staged, then all renamed). Returns seconds per extension."""
    files = files_written(targets)
    times: dict[str, float] = {}
    with staged_outputs(files) as temps:
        staged = dict(zip(files, temps, strict=True))
        for target in targets:
            backend = BACKENDS[target.suffix.lower()]
            companions = {s: staged[target.with_suffix(s)] for s in backend.companions}
            start = time.perf_counter()
            backend.write(compiled, Output(target, staged[target], companions), pose)
            ext = target.suffix.lower()
            times[ext] = times.get(ext, 0.0) + time.perf_counter() - start
    return times
