"""Part meshes in model space at rest, as manifold3d solids.

Each part is built centred at the origin along +Y, then placed by one affine matrix
W_bone * T(at) * R(rotate) * S(scale), so the whole placement is a single exact transform.
OBJ parts are read without trimesh's processing, duplicate vertices are merged deliberately,
and closedness/manifoldness is checked by us (manifold3d may silently drop bad faces).
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np

from rigc.diagnostics import Diagnostic, SpecError
from rigc.model import Part, Rig
from rigc.skeleton import Skeleton, rotation_xyz


@dataclass(frozen=True)
class ClosedMesh:
    """A closed, manifold, outward-wound triangle mesh (vertices float64, faces int64)."""

    vertices: np.ndarray
    faces: np.ndarray


def part_matrices(parts: tuple[Part, ...] | list[Part], skel: Skeleton) -> np.ndarray:
    """(P, 4, 4) transforms taking each part's canonical shape to model space at rest:
    W_bone * T(at) * R(rotate) * S(scale); identity for a mesh in model space."""
    n = len(parts)
    bones = np.array([p.bone for p in parts], dtype=np.int64)
    lengths = skel.lengths[bones] if n else np.zeros(0)
    at = np.zeros((n, 3))
    for k, part in enumerate(parts):
        if part.at is not None:
            at[k] = part.at
        elif part.shape in ("capsule", "cylinder", "box"):
            at[k, 1] = lengths[k] / 2.0
    rotate = np.array([p.rotate for p in parts], dtype=np.float64).reshape(n, 3)
    scale = np.array([p.scale for p in parts], dtype=np.float64).reshape(n, 3)
    local = np.zeros((n, 4, 4))
    local[:, :3, :3] = rotation_xyz(rotate) * scale[:, None, :]  # R @ diag(scale)
    local[:, :3, 3] = at
    local[:, 3, 3] = 1.0
    out = skel.rest_world[bones] @ local if n else local
    model = np.array([p.shape == "mesh" and p.space == "model" for p in parts], dtype=bool)
    out[model] = np.eye(4)
    return out


def _span(part: Part, skel: Skeleton) -> float:
    """A capsule's or cylinder's length: given, or its bone's length.

    Exact, never rounded: bone lengths computed from offsets differ in their last bits, but a
    cylinder meant to end flush against the next one must end exactly there (rounding even
    at 1e-12 turned such contacts into slivers), so only bitwise-equal spans share a solid.
    """
    if part.length is not None:
        return float(part.length)
    return float(skel.lengths[part.bone])


def _round_segments(part: Part) -> int:
    return max(3, int(part.segments))


def canonical_solid(part: Part, skel: Skeleton, mesh: ClosedMesh | None, spheres: dict | None = None):
    """The part's shape centred at the origin along +Y (before placement), a Manifold.

    `spheres` caches Manifold.sphere by (radius, segments) across calls: capsules of one
    radius but different lengths hull the same ball (immutable, so sharing is exact).
    """
    from manifold3d import Manifold, Mesh

    segs = _round_segments(part)

    def ball():
        key = (part.radius, segs)
        if spheres is None:
            return Manifold.sphere(part.radius, segs)
        if key not in spheres:
            spheres[key] = Manifold.sphere(part.radius, segs)
        return spheres[key]

    if part.shape == "sphere":
        return ball()
    if part.shape == "box":
        return Manifold.cube(part.size, center=True)
    if part.shape in ("capsule", "cylinder"):
        span = _span(part, skel)
        if part.shape == "cylinder":
            return Manifold.cylinder(span, part.radius, part.radius, segs, center=True).rotate(
                (-90.0, 0.0, 0.0)
            )
        sphere = ball()
        return Manifold.batch_hull(
            [sphere.translate((0.0, -span / 2, 0.0)), sphere.translate((0.0, span / 2, 0.0))]
        )
    if part.shape == "mesh":
        assert mesh is not None
        return Manifold(
            Mesh(
                vert_properties=np.ascontiguousarray(mesh.vertices, dtype=np.float32),
                tri_verts=np.ascontiguousarray(mesh.faces, dtype=np.uint32),
            )
        )
    raise ValueError(f"unknown shape {part.shape}")


def read_obj(part: Part, rig: Rig, warnings: list[Diagnostic]) -> ClosedMesh:
    """Read an OBJ part's geometry only (materials and textures are ignored, never loaded).

    Duplicate positions are merged, then every edge must be shared by exactly two faces in
    opposite directions; anything else is a SpecError naming the file and the defect.
    """
    import trimesh

    label = part.file_label or str(part.file)

    def fail(message: str) -> SpecError:
        return SpecError(
            [
                Diagnostic(
                    str(_display(rig)),
                    part.line,
                    part.column,
                    "error",
                    "mesh-invalid",
                    f"part '{part.name}': mesh file '{label}' {message}",
                )
            ]
        )

    try:
        raw = part.file.read_bytes()  # type: ignore[union-attr]
    except OSError as exc:
        raise fail(f"cannot be read: {exc.strerror or exc}") from None
    try:
        loaded = trimesh.exchange.obj.load_obj(
            io.BytesIO(raw), resolver=None, skip_materials=True, maintain_order=True, group_material=False
        )
    except Exception as exc:  # trimesh raises many types for malformed text
        raise fail(f"is not a readable OBJ file ({type(exc).__name__}: {exc})") from None
    geometry = loaded.get("geometry", loaded) if isinstance(loaded, dict) else {}
    if "vertices" in geometry:
        geometry = {"mesh": geometry}
    verts_list, faces_list, offset = [], [], 0
    for _, g in sorted(geometry.items()):
        v = np.asarray(g.get("vertices", np.zeros((0, 3))), dtype=np.float64).reshape(-1, 3)
        f = np.asarray(g.get("faces", np.zeros((0, 3))), dtype=np.int64)
        f = fan_triangulate(f.reshape(len(f), -1) if f.size else np.zeros((0, 3), np.int64))
        verts_list.append(v)
        faces_list.append(f + offset)
        offset += len(v)
    vertices = np.vstack(verts_list) if verts_list else np.zeros((0, 3))
    faces = np.vstack(faces_list) if faces_list else np.zeros((0, 3), dtype=np.int64)
    if len(faces) == 0:
        raise fail("has no faces")
    if not np.isfinite(vertices).all():
        raise fail("has non-finite vertex coordinates")
    unique, inverse = np.unique(vertices, axis=0, return_inverse=True)
    faces = inverse.reshape(-1)[faces]
    degenerate = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])
    if degenerate.any():
        raise fail(f"has {int(degenerate.sum())} degenerate faces (a repeated vertex); remove them")
    check_closed_manifold(faces, len(unique), fail)
    volume = signed_volume(unique, faces)
    if abs(volume) <= 1e-15:
        raise fail("encloses no volume")
    if volume < 0:
        faces = faces[:, ::-1].copy()
        warnings.append(
            Diagnostic(
                str(_display(rig)),
                part.line,
                part.column,
                "warning",
                "mesh-inverted",
                f"part '{part.name}': mesh file '{label}' is wound inside out; rigc flipped it",
            )
        )
    return ClosedMesh(unique, faces)


def fan_triangulate(polygons: np.ndarray) -> np.ndarray:
    """(n, k) polygons of equal size -> (n * (k - 2), 3) triangles, fanned from corner 0."""
    k = polygons.shape[1]
    if k == 3:
        return polygons
    fans = [polygons[:, [0, i, i + 1]] for i in range(1, k - 1)]
    return np.stack(fans, axis=1).reshape(-1, 3)


def _display(rig: Rig) -> str:
    return rig.display_path or str(rig.spec_path)


def check_closed_manifold(faces: np.ndarray, n_vertices: int, fail) -> None:
    """Every undirected edge in exactly two faces, once in each direction; else fail(msg)."""
    directed = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    lo, hi = directed.min(1), directed.max(1)
    undirected = lo * n_vertices + hi
    keys, counts = np.unique(undirected, return_counts=True)
    boundary = int((counts == 1).sum())
    nonmanifold = int((counts > 2).sum())
    if boundary or nonmanifold:
        problems = []
        if boundary:
            problems.append(f"{boundary} boundary edges (it has holes)")
        if nonmanifold:
            problems.append(f"{nonmanifold} non-manifold edges (shared by more than two faces)")
        raise fail(
            f"is not closed and manifold: {' and '.join(problems)}; close it or fix it in your modelling tool"
        )
    codes = directed[:, 0] * n_vertices + directed[:, 1]
    _, dcounts = np.unique(codes, return_counts=True)
    flipped = int((dcounts > 1).sum())
    if flipped:
        raise fail(
            f"is not consistently wound: {flipped} edges run the same way in both faces; make the face normals consistent"
        )


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _shape_key(part: Part, skel: Skeleton) -> tuple | None:
    """Everything `canonical_solid` reads for a primitive part; None for mesh parts."""
    segs = _round_segments(part)
    if part.shape == "sphere":
        return ("sphere", part.radius, segs)
    if part.shape == "box":
        return ("box", part.size)
    if part.shape in ("capsule", "cylinder"):
        return (part.shape, part.radius, _span(part, skel), segs)
    return None


@dataclass(frozen=True)
class PartInstances:
    """Placed part solids plus what identifies each one inside a union's triangle runs."""

    solids: list  # manifold3d Manifolds in model space, one per part, spec order
    shape_ids: np.ndarray  # (P,) original id of the canonical solid each part instances
    placements: np.ndarray  # (P, 4, 4) the transform applied to that canonical solid


