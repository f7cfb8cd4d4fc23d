"""The registry of mesh formats: a part's mesh file read by its extension into a RawMesh, every
failure a MeshFileError.

Each format module declares what it reads (`FORMAT`: its extensions, a note on each, its
reader); the supported list, the notes and the dispatch below are derived from those
declarations, so a new format is one module and one line in FORMATS. Coordinates are returned
exactly as the file stores them (after glTF/Collada node transforms, and Collada's unit): no
axis conversion (see the notes). One file only: never a .mtl, a texture or an external glTF
buffer; never Pillow.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from rigc.meshes import dae, gltf, obj, off, ply, stl
from rigc.meshes.base import MAX_FILE_BYTES, MeshFileError, RawMesh, fail

__all__ = [
    "FORMAT_NOTES",
    "SUPPORTED",
    "MeshFileError",
    "read_mesh",
    "read_mesh_bytes",
    "unsupported_message",
]

FORMATS = (obj.FORMAT, stl.FORMAT, ply.FORMAT, off.FORMAT, gltf.FORMAT, dae.FORMAT)
READERS = {ext: f.read for f in FORMATS for ext in f.notes}
FORMAT_NOTES = {ext: note for f in FORMATS for ext, note in f.notes.items()}
SUPPORTED = tuple(READERS)

# What to export instead, for formats people try that rigc does not read.
_INSTEAD = {
    ".fbx": "export the part as .glb or .obj",
    ".blend": "export the part from Blender as .glb or .obj",
    ".3ds": "export the part as .glb or .obj",
    ".usd": "export the part as .glb or .obj",
    ".usda": "export the part as .glb or .obj",
    ".usdc": "export the part as .glb or .obj",
    ".usdz": "export the part as .glb or .obj",
    ".3mf": "export the part as .stl or .obj",
    ".step": "tessellate it in your CAD tool and export .stl",
    ".stp": "tessellate it in your CAD tool and export .stl",
}


def unsupported_message(ext: str) -> str | None:
    """What to say of a mesh file extension rigc does not read (and what to export instead), or
    None when it is one rigc reads."""
    ext = ext.lower()
    if ext in READERS:
        return None
    if not ext:
        return f"the file has no file extension; rigc reads {', '.join(SUPPORTED)}"
    hint = _INSTEAD.get(ext)
    text = f"'{ext}' files are not supported; rigc reads {', '.join(SUPPORTED)}"
    return f"{text}: {hint}" if hint else text


def read_mesh(path: str | os.PathLike) -> RawMesh:
    """Read a mesh file by its extension (case-insensitive); see SUPPORTED."""
    path = Path(path)
    ext = path.suffix.lower()
    refused = unsupported_message(ext)
    if refused:
        raise fail(refused)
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
    refused = unsupported_message(ext)
    if refused:
        raise fail(refused)
    if len(data) > MAX_FILE_BYTES:
        raise fail(_too_big(len(data)))
    if not data:
        raise fail("the file is empty (0 bytes)", no_volume=True)
    return READERS[ext](bytes(data))


def _too_big(size: int) -> str:
    return f"the file is {size / 2**20:.1f} MiB; rigc reads mesh files of up to {MAX_FILE_BYTES // 2**20} MiB"
