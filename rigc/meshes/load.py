"""The mesh stage's entry point: a mesh file in, a closed outward-wound solid out (or one
MeshFileError naming every defect), with what the reader noted and what the hygiene and
`repair` changed."""

from __future__ import annotations

import os

from rigc.meshes.base import MeshFileError, RawMesh
from rigc.meshes.formats import FORMAT_NOTES, SUPPORTED, read_mesh, unsupported_message
from rigc.meshes.solid import SolidMesh, solid_mesh

__all__ = [
    "FORMAT_NOTES",
    "SUPPORTED",
    "MeshFileError",
    "RawMesh",
    "SolidMesh",
    "load_mesh",
    "read_mesh",
    "unsupported_message",
]


def load_mesh(path: str | os.PathLike, weld: float | None = None, repair: str | None = None) -> SolidMesh:
    """Read `path` by its extension, apply the hygiene (and `weld`, `repair`), check the result
    is a solid; raises MeshFileError (its message names the file's problem, not the file)."""
    return solid_mesh(read_mesh(path), weld, repair)
