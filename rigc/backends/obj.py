"""OBJ back end: the one welded mesh, a `g`/`usemtl` block per part, and a .mtl beside it.

Text is formatted in bulk (one %-format over the flattened array), not line by line in Python.
Coordinates are lossless: each is the shortest decimal that reads back to the same float32
(`shortest_digits`), so a tool that merges vertices by position sees exactly rigc's vertices (six
fixed decimals put distinct vertices of a fine mesh on one position).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rigc import __version__
from rigc.backends.output import Output
from rigc.compiler import CompiledRig
from rigc.model import REST


def _block(fmt: str, rows: np.ndarray, chunk: int = 1 << 15) -> str:
    """Rows formatted with `fmt`, a chunk of rows per %-operation (keeps temporaries small)."""
    if len(rows) == 0:
        return ""
    whole = fmt * min(chunk, len(rows))
    parts = []
    for start in range(0, len(rows), chunk):
        block = rows[start : start + chunk]
        parts.append((whole if len(block) == chunk else fmt * len(block)) % tuple(block.ravel().tolist()))
    return "".join(parts)


# "%.{d}g" for d significant digits; 9 always give back a float32 exactly
_PRECISION = np.array([f"%.{d}g" for d in range(10)], dtype=object)


def _round_trips(x: np.ndarray, digits: int) -> np.ndarray:
    """Which float32s x come back exactly from their text at `digits` significant digits."""
    text = (f"%.{digits}g " * len(x)) % tuple(x.astype(np.float64).tolist())
    return np.fromstring(text, dtype=np.float64, sep=" ").astype(np.float32) == x


# the decades of magnitude whose digit counts come from integer arithmetic (`_round_trips_exact`):
# every intermediate fits an int64 there; zeros and tiny or huge values take the text route
EXACT_DECADES = (-8, 15)
_POW5 = np.array([5**k for k in range(27)], dtype=np.int64)
_POW10 = np.array([float(10**k) for k in range(23)])  # exact float64s (10^22 is the last)


def _binary_form(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positive float32 magnitudes (as float64) as m * 2^e2, m an int64 below 2^24 (exact)."""
    mant, exp = np.frexp(a)
    return (mant * (1 << 24)).astype(np.int64), exp.astype(np.int64) - 24


