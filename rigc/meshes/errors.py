"""The errors of the mesh stage (light: the front end imports them before any mesh is read)."""

from __future__ import annotations


class MeshFileError(Exception):
    """A mesh file cannot be used. `str(error)` is the whole message, in the user's terms.

    Messages describe the file's problem ("line 12: ...", "binary STL is truncated: ...") and do
    not name the file: callers prefix them with their own context (part, file label).
    """

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message


class NoVolumeError(MeshFileError):
    """The file's geometry encloses no volume at all (an empty file, every face a point or a
    line, or the whole mesh flat): no repair can make a solid of it. The URDF importer leaves such a shape
    out, as it does a zero-size primitive; a spec's part gets the error as any other."""
