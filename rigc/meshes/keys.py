"""What a spec's mesh part may ask of the mesh stage (light: the front end checks it first)."""

REPAIRS = ("holes", "hull")
"""`repair:` values: `holes` fills holes (pymeshfix), `hull` uses the convex hull (manifold3d)."""


UP_AXIS_NOTE = "the file says {}; coordinates are read as stored (no axis conversion)"


def file_up_axis(note: str) -> str | None:
    """The axis letter of an `UP_AXIS_NOTE` ("Z" of a Z_UP file's), None for any other note."""
    head, _, _ = UP_AXIS_NOTE.partition("{}")
    if note.startswith(head) and note[len(head) + 1 : len(head) + 4] == "_UP":
        return note[len(head)]
    return None
