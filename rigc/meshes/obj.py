"""Wavefront OBJ, geometry only: `v` and `f` statements; everything else is skipped.

Vectorized: lines are found with one `flatnonzero` over the bytes and classified by their first
bytes; all `v` lines are copied into one buffer (run by run) with their keyword blanked and
parsed by one `np.fromstring`, all `f` lines likewise as integers (with `/` blanked: each
corner's vertex index is the first number of its token). Token counts per line come from
`searchsorted` over the token starts. A strict per-line pass runs only to word an error message,
or if numpy's lenient parser disagrees with the token count (then the strict pass reads it).

Supported: negative (relative) indices, `v/vt/vn`, `v//vn`, `v/vt`, n-gons, `v x y z w` and
`v x y z r g b` (extra values ignored), comments (also after data), CRLF/CR line ends, a UTF-8
BOM, no trailing newline, indented lines, `\\` at the very end of a line (continuation).
Ignored: vt vn vp l p g o s usemtl mtllib and free-form statements. No other file is opened.
"""

from __future__ import annotations

import re

import numpy as np

from rigc.meshes import base

_KEYWORDS = {
    b"v",
    b"vt",
    b"vn",
    b"vp",
    b"f",
    b"fo",
    b"l",
    b"p",
    b"g",
    b"o",
    b"s",
    b"mg",
    b"usemtl",
    b"mtllib",
    b"usemap",
    b"maplib",
    b"cstype",
    b"deg",
    b"bmat",
    b"step",
    b"curv",
    b"curv2",
    b"surf",
    b"parm",
    b"trim",
    b"hole",
    b"scrv",
    b"sp",
    b"end",
    b"con",
    b"bevel",
    b"c_interp",
    b"d_interp",
    b"lod",
    b"shadow_obj",
    b"trace_obj",
    b"ctech",
    b"stech",
    b"call",
    b"csh",
}
_COMMENT = re.compile(rb"#[^\n]*")


def read_obj(data: bytes) -> base.RawMesh:
    data = base.prepare_text(data, "OBJ")
    arr = np.frombuffer(data, dtype=np.uint8)
    conts = np.zeros(0, np.int64)
    if b"\\\n" in data:  # line continuation: blank out the backslash and the newline
        arr = arr.copy()
        conts = np.flatnonzero((arr[:-1] == 92) & (arr[1:] == 10))
        arr[conts] = 32
        arr[conts + 1] = 32
    lines = base.Lines(arr)

    def line_no(i: int) -> int:
        """1-based line number in the file of (joined) line i."""
        return int(i) + 1 + int(np.searchsorted(conts, lines.starts[i]))

    is_v = lines.keyword_is(b"v")
    is_f = lines.keyword_is(b"f")
    v_lines = np.flatnonzero(is_v)
    f_lines = np.flatnonzero(is_f)

    vertices = _vertices(arr, lines, v_lines, line_no)
    nv = len(vertices)
    if len(f_lines) == 0:
        if nv or (lines.keyword_is(b"l") | lines.keyword_is(b"p")).any():
            raise base.fail("the file has points or lines only, no faces")
        _no_geometry(data, lines, line_no)

    corners, counts = _faces(arr, lines, f_lines, v_lines, nv, line_no)
    base.check_counts(nv, int((counts - 2).sum()))
    base.check_vertices(vertices, lambda i: f"line {line_no(v_lines[i])}: the vertex")
    faces, clipped = base.triangulate(vertices, corners, counts)
    notes = []
    if clipped:
        notes.append(f"{base.plural(clipped, 'concave polygon')} ear-clipped into triangles")
    return base.finish(
        vertices, faces, notes, where_vertex=lambda i: f"line {line_no(v_lines[i])}: the vertex"
    )


def _no_geometry(data: bytes, lines: base.Lines, line_no) -> None:
    for i in range(len(lines)):
        text = lines.arr[lines.content[i] : lines.ends[i]].tobytes()
        if not text or text.startswith(b"#"):
            continue
        word = text.split()[0]
        if word not in _KEYWORDS:
            raise base.fail(
                f"the file is not an OBJ file: line {line_no(i)} starts with {base.show_token(word)}"
                f"{base.looks_like(data, 'OBJ')}"
            )
        break
    raise base.fail("the file is empty: it has no vertices and no faces", no_volume=True)


