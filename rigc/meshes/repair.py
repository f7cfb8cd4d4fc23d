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
    added = len(f) - len(cleaned.faces)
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
    what = "holes: " + " and ".join(done)
    return compacted(v, f, v, cleaned.size, cleaned.changes), what


def _hull(cleaned: Cleaned) -> tuple[Cleaned, str]:
    from manifold3d import Manifold  # heavy: only for parts that ask for `repair: hull`

    mesh = Manifold.hull_points(np.ascontiguousarray(cleaned.positions)).to_mesh64()
    v = np.ascontiguousarray(mesh.vert_properties[:, :3], dtype=np.float64)
    f = np.ascontiguousarray(mesh.tri_verts, dtype=np.int64)
    if len(f) < 4:
        raise fail("repair: hull found no convex hull: the mesh is flat (all its vertices in one plane)")
    what = f"hull: its convex hull, {plural(len(f), 'face')} instead of {len(cleaned.faces):,}"
    return compacted(v, f, v, cleaned.size, cleaned.changes), what


def _same_way_edges(faces: np.ndarray) -> int:
    """Directed edges that two faces both run along the same way (inconsistent winding)."""
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    _, counts = np.unique(directed, axis=0, return_counts=True)
    return int((counts > 1).sum())


def _open_and_singular_edges(faces: np.ndarray) -> tuple[int, int]:
    """(edges of one face, edges of three or more faces)."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    return int((counts == 1).sum()), int((counts > 2).sum())
