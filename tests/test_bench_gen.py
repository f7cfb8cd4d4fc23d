"""The benchmark's rig generator stays in step with rigc: its small rig validates and compiles."""

from __future__ import annotations

from pathlib import Path

import pytest
from support import bench_gen

from rigc.compiler import compile_rig
from rigc.frontend import load_rig
from rigc.geometry.parts import build_part_solids
from rigc.geometry.skeleton import compute_skeleton

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def gen():
    return bench_gen()


def test_small_rig_validates_and_compiles(gen, tmp_path):
    path, facts = gen.write_size("10k", tmp_path)
    rig = load_rig(path)
    assert len(rig.joints) == len(rig.parts) == facts["parts"] == 20
    assert [p.name for p in rig.poses] == ["walk"]
    # the triangle count the generator aims at is what rigc actually builds
    solids = build_part_solids(rig, compute_skeleton(rig))
    n_in = sum(s.num_tri() for s in solids)
    assert n_in == facts["expected_triangles"]
    assert abs(n_in - facts["target_triangles"]) <= 0.1 * facts["target_triangles"]
    compiled = compile_rig(rig)
    assert compiled.warnings == ()  # no hidden or floating part: every part overlaps its parent
    assert 0 < len(compiled.faces) < n_in


def test_distinct_variant_has_no_repeated_shape(gen, tmp_path):
    path = gen.write_spec(gen.size_spec_distinct("10k"), tmp_path / "distinct.yaml")
    rig = load_rig(path)
    shapes = {(p.radius, p.segments, rig.joints[p.bone].tail) for p in rig.parts}
    assert len(shapes) == len(rig.parts)


def test_validation_spec_has_500_joints(gen, tmp_path):
    rig = load_rig(gen.write_validation_spec(tmp_path))
    assert len(rig.joints) == 500


def test_segments_hit_every_target(gen):
    for size, (n_seg, target) in gen.SIZES.items():
        spine, leg = gen.choose_segments(n_seg, target)
        got = gen.expected_triangles(n_seg, spine, leg)
        assert abs(got - target) <= 0.05 * target, (size, spine, leg, got)


def test_mesh_rig_reads_as_closed_mesh_parts_and_compiles_to_one_shell(gen, tmp_path):
    """bench's mesh-part rig, small: its PLY ellipsoids pass the front end's checks (closed,
    manifold, outward), have the triangle count the generator reports, and overlap in a chain."""
    data, facts = gen.mesh_rig(tmp_path, parts=3, triangles=6000)
    rig = load_rig(gen.write_spec(data, tmp_path / "mesh_rig.yaml"))
    assert [p.shape for p in rig.parts] == ["mesh"] * 3
    assert sum(len(p.mesh.faces) for p in rig.parts) == facts["triangles"]
    assert abs(facts["triangles"] - 6000) <= 0.1 * 6000
    compiled = compile_rig(rig)
    assert compiled.warnings == ()  # none hidden, none floating
    assert (compiled.part_face_start[1:] > compiled.part_face_start[:-1]).all()
