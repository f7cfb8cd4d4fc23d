"""PLY: ascii, binary_little_endian, binary_big_endian. No units.

Reads the `vertex` element's x, y, z (any numeric type) and the `face` element's
`vertex_indices` or `vertex_index` list (any count and index types); a `tristrips` element (the
-1-separated strips some scanners write) is read too. Other elements and properties are
skipped. Binary elements with fixed-size records, and list elements whose lists all have the
same length (all triangles, all quads), are read with one `np.frombuffer`; with mixed list
lengths every record start depends on the one before, so they are found run by run (a run of
equal-sized records is checked with one vectorized read) and stepped one by one in Python only
where runs are short (triangles and quads interleaved: about 1.3 us per face). ASCII bodies are
parsed with one `np.fromstring` per element and split into properties with vectorized offsets.
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass

import numpy as np

from rigc.meshes import base

_TYPES = {
    "char": "i1",
    "int8": "i1",
    "uchar": "u1",
    "uint8": "u1",
    "short": "i2",
    "int16": "i2",
    "ushort": "u2",
    "uint16": "u2",
    "int": "i4",
    "int32": "i4",
    "uint": "u4",
    "uint32": "u4",
    "float": "f4",
    "float32": "f4",
    "double": "f8",
    "float64": "f8",
    "int64": "i8",
    "uint64": "u8",
}
_FORMATS = ("ascii", "binary_little_endian", "binary_big_endian")


@dataclass
class _Prop:
    name: str
    type: str  # numpy code without byte order
    count_type: str | None = None  # list properties only
    type_name: str = ""  # as the header spells it


@dataclass
class _Element:
    name: str
    count: int
    props: list


def read_ply(data: bytes) -> base.RawMesh:
    fmt, elements, body, header_lines = _header(data)
    vertex = next((e for e in elements if e.name == "vertex"), None)
    if vertex is None or vertex.count == 0:
        if any(e.count for e in elements if e.name in ("face", "tristrips")):
            raise base.fail("the file has faces but no vertices")
        raise base.fail("the file is empty: it has no vertices and no faces", no_volume=True)
    names = {p.name: p for p in vertex.props if p.count_type is None}
    missing = [a for a in "xyz" if a not in names]
    if missing:
        raise base.fail(
            f"the PLY vertex element has no {', '.join(missing)} propert{'y' if len(missing) == 1 else 'ies'}"
        )
    face = next((e for e in elements if e.name == "face" and e.count), None)
    strips = next((e for e in elements if e.name == "tristrips" and e.count), None)
    surface = face or strips
    if surface is None:
        raise base.fail("the file has points or lines only, no faces")
    index_prop = _index_prop(surface)
    base.check_counts(vertex.count, 0)
    wanted = {vertex.name: ["x", "y", "z"], surface.name: [index_prop]}

    if fmt == "ascii":
        columns = _ascii_body(data[body:], elements, wanted, header_lines)
    else:
        columns = _binary_body(data, body, elements, wanted, "<" if fmt == "binary_little_endian" else ">")
    vertices = np.empty((len(columns[("vertex", "x")]), 3))  # each column converted in place, no stack
    for k, a in enumerate("xyz"):
        vertices[:, k] = columns[("vertex", a)]
    extra_notes = [
        f"{base.plural(n, el + ' line')} had more values than the header declares (ignored)"
        for (el, key), n in sorted(columns.items())
        if key == "#extra"
    ]
    items, counts = columns[(surface.name, index_prop)]
    nv = len(vertices)
    noun = "face" if surface is face else "strip"
    if surface is face:
        few = np.flatnonzero(counts < 3)
        if len(few):
            k = int(few[0])
            raise base.fail(
                f"face {k:,} has {base.plural(int(counts[k]), 'vertex', 'vertices')}; a face needs at least 3"
            )
        _check_indices(items, counts, nv, noun)
        base.check_counts(nv, int((counts - 2).sum()))
        base.check_vertices(vertices, None)
        faces, clipped = base.triangulate(vertices, items.astype(np.int64, copy=False), counts)
        notes = [f"{base.plural(clipped, 'concave polygon')} ear-clipped into triangles"] if clipped else []
        notes += extra_notes
    else:
        _check_indices(items[items != -1], None, nv, noun)
        faces = _strip_triangles(items.astype(np.int64), counts)
        notes = ["triangle strips read from the tristrips element", *extra_notes]
        if len(faces) == 0:
            raise base.fail("the file has points or lines only, no faces")
    return base.finish(vertices, faces, notes)


def _index_prop(el: _Element) -> str:
    lists = [p for p in el.props if p.count_type is not None]
    for p in lists:
        if p.name in ("vertex_indices", "vertex_index"):
            break
    else:
        if len(lists) == 1 and lists[0].type[0] in "iu":
            p = lists[0]
        else:
            raise base.fail(f"the PLY {el.name} element has no vertex_indices list")
    if p.type[0] not in "iu":
        raise base.fail(f"the PLY {el.name} element's {p.name} list holds {p.type_name} values, not integers")
    return p.name


def _check_indices(items: np.ndarray, counts, nv: int, noun: str) -> None:
    if len(items) == 0 or (items.min() >= 0 and items.max() < nv):
        return  # (two reductions prove it; the mask below only names the first bad index)
    bad = (items < 0) | (items >= nv)
    if bad.any():
        k = int(np.argmax(bad))
        which = ""
        if counts is not None:
            f = int(np.searchsorted(np.cumsum(counts), k, side="right"))
            which = f"{noun} {f:,} "
        raise base.fail(
            f"{which}uses vertex index {int(items[k]):,}, but the file has "
            f"{base.plural(nv, 'vertex', 'vertices')} (indices 0 to {nv - 1:,})"
        )


def _strip_triangles(items: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Triangles of -1-separated strips (each record also ends a strip); alternate triangles
    are flipped to keep one winding; degenerate stitching triangles are dropped."""
    ends = np.cumsum(counts)
    flat = np.insert(items, ends, -1)  # a separator after each record
    brk = flat == -1
    pos = np.arange(len(flat))
    last_break = np.maximum.accumulate(np.where(brk, pos, -1))
    in_strip = pos - last_break - 1  # 0-based position within its strip
    t = np.flatnonzero(~brk & (in_strip >= 2))
    odd = (in_strip[t] % 2) == 1
    a, b, c = flat[t - 2], flat[t - 1], flat[t]
    tri = np.stack([np.where(odd, b, a), np.where(odd, a, b), c], axis=1)
    keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    return tri[keep]


