"""OFF (Object File Format, Geomview/Princeton), ASCII. No units.

Header keyword OFF with the usual prefixes (ST, C, N, 4, n: texture coordinates, colours,
normals, homogeneous coordinates, dimension) or no keyword at all; counts on the keyword line
or the next one; the edge count optional. `#` comments anywhere, blank lines anywhere. Vertex
lines may carry colours/normals/texture coordinates after x y z (ignored); face lines are
`k i1 ... ik` with an optional colour after (ignored). One record per line is read with one
`np.fromstring` per block; files that wrap records across lines differently are read as a plain
number stream (no colours then). Binary OFF is refused.
"""

from __future__ import annotations

import re

import numpy as np

from rigc.meshes import base

_KEY = re.compile(rb"(ST)?(C)?(N)?(4)?(n)?OFF")
_GLUED = re.compile(rb"((?:ST)?C?N?4?n?OFF)(\d+)")
_COMMENT = re.compile(rb"#[^\n]*")
_INT = re.compile(rb"[+-]?\d+")


def read_off(data: bytes) -> base.RawMesh:
    if not data:
        raise base.fail("the file is empty (0 bytes)", no_volume=True)
    head = data[:64].lstrip(b"\xef\xbb\xbf \t\r\n").split(None, 2)
    if len(head) >= 2 and _KEY.fullmatch(head[0]) and head[1].upper() == b"BINARY":
        raise base.fail(
            "the file is a binary OFF file; rigc reads ASCII OFF: save it as ASCII OFF or as .ply"
        )
    text = base.prepare_text(data, "OFF")
    if b"#" in text:
        text = _COMMENT.sub(b"", text)  # newlines stay: line numbers do not move
    arr = np.frombuffer(text, dtype=np.uint8)
    lines = base.Lines(arr)
    filled = np.flatnonzero(lines.content < lines.ends)
    if len(filled) == 0:
        raise base.fail("the file is empty: it has no header, vertices or faces", no_volume=True)
    nv, nf, dim, h = _header(data, lines, filled)
    rows = filled[h:]
    if len(rows) != nv + nf:
        stream = _stream(arr, lines, rows, nv, nf, dim)
        if stream is not None:
            return stream
        if len(rows) < nv + nf:
            got_v, got_f = min(len(rows), nv), max(0, len(rows) - nv)
            raise base.fail(
                f"OFF file is truncated: header says {base.plural(nv, 'vertex', 'vertices')} and "
                f"{base.plural(nf, 'face')}, file holds {got_v:,} and {got_f:,}"
            )
        raise base.fail(
            f"line {rows[nv + nf] + 1}: more lines than the header's {base.plural(nv, 'vertex', 'vertices')} "
            f"and {base.plural(nf, 'face')}"
        )
    try:
        vertices = _vertex_block(arr, lines, rows[:nv], dim)
        corners, counts = _face_block(arr, lines, rows[nv:], nv)
    except _Layout as exc:
        stream = _stream(arr, lines, rows, nv, nf, dim)
        if stream is not None:
            return stream
        raise base.fail(str(exc)) from None
    base.check_counts(nv, int((counts - 2).sum()))
    base.check_vertices(vertices, lambda i: f"line {rows[i] + 1}: the vertex")
    faces, clipped = base.triangulate(vertices, corners, counts)
    notes = [f"{base.plural(clipped, 'concave polygon')} ear-clipped into triangles"] if clipped else []
    return base.finish(vertices, faces, notes, where_vertex=lambda i: f"line {rows[i] + 1}: the vertex")


def _header(data: bytes, lines: base.Lines, filled: np.ndarray) -> tuple[int, int, int, int]:
    """(vertex count, face count, values per vertex, header lines) of `[keyword] [dim] nv nf
    [ne]`, over one or two lines."""
    words = lines.text(filled[0]).split()
    h = 1
    glued = _GLUED.fullmatch(words[0])  # "OFF8 6 12": counts glued to the keyword
    if glued:
        words = [glued.group(1), glued.group(2), *words[1:]]
    m = _KEY.fullmatch(words[0])
    dim = 3
    if m:
        rest = words[1:]
        if rest and rest[0].upper() == b"BINARY":
            raise base.fail(
                "the file is a binary OFF file; rigc reads ASCII OFF: save it as ASCII OFF or as .ply"
            )
        if m.group(5) is not None:
            if not rest:
                if len(filled) < 2:
                    raise base.fail("OFF header is incomplete: no dimension")
                rest = lines.text(filled[1]).split()
                h = 2
            if not _INT.fullmatch(rest[0]):
                raise base.fail(
                    f"line {filled[h - 1] + 1}: the OFF dimension {base.show_token(rest[0])} is not a number"
                )
            dim = int(rest[0])
            rest = rest[1:]
            if dim != 3:
                raise base.fail(f"the file is a {dim}-dimensional OFF file; a mesh part needs 3 dimensions")
        if m.group(4) is not None:  # homogeneous: x y z w
            dim += 1
        if not rest:
            if len(filled) <= h:
                raise base.fail("OFF header is incomplete: no vertex and face counts")
            rest = lines.text(filled[h]).split()
            h += 1
    elif _INT.fullmatch(words[0]):
        rest = words
    else:
        raise base.fail(
            f"the file is not an OFF file: it does not start with 'OFF'{base.looks_like(data, 'OFF')}"
        )
    count_line = filled[h - 1] + 1
    if len(rest) < 2 or len(rest) > 3 or not all(_INT.fullmatch(w) for w in rest):
        raise base.fail(
            f"line {count_line}: expected the counts 'VERTICES FACES [EDGES]', found {b' '.join(rest).decode('latin-1')!r}"
        )
    nv, nf = int(rest[0]), int(rest[1])
    if nv < 0 or nf < 0:
        raise base.fail(f"line {count_line}: negative counts")
    base.check_counts(nv, nf)
    if nv == 0 and nf == 0:
        raise base.fail("the file is empty: its header says 0 vertices and 0 faces", no_volume=True)
    if nf == 0:
        raise base.fail("the file has points or lines only, no faces")
    return nv, nf, dim, h


