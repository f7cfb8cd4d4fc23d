"""A mesh file's triangles as a closed solid: duplicates merged, closed, manifold, outward."""

from __future__ import annotations

import numpy as np

from rigc.frontend.meshes import MeshFileError
from rigc.geometry.quality import signed_volume
from rigc.model import MeshData


def closed_solid(vertices: np.ndarray, faces: np.ndarray) -> tuple[MeshData, bool]:
    """(the checked mesh, whether it was inside out and got flipped).

    Duplicate positions are merged, then every edge must be shared by exactly two faces in
    opposite directions; anything else is a MeshFileError naming the defect. We check this
    ourselves: manifold3d may silently drop bad faces of an open mesh.
    """
    if len(faces) == 0:
        raise MeshFileError("has no faces")
    if not np.isfinite(vertices).all():
        raise MeshFileError("has non-finite vertex coordinates")
    unique, inverse = np.unique(vertices, axis=0, return_inverse=True)
    faces = inverse.reshape(-1)[faces]
    degenerate = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])
    if degenerate.any():
        raise MeshFileError(f"has {int(degenerate.sum())} degenerate faces (a repeated vertex); remove them")
    check_closed_manifold(faces, len(unique))
    volume = signed_volume(unique, faces)
    if abs(volume) <= 1e-15:
        raise MeshFileError("encloses no volume")
    flipped = volume < 0
    if flipped:
        faces = faces[:, ::-1].copy()
    return MeshData(unique, faces), flipped


def check_closed_manifold(faces: np.ndarray, n_vertices: int) -> None:
    """Every undirected edge in exactly two faces, once in each direction; else MeshFileError."""
    directed = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    lo, hi = directed.min(1), directed.max(1)
    undirected = lo * n_vertices + hi
    _, counts = np.unique(undirected, return_counts=True)
    boundary = int((counts == 1).sum())
    nonmanifold = int((counts > 2).sum())
    if boundary or nonmanifold:
        problems = []
        if boundary:
            problems.append(f"{boundary} boundary edges (it has holes)")
        if nonmanifold:
            problems.append(f"{nonmanifold} non-manifold edges (shared by more than two faces)")
        raise MeshFileError(
            f"is not closed and manifold: {' and '.join(problems)}; close it or fix it in your modelling tool"
        )
    codes = directed[:, 0] * n_vertices + directed[:, 1]
    _, dcounts = np.unique(codes, return_counts=True)
    flipped = int((dcounts > 1).sum())
    if flipped:
        raise MeshFileError(
            f"is not consistently wound: {flipped} edges run the same way in both faces; make the face normals consistent"
        )
