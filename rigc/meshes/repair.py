"""`repair:` (opt-in) for a mesh part the hygiene leaves open: `holes` fills its holes, `hull`
replaces it by its convex hull.

`holes` uses MeshFix (pymeshfix, Attene's hole filler): loading cuts the mesh apart along edges
of more than two faces (each becomes boundary) and winds each shell consistently (so a closed
mesh whose export flipped some faces comes back whole), then each boundary loop is closed by a
triangulated patch that is refined and smoothed to the surrounding surface; nothing else of the
mesh is touched (only `fill_small_boundaries` is run, not MeshFix's whole clean-up, which also
removes small components and self-intersections and would move or drop real geometry). Measured
on the robot meshes of bench/meshes.py, against trimesh's `fill_holes` (closes only holes of 3
or 4 edges: most real holes stay open) and manifold3d's `Mesh.merge` (joins open edges that
coincide within its precision, fills nothing): see bench/RESULTS.md, "Real meshes".

`hull`: the convex hull (manifold3d's QuickHull, already a dependency): always closed, and the
part's outline at its largest, which is what a collision proxy wants.
"""

from __future__ import annotations

import numpy as np

from rigc.meshes.base import fail, plural
from rigc.meshes.hygiene import Cleaned, compacted
from rigc.meshes.keys import REPAIRS
from rigc.meshes.measure import FLAT, signed_volumes
from rigc.meshes.weld import components

__all__ = ["REPAIRS", "repair_mesh"]


def repair_mesh(cleaned: Cleaned, how: str) -> tuple[Cleaned, str]:
    """(the repaired mesh, one sentence saying what was done)."""
    if how == "hull":
        return _hull(cleaned)
    return fill_holes(cleaned)


def fill_holes(cleaned: Cleaned) -> tuple[Cleaned, str]:
    """Every hole closed by pymeshfix's boundary filler; the rest of the mesh as it was."""
    import pymeshfix  # heavy: only for parts that ask for `repair: holes`

    boundary, singular = _open_and_singular_edges(cleaned.faces)
    same_way = _same_way_edges(cleaned.faces)
    if boundary == 0 and singular == 0 and same_way == 0:
        return cleaned, "holes: found no hole to fill"
    tin = pymeshfix.PyTMesh()
    tin.set_quiet(True)
    tin.load_array(
        np.ascontiguousarray(cleaned.positions), np.ascontiguousarray(cleaned.faces, dtype=np.int32)
    )
    holes = tin.n_boundaries
    tin.fill_small_boundaries(nbe=0, refine=True)
    v, f = tin.return_arrays()
    v = np.ascontiguousarray(v, dtype=np.float64)
    f = np.ascontiguousarray(f, dtype=np.int64)
    if len(f) == 0:
        raise fail("repair: holes could not fill the mesh's holes (nothing was left of it)")
    f, left_open = close_small_loops(f)
    holes -= left_open
    added = len(f) - len(cleaned.faces)
    f, flat = drop_flat_shells(v, f)
    done = [f"cut the mesh apart along {plural(singular, 'edge')} of more than two faces"] if singular else []
    if holes:
        done.append(
            f"filled {plural(holes, 'hole')} ({plural(boundary, 'boundary edge')}) with {plural(added, 'new face')}"
        )
    if same_way and not holes and not singular:
        # MeshFix's loader winds every shell consistently: a closed mesh whose faces disagree
        # (an export that flipped some) comes back whole, where only a hull closed it before
        done.append(
            f"found no hole; wound its faces consistently ({plural(same_way, 'edge')} ran the same way on both sides)"
        )
    if flat:
        done.append(f"dropped {plural(flat, 'shell')} that enclosed no volume (two-sided scraps)")
    what = "holes: " + " and ".join(done)
    return compacted(v, f, v, cleaned.size, cleaned.changes), what


SMALL_LOOP_EDGES = 8  # boundary loops up to this long that MeshFix leaves are closed by a fan


