"""Unit tests of the union helpers that make the output canonical and clean."""

from __future__ import annotations

import numpy as np
import trimesh

from rigc.geometry.union import _packed_argsort, canonical_order, has_slivers, vertex_order


def _random_mesh(rng: np.random.Generator):
    """A closed manifold (every directed edge in one face, as in a union) with random parts."""
    sphere = trimesh.creation.icosphere(subdivisions=3)
    points = (sphere.vertices * rng.uniform(0.5, 2.0, 3)).astype(np.float32)
    faces = np.asarray(sphere.faces, dtype=np.int64)
    return points, faces, rng.integers(0, 5, len(faces)).astype(np.int64)


def test_canonical_order_ignores_input_order_and_face_rotation():
    rng = np.random.default_rng(1)
    points, faces, face_part = _random_mesh(rng)
    perm = rng.permutation(len(points))
    new_index = np.empty_like(perm)
    new_index[perm] = np.arange(len(perm))
    shuffled_faces = new_index[faces]
    shift = rng.integers(0, 3, len(faces))  # rotate each face's corners, keeping its winding
    shuffled_faces = np.take_along_axis(shuffled_faces, (shift[:, None] + np.arange(3)) % 3, axis=1)
    face_perm = rng.permutation(len(faces))
    a = canonical_order(points, faces, face_part)
    b = canonical_order(points[perm], shuffled_faces[face_perm], face_part[face_perm])
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    # the same triangles with the same winding: compare corner positions, each triangle
    # rotated to lead with its lexicographically smallest corner
    out_points, out_faces, out_part = a
    assert out_faces.dtype == np.int32 and out_part.dtype == np.int32
    assert (out_faces[:, 0] < out_faces[:, 1]).all() and (out_faces[:, 0] < out_faces[:, 2]).all()
    assert (np.diff(out_part) >= 0).all()
    assert _triangles(out_points, out_faces, out_part) == _triangles(points, faces, face_part)


def _triangles(points, faces, part) -> list:
    out = []
    for f, k in zip(points[faces].tolist(), part.tolist(), strict=True):
        lead = f.index(min(f))
        out.append((k, tuple(map(tuple, f[lead:] + f[:lead]))))
    return sorted(out)


def test_vertex_order_is_a_function_of_positions_and_falls_back_on_duplicates():
    rng = np.random.default_rng(2)
    points = rng.normal(size=(1000, 3)).astype(np.float32)
    order = vertex_order(points)
    assert sorted(order.tolist()) == list(range(1000))
    perm = rng.permutation(1000)
    np.testing.assert_array_equal(points[perm][vertex_order(points[perm])], points[order])
    # points differing in one coordinate only (rings of a cylinder share x and y) never tie
    column = np.repeat(points[:10, :2], 5, axis=0)
    ring = np.column_stack([column, np.tile(np.arange(5, dtype=np.float32), 10)])
    keys = ring[vertex_order(ring)]
    assert len(np.unique(keys, axis=0)) == 50
    # an exactly duplicated position: lexicographic order of the bit patterns, stable among
    # the duplicates, and -0.0 / +0.0 kept apart whatever the input order
    zeros = np.array([[0.0, 1, 2], [-0.0, 1, 2], [3, 4, 5], [3, 4, 5], [-1, 0, 0]], dtype=np.float32)
    for perm in ([0, 1, 2, 3, 4], [1, 0, 2, 3, 4], [4, 3, 1, 2, 0]):
        ordered = zeros[perm][vertex_order(zeros[perm])]
        assert np.signbit(ordered[:, 0]).tolist() == [True, True, False, False, False]
        assert ordered[:, 0].tolist() == [-1.0, 0.0, 0.0, 3.0, 3.0]
    signs = np.array([[-1.0, 0, 0], [1.0, 0, 0], [-2.0, 0, 0], [-1.0, 0, 0]], dtype=np.float32)
    assert signs[vertex_order(signs)][:, 0].tolist() == [-2.0, -1.0, -1.0, 1.0]


