"""Part meshes in model space at rest, as manifold3d solids.

Each part is built centred at the origin along +Y, then placed by one affine matrix
W_bone * T(at) * R(rotate) * S(scale), so the whole placement is a single exact transform.
Mesh parts arrive already read and checked closed by the front end (rigc.model.MeshData).
"""

from __future__ import annotations

import atexit
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from rigc.geometry.skeleton import Skeleton
from rigc.geometry.transforms import matmul, rotation_xyz
from rigc.meshes.measure import triangle_normals
from rigc.model import Part, Rig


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
    out = matmul(skel.rest_world[bones], local) if n else local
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


def canonical_solid(part: Part, skel: Skeleton, spheres: dict | None = None):
    """The part's shape centred at the origin along +Y (before placement), a Manifold.

    `spheres` caches Manifold.sphere by (radius, segments) across calls: capsules of one
    radius but different lengths hull the same ball (immutable, so sharing is exact).
    """
    from manifold3d import Manifold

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
        return mesh_solid(part)[0]
    raise ValueError(f"unknown shape {part.shape}")


def mesh_solid(part: Part) -> tuple[object, int]:
    """(a mesh part's Manifold, the original id its triangles carry through booleans).

    The trick: the id is reserved and given to the Mesh (`run_original_id`), so the solid is
    an original from its construction. Why: `as_original()` copies the whole solid and
    recomputes its normals and coplanar faces, which the construction has just done on the
    same triangles (measured on the bench's 10 x 50k-triangle mesh rig: ~90 ms, a third of
    building the solids); built this way the part stage does what any union of mesh files must
    (`Manifold(Mesh(...))`, the bench's floor) and no more.
    """
    from manifold3d import Manifold, Mesh

    assert part.mesh is not None, "the front end reads every mesh part"
    original = int(Manifold.reserve_ids(1))
    solid = Manifold(
        Mesh(
            vert_properties=np.ascontiguousarray(part.mesh.vertices, dtype=np.float32),
            tri_verts=np.ascontiguousarray(part.mesh.faces, dtype=np.uint32),
            run_original_id=np.array([original], dtype=np.uint32),
        )
    )
    return solid, original


def shape_key(part: Part, skel: Skeleton) -> tuple | None:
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
    triangles: np.ndarray  # (P,) int64 triangles of each solid (its canonical shape's: known
    # without evaluating the placed solid, which manifold3d transforms lazily)


def build_part_instances(rig: Rig, skel: Skeleton) -> PartInstances:
    """One manifold3d solid per part, in model space at rest, in spec order.

    Primitive shapes with equal parameters (mirrored limbs, repeated segments) are built once:
    manifold3d solids are immutable and the constructors deterministic, so sharing the
    canonical solid gives exactly the same placed solids. A capsule's sphere + hull costs
    milliseconds each; a 600-part rig would otherwise spend seconds here. Each canonical solid
    is made an original (its own id) once, so a union's triangle runs name the part by
    (original id, run transform) without a costly `as_original()` per placed part; a mesh
    part is an original from its construction (`mesh_solid`).

    The canonical primitives are also kept across compiles in one process (`_SHAPES`, the
    last SHAPE_CACHE shapes): `rigc view` recompiles on every edit and a batch compiles many
    specs, mostly of the same shapes. A shared solid keeps its original id; the union's
    canonical order already makes the output independent of the ids. A fresh process builds
    every shape once, as before (10k bench centipede, 4 shapes: 6 ms, then 0.3 ms).
    """
    solids = []
    spheres: dict[tuple, object] = {}
    ids = np.empty(len(rig.parts), dtype=np.int64)
    triangles = np.empty(len(rig.parts), dtype=np.int64)
    placements = part_matrices(rig.parts, skel)
    for k, part in enumerate(rig.parts):
        key = shape_key(part, skel)
        if key is None:
            solid, ids[k] = mesh_solid(part)
        else:
            solid = _SHAPES.get(key)
            if solid is None:
                solid = canonical_solid(part, skel, spheres).as_original()
                _SHAPES[key] = solid
                if len(_SHAPES) > SHAPE_CACHE:
                    _SHAPES.popitem(last=False)
            else:
                _SHAPES.move_to_end(key)
            ids[k] = solid.original_id()
        triangles[k] = solid.num_tri()
        solids.append(solid.transform(np.ascontiguousarray(placements[k, :3, :4])))
    return PartInstances(solids, ids, placements, triangles)


SHAPE_CACHE = 256  # canonical primitive solids kept across compiles (a 36-segment capsule: tens of kB)
_SHAPES: OrderedDict[tuple, object] = OrderedDict()  # shape_key -> original canonical Manifold
# emptied before the interpreter tears modules down: solids still alive when manifold3d's
# bindings are finalized make nanobind print "leaked instances" on exit
atexit.register(_SHAPES.clear)


