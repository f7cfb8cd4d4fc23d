"""A part's mesh file, read by its extension into a RawMesh; every failure a MeshFileError.

Coordinates are returned exactly as the file stores them (after glTF node transforms): no axis
or unit conversion (see FORMAT_NOTES in the package). One file only: never a .mtl, a texture or
an external glTF buffer; never Pillow.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from rigc.frontend.meshes import SUPPORTED, unsupported_message
from rigc.frontend.meshes.base import MAX_FILE_BYTES, MeshFileError, RawMesh, fail
from rigc.frontend.meshes.gltf import read_gltf
from rigc.frontend.meshes.obj import read_obj
from rigc.frontend.meshes.off import read_off
from rigc.frontend.meshes.ply import read_ply
from rigc.frontend.meshes.stl import read_stl

__all__ = ["MeshFileError", "read_mesh", "read_mesh_bytes"]

READERS = {
    ".obj": read_obj,
    ".stl": read_stl,
    ".ply": read_ply,
    ".off": read_off,
    ".glb": read_gltf,
    ".gltf": read_gltf,
}


def read_mesh(path: str | os.PathLike) -> RawMesh:
    """Read a mesh file by its extension (case-insensitive); see SUPPORTED."""
    path = Path(path)
    ext = path.suffix.lower()
    if not ext:
        raise fail(f"the file has no file extension; rigc reads {', '.join(SUPPORTED)}")
    if ext not in SUPPORTED:
        raise fail(unsupported_message(ext))
    try:
        st = path.stat()
        if stat.S_ISDIR(st.st_mode):
            raise fail("the file is a folder, not a mesh file")
        if not stat.S_ISREG(st.st_mode):
            raise fail("the file is not a regular file (a device, pipe or socket)")
        if st.st_size > MAX_FILE_BYTES:
            raise fail(_too_big(st.st_size))
        with path.open("rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)  # bounded, even if the file grows meanwhile
    except OSError as exc:
        raise fail(f"the file cannot be read: {exc.strerror or 'unknown error'}") from None
    return read_mesh_bytes(data, ext)


def read_mesh_bytes(data: bytes, suffix: str) -> RawMesh:
    """Read a mesh from bytes, the format chosen by `suffix` (".obj", "STL", ...)."""
    ext = suffix.lower() if suffix.startswith(".") else "." + suffix.lower()
    if ext not in SUPPORTED:
        raise fail(unsupported_message(ext))
    if len(data) > MAX_FILE_BYTES:
        raise fail(_too_big(len(data)))
    if not data:
        raise fail("the file is empty (0 bytes)")
    return READERS[ext](bytes(data))


def _too_big(size: int) -> str:
    return f"the file is {size / 2**20:.1f} MiB; rigc reads mesh files of up to {MAX_FILE_BYTES // 2**20} MiB"
