"""From a raw triangle mesh to a closed, manifold, outward-wound solid, or one clear error that
lists every defect.

Order: the hygiene (rigc.meshes.hygiene: noise merged, zero-area and duplicate faces dropped,
`weld`), then `repair` if the part asks for it (rigc.meshes.repair), then every remaining defect
found in one pass over the edges and reported at once: boundary edges (holes, cracks), edges of
three or more faces, edges whose two faces run the same way along them (inconsistent winding),
and a negative volume; each with an example location in the file's coordinates, and a `weld`
that closes the mesh when one does (tried, not guessed). Then orient: a mesh whose signed
volume is negative is reversed as a whole; a shell that still encloses negative volume is kept
when it lies inside a positive shell (a cavity) and reversed otherwise; positive shells are
never turned, even when they overlap (stacked primitives); `flipped` tells the caller.
manifold3d is not consulted: fed open or non-manifold triangles it has returned "no error"
while silently dropping faces. A mesh the hygiene proved a solid (`Cleaned.solid`) skips the
defect count; one shell takes its bounds from two column reductions (`_orient`). Measured on a
50k-face part (side by side, medians): `_orient` 5.6 ms instead of 19 ms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigc.meshes.base import MeshFileError, RawMesh, fail, fmt_point, plural
from rigc.meshes.hygiene import Cleaned, clean
from rigc.meshes.measure import (
    BLOCK,
    FLAT,
    column_bounds,
    row_ids,
    signed_volume,
    signed_volumes,
    unique_sorted,
)
from rigc.meshes.repair import REPAIRS, repair_mesh
from rigc.meshes.weld import close_pairs, components


@dataclass(frozen=True, eq=False)
class SolidMesh:
    """A closed, manifold, consistently outward-wound triangle mesh.

    vertices float64 (K, 3) (merged; in order of first use by `faces`), faces int64 (M, 3) in
    the file's face order (less what the hygiene dropped), volume > 0 (model units cubed),
    flipped: some or all of the file's faces were wound inside out and have been reversed;
    changes: what the hygiene merged or dropped, one sentence each (worth a warning each).
    """

    vertices: np.ndarray
    faces: np.ndarray
    volume: float
    flipped: bool
    changes: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()  # what the reader ignored or changed (RawMesh.notes)
    repaired: str | None = None  # what `repair` did, one sentence (None without `repair`)


def solid_mesh(
    raw: RawMesh, weld: float | None = None, repair: str | None = None, hint: bool = True
) -> SolidMesh:
    """The hygiene, `repair` if asked, then the check that the result is a solid. `hint`: an
    open mesh's error suggests a weld that would close it (`_suggest_weld`: several clean-ups
    more, 50-60 s of a 1.4M-triangle mesh); a caller that only wants to know (the URDF
    importer trying repairs) goes without."""
    if repair is not None and repair not in REPAIRS:
        raise fail(f"repair must be one of {', '.join(REPAIRS)}, not {repair!r}")
    cleaned, repaired = _cleaned(raw, weld, repair)
    problems = defects(cleaned)
    if problems and raw.bodies is not None:
        # one solid split over several scene objects (a body per material, say): whole, it may close
        whole = RawMesh(raw.vertices, raw.faces, raw.notes)
        merged, merged_repair = _cleaned(whole, weld, repair)
        if not defects(merged):
            cleaned, repaired, problems = merged, merged_repair, []
    if problems:
        if problems[0].startswith("not closed") and repair is None and hint:
            hint = (
                _suggest_weld(raw, weld, cleaned)
                or "; fill the holes with `repair: holes`, or use `repair: hull`"
            )
            problems[0] += hint
        raise fail("the mesh is " + "; it is also ".join(problems))
    faces, volume, flipped = _orient(cleaned.positions, cleaned.faces, cleaned.volume_terms)
    positions = cleaned.positions
    # vertices in order of first use, faces in the file's order. The first uses are distinct
    # slots of faces.ravel(), so marking them and reading the marked slots in order sorts the
    # vertices (a counting sort: half the time of an argsort); an unused vertex marks nothing.
    # In blocks, with a mask for the slots: no temporary of the corners' size but the output
    nv = len(positions)
    corners = faces.ravel()
    order_first = np.full(nv, corners.size, dtype=np.int64)
    for s in range(0, corners.size, 3 * BLOCK):
        block = corners[s : s + 3 * BLOCK]
        np.minimum.at(order_first, block, np.arange(s, s + len(block)))
    first_use = np.zeros(corners.size + 1, dtype=bool)
    first_use[order_first] = True
    new_order = corners[first_use[:-1]]
    rank = np.full(nv, -1, dtype=np.int64)
    rank[new_order] = np.arange(len(new_order))
    return SolidMesh(
        np.ascontiguousarray(positions[new_order]),
        np.ascontiguousarray(rank[faces]),
        float(volume),
        bool(flipped),
        cleaned.changes,
        tuple(raw.notes),
        repaired,
    )


def _cleaned(raw: RawMesh, weld: float | None, repair: str | None) -> tuple[Cleaned, str | None]:
    cleaned = clean(raw, weld)
    return repair_mesh(cleaned, repair) if repair is not None else (cleaned, None)


def defects(cleaned: Cleaned) -> list[str]:
    """Every defect that keeps the mesh from being a solid, one phrase each ("not closed: ...",
    "not manifold: ...", "not consistently wound: ...", and the sign of its volume when there
    are others), each with an example edge in the file's coordinates; [] for a closed,
    manifold, consistently wound mesh (at once when the hygiene proved it, `Cleaned.solid`)."""
    if cleaned.solid:
        return []
    faces, origin = cleaned.faces, cleaned.origin
    nv = len(cleaned.positions)
    d0, d1 = faces.ravel(), faces[:, [1, 2, 0]].ravel()
    lo, hi = np.minimum(d0, d1), np.maximum(d0, d1)
    key = lo * nv + hi
    # one sort of the 3M edge keys; runs of equal keys are the undirected edges
    order = np.argsort(key, kind="stable")
    ks = key[order]
    run_start = np.flatnonzero(np.concatenate(([True], ks[1:] != ks[:-1])))
    run_len = np.diff(np.concatenate((run_start, [len(ks)])))
    per_edge = np.empty(len(key), dtype=np.int64)
    per_edge[order] = np.repeat(run_len, run_len)

    def edge(e: int) -> str:
        return f"the edge from {fmt_point(origin[d0[e]])} to {fmt_point(origin[d1[e]])}"

    problems = []
    boundary, nonmanifold = per_edge == 1, per_edge > 2
    if boundary.any():
        nb = int((run_len == 1).sum())
        problems.append(
            f"not closed: it has {plural(nb, 'boundary edge')} (holes or cracks in the surface), "
            f"e.g. {edge(int(np.argmax(boundary)))}"
        )
    if nonmanifold.any():
        nn = int((run_len > 2).sum())
        twins = _opposite_twins(faces)
        problems.append(
            f"not manifold: {plural(nn, 'edge is', 'edges are')} shared by more than two faces, "
            f"e.g. {edge(int(np.argmax(nonmanifold)))}"
            + (
                f" ({plural(twins, 'face is', 'faces are')} the same triangle wound both ways)"
                if twins
                else ""
            )
        )
    pairs = run_start[run_len == 2]
    first, second = order[pairs], order[pairs + 1]
    forward = d0 < d1
    wrong = forward[first] == forward[second]
    if wrong.any():
        e = int(np.minimum(first[wrong], second[wrong]).min())
        problems.append(
            f"not consistently wound: {plural(int(wrong.sum()), 'edge joins', 'edges join')} faces whose "
            f"corners run the same way along it (some faces are flipped), e.g. {edge(e)}; make the face "
            "normals consistent in your modelling tool"
        )
    if problems:
        volume = signed_volume(cleaned.positions, faces)
        if volume < 0:
            problems.append(f"wound inside out: its faces enclose a negative volume ({volume:.3g})")
    return problems


def _opposite_twins(faces: np.ndarray) -> int:
    """How many faces have a twin with the same corners wound the other way (a two-sided face)."""
    _, inverse, counts = np.unique(row_ids(np.sort(faces, axis=1)), return_inverse=True, return_counts=True)
    return int((counts[inverse] > 1).sum())


def _orient(p: np.ndarray, faces: np.ndarray, terms: np.ndarray | None = None):
    """Shells, their volumes and orientation. Returns (faces, volume, flipped). `terms`:
    `measure.volume_terms(p, faces)`, when known."""
    nv = len(p)
    if _one_shell(nv, faces):  # the usual case: every label 0, no union-find
        vshell, fshell = np.zeros(nv, dtype=np.int64), np.zeros(len(faces), dtype=np.int64)
        n_shells = 1
    else:
        roots, vshell = np.unique(_shells(nv, faces), return_inverse=True)
        fshell = vshell[faces[:, 0]]
        n_shells = len(roots)
    vol = signed_volumes(p, faces, fshell, n_shells, terms)
    if n_shells == 1:  # the usual case: the bounds of every point (the same numbers, ~10x faster)
        lo, hi = (b[None] for b in column_bounds(p))
    else:
        lo = np.full((n_shells, 3), np.inf)
        hi = np.full((n_shells, 3), -np.inf)
        np.minimum.at(lo, vshell, p)
        np.maximum.at(hi, vshell, p)
    size = np.linalg.norm(hi - lo, axis=1)
    flat = np.abs(vol) <= FLAT * size**3
    if flat.any():
        s = int(np.argmax(flat))
        where = f" (the shell around {fmt_point((lo[s] + hi[s]) / 2)})" if n_shells > 1 else ""
        what = (
            f"{plural(int(flat.sum()), 'shell')} of the mesh's {n_shells} enclose"
            if n_shells > 1
            else "the mesh encloses"
        )
        raise fail(
            f"{what} no volume{where}: it is flat (two-sided faces, or all in one plane)",
            no_volume=bool(flat.all()),
        )
    # inside out as a whole (negative total): turn every shell first
    whole = vol.sum() < 0
    if whole:
        vol = -vol
    negative = vol < 0
    reverse = np.full(n_shells, whole)
    if negative.any():
        # a negative shell inside a positive one is a cavity (a hollow part); one that is not
        # inside any positive shell is inside out. Positive shells are never turned, even when
        # they overlap (stacked primitives are common and mean "the union")
        lone = negative & ~_inside_positive(p, faces, fshell, vshell, lo, hi, vol)
        reverse ^= lone
        vol = np.where(lone, -vol, vol)
    if reverse.any():
        rf = reverse[fshell]
        faces = faces.copy()
        faces[rf] = faces[rf][:, ::-1]
    volume = float(vol.sum())
    if not volume > 0:
        raise fail("the mesh encloses no volume", no_volume=True)
    return faces, volume, bool(reverse.any())


def _shells(nv: int, faces: np.ndarray) -> np.ndarray:
    """Each vertex's shell (the connected components of the faces' edges): its smallest vertex."""
    a = np.concatenate([faces[:, 0], faces[:, 1]])
    b = np.concatenate([faces[:, 1], faces[:, 2]])
    return components(nv, a, b)


def _one_shell(nv: int, faces: np.ndarray) -> bool:
    """True when the faces connect all nv vertices into one shell; False when they do not, or
    when this cheap proof cannot tell (then `_shells` decides).

    The trick: if every vertex but vertex 0 shares an edge with a smaller vertex, stepping to
    a smaller neighbour from any vertex ends at 0, so all are connected (`_shells` would label
    every vertex 0). Each face's edges mark their larger end, in blocks of BLOCK faces (small
    temporaries, no union-find). Why: the hygiene numbers vertices in key order (rigc.meshes.weld),
    a projection on a fixed direction, and on a convex shell a linear function has one local
    minimum, so the proof holds on most mesh parts; measured on a 50k-face part (side by side,
    medians): 0.3 ms instead of `_shells`' 4.3 ms. Otherwise (several minima, several shells)
    `_shells` runs as before.
    """
    if nv == 0:
        return False
    lower = np.zeros(nv, dtype=bool)  # lower[v]: v has a smaller neighbour
    for s in range(0, len(faces), BLOCK):
        f = faces[s : s + BLOCK]
        for k in range(3):
            a, b = f[:, k], f[:, (k + 1) % 3]
            hi = np.maximum(a, b)
            lower[hi[a != b]] = True
    return bool(lower[1:].all())


def _inside_positive(p, faces, fshell, vshell, lo, hi, vol) -> np.ndarray:
    """For each negative shell, whether one of its vertices lies inside a positive shell
    (generalized winding number of that shell > 1/2; only shells whose bounding box contains
    the vertex are evaluated). False for positive shells."""
    n_shells = len(vol)
    order = np.argsort(fshell, kind="stable")
    fs = faces[order]
    bounds = np.searchsorted(fshell[order], np.arange(n_shells + 1))
    probe_vertex = np.full(n_shells, len(p), dtype=np.int64)
    np.minimum.at(probe_vertex, vshell, np.arange(len(p)))
    out = np.zeros(n_shells, dtype=bool)
    for s in np.flatnonzero(vol < 0).tolist():
        q = p[probe_vertex[s]]
        boxes = np.flatnonzero((lo <= q).all(axis=1) & (hi >= q).all(axis=1) & (vol > 0))
        for t in boxes.tolist():
            if abs(_winding(p, fs[bounds[t] : bounds[t + 1]], q)) > 0.5:
                out[s] = True
                break
    return out


def _winding(p, tri, q) -> float:
    """Generalized winding number of the closed triangle set `tri` at point q."""
    a = p[tri[:, 0]] - q
    b = p[tri[:, 1]] - q
    c = p[tri[:, 2]] - q
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    det = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = (
        la * lb * lc
        + np.einsum("ij,ij->i", a, b) * lc
        + np.einsum("ij,ij->i", a, c) * lb
        + np.einsum("ij,ij->i", b, c) * la
    )
    return float(np.arctan2(det, den).sum() * 2.0 / (4.0 * np.pi))


def _suggest_weld(raw: RawMesh, weld: float | None, cleaned: Cleaned) -> str:
    """'; try `weld: Y`, which closes it (...)' when such a weld closes the mesh, checked by
    running the hygiene and the whole check with it; else ''.

    Candidates come from the distances between boundary vertices (found within a radius
    growing 4x from the noise level up to 1% of the mesh's size): a weld that closes a crack
    must merge some of them, so it is just above one of those distances. The 1-2-5 values just
    above them are tried, smallest first (at most 8 tries, each a full check). A crack's corner
    vertex may have only edge-adjacent partners and a crack's far ends none at all, so no
    distance is excluded and no vertex needs a partner: only the full check decides.
    """
    faces, p = cleaned.faces, cleaned.positions
    nv = len(p)
    d0, d1 = faces.ravel(), faces[:, [1, 2, 0]].ravel()
    ekey, counts = np.unique(np.minimum(d0, d1) * nv + np.maximum(d0, d1), return_counts=True)
    open_keys = ekey[counts == 1]
    bverts = unique_sorted(np.concatenate([open_keys // nv, open_keys % nv]))
    if len(bverts) > 2_000_000 or cleaned.size <= 0:
        return ""
    pb = p[bverts]
    r = cleaned.size * 4e-9
    distances = np.zeros(0)
    while r <= cleaned.size * 1e-2 and len(distances) < 64:
        try:
            i, j = close_pairs(pb, r, max_pairs=1_000_000)  # a hint, not a weld: stay cheap
        except MeshFileError:
            break
        distances = np.linalg.norm(pb[i] - pb[j], axis=1)
        r *= 4
    floor = 2 * (weld or 0.0)
    candidates = sorted({_nice_above(max(d * 1.01, floor), 1)[0] for d in distances.tolist() if d > 0})
    for candidate in candidates[:8]:
        try:
            trial = clean(raw, candidate)
            if defects(trial):
                continue
            _orient(trial.positions, trial.faces)
        except MeshFileError:
            continue
        merged, dropped = trial.welded
        drops = f" and drops {plural(dropped, 'face')} that collapse" if dropped else ""
        return f"; try `weld: {candidate:g}`, which closes it (it merges {plural(merged, 'vertex', 'vertices')}{drops})"
    return ""


def _nice_above(x: float, n: int) -> list[float]:
    """The first n values 1, 2, 5 x 10^k above x."""
    if not x > 0:
        return []
    k = int(np.floor(np.log10(x)))
    out = []
    for e in range(k, k + 3):
        for m in (1, 2, 5):
            y = float(f"{m}e{e}")
            if y > x and len(out) < n:
                out.append(y)
    return out