def canonical_bounds(part: Part, skel: Skeleton) -> np.ndarray:
    """(2, 3) lower and upper corner of the part's canonical shape (before placement)."""
    if part.shape == "mesh":
        assert part.mesh is not None, "the front end reads every mesh part"
        v = part.mesh.vertices
        return np.stack([v.min(axis=0), v.max(axis=0)])
    if part.shape == "box":
        half = 0.5 * np.asarray(part.size, dtype=np.float64)
    elif part.shape == "sphere":
        half = np.full(3, float(part.radius))
    else:
        r = float(part.radius)
        half = np.array([r, 0.5 * _span(part, skel) + (r if part.shape == "capsule" else 0.0), r])
    return np.stack([-half, half])


FLOAT32_STEPS = 100  # float32 steps a part must span where it lies (else it cannot keep its shape)


def float32_cramped(
    rig: Rig, skel: Skeleton, placements: np.ndarray
) -> list[tuple[int, float, float, float]]:
    """(part, its size, its distance from the origin, the float32 spacing there) of each part
    too small for where it lies: fewer than FLOAT32_STEPS float32 steps across its placed
    bounding box. rigc's mesh and every output are float32, so such a part is crushed (a 0.2
    box at x = 1e7, where float32 values are 1 apart, vanished: "the union is empty")."""
    if not rig.parts:
        return []
    bounds = shape_bounds(rig, skel)
    corners = np.stack(placed_corners(bounds, placements))  # (P, 8, 3)
    # its thinnest extent, placed (a capsule 1e20 long and 0.2 thick passed by its length and
    # came out a tetrahedron): each canonical extent times the length of its placed axis
    extents = np.stack([b[1] - b[0] for b in bounds]) * np.sqrt((placements[:, :3, :3] ** 2).sum(axis=1))
    size = extents.min(axis=1)
    with np.errstate(over="ignore", invalid="ignore"):
        far = np.abs(corners).max(axis=(1, 2))
        spacing = np.spacing(far.astype(np.float32)).astype(np.float64)  # NaN past float32's range
        cramped = ~(size >= FLOAT32_STEPS * spacing)
    return [(int(k), float(size[k]), float(far[k]), float(spacing[k])) for k in np.flatnonzero(cramped)]


def shape_bounds(rig: Rig, skel: Skeleton) -> list[np.ndarray]:
    """`canonical_bounds` of every part, once per distinct primitive shape (the bench
    centipedes' 200 parts have 18)."""
    seen: dict[tuple, np.ndarray] = {}
    out = []
    for part in rig.parts:
        key = shape_key(part, skel)
        if key is None:
            out.append(canonical_bounds(part, skel))
            continue
        if key not in seen:
            seen[key] = canonical_bounds(part, skel)
        out.append(seen[key])
    return out


def placed_corners(bounds: list[np.ndarray], placements: np.ndarray) -> list[np.ndarray]:
    """(8, 3) model-space corners of each part's placed canonical bounding box."""
    pick = np.array([[i, j, m] for i in (0, 1) for j in (0, 1) for m in (0, 1)])
    out = []
    for k, b in enumerate(bounds):
        c = b[pick, np.arange(3)]
        out.append(matmul(c, placements[k, :3, :3].T) + placements[k, :3, 3])
    return out


def with_rows(
    instances: PartInstances, rig: Rig, skel: Skeleton, rows: dict[int, tuple[float, ...]]
) -> PartInstances:
    """The same parts, with capsules and cylinders listed in `rows` rebuilt with extra rings
    at those heights (canonical y, strictly between the ends of the straight side).

    The surface is exactly the same (the new rings lie on the side's flat facets, dividing each
    long quad into a ladder); only the tessellation changes, so a smooth band near a seam has
    rows of vertices to blend over instead of one needle from ring to ring."""
    solids = list(instances.solids)
    ids = instances.shape_ids.copy()
    triangles = instances.triangles.copy()
    made: dict[tuple, object] = {}
    for k, heights in sorted(rows.items()):
        part = rig.parts[k]
        shape = shape_key(part, skel)
        key = (shape, heights)
        solid = made.get(key)
        if solid is None:
            # the canonical shape build_part_instances just made (or kept), not a second
            # sphere + hull: ~20 ms of the 100k smooth centipede's 70 ms of rows
            canonical = _SHAPES.get(shape) or canonical_solid(part, skel)
            solid = made[key] = _laddered(canonical, heights).as_original()
        ids[k] = solid.original_id()
        triangles[k] = solid.num_tri()
        solids[k] = solid.transform(np.ascontiguousarray(instances.placements[k, :3, :4]))
    return PartInstances(solids, ids, instances.placements, triangles)


