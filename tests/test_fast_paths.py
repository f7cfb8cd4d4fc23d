"""The speed work's fast paths give exactly what the plain ways give (issue 19): run -> part
matching, seam part pairs, default part names, YAML conversion at its limits, the shape cache."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from manifold3d import Manifold, OpType

from rigc.compiler import compile_rig
from rigc.diagnostics import SpecError
from rigc.frontend import load_rig
from rigc.frontend.context import SpecContext
from rigc.frontend.yaml_source import MAX_DEPTH, Positions, load_yaml
from rigc.geometry import parts as parts_module
from rigc.geometry import union as union_module
from rigc.geometry.binding import bind_rigid
from rigc.geometry.parts import build_part_instances
from rigc.geometry.shells import seam_part_pairs
from rigc.geometry.skeleton import compute_skeleton
from rigc.meshes.measure import unique_sorted

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _runs_to_parts_by_loop(mesh, shape_ids: np.ndarray, placements: np.ndarray) -> np.ndarray:
    """The plain way: each run's candidates and the first of the smallest transform errors."""
    run_ids = np.asarray(mesh.run_original_id, dtype=np.int64)
    run_xf = np.swapaxes(np.asarray(mesh.run_transform, dtype=np.float64).reshape(-1, 4, 3), 1, 2)
    if len(run_xf) == 0:
        run_xf = np.broadcast_to(np.eye(4)[:3], (len(run_ids), 3, 4))
    out = []
    for oid, xf in zip(run_ids, run_xf, strict=True):
        candidates = np.flatnonzero(shape_ids == oid)
        error = np.abs(placements[candidates, :3, :4] - xf).max(axis=(1, 2))
        out.append(candidates[int(np.argmin(error))])
    return np.array(out, dtype=np.int64)


@pytest.mark.parametrize("spec", ["biped.yaml", "quadruped.yaml", "snake.yaml"])
def test_runs_to_parts_matches_the_loop_in_any_block_size(spec, monkeypatch):
    rig = load_rig(EXAMPLES / spec)
    instances = build_part_instances(rig, compute_skeleton(rig))
    mesh = Manifold.batch_boolean(instances.solids, OpType.Add).to_mesh()
    expected = _runs_to_parts_by_loop(mesh, instances.shape_ids, instances.placements)
    for block in (1, 5, 1 << 16):  # one run per block, several, all at once
        monkeypatch.setattr(union_module, "PAIRS_AT_ONCE", block)
        got = union_module.runs_to_parts(mesh, instances.shape_ids, instances.placements)
        assert got.tolist() == expected.tolist()


def test_runs_to_parts_refuses_unknown_ids_and_stray_transforms():
    rig = load_rig(EXAMPLES / "biped.yaml")
    instances = build_part_instances(rig, compute_skeleton(rig))
    mesh = Manifold.batch_boolean(instances.solids, OpType.Add).to_mesh()
    with pytest.raises(RuntimeError, match="unknown original id"):
        union_module.runs_to_parts(mesh, instances.shape_ids + 10**6, instances.placements)
    moved = instances.placements.copy()
    moved[:, :3, 3] += 1.0
    with pytest.raises(RuntimeError, match="matches no part placement"):
        union_module.runs_to_parts(mesh, instances.shape_ids, moved)


def _seam_pairs_by_sets(faces: np.ndarray, face_part: np.ndarray) -> list[list[int]]:
    parts_of: dict[int, set[int]] = {}
    for face, part in zip(faces.tolist(), face_part.tolist(), strict=True):
        for v in face:
            parts_of.setdefault(v, set()).add(part)
    pairs = {pair for ps in parts_of.values() for pair in itertools.combinations(sorted(ps), 2)}
    return [list(p) for p in sorted(pairs)]


def test_seam_part_pairs_matches_sets_of_parts_per_vertex():
    rng = np.random.default_rng(7)
    for n_vertices, n_faces, n_parts in ((30, 40, 4), (200, 300, 9), (12, 60, 2), (50, 20, 1)):
        faces = rng.integers(0, n_vertices, (n_faces, 3))
        face_part = np.sort(rng.integers(0, n_parts, n_faces))
        got = seam_part_pairs(faces.astype(np.int32), face_part.astype(np.int32))
        assert got.dtype == np.int64 and got.shape[1] == 2
        assert got.tolist() == _seam_pairs_by_sets(faces, face_part)
    assert seam_part_pairs(np.zeros((0, 3), dtype=np.int32), np.zeros(0, dtype=np.int32)).shape == (0, 2)


def test_seam_part_pairs_of_a_compiled_rig():
    compiled = compile_rig(load_rig(EXAMPLES / "biped.yaml"))
    got = seam_part_pairs(compiled.faces, compiled.face_part)
    assert len(got) > 0
    assert got.tolist() == _seam_pairs_by_sets(compiled.faces, compiled.face_part)