def _block(lines: base.Lines, which: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The chosen lines with their one-letter keyword blanked, as one writable buffer, comments
    removed; and the start of each line in it."""
    sub, starts = base.select_lines(lines, which, skip=1)
    if len(sub) and (sub == 35).any():  # '#': a comment after the data
        sub = np.frombuffer(_COMMENT.sub(b"", sub.tobytes()), dtype=np.uint8).copy()
        starts = base.line_starts_of(sub)
    return sub, starts


def _vertices(arr, lines, v_lines, line_no) -> np.ndarray:
    if len(v_lines) == 0:
        return np.zeros((0, 3))
    base.check_counts(len(v_lines), 0)
    sub, starts = _block(lines, v_lines)
    counts = base.per_segment(base.token_starts(sub <= 32), starts, len(sub))
    short = np.flatnonzero(counts < 3)
    if len(short):
        i = int(short[0])
        raise base.fail(
            f"line {line_no(v_lines[i])}: a vertex needs 3 coordinates (x y z), found {int(counts[i])}"
        )
    values = base.parse_numbers(sub, int(counts.sum()), np.float64)
    if values is None:
        values = _strict(sub, starts, v_lines, line_no, integer=False)
    if (counts == 3).all():
        return values.reshape(-1, 3)
    offsets = np.cumsum(counts) - counts
    return values[offsets[:, None] + np.arange(3)]


def _strict(sub, starts, which, line_no, integer: bool) -> np.ndarray:
    data = sub.tobytes()
    bounds = [*starts.tolist(), len(data)]
    out = []
    what = "a valid face index" if integer else "a number"
    for i in range(len(starts)):
        line = data[bounds[i] : bounds[i + 1]]
        if integer:
            line = line.replace(b"/", b" ")
        values, bad = base.strict_line_numbers(line, integer)
        if bad is not None:
            raise base.fail(f"line {line_no(which[i])}: {base.show_token(bad)} is not {what}")
        out.extend(values)
    return np.array(out, dtype=np.int64 if integer else np.float64)


def _faces(arr, lines, f_lines, v_lines, nv, line_no) -> tuple[np.ndarray, np.ndarray]:
    """Flat 0-based vertex index per corner and corner count per face."""
    sub, starts = _block(lines, f_lines)
    ws = sub <= 32
    corner_pos = base.token_starts(ws)
    counts = base.per_segment(corner_pos, starts, len(sub))
    short = np.flatnonzero(counts < 3)
    if len(short):
        i = int(short[0])
        raise base.fail(
            f"line {line_no(f_lines[i])}: a face needs at least 3 vertices, found {int(counts[i])}"
        )
    slash = sub == 47
    if slash.any():
        lead = slash[corner_pos]
        if lead.any():  # a corner like '/2/3' has no vertex index
            k = int(np.flatnonzero(lead)[0])
            i = int(np.searchsorted(starts, corner_pos[k], side="right") - 1)
            tok = sub[corner_pos[k] :].tobytes().split()[0]
            raise base.fail(
                f"line {line_no(f_lines[i])}: face corner {base.show_token(tok)} has no vertex index"
            )
        number_pos = base.token_starts(ws | slash)
        first_number = np.searchsorted(number_pos, corner_pos)  # each corner's vertex index
        text = sub.copy()
        text[slash] = 32
        n_numbers = len(number_pos)
    else:
        first_number = None
        text = sub
        n_numbers = len(corner_pos)
    numbers = base.parse_numbers(text, n_numbers, np.int64)
    if numbers is None:
        numbers = _strict(sub, starts, f_lines, line_no, integer=True)
    raw = numbers if first_number is None else numbers[first_number]

    face_of_corner = np.repeat(np.arange(len(counts)), counts)
    before = np.searchsorted(v_lines, f_lines)  # vertices defined before each face line
    negative = raw < 0
    idx = raw - 1
    if negative.any():
        idx = np.where(negative, before[face_of_corner] + raw, idx)
    bad = (raw == 0) | (idx < 0) | (idx >= nv)
    if bad.any():
        k = int(np.argmax(bad))
        f = int(face_of_corner[k])
        where = f"line {line_no(f_lines[f])}"
        _recheck(sub, starts, f, where)
        r = int(raw[k])
        if r == 0:
            raise base.fail(f"{where}: face index 0 is not valid (OBJ counts vertices from 1)")
        if r > 0:
            raise base.fail(
                f"{where}: face index {r} refers to vertex {r}, but the file has {base.plural(nv, 'vertex', 'vertices')}"
            )
        raise base.fail(
            f"{where}: face index {r} refers {base.plural(-r, 'vertex', 'vertices')} back, but only "
            f"{base.plural(int(before[f]), 'vertex', 'vertices')} "
            f"{'comes' if int(before[f]) == 1 else 'come'} before this line"
        )
    return idx, counts


def _recheck(sub, starts, f, where) -> None:
    """Before blaming an index, make sure numpy's lenient parser did not misread a token."""
    end = starts[f + 1] if f + 1 < len(starts) else len(sub)
    line = sub[starts[f] : end].tobytes().replace(b"/", b" ")
    _, bad = base.strict_line_numbers(line, integer=True)
    if bad is not None:
        raise base.fail(f"{where}: {base.show_token(bad)} is not a valid face index")


FORMAT = base.Format(
    {
        ".obj": "Wavefront OBJ (text). No units or axes in the format: coordinates are model units "
        "in the frame the spec's `space` names. Only v and f are read; .mtl and textures are never opened."
    },
    read_obj,
)