def _laddered(solid, heights: tuple[float, ...]):
    """A capsule or cylinder (axis Y) with its side strips cut at `heights`: the strips between
    the two end rings (equal x, z; y = -h and +h) are replaced by ladders of quads.

    The closeness tests are np.isclose's own formula on finite values (|a - b| <= atol + rtol
    |b|) and the ladder is built as one (levels, 2, ring, 3) array, not a stack per strip: the
    same points and triangles, 0.6 -> 0.35 ms a shape before manifold3d builds it (about 0.9 ms
    more, which stays)."""
    from manifold3d import Error, Manifold, Mesh64

    # in double precision throughout: the end rings must stay bit-equal to those of the rigid
    # shape, or a neighbour meeting them flush (a chain of equal capsules) leaves slivers
    mesh = solid.to_mesh64()
    p = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
    f = np.asarray(mesh.tri_verts, dtype=np.int64).reshape(-1, 3)
    y = p[:, 1]
    h = float(np.abs(y).max())
    radial = np.hypot(p[:, 0], p[:, 2])
    r_max = radial.max()
    ring = np.abs(radial - r_max) <= 1e-8 + 1e-6 * np.abs(r_max)  # np.isclose(.., rtol=1e-6)
    y_lo, y_hi = y[ring].min(), y[ring].max()
    bottom = np.flatnonzero(ring & (y < 0) & (np.abs(y - y_lo) <= 1e-12 + 1e-9 * np.abs(y_lo)))
    top = np.flatnonzero(ring & (y > 0) & (np.abs(y - y_hi) <= 1e-12 + 1e-9 * np.abs(y_hi)))
    bottom = bottom[np.argsort(np.arctan2(p[bottom, 2], p[bottom, 0]))]
    top = top[np.argsort(np.arctan2(p[top, 2], p[top, 0]))]
    on_ring = np.zeros(len(p), dtype=bool)
    on_ring[bottom] = on_ring[top] = True
    c0, c1, c2 = f[:, 0], f[:, 1], f[:, 2]
    y0, y1, y2 = y[c0], y[c1], y[c2]
    side = on_ring[c0] & on_ring[c1] & on_ring[c2]
    side &= ((y0 < 0) | (y1 < 0) | (y2 < 0)) & ((y0 > 0) | (y1 > 0) | (y2 > 0))
    if len(bottom) != len(top):
        return solid  # not the ring-to-ring strips this expects: keep the shape as built
    a, b = p[bottom][:, [0, 2]], p[top][:, [0, 2]]
    if not np.all(np.abs(a - b) <= 1e-6 * h + 1e-5 * np.abs(b)):  # np.allclose(a, b, atol=1e-6 h)
        return solid
    n = len(bottom)
    q = np.repeat(p[bottom][None], len(heights), axis=0)
    q[:, :, 1] = np.array(heights, dtype=np.float64)[:, None]
    levels = np.concatenate([bottom[None], len(p) + np.arange(len(heights) * n).reshape(-1, n), top[None]])
    i, j = np.arange(n), (np.arange(n) + 1) % n
    lo, hi = levels[:-1], levels[1:]
    ladder = np.stack(
        [
            np.stack([lo[:, i], hi[:, i], hi[:, j]], axis=-1),
            np.stack([lo[:, i], hi[:, j], lo[:, j]], axis=-1),
        ],
        axis=1,
    )
    tris = ladder.reshape(-1, 3)
    points = np.concatenate([p, q.reshape(-1, 3)])
    normal = triangle_normals(points, tris)
    outward = points[tris].mean(axis=1) * np.array([1.0, 0.0, 1.0])
    if np.einsum("ij,ij->i", normal, outward).mean() < 0:
        tris = tris[:, [0, 2, 1]]
    faces = np.concatenate([f[~side], tris])
    laddered = Manifold(Mesh64(vert_properties=points, tri_verts=faces.astype(np.uint64)))
    # A side that is not the plain ring-to-ring strips (a 400-segment capsule's hull split one
    # quad across a vertex off the rings) makes the ladder not manifold: keep the shape as
    # built then (its band blends over fewer rows) rather than fail the union.
    return laddered if laddered.status() == Error.NoError else solid


def build_part_solids(rig: Rig, skel: Skeleton) -> list:
    """The placed solids of `build_part_instances` alone (for volumes, benchmarks)."""
    return build_part_instances(rig, skel).solids


def part_thickness(instances: PartInstances) -> np.ndarray:
    """(P,) 2 x volume / surface area of each placed part solid: the radius of the infinite
    cylinder with the same ratio, the size smooth bands are measured in (rigc.geometry.seams).

    Rotation and translation leave it unchanged, so it is computed once per canonical shape and
    scale (the placement's column norms): a 600-part rig of repeated capsules evaluates a few
    solids instead of all of them."""
    out = np.empty(len(instances.solids))
    seen: dict[tuple, float] = {}
    scales = np.linalg.norm(instances.placements[:, :3, :3], axis=1)
    for k, solid in enumerate(instances.solids):
        key = (int(instances.shape_ids[k]), *np.round(scales[k], 12).tolist())
        if key not in seen:
            seen[key] = 2.0 * solid.volume() / max(solid.surface_area(), 1e-300)
        out[k] = seen[key]
    return out