def _header(data: bytes):
    start = 3 if data.startswith(b"\xef\xbb\xbf") else 0
    if data[start : start + 3] != b"ply" or data[start + 3 : start + 4] not in (b"\n", b"\r"):
        if not data:
            raise base.fail("the file is empty (0 bytes)", no_volume=True)
        raise base.fail(
            f"the file is not a PLY file: it does not start with 'ply'{base.looks_like(data, 'PLY')}"
        )
    end = data.find(b"end_header")
    if end < 0:
        raise base.fail("PLY header has no 'end_header' line (the file is truncated or damaged)")
    body = end + len(b"end_header")
    while data[body : body + 1] in (b" ", b"\t"):
        body += 1
    if data[body : body + 2] == b"\r\n":
        body += 2
    elif data[body : body + 1] in (b"\n", b"\r"):
        body += 1
    elif body < len(data):
        raise base.fail("PLY header's 'end_header' is not followed by a line break")
    try:
        text = data[start:end].decode("ascii")
    except UnicodeDecodeError:
        text = data[start:end].decode("latin-1")
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    fmt = None
    elements: list[_Element] = []
    for n, line in enumerate(lines[1:], start=2):
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        key = words[0]
        if key == "format":
            if len(words) < 2 or words[1] not in _FORMATS:
                raise base.fail(
                    f"PLY header line {n}: unknown format {' '.join(words[1:])!r}; "
                    "expected ascii, binary_little_endian or binary_big_endian"
                )
            fmt = words[1]
        elif key == "element":
            if len(words) != 3 or not re.fullmatch(r"[0-9]+", words[2]):
                raise base.fail(f"PLY header line {n}: expected 'element NAME COUNT', found {line.strip()!r}")
            elements.append(_Element(words[1], int(words[2]), []))
        elif key == "property":
            if not elements:
                raise base.fail(f"PLY header line {n}: a property before any element")
            if len(words) >= 2 and words[1] == "list":
                if len(words) != 5 or words[2] not in _TYPES or words[3] not in _TYPES:
                    raise base.fail(
                        f"PLY header line {n}: expected 'property list COUNT_TYPE TYPE NAME', found {line.strip()!r}"
                    )
                if _TYPES[words[2]][0] == "f":
                    raise base.fail(
                        f"PLY header line {n}: a list count must be an integer type, not {words[2]}"
                    )
                elements[-1].props.append(_Prop(words[4], _TYPES[words[3]], _TYPES[words[2]], words[3]))
            else:
                if len(words) != 3 or words[1] not in _TYPES:
                    raise base.fail(
                        f"PLY header line {n}: expected 'property TYPE NAME', found {line.strip()!r}"
                    )
                elements[-1].props.append(_Prop(words[2], _TYPES[words[1]], None, words[1]))
        else:
            raise base.fail(f"PLY header line {n}: unknown keyword {key!r}")
    if fmt is None:
        raise base.fail("PLY header has no 'format' line")
    header_lines = data[:body].replace(b"\r\n", b"\n").replace(b"\r", b"\n").count(b"\n")
    return fmt, elements, body, header_lines


