"""The mesh stage: mesh files of mesh parts read by extension (a registry of format modules:
`formats`), cleaned as DCC importers do (`hygiene`), repaired on request (`repair`), checked to
be a closed, manifold, outward-wound solid (`solid`); the maths and tolerances every stage
shares (`measure`). Below the front end, which turns a part's file into model data with it.

Entry points: `load_mesh(path, weld=None, repair=None)` -> SolidMesh, or MeshFileError;
`read_mesh(path)`, the file only read; and `unsupported_message(ext)`, what to do with a file rigc cannot read. A spec without mesh parts
must not pay for numpy and the readers (`rigc validate` runs on every commit), so this module
is light and imports `rigc.meshes.load` on first use; the import under TYPE_CHECKING is that
same edge, there for import-linter (which checks it against the layers) and for readers.
"""

from __future__ import annotations

import importlib
import os
from typing import TYPE_CHECKING

from rigc.meshes.errors import MeshFileError, NoVolumeError

if TYPE_CHECKING:
    from rigc.meshes import load

__all__ = ["MeshFileError", "NoVolumeError", "load_mesh", "read_mesh", "solid_mesh", "unsupported_message"]


def load_mesh(
    path: str | os.PathLike, weld: float | None = None, repair: str | None = None
) -> load.SolidMesh:
    """A mesh file read, cleaned, repaired if asked and checked (see rigc.meshes.load)."""
    return importlib.import_module("rigc.meshes.load").load_mesh(path, weld, repair)


def read_mesh(path: str | os.PathLike) -> load.RawMesh:
    """A mesh file only read, as its format gives it (no hygiene, no checks): MeshFileError
    when it is not a readable mesh file at all."""
    return importlib.import_module("rigc.meshes.load").read_mesh(path)


def solid_mesh(raw: load.RawMesh, repair: str | None = None, hint: bool = True) -> load.SolidMesh:
    """A mesh already read (`read_mesh`), cleaned, repaired if asked and checked."""
    return importlib.import_module("rigc.meshes.solid").solid_mesh(raw, None, repair, hint)


def unsupported_message(ext: str) -> str | None:
    """What to say of a mesh file extension rigc does not read, or None when it reads it."""
    return importlib.import_module("rigc.meshes.load").unsupported_message(ext)