def test_canonical_order_tells_apart_copies_of_one_position():
    """Cubes touching along an edge: manifold3d keeps two vertices at each end of that edge
    (one per sheet). Their order must come from the geometry, not from the input order."""
    from manifold3d import Manifold, OpType

    union = Manifold.batch_boolean(
        [Manifold.cube((1, 1, 1)), Manifold.cube((1, 1, 1)).translate((1, 1, 0))], OpType.Add
    )
    mesh = union.to_mesh()
    points = np.array(mesh.vert_properties, dtype=np.float32)[:, :3]
    faces = np.array(mesh.tri_verts, dtype=np.int64).reshape(-1, 3)
    assert len(np.unique(points, axis=0)) < len(points)  # the case under test: duplicates
    face_part = (points[faces[:, 0], 0] + points[faces[:, 1], 0] + points[faces[:, 2], 0] > 1.5).astype(
        np.int64
    )
    reference = canonical_order(points, faces, face_part)
    rng = np.random.default_rng(4)
    for _ in range(20):
        perm = rng.permutation(len(points))
        new_index = np.empty_like(perm)
        new_index[perm] = np.arange(len(perm))
        face_perm = rng.permutation(len(faces))
        again = canonical_order(points[perm], new_index[faces][face_perm], face_part[face_perm])
        for x, y in zip(reference, again, strict=True):
            np.testing.assert_array_equal(x, y)


def test_has_slivers_finds_a_degenerate_triangle_in_any_chunk():
    rng = np.random.default_rng(3)
    points, faces, _ = _random_mesh(rng)
    assert not has_slivers(points, faces, chunk=64)
    # a triangle whose third corner lies on the line through the other two (zero height)
    n = len(points)
    collinear = np.vstack(
        [points, np.array([[0, 0, 0], [0.5, 0.25, 0.125], [1, 0.5, 0.25]], dtype=np.float32)]
    )
    bad = np.vstack([faces, [[n, n + 2, n + 1]]])
    assert has_slivers(collinear, bad, chunk=64)  # the bad face is in the last chunk
    assert has_slivers(collinear, bad[::-1].copy(), chunk=64)  # and in the first
    assert not has_slivers(points, faces[:0])
    # thin but sound: a height of 1e-6 of the edge is far above manifold3d's collapse threshold
    thin = np.vstack([points, np.array([[0, 0, 0], [1, 0, 0], [0.5, 1e-6, 0]], dtype=np.float32)])
    assert not has_slivers(thin, np.vstack([faces, [[n, n + 1, n + 2]]]), chunk=64)


def test_skeleton_rank_walks_limbs_before_the_chain_that_carries_on():
    from rigc.geometry.union import skeleton_rank

    # 0 root; 1 spine -> 4 spine; 2 leg (3 its foot) on the root; 5 arm on joint 4
    parents = np.array([-1, 0, 0, 2, 1, 4])
    rank = skeleton_rank(parents)
    assert sorted(rank.tolist()) == list(range(6))
    order = np.argsort(rank).tolist()
    assert order == [0, 2, 3, 1, 4, 5]  # the two-joint leg before the three-joint spine subtree