# --------------------------------------------------------------------------------------------
# ASCII


def _ascii_body(body: bytes, elements, wanted, header_lines: int) -> dict:
    text = base.prepare_text(body, "ASCII PLY") if body else b"\n"
    arr = np.frombuffer(text, dtype=np.uint8)
    lines = base.Lines(arr)
    filled = np.flatnonzero(lines.content < lines.ends)
    out = {}
    at = 0
    last = max(i for i, e in enumerate(elements) if e.name in wanted)
    for el in elements[: last + 1]:
        if at + el.count > len(filled):
            raise base.fail(
                f"ASCII PLY is truncated: header says {_count(el)}, file holds {max(0, len(filled) - at):,}"
            )
        rows = filled[at : at + el.count]
        at += el.count
        if el.name not in wanted or el.count == 0:
            continue
        sub, starts = base.select_lines(lines, rows)
        counts = base.token_counts(sub, starts)

        def line_no(i, rows=rows):
            return header_lines + int(rows[i]) + 1

        values = base.parse_numbers(sub, int(counts.sum()), np.float64)
        if values is None:
            values = base.strict_parse_lines(sub, starts, line_no, "a number")
        out.update(_walk_ascii(el, values, counts, wanted[el.name], line_no))
    return out


def _walk_ascii(el: _Element, values, counts, names, line_no) -> dict:
    """Split each line's values into the element's properties, all lines at once."""
    first = np.cumsum(counts) - counts
    end = first + counts
    cur = first.copy()
    out = {}
    for p in el.props:
        short = cur >= end
        if short.any():
            i = int(np.argmax(short))
            raise base.fail(f"line {line_no(i)}: too few values for a {el.name} (missing {p.name})")
        if p.count_type is None:
            if p.name in names:
                out[(el.name, p.name)] = values[cur]
            cur = cur + 1
            continue
        c = values[cur]
        bad = ~np.isfinite(c) | (c < 0) | (c != np.floor(c))
        bad |= cur + 1 + np.where(bad, 0, c) > end
        if bad.any():
            i = int(np.argmax(bad))
            raise base.fail(
                f"line {line_no(i)}: the {p.name} list says {values[cur[i]]:g} values, "
                f"but the line has {int(end[i] - cur[i] - 1)} after it"
            )
        c = c.astype(np.int64)
        if p.name in names:
            total = int(c.sum())
            ramp = np.arange(total) - np.repeat(np.cumsum(c) - c, c)
            items = values[np.repeat(cur + 1, c) + ramp]
            frac = ~(np.abs(items) < 2.0**62) | (items != np.floor(items))
            if frac.any():
                i = int(np.searchsorted(np.cumsum(c), int(np.argmax(frac)), side="right"))
                raise base.fail(
                    f"line {line_no(i)}: {p.name} holds {items[np.argmax(frac)]:g}, not a vertex index"
                )
            out[(el.name, p.name)] = (items.astype(np.int64), c)
        cur = cur + 1 + c
    extra = int((cur != end).sum())
    if extra:  # undeclared trailing values (MeshLab/VCG writes some): not geometry, ignored
        out[(el.name, "#extra")] = extra
    return out


def _count(el: _Element) -> str:
    """'8 vertices', '1 face', '3 edge records'."""
    if el.name == "vertex":
        return base.plural(el.count, "vertex", "vertices")
    if el.name == "face":
        return base.plural(el.count, "face")
    return base.plural(el.count, f"{el.name} record")


# --------------------------------------------------------------------------------------------
# Binary


def _binary_body(data: bytes, offset: int, elements, wanted, bo: str) -> dict:
    out = {}
    last = max(i for i, e in enumerate(elements) if e.name in wanted)
    for el in elements[: last + 1]:
        offset, cols = _binary_element(data, offset, el, bo, wanted.get(el.name, ()))
        out.update(cols)
    return out