def build_part_instances(rig: Rig, skel: Skeleton, warnings: list[Diagnostic]) -> PartInstances:
    """One manifold3d solid per part, in model space at rest, in spec order.

    Primitive shapes with equal parameters (mirrored limbs, repeated segments) are built once:
    manifold3d solids are immutable and the constructors deterministic, so sharing the
    canonical solid gives exactly the same placed solids. A capsule's sphere + hull costs
    milliseconds each; a 600-part rig would otherwise spend seconds here. Each canonical solid
    is made an original (its own id) once, so a union's triangle runs name the part by
    (original id, run transform) without a costly `as_original()` per placed part.
    """
    solids = []
    shapes: dict[tuple, object] = {}
    spheres: dict[tuple, object] = {}
    ids = np.empty(len(rig.parts), dtype=np.int64)
    placements = part_matrices(rig.parts, skel)
    for k, part in enumerate(rig.parts):
        key = _shape_key(part, skel)
        if key is None:
            solid = canonical_solid(part, skel, read_obj(part, rig, warnings)).as_original()
        else:
            solid = shapes.get(key)
            if solid is None:
                solid = shapes[key] = canonical_solid(part, skel, None, spheres).as_original()
        ids[k] = solid.original_id()
        solids.append(solid.transform(np.ascontiguousarray(placements[k, :3, :4])))
    return PartInstances(solids, ids, placements)


def build_part_solids(rig: Rig, skel: Skeleton, warnings: list[Diagnostic]) -> list:
    """The placed solids of `build_part_instances` alone (for volumes, benchmarks)."""
    return build_part_instances(rig, skel, warnings).solids