def _centipede(tmp_path, n_seg: int, spine: int, leg: int):
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    spec = importlib.util.spec_from_file_location("bench_gen_union", root / "bench" / "gen.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    return gen.write_spec(gen.centipede(n_seg, spine, leg), tmp_path / "centipede.yaml")


def test_a_large_rig_unions_in_chunks_along_the_skeleton_to_the_same_solid(tmp_path, monkeypatch):
    """80 parts, 216k input triangles: unioned in chunks (fewer solids reach the final union),
    deterministically, and the mesh is the one-batch union's up to float rounding: the same
    triangles per part, the same volume, closed and manifold."""
    from rigc.compiler import compile_rig
    from rigc.frontend import load_rig
    from rigc.geometry import union
    from rigc.geometry.parts import build_part_instances
    from rigc.geometry.quality import signed_volume
    from rigc.geometry.skeleton import compute_skeleton

    rig = load_rig(_centipede(tmp_path, 16, 96, 64))
    skel = compute_skeleton(rig)
    part_bone = np.array([p.bone for p in rig.parts], dtype=np.int64)
    solids = build_part_instances(rig, skel).solids
    chunks = union._chunk_unions(solids, (part_bone, skel.parents))
    assert len(union._chunk_unions(solids, None)) == len(solids) == 80
    assert union.MIN_CHUNKS < len(chunks) <= min(len(solids) // union.CHUNK_PARTS, union.MAX_CHUNKS)
    with monkeypatch.context() as patch:  # a larger rig gets larger chunks, never more than MAX_CHUNKS
        patch.setattr(union, "MAX_CHUNKS", union.MIN_CHUNKS)
        assert len(union._chunk_unions(solids, (part_bone, skel.parents))) == union.MIN_CHUNKS
    chunked, again = compile_rig(rig), compile_rig(rig)
    for a, b in ((chunked.points, again.points), (chunked.faces, again.faces)):
        np.testing.assert_array_equal(a, b)
    monkeypatch.setattr(union, "MIN_CHUNKS", 10**9)  # one batch union of every part
    flat = compile_rig(rig)
    counts = [np.bincount(c.face_part, minlength=len(rig.parts)) for c in (chunked, flat)]
    np.testing.assert_array_equal(*counts)
    volumes = [signed_volume(c.points.astype(np.float64), c.faces) for c in (chunked, flat)]
    assert abs(volumes[0] - volumes[1]) <= 1e-7 * volumes[1]
    directed = np.stack([chunked.faces, np.roll(chunked.faces, -1, axis=1)], axis=-1).reshape(-1, 2)
    keys = directed[:, 0].astype(np.int64) * len(chunked.points) + directed[:, 1]
    reverse = directed[:, 1].astype(np.int64) * len(chunked.points) + directed[:, 0]
    assert len(np.unique(keys)) == len(keys)  # every directed edge once ...
    assert np.isin(reverse, keys).all()  # ... and its reverse too: closed and manifold


def test_packed_argsort_is_argsort_where_it_answers():
    """On distinct keys (full int64 keys below a bound, uint64 keys whose top bits differ) the
    packed value sort gives np.argsort's order; on keys with ties (or ties in the top bits it
    keeps) it declines, so the caller's argsort decides."""
    rng = np.random.default_rng(5)
    answered = declined = 0
    for trial in range(300):
        n = int(rng.integers(2, 5000))
        kind = trial % 4
        if kind == 0:  # random 64-bit keys: top bits almost surely distinct
            keys, bound = rng.integers(0, 2**63, n, dtype=np.uint64), None
        elif kind == 1:  # only the top 6 bits vary: ties in what is kept
            keys, bound = rng.integers(0, 50, n).astype(np.uint64) << np.uint64(58), None
        elif kind == 2:  # distinct int64 keys below a bound
            keys, bound = rng.permutation(np.unique(rng.integers(0, 2**30, n))), 2**30
        else:  # int64 keys with repeats
            keys, bound = rng.integers(0, n // 2 + 1, n), n // 2 + 1
        got = _packed_argsort(keys, bound)
        distinct = len(np.unique(keys)) == len(keys)
        if got is None:
            declined += 1
            assert kind == 1 or not distinct, trial
        else:
            answered += 1
            assert distinct and got.dtype == np.intp and np.array_equal(got, np.argsort(keys)), trial
    assert answered >= 140 and declined >= 70
    assert _packed_argsort(np.arange(10, dtype=np.int64), 2**62) is None  # no room for the index
