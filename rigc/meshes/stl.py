"""STL, ASCII and binary. No units: coordinates are taken as they are.

Binary or ASCII is decided by the size formula first: a file of exactly 84 + 50 n bytes whose
header count is n is binary, even when its 80-byte header starts with "solid" (SolidWorks and
others write such headers). Otherwise a file starting with "solid" that is text is ASCII.
A binary file whose header count is 0 but whose size fits whole triangles is read by its size
(streaming writers that never went back to fill in the count).

ASCII: several `solid` blocks are concatenated; a facet with more than 3 vertices is fanned.
"""

from __future__ import annotations

import numpy as np

from rigc.meshes import base

_RECORD = np.dtype([("normal", "<f4", (3,)), ("v", "<f4", (3, 3)), ("attr", "<u2")])


def read_stl(data: bytes) -> base.RawMesh:
    size = len(data)
    if size >= 84:
        n = int.from_bytes(data[80:84], "little")
        if size == 84 + 50 * n:
            return _binary(data, n)
    head = data[:512].lstrip(b"\xef\xbb\xbf \t\r\n")
    if head[:5].lower() == b"solid":
        text = data.rstrip(b"\x00")  # some writers pad an ASCII STL with NUL bytes
        if _texty(text[:4096]):
            if len(text) == len(data):
                return _ascii(data)
            raw = _ascii(text)
            padding = (
                f"the file ends in {base.plural(len(data) - len(text), 'NUL byte')} after its text (ignored)"
            )
            return base.RawMesh(raw.vertices, raw.faces, (*raw.notes, padding), raw.bodies)
    if size == 0:
        raise base.fail("the file is empty (0 bytes)", no_volume=True)
    if _texty(data[:4096]) and not _BINARY_BYTES[np.frombuffer(data[:4096], np.uint8)].any():
        raise base.fail(
            f"the file is not an STL file: it is text, but an ASCII STL starts with 'solid'{base.looks_like(data, 'ASCII STL')}"
        )
    if size < 84:
        raise base.fail(
            f"the file is too short to be a binary STL file ({base.plural(size, 'byte')}; the header alone is 84)"
            f"{base.looks_like(data, 'binary STL')}"
        )
    n = int.from_bytes(data[80:84], "little")
    held = (size - 84) // 50
    if n == 0 and (size - 84) % 50 == 0:
        return _binary(data, held)
    hint = base.looks_like(data, "binary STL")
    if hint and head[:5].lower() == b"solid":  # text with a NUL byte in it: neither kind
        raise base.fail(
            f"the file starts like an ASCII STL ('solid') but holds binary data (a NUL byte at byte "
            f"{data.index(bytes(1)):,}), and as a binary STL its size does not fit its triangle count: re-export it"
        )
    if hint:
        raise base.fail(f"the file is not an STL file{hint}")
    if size < 84 + 50 * n <= base.MAX_FILE_BYTES:
        raise base.fail(f"binary STL is truncated: header says {n:,} triangles, file holds {held:,}")
    raise base.fail(
        f"the file is not a valid STL file: as binary STL its header says {n:,} triangles "
        f"({84 + 50 * n:,} bytes), but the file is {size:,} bytes"
    )


def _texty(head: bytes) -> bool:
    return b"\x00" not in head


_BINARY_BYTES = np.zeros(256, dtype=bool)
_BINARY_BYTES[[*range(0, 9), *range(14, 32), 127]] = True


def _binary(data: bytes, n: int) -> base.RawMesh:
    base.check_counts(3 * n, n)
    if n == 0:
        raise base.fail("the file is empty: the binary STL holds 0 triangles", no_volume=True)
    rec = np.frombuffer(data, dtype=_RECORD, count=n, offset=84)
    with np.errstate(invalid="ignore"):  # signalling NaNs: reported by base.finish()
        vertices = rec["v"].reshape(-1, 3).astype(np.float64)
    faces = np.arange(3 * n, dtype=np.int64).reshape(-1, 3)
    return base.finish(vertices, faces, where_vertex=lambda i: f"triangle {i // 3 + 1:,}")


def _ascii(data: bytes) -> base.RawMesh:
    data = base.prepare_text(data, "ASCII STL")
    arr = np.frombuffer(data, dtype=np.uint8)
    lines = base.Lines(arr)
    blank = lines.content == lines.ends
    is_vertex = _keyword(lines, b"vertex")
    is_facet = _keyword(lines, b"facet")
    known = blank | is_vertex | is_facet
    for word in (b"solid", b"outer", b"endloop", b"endfacet", b"endsolid"):
        known |= _keyword(lines, word)
    if not known.all():
        i = int(np.argmin(known))
        word = lines.arr[lines.content[i] : lines.ends[i]].tobytes().split()[0]
        raise base.fail(f"line {i + 1}: {base.show_token(word)} is not an ASCII STL keyword")
    v_lines = np.flatnonzero(is_vertex)
    f_lines = np.flatnonzero(is_facet)
    if len(v_lines) == 0:
        raise base.fail("the file is empty: the ASCII STL has no facets", no_volume=True)
    base.check_counts(len(v_lines), len(v_lines) // 3)
    sub, starts = base.select_lines(lines, v_lines, skip=6)
    counts = base.token_counts(sub, starts)
    wrong = np.flatnonzero(counts != 3)
    if len(wrong):
        i = int(wrong[0])
        raise base.fail(f"line {v_lines[i] + 1}: a vertex needs 3 coordinates, found {int(counts[i])}")
    values = base.parse_numbers(sub, 3 * len(v_lines), np.float64)
    if values is None:
        values = base.strict_parse_lines(sub, starts, lambda i: int(v_lines[i]) + 1, "a number")
    vertices = values.reshape(-1, 3)

    # vertices per facet: each vertex belongs to the last facet line before it
    if len(f_lines) == 0 or f_lines[0] > v_lines[0]:
        raise base.fail(f"line {v_lines[0] + 1}: a vertex outside any facet")
    owner = np.searchsorted(f_lines, v_lines, side="right") - 1
    per_facet = np.bincount(owner, minlength=len(f_lines))
    few = np.flatnonzero(per_facet < 3)
    if len(few):
        k = int(few[0])
        if k == len(f_lines) - 1 and not _keyword(lines, b"endsolid")[f_lines[k] :].any():
            raise base.fail(
                f"ASCII STL is truncated: the last facet (line {f_lines[k] + 1}) has "
                f"{base.plural(int(per_facet[k]), 'vertex', 'vertices')}"
            )
        raise base.fail(f"line {f_lines[k] + 1}: a facet needs 3 vertices, found {int(per_facet[k])}")
    if (per_facet == 3).all():
        faces = np.arange(len(vertices), dtype=np.int64).reshape(-1, 3)
    else:  # polygonal facets (non-standard): fan
        faces, _ = base.triangulate(vertices, np.arange(len(vertices), dtype=np.int64), per_facet)
    return base.finish(vertices, faces, where_vertex=lambda i: f"line {v_lines[i] + 1}: the vertex")


def _keyword(lines: base.Lines, word: bytes) -> np.ndarray:
    mask = np.ones(len(lines), dtype=bool)
    for k, ch in enumerate(word):
        mask &= (lines.byte(k) | 0x20) == ch
    return mask & (lines.byte(len(word)) <= 32)


FORMAT = base.Format(
    {
        ".stl": "STL, ASCII or binary. No units (3D printing tools assume millimetres; rigc does not): "
        "coordinates are model units. Every triangle stands alone; shared corners are merged by the hygiene."
    },
    read_stl,
)