def test_binding_seam_vertices_are_the_vertices_of_two_parts_and_give_the_same_pairs():
    """Binding.seam_vertex (found on the binding's way) is exactly the set of vertices with
    corners of two or more parts, so seam_part_pairs given it finds the very same pairs."""
    rng = np.random.default_rng(11)
    cases = []
    for n_vertices, n_faces, n_parts in ((30, 40, 4), (200, 300, 9), (12, 60, 2), (50, 20, 1)):
        used = np.unique(rng.integers(0, n_vertices, (n_faces, 3)), return_inverse=True)[1]
        cases.append((used.reshape(n_faces, 3), np.sort(rng.integers(0, n_parts, n_faces)), n_parts))
    compiled = compile_rig(load_rig(EXAMPLES / "biped.yaml"))
    cases.append((compiled.faces, compiled.face_part, len(compiled.rig.parts)))
    for faces, face_part, n_parts in cases:
        n_vertices = int(faces.max()) + 1
        part_bone = np.arange(n_parts) % 3
        rank = np.arange(3)
        binding = bind_rigid(faces.astype(np.int32), face_part, part_bone, rank, n_vertices)
        parts_of: dict[int, set[int]] = {}
        for face, part in zip(faces.tolist(), face_part.tolist(), strict=True):
            for v in face:
                parts_of.setdefault(v, set()).add(part)
        expected = np.zeros(n_vertices, dtype=bool)
        expected[[v for v, ps in parts_of.items() if len(ps) > 1]] = True
        assert np.array_equal(binding.seam_vertex, expected)
        got = seam_part_pairs(faces, face_part, binding.seam_vertex)
        assert got.dtype == np.int64
        assert got.tolist() == _seam_pairs_by_sets(faces, face_part)


def test_default_part_names_count_each_bone_in_spec_order():
    parts = [{"bone": "a"}, {"bone": "b"}, {"bone": "a", "name": "x"}, 3, {"bone": 5}, {"bone": "a"}, {}]
    ctx = SpecContext({"parts": parts}, Positions(), "s.yaml", Path("/s.yaml"), Path("/"))
    names = [ctx.entry_name("parts", i) for i in range(len(parts))]
    assert names == ["a_0", "b_0", "x", None, None, "a_2", None]
    parts.append({"bone": "b"})  # a longer list is counted afresh
    assert ctx.entry_name("parts", 7) == "b_1"


def _nested(depth: int) -> str:
    return "a: " + "[" * depth + "1, 2" + "]" * depth + "\n"


def test_yaml_nesting_limit_is_exact(tmp_path):
    ok, deep = tmp_path / "ok.yaml", tmp_path / "deep.yaml"
    ok.write_text(_nested(MAX_DEPTH - 1))  # the innermost scalars at depth MAX_DEPTH: allowed
    deep.write_text(_nested(MAX_DEPTH))  # one level more
    data, positions = load_yaml(ok, "ok.yaml")
    inner = data["a"]
    path: tuple = ("a",)
    for _ in range(MAX_DEPTH - 2):
        inner = inner[0]
        path = (*path, 0)
    assert inner == [1, 2]
    assert positions.value((*path, 1)) == (1, 3 + (MAX_DEPTH - 1) + 4)  # the '2'
    with pytest.raises(SpecError) as err:
        load_yaml(deep, "deep.yaml")
    got = [(d.line, d.column, d.code) for d in err.value.diagnostics]
    assert got == [(1, 3 + MAX_DEPTH + 1, "yaml-too-large")]  # at the first scalar too deep