def _scaled(m: np.ndarray, e2: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(floor(m 2^e2 10^s), the sign of its fraction minus 1/2), exactly, value by value."""
    whole = np.empty(len(m), dtype=np.int64)
    half = np.empty(len(m), dtype=np.int64)
    up = np.flatnonzero(s >= 0)  # m 5^s 2^(e2 + s): an integer shifted
    prod, shift = m[up] * _POW5[s[up]], e2[up] + s[up]
    left = shift >= 0
    whole[up[left]], half[up[left]] = prod[left] << shift[left], -1
    right, prod = -shift[~left], prod[~left]
    kept = prod >> right
    whole[up[~left]] = kept
    half[up[~left]] = np.sign(prod - (kept << right) - (np.int64(1) << (right - 1)))
    down = np.flatnonzero(s < 0)  # m 2^(e2 - k) / 5^k, k = -s: an integer division
    k, shift = -s[down], e2[down] + s[down]
    num = np.where(shift >= 0, m[down] << np.maximum(shift, 0), m[down])
    den = np.where(shift >= 0, _POW5[k], _POW5[k] << np.maximum(-shift, 0))
    kept, rest = np.divmod(num, den)
    whole[down], half[down] = kept, np.sign(2 * rest - den)
    return whole, half


def _decimal_exponents(m: np.ndarray, e2: np.ndarray, a: np.ndarray) -> np.ndarray:
    """e with 10^e <= a < 10^(e + 1), exactly (log10 alone can miss by one next to a power)."""
    e = np.floor(np.log10(a)).astype(np.int64)
    lead, _ = _scaled(m, e2, -e)  # the leading digit, 1..9 when e is right
    return e + (lead >= 10) - (lead == 0)


def _round_trips_exact(x: np.ndarray, m: np.ndarray, e2: np.ndarray, e10: np.ndarray, digits: int):
    """`_round_trips(x, digits)` by arithmetic, for x of m * 2^e2 and decimal exponents e10
    within EXACT_DECADES: the text's digits are |x| rounded half to even (%-formatting rounds
    the exact binary value), and the number they spell, m' * 10^p, is one float64 multiply or
    divide by the exact 10^|p|, rounded as any correct strtod rounds it (Clinger's fast path:
    m' < 2^53, |p| <= 22), then to float32 as the text route does."""
    s = digits - 1 - e10
    whole, half = _scaled(m, e2, s)
    spelt = (whole + ((half > 0) | ((half == 0) & (whole % 2 == 1)))).astype(np.float64)
    back = np.where(s <= 0, spelt * _POW10[np.clip(-s, 0, 22)], spelt / _POW10[np.clip(s, 0, 22)])
    return back.astype(np.float32) == np.abs(x)


def _fewest_digits(n: int, round_trips) -> np.ndarray:
    """The search over digit counts: `round_trips(rows, d)` tells which of those values come
    back from d digits. 8 is tried on all, those it settles at 7, 6, ... while they keep
    round-tripping (fewer digits round-trip only if more do); the rest need 9."""
    digits = np.full(n, 9, dtype=np.int64)
    settled = np.flatnonzero(round_trips(np.arange(n), 8))
    digits[settled] = 8
    for d in (7, 6, 5, 4, 3, 2, 1):
        if len(settled) == 0:
            break
        settled = settled[round_trips(settled, d)]
        digits[settled] = d
    return digits


def shortest_digits(x: np.ndarray) -> np.ndarray:
    """For each float32 of x (1-D), the fewest significant digits whose "%g" text reads back to
    it exactly.

    The search runs over digit counts, not values (`_fewest_digits`; a float32 carries 7.2
    digits, so most need 8 or 9). The test at each count is integer arithmetic on the values'
    binary form (`_round_trips_exact`) for magnitudes within EXACT_DECADES, giving exactly the
    answer of formatting and parsing them, which the rest (zeros, tiny and huge values) still
    do. Measured on the 100k bench centipede's 109k coordinates (side by side, medians): 15 ms
    instead of 121 ms with text for all (a third of its OBJ write's 166 ms was left).
    """
    x = np.asarray(x, dtype=np.float32)
    a = np.abs(x.astype(np.float64))
    e = np.floor(np.log10(np.where(a > 0, a, 1.0)))
    near = np.flatnonzero((a > 0) & (e >= EXACT_DECADES[0] - 1) & (e <= EXACT_DECADES[1] + 1))
    m, e2 = _binary_form(a[near])
    e10 = _decimal_exponents(m, e2, a[near])
    inside = (e10 >= EXACT_DECADES[0]) & (e10 <= EXACT_DECADES[1])
    exact = near[inside]
    m, e2, e10, xe = m[inside], e2[inside], e10[inside], x[exact]
    digits = np.empty(len(x), dtype=np.int64)
    digits[exact] = _fewest_digits(
        len(exact), lambda rows, d: _round_trips_exact(xe[rows], m[rows], e2[rows], e10[rows], d)
    )
    other = np.ones(len(x), dtype=bool)
    other[exact] = False
    xo = x[other]
    digits[other] = _fewest_digits(len(xo), lambda rows, d: _round_trips(xo[rows], d))
    return digits


def vertex_lines(points: np.ndarray, chunk: int = 1 << 15) -> str:
    """'v x y z' lines, each coordinate the shortest text of its float32 (see shortest_digits)."""
    out = []
    for start in range(0, len(points), chunk):
        x = np.ascontiguousarray(points[start : start + chunk], dtype=np.float32)
        d = shortest_digits(x.ravel()).reshape(-1, 3)
        table = np.empty((len(x), 7), dtype=object)
        table[:, 0], table[:, 2], table[:, 4], table[:, 6] = "v ", " ", " ", "\n"
        table[:, 1], table[:, 3], table[:, 5] = _PRECISION[d[:, 0]], _PRECISION[d[:, 1]], _PRECISION[d[:, 2]]
        out.append("".join(table.ravel().tolist()) % tuple(x.ravel().astype(np.float64).tolist()))
    return "".join(out)


def obj_text(compiled: CompiledRig, mtl_name: str, pose: str | None = None) -> str:
    """The OBJ file's text, rest pose unless `pose` names one."""
    rig = compiled.rig
    points = compiled.points if pose in (None, REST) else compiled.posed_points(pose)
    out = [
        f"# rigc {__version__}: {rig.name}, pose {pose or REST}, {len(points)} vertices, {len(compiled.faces)} triangles\n",
        f"mtllib {mtl_name}\n",
        f"o {rig.name}\n",
        vertex_lines(points),
    ]
    faces = compiled.faces.astype(np.int64) + 1
    for k, part in enumerate(rig.parts):
        own = faces[compiled.part_faces(k)]
        if len(own) == 0:
            continue  # wholly inside other parts: no faces, no group (a warning says so)
        out.append(f"g {part.name}\nusemtl {part.name}\n")
        out.append(_block("f %d %d %d\n", own))
    return "".join(out)


def mtl_text(compiled: CompiledRig) -> str:
    lines = [f"# rigc {__version__}: materials of {compiled.rig.name}\n"]
    for part in compiled.rig.parts:
        r, g, b = part.color
        lines.append(f"newmtl {part.name}\nKd {r:.6f} {g:.6f} {b:.6f}\nKa 0 0 0\nKs 0 0 0\nd 1\nillum 1\n\n")
    return "".join(lines)


def write_obj(compiled: CompiledRig, out: Output, pose: str | None = None) -> None:
    """The OBJ and its .mtl (a companion staged with every other output of the compile)."""
    mtl_name = out.target.with_suffix(".mtl").name
    Path(out.temp).write_text(obj_text(compiled, mtl_name, pose), encoding="utf-8")
    Path(out.companions[".mtl"]).write_text(mtl_text(compiled), encoding="utf-8")
