"""Shared pieces of the mesh readers: the error (from errors.py), the result type, limits, text preparation,
vectorized line/token handling and polygon triangulation.

Everything here works on whole numpy arrays; the only Python loops are over runs of lines (not
lines), over a file's few header lines, over lines while wording an error message, and over
polygons of 5+ corners that are not star-shaped from their first corner (ear clipping).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from rigc.meshes.errors import MeshFileError, NoVolumeError
from rigc.meshes.measure import triangle_normals

MAX_FILE_BYTES = 256 * 1024 * 1024
"""Largest mesh file read (256 MiB)."""
MAX_TRIANGLES = 20_000_000
"""Largest triangle count read (after triangulating polygons, after glTF instancing)."""
MAX_VERTICES = 30_000_000
"""Largest vertex count read (triangle-soup formats store three per triangle)."""
MAX_EAR_CLIP_WORK = 20_000_000
"""Bound on the sum of squared corner counts of polygons that need ear clipping (~1.5 s)."""
MAX_COORDINATE = 1e30
"""Largest coordinate magnitude (beyond it volumes overflow; no real part is that large)."""


@dataclass(frozen=True, eq=False)
class RawMesh:
    """A triangle mesh as the file stores it: vertices float64 (N, 3), faces int64 (M, 3).

    Nothing merged or reordered; polygons fanned or ear-clipped into triangles. `notes` are
    harmless things the reader ignored or changed that a caller may want to mention. `bodies`
    (M,) int64, or None for one body: the scene object each face belongs to (a glTF or Collada
    node's mesh instance); vertices are merged within a body only, so two closed bodies that
    touch along an edge stay two closed bodies (rigc.meshes.solid merges them whole when only
    the whole is closed).
    """

    vertices: np.ndarray
    faces: np.ndarray
    notes: tuple[str, ...] = field(default=())
    bodies: np.ndarray | None = None


@dataclass(frozen=True)
class Format:
    """What a format module declares for the registry (rigc.meshes.formats): for each file
    extension it reads (lower case, with the dot) a note on its units, axes and what is read;
    and its reader, bytes -> RawMesh. The supported list, the notes and the dispatch are all
    derived from these declarations."""

    notes: dict[str, str]
    read: Callable[[bytes], RawMesh]


def fail(message: str, no_volume: bool = False) -> MeshFileError:
    return NoVolumeError(message) if no_volume else MeshFileError(message)


def plural(n: int, word: str, many: str | None = None) -> str:
    return f"{n:,} {word if n == 1 else (many or word + 's')}"


def fmt_point(p) -> str:
    return "(" + ", ".join(f"{float(c):.6g}" for c in p) + ")"


def show_token(tok: bytes, limit: int = 24) -> str:
    """A file's token for a message: quoted, printable, shortened."""
    text = tok.decode("utf-8", "replace")
    text = "".join(c if c.isprintable() else "?" for c in text)
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return f"'{text}'"


def check_counts(n_vertices: int, n_triangles: int) -> None:
    if n_triangles > MAX_TRIANGLES:
        raise fail(
            f"the file has {n_triangles:,} triangles; rigc reads meshes of up to {MAX_TRIANGLES:,} triangles"
        )
    if n_vertices > MAX_VERTICES:
        raise fail(
            f"the file has {n_vertices:,} vertices; rigc reads meshes of up to {MAX_VERTICES:,} vertices"
        )


# --------------------------------------------------------------------------------------------
# What a file looks like (for messages when the extension does not match the content)

_OFF_KEYWORD = re.compile(rb"^(ST)?C?N?4?n?OFF(\s|$)")


def sniff(data: bytes) -> str | None:
    """A short description of what the bytes look like, or None if nothing known."""
    head = data[:4096]
    if head.startswith(b"glTF"):
        return "binary glTF (.glb)"
    if head.startswith(b"PK\x03\x04"):
        return "a ZIP archive (for example .3mf, .usdz or .zip)"
    if head.startswith(b"Kaydara FBX Binary"):
        return "FBX"
    if head.startswith(b"BLENDER"):
        return "a Blender .blend file"
    if head.startswith(b"PXR-USDC") or head.startswith(b"#usda"):
        return "USD"
    if head.startswith(b"\x89PNG") or head.startswith(b"\xff\xd8\xff"):
        return "an image"
    stripped = head.lstrip(b"\xef\xbb\xbf \t\r\n")
    if stripped.startswith(b"ply") and stripped[3:4] in (b"\n", b"\r"):
        return "PLY (.ply)"
    if _OFF_KEYWORD.match(stripped):
        return "OFF (.off)"
    if stripped.startswith(b"{") and b'"asset"' in head:
        return "glTF JSON (.gltf)"
    if stripped[:5].lower() == b"solid" and b"facet" in head.lower():
        return "ASCII STL (.stl)"
    if len(data) >= 84 and 84 + 50 * int.from_bytes(data[80:84], "little") == len(data):
        return "binary STL (.stl)"
    if re.search(rb"(^|\n)v[ \t][^\n]*\n(.*\n)*f[ \t]", head):
        return "OBJ (.obj)"
    return None


def looks_like(data: bytes, own: str) -> str:
    """'; it looks like X' when the content is recognisably another format, else ''."""
    what = sniff(data)
    if what is None or what.startswith(own):
        return ""
    return f"; it looks like {what} instead"


# --------------------------------------------------------------------------------------------
# Text

_BOM = b"\xef\xbb\xbf"
# Control bytes that never occur in a text mesh file (tab, LF, VT, FF, CR and ESC-free text only).
_BINARY = np.zeros(256, dtype=bool)
_BINARY[[*range(0, 9), *range(14, 32), 127]] = True
_TEXT_BYTES = bytes(i for i in range(256) if not _BINARY[i])


def prepare_text(data: bytes, fmt: str) -> bytes:
    """Checked, normalised text: no BOM, LF line ends only, ending with a newline.

    Raises MeshFileError for UTF-16 and for binary content. Bytes above 127 are allowed
    (UTF-8 or Latin-1 names and comments); numbers are ASCII anyway.
    """
    if data.startswith(_BOM):
        data = data[3:]
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise fail(f"the file is UTF-16 text; save it as UTF-8 or ASCII ({fmt} files are plain text)")
    if data.translate(None, _TEXT_BYTES):  # C speed: deletes every allowed byte
        pos = int(np.argmax(_BINARY[np.frombuffer(data, dtype=np.uint8)]))
        raise fail(
            f"the file is not a text file (binary data at byte {pos:,}); {fmt} files are text{looks_like(data, fmt)}"
        )
    if b"\r" in data:
        data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    if not data.endswith(b"\n"):
        data += b"\n"
    return data


class Lines:
    """Line geometry of a prepared text buffer (each line ends with b'\\n').

    `starts[i]`..`ends[i]` (exclusive, at the newline) is line i, 0-based. `content[i]` is the
    first byte of the line that is not a space or tab (== ends[i] for a blank line).
    """

    def __init__(self, arr: np.ndarray):
        self.arr = arr
        self.n = len(arr)
        nl = np.flatnonzero(arr == 10)
        self.ends = nl
        self.starts = np.concatenate(([0], nl[:-1] + 1)) if len(nl) else np.zeros(0, np.int64)
        content = self.starts.copy()
        lead = (arr[content] == 32) | (arr[content] == 9)
        while lead.any():  # one step per indentation column, each over all indented lines
            idx = np.flatnonzero(lead)
            content[idx] += 1
            lead[idx] = (arr[content[idx]] == 32) | (arr[content[idx]] == 9)
        self.content = content

    def __len__(self) -> int:
        return len(self.starts)

    def byte(self, k: int) -> np.ndarray:
        """The k-th byte of each line's content (a newline where the line is shorter)."""
        pos = np.minimum(self.content + k, self.ends)
        return self.arr[pos]

    def keyword_is(self, word: bytes) -> np.ndarray:
        """Lines whose content starts with `word` followed by whitespace or the line end."""
        mask = np.ones(len(self), dtype=bool)
        for k, ch in enumerate(word):
            mask &= self.byte(k) == ch
        return mask & (self.byte(len(word)) <= 32)

    def text(self, i: int) -> bytes:
        return self.arr[self.starts[i] : self.ends[i]].tobytes()


def select_lines(lines: Lines, which: np.ndarray, skip: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The chosen lines (whole, each with its newline) copied into one writable buffer, with
    the first `skip` bytes of each line's content (its keyword) blanked; and where each line
    starts in it. Runs of consecutive lines are copied as slices (usually a handful: all `v`
    lines, the `f` lines between `usemtl` lines); many scattered lines use one index gather."""
    arr = lines.arr
    if len(which) == 0:
        return np.zeros(0, dtype=np.uint8), np.zeros(0, dtype=np.int64)
    starts = lines.starts[which]
    ends = lines.ends[which] + 1
    lengths = ends - starts
    out_starts = np.cumsum(lengths) - lengths
    brk = np.flatnonzero(which[1:] != which[:-1] + 1) + 1
    if len(brk) < 4096:
        firsts = np.concatenate(([0], brk))
        lasts = np.concatenate((brk - 1, [len(which) - 1]))
        sub = np.concatenate(
            [arr[starts[a] : ends[b]] for a, b in zip(firsts.tolist(), lasts.tolist(), strict=True)]
        )
    else:
        total = int(lengths.sum())
        sub = arr[np.repeat(starts - out_starts, lengths) + np.arange(total)]
    if skip:
        kw = out_starts + (lines.content[which] - starts)
        for k in range(skip):
            sub[kw + k] = 32
    return sub, out_starts


def token_starts(sep: np.ndarray) -> np.ndarray:
    """Positions where a token begins, given a separator mask."""
    first = ~sep
    first[1:] &= sep[:-1]
    return np.flatnonzero(first)


def per_segment(positions: np.ndarray, seg_starts: np.ndarray, total: int) -> np.ndarray:
    """How many of the sorted `positions` fall in each segment [seg_starts[i], seg_starts[i+1])."""
    bounds = np.searchsorted(positions, np.concatenate((seg_starts, [total])))
    return np.diff(bounds)


def token_counts(sub: np.ndarray, line_starts: np.ndarray) -> np.ndarray:
    """Number of whitespace-separated tokens in each line of `sub`."""
    if len(line_starts) == 0:
        return np.zeros(0, dtype=np.int64)
    return per_segment(token_starts(sub <= 32), line_starts, len(sub))


def line_starts_of(sub: np.ndarray) -> np.ndarray:
    nl = np.flatnonzero(sub == 10)
    return np.concatenate(([0], nl[:-1] + 1)) if len(nl) else np.zeros(0, np.int64)


_FLOAT = re.compile(rb"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf(?:inity)?|nan)", re.IGNORECASE)
_INT = re.compile(rb"[+-]?\d+")


def parse_numbers(sub: np.ndarray, expected: int, dtype) -> np.ndarray | None:
    """All whitespace-separated numbers of a byte buffer, or None if it is not exactly
    `expected` well-formed numbers (the caller then locates the problem with a strict pass)."""
    if expected == 0:
        return np.zeros(0, dtype=dtype)
    try:
        values = np.fromstring(sub.tobytes(), dtype=dtype, sep=" ")
    except ValueError:
        return None
    if len(values) != expected:
        return None
    return values


def strict_line_numbers(line: bytes, integer: bool = False):
    """Parse one line's tokens strictly; returns (values, None) or (None, bad_token)."""
    pattern = _INT if integer else _FLOAT
    out = []
    for tok in line.split():
        if not pattern.fullmatch(tok):
            return None, tok
        out.append(int(tok) if integer else float(tok))
    return out, None


def strict_parse_lines(
    sub: np.ndarray, starts: np.ndarray, line_no, what: str, integer: bool = False
) -> np.ndarray:
    """The slow exact path: parse every line strictly, raising at the first bad token with its
    file line number (`line_no(i)` maps a line of `sub` to the file's 1-based line)."""
    data = sub.tobytes()
    bounds = list(starts) + [len(data)]
    out: list = []
    for i in range(len(starts)):
        values, bad = strict_line_numbers(data[bounds[i] : bounds[i + 1]], integer)
        if bad is not None:
            raise fail(f"line {line_no(i)}: {show_token(bad)} is not {what}")
        out.extend(values)
    return np.array(out, dtype=np.int64 if integer else np.float64)


# --------------------------------------------------------------------------------------------
# Polygons


def triangulate(vertices: np.ndarray, corners: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, int]:
    """Triangles of polygons given as a flat corner list (vertex indices) and corner counts
    (each >= 3), polygon by polygon, wound like the polygon.

    Each polygon is fanned from its first corner when every fan triangle faces the same way as
    the polygon's vector area (then the polygon is star-shaped from that corner: convex
    polygons, and concave ones whose reflex corner is the fan's centre). A quad that fails
    takes its other diagonal; a larger polygon that fails is ear-clipped in its best-fit
    plane. Returns (faces (T, 3) int64, number of polygons re-triangulated that way).
    """
    counts = counts.astype(np.int64, copy=False)
    if len(counts) == 0:
        return np.zeros((0, 3), np.int64), 0
    corners = corners.astype(np.int64, copy=False)
    if (counts == 3).all():
        return corners.reshape(-1, 3), 0
    offsets = np.cumsum(counts) - counts
    ntri = counts - 2
    tri_start = np.cumsum(ntri) - ntri
    poly = np.repeat(np.arange(len(counts)), ntri)
    j = np.arange(len(poly)) - tri_start[poly]
    base = offsets[poly]
    faces = np.stack([corners[base], corners[base + j + 1], corners[base + j + 2]], axis=1)

    big_t = np.flatnonzero(ntri[poly] >= 2)  # triangles of polygons with 4+ corners
    if len(big_t) == 0:
        return faces, 0
    n = triangle_normals(vertices, faces[big_t])
    big_p = np.flatnonzero(ntri >= 2)
    # vector area of each big polygon: the sum of its fan triangles' normals (exact)
    seg = np.searchsorted(big_t, tri_start[big_p])
    area = np.add.reduceat(n, seg, axis=0)
    which = np.searchsorted(big_p, poly[big_t])
    dot = np.einsum("ij,ij->i", n, area[which])
    tol = 1e-12 * np.linalg.norm(n, axis=1) * np.linalg.norm(area[which], axis=1)
    wrong = np.zeros(len(big_p), dtype=bool)
    np.logical_or.at(wrong, which, dot < -tol)
    bad = big_p[wrong]
    if len(bad) == 0:
        return faces, 0
    fixed = 0
    quads = bad[counts[bad] == 4]
    if len(quads):  # the other diagonal: (1, 2, 3) and (1, 3, 0)
        c = corners[offsets[quads][:, None] + np.arange(4)]
        alt = np.stack([c[:, [1, 2, 3]], c[:, [1, 3, 0]]], axis=1)  # (q, 2, 3)
        na = triangle_normals(vertices, alt.reshape(-1, 3)).reshape(-1, 2, 3)
        good = np.einsum("ij,ij->i", na[:, 0], na[:, 1]) > 0
        rows = tri_start[quads[good]]
        faces[rows] = alt[good, 0]
        faces[rows + 1] = alt[good, 1]
        fixed += int(good.sum())
    rest = bad[counts[bad] >= 5]
    work = int((counts[rest].astype(np.float64) ** 2).sum())
    if work > MAX_EAR_CLIP_WORK:
        raise fail(
            f"the file has {plural(len(rest), 'concave polygon')} with up to {int(counts[rest].max()):,} "
            "corners, too many to triangulate here; triangulate them in your modelling tool"
        )
    for p in rest.tolist():  # rare: concave polygons with 5+ corners
        idx = corners[offsets[p] : offsets[p] + counts[p]]
        faces[tri_start[p] : tri_start[p] + ntri[p]] = idx[_ear_clip(vertices[idx])]
        fixed += 1
    return faces, fixed


def _ear_clip(points: np.ndarray) -> np.ndarray:
    """Ear-clipping triangulation of one simple polygon (k, 3): (k - 2, 3) local indices wound
    like the polygon. A doubly linked ring; a corner is an ear when it is convex and no reflex
    corner lies in its triangle (only reflex corners can). If no ear is left (a self-intersecting
    polygon), the rest is fanned."""
    k = len(points)
    centre = points.mean(axis=0)
    normal = np.cross(points - centre, np.roll(points, -1, axis=0) - centre).sum(axis=0)
    axis = int(np.argmax(np.abs(normal)))
    # the two other axes in cyclic order (y, z / z, x / x, y), so that a polygon turning
    # counter-clockwise about +axis is counter-clockwise in the projection
    xy = points[:, [(axis + 1) % 3, (axis + 2) % 3]]
    if normal[axis] < 0:  # make the projection counter-clockwise
        xy = xy[:, ::-1]
    xs, ys = xy[:, 0].tolist(), xy[:, 1].tolist()

    def reflex_at(a: int, b: int, c: int) -> bool:
        """Not strictly convex at b: a right turn, or straight up to rounding (relative to
        the edges: corners collinear in the file but turned off the axes must not make ears
        of zero area, which the hygiene would drop, leaving a hole)."""
        ux, uy, vx, vy = xs[b] - xs[a], ys[b] - ys[a], xs[c] - xs[b], ys[c] - ys[b]
        return ux * vy - uy * vx <= 1e-12 * math.hypot(ux, uy) * math.hypot(vx, vy)

    prev = [(i - 1) % k for i in range(k)]
    nxt = [(i + 1) % k for i in range(k)]
    reflex = np.array([reflex_at(prev[i], i, nxt[i]) for i in range(k)])
    tris = []
    remaining = k
    i = 0
    stall = 0
    while remaining > 3 and stall <= remaining:
        a, c = prev[i], nxt[i]
        if not reflex[i] and not _reflex_inside(xy, reflex, a, i, c):
            tris.append((a, i, c))
            nxt[a], prev[c] = c, a
            remaining -= 1
            for j in (a, c):  # both ways: a convex corner can turn straight (a zero-area ear)
                reflex[j] = reflex_at(prev[j], j, nxt[j])
            i = a
            stall = 0
        else:
            i = c
            stall += 1
    ring = [i]
    while len(ring) < remaining:
        ring.append(nxt[ring[-1]])
    for t in range(1, len(ring) - 1):
        tris.append((ring[0], ring[t], ring[t + 1]))
    return np.array(tris, dtype=np.int64).reshape(-1, 3)


def _reflex_inside(xy: np.ndarray, reflex: np.ndarray, a: int, b: int, c: int) -> bool:
    """Whether a reflex corner (other than a, b, c and their duplicates) is in triangle abc.
    (Clipped corners are never reflex: an ear is convex.)"""
    q = xy[reflex]
    if len(q) == 0:
        return False
    pa, pb, pc = xy[a], xy[b], xy[c]
    q = q[~((q == pa).all(1) | (q == pb).all(1) | (q == pc).all(1))]

    def side(p0, p1):
        return (p1[0] - p0[0]) * (q[:, 1] - p0[1]) - (p1[1] - p0[1]) * (q[:, 0] - p0[0])

    return bool(((side(pa, pb) >= 0) & (side(pb, pc) >= 0) & (side(pc, pa) >= 0)).any())


def check_vertices(vertices: np.ndarray, where_vertex=None) -> None:
    """Every coordinate finite and of a sane size (else volumes overflow).

    Proven first by two whole-array reductions (a NaN makes the comparison false, an infinity
    is above the limit): 0.04 ms for 25k vertices instead of 1.0 ms for the per-vertex masks
    (side by side, medians), which then run only to name the first bad vertex."""
    if vertices.size == 0 or float(np.maximum(-vertices.min(), vertices.max())) <= MAX_COORDINATE:
        return  # (np.maximum keeps a NaN, where Python's max may drop it)
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        where = where_vertex(i) if where_vertex else f"vertex {i + 1:,}"
        raise fail(
            f"{where} has a coordinate that is not a finite number ({', '.join(f'{c:g}' for c in vertices[i])})"
        )
    big = (np.abs(vertices) > MAX_COORDINATE).any(axis=1)
    if big.any():
        i = int(np.argmax(big))
        where = where_vertex(i) if where_vertex else f"vertex {i + 1:,}"
        raise fail(
            f"{where} has a coordinate of {np.abs(vertices[i]).max():g}; rigc reads coordinates "
            f"up to {MAX_COORDINATE:g} in size"
        )


def finish(vertices: np.ndarray, faces: np.ndarray, notes=(), where_vertex=None, bodies=None) -> RawMesh:
    """Final checks shared by all readers: coordinates finite and sane, limits."""
    vertices = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
    faces = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    check_counts(len(vertices), len(faces))
    check_vertices(vertices, where_vertex)
    if bodies is not None:
        bodies = np.ascontiguousarray(bodies, dtype=np.int64)
        if len(bodies) != len(faces):
            raise ValueError("RawMesh bodies need one entry per face")
        if len(bodies) == 0 or bodies.max() == bodies.min():
            bodies = None  # one body: nothing to keep apart
    return RawMesh(vertices, faces, tuple(notes), bodies)