def close_small_loops(faces: np.ndarray) -> tuple[np.ndarray, int]:
    """(faces with every small boundary loop closed, loops still open).

    MeshFix's filler leaves a few loops open (seen on real robot meshes: Talos's ankle, Go2's
    calf, Unitree H2's links, one 3-edge loop each), and one open loop sent a whole part to its
    convex hull. A loop of at most SMALL_LOOP_EDGES edges is closed by a fan from its first
    vertex, wound against the loop (each new edge runs opposite its boundary edge). Only simple
    loops are closed (each vertex on at most one); anything longer or tangled stays open for
    the caller's check to report. Few edges are left by then, so the loops are walked in Python.
    """
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    undirected = np.sort(directed, axis=1)
    n = int(faces.max(initial=-1)) + 1
    keys = undirected[:, 0] * n + undirected[:, 1]
    unique, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    boundary = directed[counts[inverse] == 1]
    if len(boundary) == 0:
        return faces, 0
    starts, ends = boundary[:, 0].tolist(), boundary[:, 1].tolist()
    following = dict(zip(starts, ends, strict=True))
    if len(following) < len(starts) or set(ends) != set(following):
        return faces, _loop_count(following)  # a vertex on two loops, or a chain: not simple loops
    patches, left_open, seen = [], 0, set()
    for first in starts:
        if first in seen:
            continue
        loop = [first]
        while following[loop[-1]] != first and len(loop) <= len(starts):
            loop.append(following[loop[-1]])
        seen.update(loop)
        if len(loop) > SMALL_LOOP_EDGES:
            left_open += 1
            continue
        patches.extend((loop[0], loop[k + 1], loop[k]) for k in range(1, len(loop) - 1))
    if not patches:
        return faces, left_open
    return np.vstack([faces, np.array(patches, dtype=faces.dtype)]), left_open


def drop_flat_shells(points: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, int]:
    """(faces without the shells that enclose no volume, how many were dropped), when some
    shell does enclose one. Cutting a mesh apart along edges of more than two faces leaves
    scraps (a triangle and its back, a folded strip) that close but hold nothing: Romeo's and
    Talos's meshes had 1 to 4 of them among 6 to 20 shells, and each sent its whole part to
    the convex hull. A scrap adds nothing to the solid, so it goes (the summary says so)."""
    nv = len(points)
    shell = components(
        nv, np.concatenate([faces[:, 0], faces[:, 1]]), np.concatenate([faces[:, 1], faces[:, 2]])
    )
    roots, vshell = np.unique(shell, return_inverse=True)
    if len(roots) < 2:
        return faces, 0
    fshell = vshell[faces[:, 0]]
    vol = signed_volumes(points, faces, fshell, len(roots))
    lo = np.full((len(roots), 3), np.inf)
    hi = np.full((len(roots), 3), -np.inf)
    np.minimum.at(lo, vshell, points)
    np.maximum.at(hi, vshell, points)
    flat = np.abs(vol) <= FLAT * np.linalg.norm(hi - lo, axis=1) ** 3
    if not flat.any() or flat.all():
        return faces, 0
    return faces[~flat[fshell]], int(flat.sum())


def _loop_count(following: dict[int, int]) -> int:
    """How many loops the boundary's edges form, roughly (for the summary's count)."""
    return max(1, len(following) // 3)


def _hull(cleaned: Cleaned) -> tuple[Cleaned, str]:
    from manifold3d import Manifold  # heavy: only for parts that ask for `repair: hull`

    mesh = Manifold.hull_points(np.ascontiguousarray(cleaned.positions)).to_mesh64()
    v = np.ascontiguousarray(mesh.vert_properties[:, :3], dtype=np.float64)
    f = np.ascontiguousarray(mesh.tri_verts, dtype=np.int64)
    if len(f) < 4:
        raise fail("repair: hull found no convex hull: the mesh is flat (all its vertices in one plane)")
    what = f"hull: its convex hull, {plural(len(f), 'face')} instead of {len(cleaned.faces):,}"
    return compacted(v, f, v, cleaned.size, cleaned.changes), what


def _edge_keys(edges: np.ndarray) -> np.ndarray:
    """One int64 per (a, b) row: a 1-D `np.unique` is ~10x faster than a row-wise one (axis=0),
    which took ~25 s of a 1.4M-triangle mesh's repair."""
    n = int(edges.max(initial=-1)) + 1
    return edges[:, 0].astype(np.int64) * n + edges[:, 1]


def _same_way_edges(faces: np.ndarray) -> int:
    """Directed edges that two faces both run along the same way (inconsistent winding)."""
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    _, counts = np.unique(_edge_keys(directed), return_counts=True)
    return int((counts > 1).sum())


def _open_and_singular_edges(faces: np.ndarray) -> tuple[int, int]:
    """(edges of one face, edges of three or more faces)."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(_edge_keys(e), return_counts=True)
    return int((counts == 1).sum()), int((counts > 2).sum())
