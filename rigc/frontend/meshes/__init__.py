"""Mesh files of mesh parts: read by extension, checked to be a closed solid, kept in the model.

The front end reads every mesh part (so `rigc validate` rejects exactly what `rigc compile`
would), but a spec without mesh parts must not pay for numpy and the readers: they are loaded
by name, on first use, like the CLI's commands.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from rigc.frontend.context import SpecContext
from rigc.frontend.yaml_source import Path_
from rigc.model import MeshData

# extension -> the module that reads it (rigc.frontend.meshes.<module>.read)
READERS = {".obj": "obj"}
SUPPORTED = tuple(READERS)


class MeshFileError(Exception):
    """A mesh file that cannot be a part: the message says what is wrong, in the user's terms."""


def read_part_mesh(ctx: SpecContext, where: Path_, file: Path, label: str) -> MeshData | None:
    """Read and check one part's mesh file; on a defect, report it at `where` (the spec's `file`
    value) as '<label> <what is wrong>' and return None."""
    reader = importlib.import_module(f"rigc.frontend.meshes.{READERS[file.suffix.lower()]}")
    solid = importlib.import_module("rigc.frontend.meshes.solid")
    try:
        vertices, faces = reader.read(file)
        mesh, flipped = solid.closed_solid(vertices, faces)
    except MeshFileError as exc:
        ctx.error(where, "mesh-invalid", f"{label} {exc}")
        return None
    if flipped:
        ctx.warning(where, "mesh-inverted", f"{label} is wound inside out; rigc flipped it")
    return mesh