def test_yaml_positions_keys_tags_and_duplicates(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text("top:\n  k: [1, x, 2.5]\n  1e3: v\n  q: 'on'\nflow: {a: 1, b: [true, ~]}\n")
    data, positions = load_yaml(spec, "s.yaml")
    assert data == {"top": {"k": [1, "x", 2.5], "1e3": "v", "q": "on"}, "flow": {"a": 1, "b": [True, None]}}
    assert positions.value(("top", "k", 2)) == (2, 13)
    assert positions.key(("top", "1e3")) == (3, 3)
    assert positions.value(("top", "1e3")) == (3, 8)
    assert positions.value(("flow", "b", 1)) == (5, 24)
    assert positions.key(("flow", "b")) == (5, 14)
    assert positions.value(("flow", "b")) == (5, 17)
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: 1\nb: !!int x\nc: {d: 1, d: 2}\n!!str e: !foo 3\n")
    with pytest.raises(SpecError) as err:
        load_yaml(bad, "bad.yaml")
    got = [(d.line, d.column, d.code) for d in err.value.diagnostics]
    assert got == [(2, 4, "yaml-tag"), (3, 11, "duplicate-key"), (4, 1, "yaml-tag"), (4, 10, "yaml-tag")]
    # the contract: no tags, standard ones included (`!!float "0.1"` once made a number of a string)
    tagged = tmp_path / "tagged.yaml"
    tagged.write_text('r: !!float "0.1"\nm: !!map {a: 1}\ns: !!seq [1]\nn: !!str 12\nplain: "0.1"\n')
    with pytest.raises(SpecError) as err:
        load_yaml(tagged, "tagged.yaml")
    assert [(d.line, d.column, d.message) for d in err.value.diagnostics] == [
        (row, col, f"tag '{tag}' is not allowed (a spec has no tags); write the plain value")
        for row, col, tag in [(1, 4, "!!float"), (2, 4, "!!map"), (3, 4, "!!seq"), (4, 4, "!!str")]
    ]


def test_shape_cache_gives_the_same_mesh_as_a_fresh_build(monkeypatch):
    rig = load_rig(EXAMPLES / "biped.yaml")
    monkeypatch.setattr(parts_module, "_SHAPES", type(parts_module._SHAPES)())
    first = compile_rig(rig)
    assert len(parts_module._SHAPES) > 0
    again = compile_rig(rig)  # every canonical solid from the cache
    for a, b in (
        (first.points, again.points),
        (first.faces, again.faces),
        (first.face_part, again.face_part),
    ):
        assert np.array_equal(a, b)
    monkeypatch.setattr(parts_module, "SHAPE_CACHE", 1)
    parts_module._SHAPES.clear()
    compile_rig(rig)
    assert len(parts_module._SHAPES) == 1  # the bound holds


def test_check_finite_flat_pass_defers_to_the_path_walk():
    from rigc.frontend.semantics import check_finite

    def codes(data) -> list[tuple[str, str]]:
        ctx = SpecContext(data, Positions(), "s.yaml", Path("/s.yaml"), Path("/"))
        check_finite(ctx, data, ())
        return [(d.code, d.message) for d in ctx.diags]

    assert codes({"a": [1.0, 2, "x", None, True, {"b": [0.5]}]}) == []
    assert codes({"a": [1.0, {"b": float("inf")}]}) == [("not-finite", "a[1].b: inf is not a finite number")]
    assert codes({"a": np.float64("nan")}) == [
        ("not-finite", "a: nan is not a finite number")
    ]  # a float subclass
    assert codes({"a": (1.0, 2.0), "b": 10**301})[0][0] == "not-finite"  # an odd type, then the huge int


@pytest.mark.parametrize("shape", [(0,), (1,), (2,), (7,), (5000,), (40, 3)])
@pytest.mark.parametrize("dtype", [np.int32, np.int64, np.uint32])
def test_unique_sorted_is_np_unique(shape, dtype):
    rng = np.random.default_rng(sum(shape))
    values = rng.integers(0, max(2, shape[0] // 3), shape).astype(dtype)  # many repeats
    expected = np.unique(values)
    got = unique_sorted(values)
    assert got.dtype == expected.dtype and np.array_equal(got, expected)


@pytest.mark.parametrize(
    "spec",
    [
        *sorted(EXAMPLES.glob("*.yaml")),
        *sorted((Path(__file__).parent / "specs" / "rigs").glob("*.yaml")),
        Path(__file__).parent / "specs" / "smooth" / "palm_corner_finger.yaml",
    ],
    ids=lambda p: p.stem,
)
def test_gltf_writers_give_pygltflib_s_bytes(spec):
    """rigc's glTF JSON (`gltf_dict`'s fast walk, in the .gltf text and inside the .glb) against
    pygltflib's own `gltf_to_json` and `save_to_bytes` of the same objects, byte for byte."""
    import base64
    import dataclasses

    from pygltflib import GLTF2

    from rigc.backends.gltf import build_gltf

    compiled = compile_rig(load_rig(spec))

    def both():  # rigc's GLTF2 and a plain one of the same objects (packing replaces some)
        fast, data = build_gltf(compiled)
        return fast, GLTF2(**{f.name: getattr(fast, f.name) for f in dataclasses.fields(GLTF2)}), data

    fast, plain, data = both()
    assert type(fast) is not GLTF2
    for gltf in (fast, plain):
        gltf.set_binary_blob(data)
    assert b"".join(fast.save_to_bytes()) == b"".join(plain.save_to_bytes())
    fast, plain, data = both()
    fast.buffers[0].uri = "data:application/octet-stream;base64," + base64.b64encode(data).decode("ascii")
    assert fast.gltf_to_json() == plain.gltf_to_json()
