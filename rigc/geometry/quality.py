"""Measures of a mesh's geometry, shared by the front end's checks and the passes, and the
posed-mesh quality measures that say what a skinning mode does to a rig (`defect_summary`)."""

from __future__ import annotations

import numpy as np

from rigc.geometry.intersections import intersecting_pairs
from rigc.meshes.measure import diagonal, signed_volume, triangle_normals

__all__ = ["defect_summary", "signed_volume", "triangle_normals"]  # the measures, from their one home


# ---- posed-mesh quality: what a skinning mode does to a rig --------------------------------
#
# Why these and not volume: the signed volume of a posed mesh hardly moves when a seam shears
# into fans or a fold pushes a few triangles through each other (the snake's `coil` stays at
# 0.95 with every defect gone), while these count exactly the triangles a viewer sees go wrong.


def _area_floor(points: np.ndarray) -> float:
    """Twice-area below which a triangle is numerically degenerate: (1e-6 of the size)^2.

    Float32 rest points carry ~1e-7 relative error per coordinate, so the area (and the normal's
    direction) of a sliver thinner than ~1e-6 of the model is noise; such triangles are judged
    only when they grow past it (a sliver stretched into a visible fan is a real defect)."""
    if len(points) == 0:
        return 0.0
    return (1e-6 * diagonal(points, floor=1e-30)) ** 2


def _cofactor(m: np.ndarray) -> np.ndarray:
    """Cofactor matrices (..., 3, 3): cof(M) n is the normal of a plane with normal n mapped by M
    (det(M) M^-T, defined and continuous even where M is singular)."""
    c0, c1, c2 = m[..., :, 0], m[..., :, 1], m[..., :, 2]
    return np.stack([np.cross(c1, c2), np.cross(c2, c0), np.cross(c0, c1)], axis=-1)


def stretched_or_inverted(
    rest_points: np.ndarray,
    posed_points: np.ndarray,
    faces: np.ndarray,
    vertex_linear: np.ndarray,
    ratio: float = 2.0,
) -> np.ndarray:
    """Per-face mask (F,): the posed triangle is stretched or inverted.

    - stretched: posed area > `ratio` x rest area (and above the numerical floor). Area is
      invariant under rotation, so a rigidly moved triangle is never stretched; a fan sheared
      across a bent seam is.
    - inverted: dot(n_posed, cof(M) n_rest) < 0, M the sum of the linear parts of its corners'
      skinning matrices (`vertex_linear` (V, 3, 3), rigc.geometry.skinning.vertex_linear). A
      triangle whose corners share one matrix faces exactly cof(M) n_rest, so it is inverted
      only when folded over by its neighbours' motion, whatever its limb's rotation (against the
      rest normal, every forearm turned past 90 degrees would count as inverted).
    Triangles degenerate at rest and posed are neither."""
    n_rest = triangle_normals(rest_points, faces)
    n_posed = triangle_normals(posed_points, faces)
    area_rest = np.linalg.norm(n_rest, axis=1)
    area_posed = np.linalg.norm(n_posed, axis=1)
    floor = _area_floor(rest_points)
    stretched = (area_posed > ratio * area_rest) & (area_posed > floor)
    m = sum(np.take(vertex_linear, faces[:, k], axis=0) for k in range(3))
    reference = np.einsum("fij,fj->fi", _cofactor(m), n_rest)
    inverted = (np.einsum("fi,fi->f", n_posed, reference) < 0.0) & (area_rest > floor) & (area_posed > floor)
    return stretched | inverted


def defect_summary(
    rest_points: np.ndarray, posed_points: np.ndarray, faces: np.ndarray, vertex_linear: np.ndarray
) -> dict:
    """Stretched-or-inverted triangles, intersecting pairs (rigc.geometry.intersections) and the
    share of the posed area in either (area-weighted, so meshes of different refinement compare
    fairly; a long needle crossed at its tip counts its whole area), plus the bad-face mask."""
    bad = stretched_or_inverted(rest_points, posed_points, faces, vertex_linear)
    pairs = intersecting_pairs(posed_points, faces)
    n_si = int(bad.sum())
    bad[pairs.reshape(-1)] = True
    area = 0.5 * np.linalg.norm(triangle_normals(posed_points, faces), axis=1)
    total = float(area.sum())
    return {
        "stretched_or_inverted": n_si,
        "intersecting_pairs": int(len(pairs)),
        "bad_area_share": float(area[bad].sum() / total) if total > 0 else 0.0,
        "bad_mask": bad,
    }