class _Layout(Exception):
    """A line does not hold the record the header promises (maybe the numbers wrap)."""


def _numbers(arr, lines, rows):
    sub, starts = base.select_lines(lines, rows)
    counts = base.token_counts(sub, starts)
    values = base.parse_numbers(sub, int(counts.sum()), np.float64)
    if values is None:
        values = base.strict_parse_lines(sub, starts, lambda i: int(rows[i]) + 1, "a number")
    return values, counts


def _vertex_block(arr, lines, rows, dim) -> np.ndarray:
    if len(rows) == 0:
        return np.zeros((0, 3))
    values, counts = _numbers(arr, lines, rows)
    short = np.flatnonzero(counts < dim)
    if len(short):
        i = int(short[0])
        raise _Layout(f"line {rows[i] + 1}: a vertex needs {dim} coordinates, found {int(counts[i])}")
    first = np.cumsum(counts) - counts
    v = values[first[:, None] + np.arange(dim)]
    if dim == 4:
        w = v[:, 3:4]
        if (w == 0).any():
            i = int(np.flatnonzero(w[:, 0] == 0)[0])
            raise base.fail(f"line {rows[i] + 1}: homogeneous vertex with w = 0")
        v = v[:, :3] / w
    return v


def _face_block(arr, lines, rows, nv):
    values, counts = _numbers(arr, lines, rows)
    first = np.cumsum(counts) - counts
    k = values[first]
    bad = ~(np.abs(k) < 2.0**31) | (k != np.floor(k)) | (k < 0)
    if bad.any():
        i = int(np.argmax(bad))
        raise _Layout(
            f"line {rows[i] + 1}: a face must start with its vertex count, found {values[first[i]]:g}"
        )
    k = k.astype(np.int64)
    few = np.flatnonzero(k < 3)
    if len(few):
        i = int(few[0])
        raise base.fail(f"line {rows[i] + 1}: a face needs at least 3 vertices, found {int(k[i])}")
    extra = counts - 1 - k
    wrong = np.flatnonzero((extra < 0) | (extra > 4))
    if len(wrong):
        i = int(wrong[0])
        raise _Layout(
            f"line {rows[i] + 1}: the face lists {int(k[i])} vertices but the line has "
            f"{int(counts[i]) - 1} values after the count"
        )
    ramp = np.arange(int(k.sum())) - np.repeat(np.cumsum(k) - k, k)
    idx = values[np.repeat(first + 1, k) + ramp]
    _check(idx, k, nv, lambda f: f"line {rows[f] + 1}")
    return idx.astype(np.int64), k


def _check(idx, k, nv, where) -> None:
    bad = (idx != np.floor(idx)) | (idx < 0) | (idx >= nv)
    if bad.any():
        c = int(np.argmax(bad))
        f = int(np.searchsorted(np.cumsum(k), c, side="right"))
        value = float(idx[c])
        if value != np.floor(value):  # (shown in full: '{:g}' printed 1.0000001 as 1)
            raise base.fail(f"{where(f)}: vertex index {value!r} is not a whole number")
        raise base.fail(
            f"{where(f)}: vertex index {value:.0f} is not valid: the file has "
            f"{base.plural(nv, 'vertex', 'vertices')} (indices 0 to {nv - 1:,})"
        )


def _stream(arr, lines, rows, nv, nf, dim):
    """The body read as one stream of numbers (records wrapped across lines); None if that
    does not fit the header exactly either."""
    if len(rows) == 0:
        return None
    sub, starts = base.select_lines(lines, rows)
    counts = base.token_counts(sub, starts)
    values = base.parse_numbers(sub, int(counts.sum()), np.float64)
    if values is None or len(values) < dim * nv + nf:
        return None
    v = values[: dim * nv].reshape(nv, dim)
    if dim == 4:
        if (v[:, 3] == 0).any():
            return None
        v = v[:, :3] / v[:, 3:4]
    rest = values[dim * nv :]
    pos = 0
    ks, starts_f = [], []
    n = len(rest)
    for _ in range(nf):  # the fallback path: one step per face
        if pos >= n:
            return None
        kk = rest[pos]
        if not 3 <= kk < 2.0**31 or kk != int(kk):
            return None
        ks.append(int(kk))
        starts_f.append(pos + 1)
        pos += 1 + int(kk)
    if pos != n:
        return None
    k = np.array(ks, dtype=np.int64)
    ramp = np.arange(int(k.sum())) - np.repeat(np.cumsum(k) - k, k)
    idx = rest[np.repeat(np.array(starts_f, dtype=np.int64), k) + ramp]
    _check(idx, k, nv, lambda f: f"face {f:,}")
    base.check_counts(nv, int((k - 2).sum()))
    base.check_vertices(v)
    faces, clipped = base.triangulate(v, idx.astype(np.int64), k)
    notes = ["records wrapped across lines: read as a number stream"]
    if clipped:
        notes.append(f"{base.plural(clipped, 'concave polygon')} ear-clipped into triangles")
    return base.finish(v, faces, notes)


FORMAT = base.Format(
    {".off": "OFF (text). No units: coordinates are model units. Colours are ignored."}, read_off
)