def _truncated(el: _Element, held: int) -> Exception:
    return base.fail(f"binary PLY is truncated: header says {_count(el)}, file holds {held:,}")


def _binary_element(data: bytes, offset: int, el: _Element, bo: str, names) -> tuple[int, dict]:
    remaining = len(data) - offset
    if el.count == 0:
        return offset, {}
    if all(p.count_type is None for p in el.props):
        dt = np.dtype([(f"p{i}", bo + p.type) for i, p in enumerate(el.props)])
        if dt.itemsize * el.count > remaining:
            raise _truncated(el, remaining // max(dt.itemsize, 1))
        rec = np.frombuffer(data, dtype=dt, count=el.count, offset=offset)
        cols = {(el.name, p.name): rec[f"p{i}"] for i, p in enumerate(el.props) if p.name in names}
        return offset + dt.itemsize * el.count, cols

    # Every record holds at least its fixed fields and list counts: a header claiming more
    # records than that fits in the file is refused before anything is sized by its count.
    least = sum(np.dtype(p.count_type or p.type).itemsize for p in el.props)
    if least * el.count > remaining:
        raise base.fail(
            f"binary PLY is truncated: header says {_count(el)}, file holds at most {remaining // least:,}"
        )
    # lists: first try "every record like the first" (all triangles, all quads)
    lens = _record_lists(data, offset, el, bo)
    if lens is None:
        raise _truncated(el, 0)
    fields = []
    for i, p in enumerate(el.props):
        if p.count_type is None:
            fields.append((f"p{i}", bo + p.type))
        else:
            fields.append((f"c{i}", bo + p.count_type))
            fields.append((f"l{i}", bo + p.type, (lens[i],)))
    dt = np.dtype(fields)
    if dt.itemsize * el.count <= remaining:
        rec = np.frombuffer(data, dtype=dt, count=el.count, offset=offset)
        if all((rec[f"c{i}"] == lens[i]).all() for i, p in enumerate(el.props) if p.count_type):
            cols = {}
            for i, p in enumerate(el.props):
                if p.name in names and p.count_type is not None:
                    items = rec[f"l{i}"]
                    # one copy out of the records: to int64 at once when the indices are integers
                    # (what the caller wants; reshaping the strided field first copied it twice)
                    # (uint64 indices past int64 stay as they are: the index check names them)
                    if items.dtype.kind in "iu" and not _past_int64(items):
                        items = items.astype(np.int64)
                    items = items.reshape(-1)
                    cols[(el.name, p.name)] = (items, np.full(el.count, lens[i], np.int64))
            return offset + dt.itemsize * el.count, cols
    return _scan_records(data, offset, el, bo, names)


def _past_int64(items: np.ndarray) -> bool:
    return (
        items.dtype.kind == "u" and items.dtype.itemsize == 8 and items.size > 0 and int(items.max()) >= 2**63
    )


def _record_lists(data, offset, el, bo):
    """List lengths of the record at `offset` ({prop index: length}), None if it is cut off."""
    lens = {}
    for i, p in enumerate(el.props):
        if p.count_type is None:
            offset += np.dtype(p.type).itemsize
            continue
        cs = np.dtype(p.count_type).itemsize
        if offset + cs > len(data):
            return None
        c = int(np.frombuffer(data, bo + p.count_type, 1, offset)[0])
        if c < 0:
            raise base.fail(f"the PLY {el.name} element's first {p.name} list has a negative length ({c})")
        lens[i] = c
        offset += cs + c * np.dtype(p.type).itemsize
    return lens if offset <= len(data) else None


def _scan_records(data: bytes, offset: int, el: _Element, bo: str, names) -> tuple[int, dict]:
    """Records of varying size (lists of different lengths).

    Record starts form a chain (each start depends on the previous record's list lengths), so
    they are found run by run: from a record, the next W records are assumed to have the same
    list lengths, their count fields are checked with one vectorized read, and the run of
    matching ones is accepted (W doubles while runs continue). Where runs are short (tris and
    quads interleaved) single records are stepped in Python. Then every list is extracted with
    one vectorized gather."""
    scanner = _RecordScanner(data, el, bo)
    rec_start, lens, off = scanner.starts(offset)
    cols = {}
    j = 0
    for p in el.props:
        if p.count_type is None:
            continue
        if p.name in names:
            steps = scanner.steps
            pre_total = sum(steps[k][0] + steps[k][1].itemsize for k in range(j + 1))
            prior = sum(lens[:, k] * steps[k][2] for k in range(j)) if j else 0
            item_start = rec_start + pre_total + prior
            c = lens[:, j]
            isz = steps[j][2]
            total = int(c.sum())
            ramp = np.arange(total) - np.repeat(np.cumsum(c) - c, c)
            pos = np.repeat(item_start, c) + ramp * isz
            raw = scanner.buf[pos[:, None] + np.arange(isz)].reshape(-1)
            cols[(el.name, p.name)] = (raw.view(bo + p.type), c)
        j += 1
    return off, cols


class _RecordScanner:
    """Where each record of a variable-size binary element starts, and its list lengths."""

    def __init__(self, data: bytes, el: _Element, bo: str):
        self.data, self.el, self.size = data, el, len(data)
        self.buf = np.frombuffer(data, dtype=np.uint8)
        self.steps = []  # per list: (fixed bytes before its count, count dtype, item size)
        fixed = 0
        for p in el.props:
            if p.count_type is None:
                fixed += np.dtype(p.type).itemsize
            else:
                self.steps.append((fixed, np.dtype(bo + p.count_type), np.dtype(p.type).itemsize))
                fixed = 0
        self.tail = fixed
        self.structs = [struct.Struct(bo + _STRUCT[ct.str[1:]]) for _, ct, _ in self.steps]

    def one(self, off: int, r: int):
        """List lengths, count-field offsets (relative) and size of the record at off."""
        rel = 0
        cs, where = [], []
        for (pre, _, isz), st in zip(self.steps, self.structs, strict=True):
            rel += pre
            if off + rel + st.size > self.size:
                raise _truncated(self.el, r)
            c = st.unpack_from(self.data, off + rel)[0]
            if c < 0:
                raise base.fail(f"{self.el.name} {r:,} has a list of negative length ({c})")
            if c * isz > self.size:  # (a uint64 count can be past what int64 arrays hold)
                raise base.fail(
                    f"binary PLY is truncated: {self.el.name} {r:,} has a list of {c:,} values, more than the file holds"
                )
            cs.append(c)
            where.append(rel)
            rel += st.size + c * isz
        return cs, where, rel + self.tail

    def run_length(self, off: int, n: int, rsize: int, where, cs) -> int:
        """How many of the next n records (from off, each rsize bytes) have the lengths cs."""
        if n <= 1:
            return 1
        pos = off + rsize * np.arange(n, dtype=np.int64)
        ok = np.ones(n, dtype=bool)
        for (_, ct, _), w, c in zip(self.steps, where, cs, strict=True):
            at = pos + w
            inside = at + ct.itemsize <= self.size
            ok &= inside
            at = np.where(inside, at, 0)
            got = self.buf[at[:, None] + np.arange(ct.itemsize)].reshape(-1).view(ct)
            ok &= got == c
        return n if ok.all() else int(np.argmin(ok))

    def starts(self, offset: int) -> tuple[np.ndarray, np.ndarray, int]:
        """(record starts, list lengths (records, lists), the offset after the element)."""
        count = self.el.count
        rec_start = np.empty(count, dtype=np.int64)
        lens = np.empty((count, len(self.steps)), dtype=np.int64)
        r, off, window = 0, offset, 64
        while r < count:
            cs, where, rsize = self.one(off, r)
            n = min(window, count - r)
            m = self.run_length(off, n, rsize, where, cs)
            rec_start[r : r + m] = off + rsize * np.arange(m, dtype=np.int64)
            lens[r : r + m] = cs
            r += m
            off += rsize * m
            if m == n:
                window = min(window * 2, 1 << 16)
            elif m < 8:  # short runs: step records one by one for a while
                window = 64
                for _ in range(min(256, count - r)):
                    cs, _, rsize = self.one(off, r)
                    rec_start[r] = off
                    lens[r] = cs
                    r += 1
                    off += rsize
            else:
                window = max(64, 2 * m)
        if off > self.size:
            raise _truncated(self.el, count - 1)
        return rec_start, lens, off


_STRUCT = {"i1": "b", "u1": "B", "i2": "h", "u2": "H", "i4": "i", "u4": "I", "i8": "q", "u8": "Q"}


FORMAT = base.Format(
    {
        ".ply": "PLY, ascii or binary (either byte order). No units: coordinates are model units. "
        "Reads vertex x/y/z and face vertex_indices (or vertex_index)."
    },
    read_ply,
)
