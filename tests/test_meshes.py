"""The mesh readers and solid checks of mesh parts (rigc.meshes), on real files.

The synthetic files in tests/meshes/ come from tests/meshes/make_meshes.py, which also writes
manifest.json (expected volume / triangle count / error words per file); files named tp_* are
third-party files copied from trimesh's models/ folder (see tests/meshes/README.md).
"""

from __future__ import annotations

import importlib.util
import io
import json
import os
import random
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from rigc.meshes import base, formats, weld
from rigc.meshes.base import MAX_FILE_BYTES, MAX_TRIANGLES, MeshFileError, RawMesh
from rigc.meshes.formats import FORMAT_NOTES, SUPPORTED, read_mesh, read_mesh_bytes
from rigc.meshes.solid import solid_mesh

ROOT = Path(__file__).resolve().parents[1]

MESHES = ROOT / "tests" / "meshes"
MANIFEST = json.loads((MESHES / "manifest.json").read_text())
GOOD = sorted(n for n, e in MANIFEST.items() if e["ok"])
BAD = sorted(n for n, e in MANIFEST.items() if not e["ok"])


def _make_meshes():
    spec = importlib.util.spec_from_file_location("make_meshes", MESHES / "make_meshes.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


MM = _make_meshes()

# a message must speak the user's language: no exception class or module names, no tracebacks
_PYTHONIC = re.compile(
    r"Traceback|\b[A-Z][A-Za-z]*(Error|Exception|Warning)\b|\bnumpy\b|\bnp\.|\brigc\.\w|\.py\b|errno|"
    r"\bNone\b|object at 0x|\bdtype\b|\bint64\b|\bfloat64\b"
)


def assert_user_message(msg: str) -> None:
    assert msg and msg == msg.strip()
    own = re.sub(r"'[^']*'", "''", msg)  # text quoted from the file is the file's business
    assert not _PYTHONIC.search(own), msg
    assert "\n" not in msg, msg


def manifold_volume(v: np.ndarray, f: np.ndarray):
    from manifold3d import Manifold, Mesh64

    m = Manifold(
        Mesh64(
            vert_properties=np.ascontiguousarray(v, np.float64), tri_verts=np.ascontiguousarray(f, np.uint64)
        )
    )
    return m


# ---------------------------------------------------------------------------------- manifest


@pytest.mark.parametrize("name", GOOD)
def test_good_file_reads_and_matches_manifold3d(name):
    e = MANIFEST[name]
    raw = read_mesh(MESHES / name)
    assert raw.vertices.dtype == np.float64 and raw.vertices.shape[1] == 3
    assert raw.faces.dtype == np.int64 and raw.faces.shape[1] == 3
    solid = solid_mesh(raw, e["weld"])
    assert len(solid.faces) == e["triangles"]
    assert solid.flipped == e["flipped"]
    assert solid.changes == tuple(e.get("changes", ())), "the hygiene's warnings, word for word"
    if e["volume"] is not None:
        assert solid.volume == pytest.approx(e["volume"], rel=1e-6)
    else:
        assert solid.volume == pytest.approx(e["approx_volume"], rel=1e-4)
    m = manifold_volume(solid.vertices, solid.faces)
    assert m.status().name == "NoError"
    assert m.num_tri() == len(solid.faces), "manifold3d dropped triangles"
    assert m.volume() == pytest.approx(solid.volume, rel=1e-6)
    assert solid.faces.min() >= 0 and solid.faces.max() == len(solid.vertices) - 1


@pytest.mark.parametrize("name", BAD)
def test_bad_file_is_refused_with_its_reason(name):
    e = MANIFEST[name]
    with pytest.raises(MeshFileError) as info:
        raw = read_mesh(MESHES / name)
        assert e["stage"] == "solid", f"{name} should fail while reading"
        solid_mesh(raw, e["weld"])
    msg = str(info.value)
    for word in e["error"]:
        assert word in msg, (word, msg)
    assert_user_message(msg)
    if e["stage"] == "solid":  # it must have been readable
        read_mesh(MESHES / name)


def test_every_generated_file_is_in_the_manifest():
    on_disk = {p.name for p in MESHES.iterdir() if p.is_file()}
    listed = set(MANIFEST)
    extra = on_disk - listed - {"make_meshes.py", "manifest.json", "README.md", "LICENSE-trimesh.md"}
    assert all(n.startswith("tp_") for n in extra), extra
    assert listed <= on_disk


def test_generator_is_deterministic(tmp_path):
    """Re-running make_meshes.py elsewhere gives byte-identical files."""
    import shutil

    shutil.copy(MESHES / "make_meshes.py", tmp_path / "make_meshes.py")
    subprocess.run([sys.executable, str(tmp_path / "make_meshes.py")], check=True, cwd=tmp_path)
    for name in MANIFEST:
        assert (tmp_path / name).read_bytes() == (MESHES / name).read_bytes(), name


def test_each_format_has_a_closed_solid_and_refusals():
    by_ext = {}
    for name, e in MANIFEST.items():
        by_ext.setdefault(Path(name).suffix.lower(), []).append(e)
    for ext in SUPPORTED:
        kinds = by_ext[ext]
        assert any(k["ok"] for k in kinds), ext
        assert any(not k["ok"] for k in kinds), ext


# ---------------------------------------------------------------------------------- third-party

THIRD_PARTY = {
    # name: (triangles, volume or None for an error, words of the expected error)
    "tp_BoxInterleaved.glb": (12, 1.0, ()),
    "tp_nested.glb": (36, 0.8987790543021932, ()),
    "tp_cube.glb": (12, 7.9999999205274825, ()),  # JSON chunk not padded to 4 bytes; float32 coordinates
    "tp_rgb_cube_with_primitives.gltf": (12, 8.0, ()),
    "tp_cube.OBJ": (12, 1.0, ()),
    "tp_negative_indices.obj": (12, 8.0, ()),
    "tp_textured_tetrahedron.obj": (4, 0.4965687757125001, ()),  # names a .mtl with a texture
    "tp_cube_blender_uv.ply": (12, 1.0, ()),
    "tp_fuze.ply": (1000, 0.0006066887624291841, ()),
    "tp_fuze_ascii.ply": (1000, 0.0006066887647235469, ()),  # undeclared values after each face
    "tp_comments.off": (12, 12.31680822508527, ()),
    "tp_whitespace.off": (12, 12.31680822508527, ()),  # "OFF8 6 12" on an indented line
    "tp_unit_sphere.STL": (1280, 4.152740749007245, ()),
    "tp_two_objects_mixed_case_names.stl": (24, 2.0, ()),
    "tp_simple_pole.glb": (580, 48.6755358150717, ()),  # 11 outward shells, 4 inside others: none turned
    "tp_rabbit.obj": (1252, 6.648506089242197, ()),  # 9 outward shells, 3 inside others
    "tp_featuretype.STL": (3476, 11.627733431196729, ()),  # cracks 1e-16 wide: merged as float noise
    "tp_multibody.stl": (32, None, ("is not consistently wound", "12 edges")),
    "tp_Mesh_PrimitiveMode_04.gltf": (0, None, ("separate file", "'Mesh_PrimitiveMode_04.bin'")),
}


@pytest.mark.parametrize("name", sorted(THIRD_PARTY))
def test_third_party_file(name):
    tris, vol, words = THIRD_PARTY[name]
    assert (MESHES / name).stat().st_size < 200_000
    if vol is None:
        with pytest.raises(MeshFileError) as info:
            solid_mesh(read_mesh(MESHES / name))
        for w in words:
            assert w in str(info.value)
        assert_user_message(str(info.value))
        return
    raw = read_mesh(MESHES / name)
    solid = solid_mesh(raw)
    assert len(solid.faces) == tris
    assert solid.volume == pytest.approx(vol, rel=1e-9)
    m = manifold_volume(solid.vertices, solid.faces)
    assert m.num_tri() == tris
    assert m.volume() == pytest.approx(solid.volume, rel=1e-6)


def test_float_noise_closes_the_real_cracked_file_with_a_warning():
    """trimesh loads tp_featuretype.STL as closed; its cracks are 1e-16 wide: the noise merge
    closes them (its .ply twin in trimesh encloses 11.6277) and says so."""
    solid = solid_mesh(read_mesh(MESHES / "tp_featuretype.STL"))
    assert solid.volume == pytest.approx(11.6277, rel=1e-4)
    assert solid.changes == (
        "merged 288 vertices closer than 5.76e-09 (float noise: 1e-9 of the mesh's size) to another",
    )


# ---------------------------------------------------------------------------------- OBJ


def _cube_obj(**kw) -> bytes:
    v, q = MM.cube()
    return MM.obj_text(v, q, **kw).encode()


def test_obj_variants_give_identical_geometry():
    ref = read_mesh(MESHES / "cube_quads_vt_vn.obj")
    for name in [
        "cube_negative_indices.obj",
        "cube_v_vn.obj",
        "cube_mixed_corner_forms.obj",
        "cube_crlf_bom_no_final_newline.obj",
        "cube_line_continuation.obj",
        "cube_indented_inline_comments.obj",
        "cube_vertex_colours.obj",
        "cube_vertex_w.obj",
        "cube_tabs_and_blank_lines.obj",
    ]:
        a = solid_mesh(read_mesh(MESHES / name))
        b = solid_mesh(ref)
        assert np.array_equal(np.sort(a.vertices, axis=0), np.sort(b.vertices, axis=0)), name
        assert a.volume == b.volume == 8.0, name


def test_obj_negative_indices_resolve_against_vertices_so_far():
    data = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 0 0 1\nf -4 -2 -1\nf 1 2 -1\n"
    raw = read_mesh_bytes(data, ".obj")
    assert raw.faces.tolist() == [[0, 1, 2], [0, 2, 3], [0, 1, 3]]


def test_obj_forward_reference_is_allowed():
    raw = read_mesh_bytes(b"f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", ".obj")
    assert raw.faces.tolist() == [[0, 1, 2]]


def test_obj_line_numbers_count_continuations_and_crlf():
    data = b"v 0 0 0\r\nv 1 \\\r\n0 0\r\nv 0 1 0\r\n\r\nf 1 2 4\r\n"
    with pytest.raises(
        MeshFileError, match=r"^line 6: face index 4 refers to vertex 4, but the file has 3 vertices$"
    ):
        read_mesh_bytes(data, ".obj")


def test_obj_numbers_numpy_would_misread_are_reported():
    base = b"v 0 0 0\nv 1 0 0\nv 0 1 0\n"
    for face, bad in [
        (b"f 1 2 -\n", "'-'"),
        (b"f 1 - 2 3\n", "'-'"),
        (b"f 1 2 3.5\n", "'3.5'"),
        (b"f 1 2 +\n", "'+'"),
        (b"f 1 2 1e3\n", "'1e3'"),
        (b"f 1/ 2 3x\n", "'3x'"),
    ]:
        with pytest.raises(MeshFileError) as info:
            read_mesh_bytes(base + face, ".obj")
        assert info.value.message.startswith("line 4: ") and bad in str(info.value), (face, str(info.value))
    for vline, bad in [
        (b"v 1 2 -\n", "'-'"),
        (b"v 1 2 3abc\n", "'3abc'"),
        (b"v 1_0 2 3\n", "'1_0'"),
        (b"v 0x10 2 3\n", "'0x10'"),
    ]:
        with pytest.raises(MeshFileError, match=re.escape(bad)):
            read_mesh_bytes(vline + b"f 1 1 1\n", ".obj")


def test_obj_corner_without_vertex_index():
    with pytest.raises(MeshFileError, match=r"line 4: face corner '/2' has no vertex index"):
        read_mesh_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 /2\n", ".obj")


def test_obj_mtl_and_textures_are_never_opened(tmp_path):
    """In a fresh interpreter with an audit hook: reading opens exactly one file, and neither
    Pillow, charset_normalizer nor trimesh is imported."""
    (tmp_path / "part.mtl").write_text("newmtl m\nmap_Kd texture.png\n")
    (tmp_path / "texture.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    (tmp_path / "part.obj").write_bytes(b"mtllib part.mtl\nusemtl m\n" + _cube_obj())
    gltf = tmp_path / "scene.gltf"
    gltf.write_bytes((MESHES / "scene_nested_instanced_data_uri.gltf").read_bytes())
    script = textwrap.dedent(
        f"""
        import sys
        from rigc.meshes.formats import read_mesh
        from rigc.meshes.solid import solid_mesh
        opened = []
        def hook(event, args):
            if event == "open" and isinstance(args[0], str) and args[0].startswith({str(tmp_path)!r}):
                opened.append(args[0])
        sys.addaudithook(hook)
        for name in ("part.obj", "scene.gltf"):
            solid_mesh(read_mesh({str(tmp_path)!r} + "/" + name))
        print(sorted(opened))
        print([m for m in ("PIL", "charset_normalizer", "trimesh", "scipy") if m in sys.modules])
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    ).stdout.split("\n")
    assert out[0] == repr(sorted([str(tmp_path / "part.obj"), str(tmp_path / "scene.gltf")]))
    assert out[1] == "[]"


def test_obj_concave_ngon_is_ear_clipped_and_convex_ones_fanned():
    # an E-shaped (comb) prism: the caps are 12-gons that are not star-shaped from corner 0
    e2 = np.array(
        [[0, 0], [3, 0], [3, 1], [1, 1], [1, 2], [3, 2], [3, 3], [1, 3], [1, 4], [3, 4], [3, 5], [0, 5]],
        float,
    )
    n = len(e2)
    v = np.concatenate([np.c_[e2, np.zeros(n)], np.c_[e2, np.ones(n)]])
    polys = [list(range(n - 1, -1, -1)), list(range(n, 2 * n))]
    polys += [[k, (k + 1) % n, (k + 1) % n + n, k + n] for k in range(n)]
    area = 0.5 * abs(np.dot(e2[:, 0], np.roll(e2[:, 1], -1)) - np.dot(e2[:, 1], np.roll(e2[:, 0], -1)))
    raw = read_mesh_bytes(MM.obj_text(v, polys).encode(), ".obj")
    assert any("ear-clipped" in note for note in raw.notes)
    solid = solid_mesh(raw)
    assert solid.volume == pytest.approx(area)  # 11
    assert manifold_volume(solid.vertices, solid.faces).volume() == pytest.approx(area)


def test_concave_quad_takes_its_other_diagonal():
    # arrowhead caps: reflex corner at index 3, so the fan (0,1,2)+(0,2,3) would fold
    a2 = np.array([[0, 0], [2, 1], [0, 2], [1, 1]], float)
    v = np.concatenate([np.c_[a2, np.zeros(4)], np.c_[a2, np.ones(4)]])
    polys = [[3, 2, 1, 0], [4, 5, 6, 7]] + [[k, (k + 1) % 4, (k + 1) % 4 + 4, k + 4] for k in range(4)]
    raw = read_mesh_bytes(MM.obj_text(v, polys).encode(), ".obj")
    solid = solid_mesh(raw)
    assert solid.volume == pytest.approx(1.0)
    # every cap triangle has the cap's orientation (no folded triangle)
    caps = raw.faces[:4]
    n = np.cross(
        raw.vertices[caps[:, 1]] - raw.vertices[caps[:, 0]],
        raw.vertices[caps[:, 2]] - raw.vertices[caps[:, 0]],
    )
    assert (n[:2, 2] < 0).all() and (n[2:, 2] > 0).all()


def test_triangulate_random_star_polygons_cover_their_area():
    rng = np.random.default_rng(3)
    for k in range(5, 30):
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
        rad = rng.uniform(0.3, 1.0, k)
        pts = np.c_[rad * np.cos(ang), rad * np.sin(ang), np.zeros(k)]
        start = int(rng.integers(k))
        order = np.roll(np.arange(k), -start)
        tris, _ = base.triangulate(pts, order, np.array([k]))
        n = np.cross(pts[tris[:, 1]] - pts[tris[:, 0]], pts[tris[:, 2]] - pts[tris[:, 0]])[:, 2]
        area = 0.5 * abs(
            np.dot(pts[:, 0], np.roll(pts[:, 1], -1)) - np.dot(pts[:, 1], np.roll(pts[:, 0], -1))
        )
        assert (n >= -1e-12).all(), k  # no folded triangle
        assert 0.5 * n.sum() == pytest.approx(area), k


# ---------------------------------------------------------------------------------- STL / PLY / OFF


def test_stl_binary_with_solid_header_is_binary_and_equals_plain_binary():
    a = read_mesh(MESHES / "icosphere_binary_solid_header.stl")
    b = read_mesh(MESHES / "icosphere_binary.stl")
    assert (MESHES / "icosphere_binary_solid_header.stl").read_bytes()[:5] == b"solid"
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)


def test_stl_ascii_and_binary_agree():
    a = solid_mesh(read_mesh(MESHES / "icosphere_ascii.stl"))
    b = solid_mesh(read_mesh(MESHES / "icosphere_binary.stl"))
    assert len(a.vertices) == len(b.vertices) == 162
    assert a.volume == pytest.approx(b.volume, rel=1e-6)


def test_ascii_stl_padded_with_nul_bytes_is_read_with_a_note_and_a_nul_inside_is_named():
    text = (MESHES / "icosphere_ascii.stl").read_bytes()
    plain = read_mesh_bytes(text, ".stl")
    padded = read_mesh_bytes(text + bytes(4), ".stl")  # once "not an STL file; it looks like ASCII STL"
    assert np.array_equal(padded.vertices, plain.vertices) and np.array_equal(padded.faces, plain.faces)
    assert padded.notes == (*plain.notes, "the file ends in 4 NUL bytes after its text (ignored)")
    with pytest.raises(
        MeshFileError,
        match=r"starts like an ASCII STL \('solid'\) but holds binary data \(a NUL byte at byte 40\)",
    ):
        read_mesh_bytes(text[:40] + bytes(1) + text[40:], ".stl")


def test_ply_three_encodings_agree():
    ref = read_mesh(MESHES / "torus_ascii.ply")
    for name in [
        "torus_binary_le.ply",
        "torus_binary_be.ply",
        "torus_mixed_tris_quads_binary.ply",
        "torus_mixed_tris_quads_binary_plain.ply",
        "torus_mixed_uchar_plain.ply",
    ]:
        raw = read_mesh(MESHES / name)
        assert np.allclose(raw.vertices, ref.vertices, atol=1e-7), name
        assert solid_mesh(raw).volume == pytest.approx(solid_mesh(ref).volume, rel=1e-6), name


def test_ply_mixed_list_lengths_long_runs_and_short_runs():
    """The record scanner: long runs (vectorized), alternating tris/quads (stepped)."""
    v, q = MM.torus(nu=40, nv=30)
    polys = []
    for n, quad in enumerate(q.tolist()):
        if n < 300 or n % 2:  # a long run of quads, then alternating tris and quads
            polys.append(quad)
        else:
            polys += [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]]
    for fmt in ("binary_little_endian", "binary_big_endian"):
        for ctype in ("uchar", "ushort", "int"):
            data = MM.ply_bytes(v, polys, fmt, vtype="double", ctype=ctype, extra=False)
            raw = read_mesh_bytes(data, ".ply")
            assert len(raw.faces) == 2 * len(q)
            assert solid_mesh(raw).volume == pytest.approx(MM.volume(v, MM.quads_to_tris(q)), rel=1e-9)


def test_ply_truncated_in_mixed_records():
    v, q = MM.torus(nu=10, nv=8)
    polys = [quad if n % 2 else quad[:3] for n, quad in enumerate(q.tolist())]
    data = MM.ply_bytes(v, polys, "binary_little_endian", extra=False)
    with pytest.raises(MeshFileError, match=r"^binary PLY is truncated: header says 80 faces, file holds"):
        read_mesh_bytes(data[:-7], ".ply")


def _box_ply(
    faces: str, count_type: str = "uchar", index_type: str = "int", records: bytes | None = None
) -> bytes:
    """A binary PLY of the unit box's 8 corners and 6 quads, with a given face count line."""
    import struct

    corners = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    head = (
        "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
        f"property float z\nelement face {faces}\nproperty list {count_type} {index_type} vertex_indices\nend_header\n"
    )
    c, i = {"uchar": "B", "uint64": "Q"}[count_type], {"int": "i", "uint64": "Q"}[index_type]
    body = records if records is not None else b"".join(struct.pack(f"<{c}4{i}", 4, *q) for q in quads)
    return head.encode() + b"".join(struct.pack("<3f", *v) for v in corners) + body


def test_ply_record_counts_past_the_file_are_refused_before_anything_is_sized_by_them():
    import struct

    assert read_mesh_bytes(_box_ply("6"), ".ply").faces.shape == (12, 3)
    with pytest.raises(MeshFileError, match=r"header says 4,000,000,000 faces, file holds at most \d+$"):
        read_mesh_bytes(_box_ply("4000000000"), ".ply")  # once: 30 GB of arrays, then MemoryError
    huge = b"".join(struct.pack("<Q4i", 2**63 + 4 if k == 2 else 4, 0, 1, 2, 3) for k in range(6))
    with pytest.raises(MeshFileError, match=r"face 2 has a list of 9,223,372,036,854,775,812 values"):
        read_mesh_bytes(_box_ply("6", count_type="uint64", records=huge), ".ply")  # once: OverflowError
    far = b"".join(struct.pack("<B4Q", 4, 0, 1, 2, 2**63 + 5 if k == 3 else 3) for k in range(6))
    with pytest.raises(MeshFileError, match=r"face 3 uses vertex index 9,223,372,036,854,775,813, but"):
        read_mesh_bytes(_box_ply("6", index_type="uint64", records=far), ".ply")  # once: a negative index


def test_off_extra_line_is_refused():
    data = (MESHES / "cube_comments.off").read_bytes() + b"4 0 1 2 3\n"
    with pytest.raises(MeshFileError, match="more lines than the header"):
        read_mesh_bytes(data, ".off")


def test_off_bad_vertex_indices_are_named_as_written():
    box = "OFF\n8 6 0\n" + "".join(f"{x} {y} {z}\n" for x in (0, 1) for y in (0, 1) for z in (0, 1))
    quads = "4 0 1 3 2\n4 4 6 7 5\n4 0 4 5 1\n4 2 3 7 6\n4 0 2 6 4\n4 1 5 7 3\n"
    assert len(read_mesh_bytes((box + quads).encode(), ".off").faces) == 12
    with pytest.raises(MeshFileError, match=r"vertex index 1.0000001 is not a whole number$"):
        read_mesh_bytes((box + quads.replace("4 0 1 3 2", "4 0 1.0000001 3 2")).encode(), ".off")
    with pytest.raises(MeshFileError, match=r"vertex index 9 is not valid: the file has 8 vertices"):
        read_mesh_bytes((box + quads.replace("4 0 1 3 2", "4 0 9 3 2")).encode(), ".off")


# ---------------------------------------------------------------------------------- glTF


def _scene_expectation():
    iv, it = MM.icosphere(2)
    iv32 = iv.astype(np.float32).astype(np.float64)
    q45 = (0.0, float(np.sin(np.pi / 8)), 0.0, float(np.cos(np.pi / 8)))
    grand = (
        MM.trs_matrix(t=(0, 0, 3), q=q45)
        @ MM.trs_matrix(s=(0.5,) * 3, t=(0, 1, 0))
        @ MM.trs_matrix(t=(1, 0, 0))
    )
    mirror = MM.trs_matrix(t=(0, 0, 3), q=q45) @ MM.trs_matrix(t=(-4, 0, 0), s=(-1, 1, 1))
    return iv32, it, grand, mirror


@pytest.mark.parametrize("name", ["scene_nested_instanced.glb", "scene_nested_instanced_data_uri.gltf"])
def test_gltf_nested_transforms_instancing_and_mirror(name):
    raw = read_mesh(MESHES / name)
    iv32, it, grand, mirror = _scene_expectation()
    n = len(iv32)
    got_grand = raw.vertices[:n]
    got_mirror = raw.vertices[n : 2 * n]
    assert np.allclose(got_grand, iv32 @ grand[:3, :3].T + grand[:3, 3], atol=1e-12)
    assert np.allclose(got_mirror, iv32 @ mirror[:3, :3].T + mirror[:3, 3], atol=1e-12)
    # the mirrored instance keeps an outward winding: its own signed volume is positive
    f = raw.faces[len(it) : 2 * len(it)]
    assert MM.volume(raw.vertices, f) > 0
    assert MM.volume(raw.vertices, raw.faces[: len(it)]) > 0
    # the node in the other scene (x = 100) is not read; the box is scaled by (1, 2, 3) at x = 10
    assert raw.vertices[:, 0].max() < 50
    box = raw.vertices[(raw.vertices[:, 0] > 8)]
    assert np.allclose(box.min(axis=0), [9, -2, -3]) and np.allclose(box.max(axis=0), [11, 2, 3])
    solid = solid_mesh(raw)
    assert not solid.flipped


def test_gltf_data_uri_equals_glb():
    a = read_mesh(MESHES / "scene_nested_instanced.glb")
    b = read_mesh(MESHES / "scene_nested_instanced_data_uri.gltf")
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)


def test_gltf_skinned_mesh_is_read_at_rest():
    raw = read_mesh(MESHES / "skinned_cube.glb")
    assert np.allclose(raw.vertices.mean(axis=0), [0, 5, 0])


def _mini_gltf(prim_extra=None, doc_extra=None, mode=4, indices=True):
    v, q = MM.cube()
    t = MM.quads_to_tris(q)
    g = MM.GltfBuilder()
    pos = g.accessor(v.astype(np.float32), 5126, "VEC3")
    prim = {"attributes": {"POSITION": pos}, "mode": mode}
    if indices:
        prim["indices"] = g.accessor(t.astype(np.uint32).ravel(), 5125, "SCALAR")
    prim.update(prim_extra or {})
    g.mesh([prim])
    g.doc["nodes"] = [{"mesh": 0}]
    g.doc["scenes"] = [{"nodes": [0]}]
    g.doc.update(doc_extra or {})
    return g


def test_gltf_triangle_fan_and_no_scenes():
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    g = MM.GltfBuilder()
    pos = g.accessor(v, 5126, "VEC3")
    g.mesh([{"attributes": {"POSITION": pos}, "mode": 6}])
    g.doc["nodes"] = [{"mesh": 0, "translation": [0, 0, 2]}]
    del g.doc["scenes"], g.doc["scene"]
    raw = read_mesh_bytes(g.glb(), ".glb")
    assert raw.faces.tolist() == [[1, 2, 0], [2, 3, 0]]
    assert np.allclose(raw.vertices[:, 2], 2)


def test_gltf_gpu_instancing_and_quantized_positions():
    v, q = MM.cube()
    t = MM.quads_to_tris(q)
    g = MM.GltfBuilder()
    pos = g.accessor((v * 100).astype(np.int16), 5122, "VEC3")  # KHR_mesh_quantization style
    idx = g.accessor(t.astype(np.uint16).ravel(), 5123, "SCALAR")
    g.mesh([{"attributes": {"POSITION": pos}, "indices": idx}])
    tr = g.accessor(np.array([[0, 0, 0], [500, 0, 0], [0, 500, 0]], np.float32), 5126, "VEC3")
    g.doc["nodes"] = [
        {
            "mesh": 0,
            "scale": [0.01, 0.01, 0.01],
            "extensions": {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": tr}}},
        }
    ]
    g.doc["scenes"] = [{"nodes": [0]}]
    g.doc["extensionsRequired"] = ["KHR_mesh_quantization", "EXT_mesh_gpu_instancing"]
    solid = solid_mesh(read_mesh_bytes(g.glb(), ".glb"))
    assert solid.volume == pytest.approx(24.0)
    assert np.allclose(solid.vertices.max(axis=0), [6, 6, 1])


def test_gltf_refusals():
    cases = [
        (
            _mini_gltf(doc_extra={"extensionsRequired": ["KHR_future_geometry"]}),
            "requires the glTF extension KHR_future_geometry",
        ),
        (_mini_gltf(mode=1), "points or lines only, no faces"),
        (_mini_gltf(prim_extra={"indices": 99}), "refers to accessor 99, but the file has 2 accessors"),
    ]
    g = _mini_gltf()
    g.doc["accessors"][1]["count"] = 10_000
    cases.append((g, "reads past the end of its buffer"))
    g = _mini_gltf()
    g.doc["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]
    cases.append((g, "has a cycle"))
    g = _mini_gltf()
    g.doc["nodes"][0]["rotation"] = [0, 0, 0, 0]
    cases.append((g, "quaternion is zero"))
    for builder, words in cases:
        with pytest.raises(MeshFileError, match=re.escape(words)):
            read_mesh_bytes(builder.glb(), ".glb")


def test_gltf_data_less_accessors_are_bounded_by_what_the_file_holds(monkeypatch):
    """An accessor without a bufferView is zeros (with its sparse values over them): a few
    hundred bytes once asked for 30M positions (47 s, 5 GB before a refusal) or 20M instance
    matrices (22 s, 7 GB). Now refused at once (and instances before their matrices are built);
    a small one (a placeholder morph target) is read."""
    g = _mini_gltf()
    g.doc["accessors"][0] = {"componentType": 5126, "count": 30_000_000, "type": "VEC3"}
    with pytest.raises(
        MeshFileError,
        match=r"accessor 0 \(mesh 0 primitive 0 POSITION\) has 30,000,000 elements but no bufferView",
    ):
        read_mesh_bytes(g.glb(), ".glb")
    g = _mini_gltf()
    g.doc["accessors"].append({"componentType": 5126, "count": 19_999_999, "type": "VEC3"})
    g.doc["nodes"][0]["extensions"] = {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 2}}}
    with pytest.raises(
        MeshFileError, match=r"instance TRANSLATION\) has 19,999,999 elements but no bufferView"
    ):
        read_mesh_bytes(g.glb(), ".glb")
    g = _mini_gltf()
    tr = g.accessor(np.arange(33, dtype=np.float32).reshape(11, 3), 5126, "VEC3")
    g.doc["nodes"][0]["extensions"] = {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": tr}}}
    monkeypatch.setattr(base, "MAX_VERTICES", 30)  # each instance adds at least 3 vertices
    with pytest.raises(
        MeshFileError, match=r"node 0 has 11 instances; rigc reads meshes of up to 30 vertices"
    ):
        read_mesh_bytes(g.glb(), ".glb")
    monkeypatch.undo()
    g = _mini_gltf()
    n = len(MM.cube()[0])
    g.doc["accessors"].append({"componentType": 5126, "count": n, "type": "VEC3"})  # all zero: no change
    g.doc["meshes"][0]["primitives"][0]["targets"] = [{"POSITION": 2}]
    g.doc["meshes"][0]["weights"] = [1.0]
    plain = read_mesh_bytes(_mini_gltf().glb(), ".glb")
    assert np.array_equal(read_mesh_bytes(g.glb(), ".glb").vertices, plain.vertices)


def test_gltf_external_image_is_fine_but_external_geometry_buffer_is_not():
    g = _mini_gltf()
    g.doc["images"] = [{"uri": "texture.png"}]
    read_mesh_bytes(g.gltf(), ".gltf")
    with pytest.raises(MeshFileError, match="embed the buffers"):
        read_mesh_bytes(g.gltf(uri="geometry.bin"), ".gltf")


# ---------------------------------------------------------------------------------- solid / weld


def _permuted(raw: RawMesh, seed: int) -> RawMesh:
    rng = np.random.default_rng(seed)
    perm = rng.permutation(len(raw.vertices))
    inv = np.empty_like(perm)
    inv[perm] = np.arange(len(perm))
    return RawMesh(raw.vertices[perm], inv[raw.faces][rng.permutation(len(raw.faces))])


@pytest.mark.parametrize("weld", [None, 1e-4])
def test_result_does_not_depend_on_vertex_or_face_order(weld):
    raw = read_mesh(MESHES / ("cube_cracked.obj" if weld else "icosphere_binary.stl"))
    ref = solid_mesh(raw, weld)
    key = np.lexsort(ref.vertices.T)
    for seed in range(4):
        other = solid_mesh(_permuted(raw, seed), weld)
        assert np.array_equal(other.vertices[np.lexsort(other.vertices.T)], ref.vertices[key])  # bit for bit
        assert other.volume == pytest.approx(ref.volume, rel=1e-12)


def test_close_pairs_finds_every_pair_closer_than_weld():
    rng = np.random.default_rng(11)
    for trial in range(20):
        n = int(rng.integers(2, 400))
        w = float(rng.choice([1e-3, 0.05, 0.2]))
        p = rng.uniform(-1, 1, (n, 3)) * rng.choice([1.0, 1e3])
        p[: n // 3] = p[rng.integers(0, n, n // 3)] + rng.normal(0, w / 2, (n // 3, 3))
        i, j = weld.close_pairs(p, w)
        got = {(min(a, b), max(a, b)) for a, b in zip(i.tolist(), j.tolist(), strict=True)}
        d = np.linalg.norm(p[:, None] - p[None], axis=2)
        want = {(a, b) for a, b in zip(*np.nonzero(np.triu(d < w, 1)), strict=True)}
        assert got == want, trial


def test_close_pairs_with_a_grid_too_large_for_63_bits():
    """Cells are then keyed by a linear hash; pairs must still all be found."""
    rng = np.random.default_rng(5)
    base = rng.uniform(-1e6, 1e6, (200, 3))
    p = np.concatenate([base, base + rng.normal(0, 1e-7, base.shape)])
    i, j = weld.close_pairs(p, 1e-6)
    got = {(min(a, b), max(a, b)) for a, b in zip(i.tolist(), j.tolist(), strict=True)}
    d = np.linalg.norm(p[:, None] - p[None], axis=2)
    want = {(a, b) for a, b in zip(*np.nonzero(np.triu(d < 1e-6, 1)), strict=True)}
    assert got == want and len(want) >= 150


def test_weld_is_single_linkage():
    """Points 0.6 weld apart in a chain all become one vertex: closer than weld is transitive."""
    p = np.c_[np.arange(10) * 0.6, np.zeros(10), np.zeros(10)]
    labels, pos, first, distinct = weld.merge_vertices(p, 1.0)
    assert len(pos) == 1 and (labels == 0).all() and distinct == 10
    assert np.allclose(pos[0], [2.7, 0, 0])


def test_components_matches_a_simple_reference():
    rng = np.random.default_rng(2)
    n = 500
    a = rng.integers(0, n, 400)
    b = rng.integers(0, n, 400)
    got = weld.components(n, a, b)
    ref = np.arange(n)
    changed = True
    while changed:
        m = np.minimum(ref[a], ref[b])
        new = ref.copy()
        np.minimum.at(new, a, m)
        np.minimum.at(new, b, m)
        changed = not np.array_equal(new, ref)
        ref = new
    assert np.array_equal(got, ref)


def test_cracked_cube_suggestion_works():
    raw = read_mesh(MESHES / "cube_cracked.obj")
    with pytest.raises(MeshFileError) as info:
        solid_mesh(raw)
    suggested = float(re.search(r"try `weld: ([0-9.e+-]+)`", str(info.value)).group(1))
    assert 2e-5 <= suggested <= 1e-4
    assert solid_mesh(raw, suggested).volume == pytest.approx(8, rel=1e-4)
    with pytest.raises(MeshFileError, match="try `weld:"):
        solid_mesh(raw, 1e-7)  # too small: still cracked, and told what would work


def test_a_weld_drops_the_faces_it_collapses_or_is_refused_when_too_large():
    """Merge by distance as DCCs do: a weld longer than some edges drops the faces that
    collapse and says how many; one longer than the whole mesh leaves nothing; a weld that would
    compare billions of pairs is refused up front."""
    raw = read_mesh(MESHES / "icosphere.obj")
    solid = solid_mesh(raw, 0.28)  # its edges are 0.276..0.325 long: the shortest collapse
    assert solid.changes == (
        "weld 0.28 merged 101 vertices into others and dropped 240 faces that collapsed",
    )
    assert len(solid.faces) == 80 and 0 < solid.volume < 0.3  # 320 faces, 3.9 before
    with pytest.raises(MeshFileError) as info:
        solid_mesh(raw, 5.0)
    assert (
        str(info.value) == "weld 5 collapsed every face of the mesh (it is 3.46 across); use a smaller weld"
    )
    pts = np.random.default_rng(1).uniform(0, 1, (30000, 3))
    with pytest.raises(MeshFileError, match="weld 10 is too large for this mesh"):
        weld.close_pairs(pts, 10.0)


@pytest.mark.parametrize("weld", [0, -1, float("nan"), float("inf"), True, "0.1"])
def test_weld_must_be_positive(weld):
    raw = read_mesh(MESHES / "icosphere.obj")
    with pytest.raises(MeshFileError, match="weld must be a positive number"):
        solid_mesh(raw, weld)


def test_solid_reports_one_boundary_edge_in_file_coordinates():
    raw = read_mesh(MESHES / "open_box.obj")
    with pytest.raises(MeshFileError) as info:
        solid_mesh(raw)
    m = re.search(r"from \(([^)]*)\) to \(([^)]*)\)", str(info.value))
    a = np.array([float(x) for x in m.group(1).split(",")])
    b = np.array([float(x) for x in m.group(2).split(",")])
    rows = [tuple(r) for r in raw.vertices.tolist()]
    assert tuple(a) in rows and tuple(b) in rows


def test_unused_vertices_are_ignored():
    data = _cube_obj() + b"v 50 50 50\n"
    solid = solid_mesh(read_mesh_bytes(data, ".obj"))
    assert len(solid.vertices) == 8 and solid.volume == 8


def test_negative_zero_merges_with_zero():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [-0.0, 0, 0]])
    f = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [4, 3, 2]])
    solid = solid_mesh(RawMesh(v, f))
    assert len(solid.vertices) == 4 and solid.volume == pytest.approx(1 / 6)


# ---------------------------------------------------------------------------------- files, limits


def test_file_level_errors(tmp_path):
    cases = {
        tmp_path / "missing.obj": "cannot be read: No such file or directory",
        tmp_path
        / "part.fbx": "'.fbx' files are not supported; rigc reads .obj, .stl, .ply, .off, .glb, .gltf, .dae: export the part as .glb or .obj",
        tmp_path / "part": "has no file extension",
    }
    (tmp_path / "folder.obj").mkdir()
    cases[tmp_path / "folder.obj"] = "is a folder, not a mesh file"
    os.mkfifo(tmp_path / "pipe.obj")
    cases[tmp_path / "pipe.obj"] = "is not a regular file"
    for path, words in cases.items():
        with pytest.raises(MeshFileError) as info:
            read_mesh(path)
        assert words in str(info.value)
        assert_user_message(str(info.value))


def test_extension_is_case_insensitive(tmp_path):
    p = tmp_path / "CUBE.ObJ"
    p.write_bytes(_cube_obj())
    assert len(read_mesh(p).faces) == 12


def test_limits(monkeypatch, tmp_path):
    p = tmp_path / "cube.stl"
    p.write_bytes((MESHES / "icosphere_binary.stl").read_bytes())
    monkeypatch.setattr(formats, "MAX_FILE_BYTES", 1000)
    with pytest.raises(MeshFileError, match=r"is 0\.0 MiB; rigc reads mesh files of up to 0 MiB"):
        read_mesh(p)
    monkeypatch.undo()
    monkeypatch.setattr(base, "MAX_TRIANGLES", 100)
    for name in [
        "icosphere_binary.stl",
        "icosphere.obj",
        "torus_binary_le.ply",
        "scene_nested_instanced.glb",
        "icosphere_counts_on_keyword_line.off",
        "icosphere_ascii.stl",
    ]:
        with pytest.raises(MeshFileError, match=r"triangles; rigc reads meshes of up to 100 triangles"):
            read_mesh(MESHES / name)


def test_the_documented_limits():
    assert MAX_FILE_BYTES == 256 * 2**20
    assert MAX_TRIANGLES == 20_000_000


def test_format_notes_cover_every_format():
    assert set(FORMAT_NOTES) == set(SUPPORTED)
    assert "Y-up" in FORMAT_NOTES[".glb"] and "metres" in FORMAT_NOTES[".glb"]
    assert "No units" in FORMAT_NOTES[".stl"]


# ---------------------------------------------------------------------------------- fuzz


def _mutations(data: bytes, rng: random.Random, n: int):
    yield b""
    for cut in sorted({1, 2, 10, 83, 84, 85, len(data) // 2, len(data) - 1}):
        if 0 < cut < len(data):
            yield data[:cut]
    for _ in range(n):
        b = bytearray(data)
        kind = rng.randrange(4)
        if kind == 0:
            for _ in range(rng.randint(1, 8)):
                b[rng.randrange(len(b))] = rng.randrange(256)
        elif kind == 1:
            pos = rng.randrange(len(b))
            b[pos:pos] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 16)))
        elif kind == 2:
            pos = rng.randrange(len(b))
            del b[pos : pos + rng.randint(1, 64)]
        else:  # text-level: swap in a random token
            tok = rng.choice(
                [
                    b"-",
                    b"0",
                    b"-1",
                    b"nan",
                    b"1e999",
                    b"/",
                    b"//",
                    b"#",
                    b"\\",
                    b"\r",
                    b"\x00",
                    b"99999999999999999999",
                    b"f",
                    b"v",
                    b"{",
                    b"}",
                    b'"',
                    b"[]",
                    b"-2147483648",
                ]
            )
            pos = rng.randrange(len(b))
            b[pos:pos] = tok
        yield bytes(b)


FUZZ_SOURCES = [
    "cube_quads_vt_vn.obj",
    "cube_negative_indices.obj",
    "icosphere_ascii.stl",
    "icosphere_binary.stl",
    "torus_ascii.ply",
    "torus_binary_le.ply",
    "torus_mixed_tris_quads_binary.ply",
    "cube_comments.off",
    "scene_nested_instanced.glb",
    "scene_nested_instanced_data_uri.gltf",
    "skinned_cube.glb",
    "cube_tristrips.ply",
    "tp_fuze.ply",
    "tp_nested.glb",
]


@pytest.mark.parametrize("name", FUZZ_SOURCES)
def test_fuzzed_files_fail_only_with_mesh_file_errors(name):
    data = (MESHES / name).read_bytes()
    rng = random.Random(name)
    ext = Path(name).suffix
    outcomes = {"ok": 0, "refused": 0}
    for mutated in _mutations(data, rng, 150):
        try:
            raw = read_mesh_bytes(mutated, ext)
            solid_mesh(raw)
            outcomes["ok"] += 1
        except MeshFileError as exc:
            assert_user_message(str(exc))
            outcomes["refused"] += 1
    assert outcomes["refused"] > 0


def test_json_fuzz_of_gltf_structure():
    """Wrong types in every place of a glTF document: only MeshFileError."""
    g = _mini_gltf()
    base = json.loads(g.gltf())
    rng = random.Random(7)
    junk = [None, -1, 0, 1.5, 10**12, "x", [], {}, [1, 2], {"a": 1}, True]

    def paths(obj, prefix=()):
        yield prefix
        if isinstance(obj, dict):
            for k, v in obj.items():
                yield from paths(v, prefix + (k,))
        elif isinstance(obj, list):
            for i, v in enumerate(obj):
                yield from paths(v, prefix + (i,))

    all_paths = [p for p in paths(base) if p]
    for path in all_paths:
        for value in rng.sample(junk, 4):
            doc = json.loads(json.dumps(base))
            obj = doc
            for k in path[:-1]:
                obj = obj[k]
            obj[path[-1]] = value
            try:
                solid_mesh(read_mesh_bytes(json.dumps(doc).encode(), ".gltf"))
            except MeshFileError as exc:
                assert_user_message(str(exc))


def test_exact_merge_falls_back_to_lexicographic_order_on_key_ties(monkeypatch):
    """Along (1, 0, 0) every position of a face shares its key with others: the exact path."""
    raw = read_mesh(MESHES / "icosphere_binary.stl")
    ref = solid_mesh(raw)
    monkeypatch.setattr(weld, "_KEY_DIRECTION", np.array([1.0, 0.0, 0.0]))
    other = solid_mesh(raw)
    assert np.array_equal(other.vertices, ref.vertices) and np.array_equal(other.faces, ref.faces)
    labels, rep = weld.unique_positions(raw.vertices)
    assert len(rep) == 162 and np.array_equal(raw.vertices[rep][labels], raw.vertices)


def _comb(teeth: int) -> np.ndarray:
    """A comb-shaped polygon (not star-shaped from any corner): 2 + 4 * teeth corners, z = 0."""
    xs = []
    for k in range(teeth):
        xs += [[2 * k, 1], [2 * k, 5], [2 * k + 1, 5], [2 * k + 1, 1]]
    poly = np.array([[0, 0], [2 * teeth, 0], *xs[::-1]], float)
    return np.c_[poly, np.zeros(len(poly))]


def test_large_concave_polygon_is_ear_clipped_exactly():
    p = _comb(200)
    tris, clipped = base.triangulate(p, np.arange(len(p)), np.array([len(p)]))
    assert clipped == 1 and len(tris) == len(p) - 2
    nz = np.cross(p[tris[:, 1]] - p[tris[:, 0]], p[tris[:, 2]] - p[tris[:, 0]])[:, 2]
    x, y = p[:, 0], p[:, 1]
    area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))  # shoelace
    assert (nz > 0).all() and 0.5 * nz.sum() == pytest.approx(area)


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("flip", [False, True])
def test_ear_clipping_works_facing_any_axis_and_way(axis, flip):
    # The comb normal to each axis, wound both ways, and turned a little off it: no triangle
    # faces against the polygon's own normal and together they cover its area once. (Facing +-Y, the
    # projection's axes were once in the wrong order, so reflex corners were clipped as ears.)
    flat = _comb(3)
    p = np.roll(flat, -1 - axis, axis=1)  # the comb's normal (its zero column) onto `axis`
    if flip:
        p = p[::-1]
    turn = np.deg2rad(7.0)
    c, s = np.cos(turn), np.sin(turn)
    p = p @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    normal = np.cross(p - p.mean(0), np.roll(p, -1, axis=0) - p.mean(0)).sum(0)
    tris, clipped = base.triangulate(p, np.arange(len(p)), np.array([len(p)]))
    assert clipped == 1 and len(tris) == len(p) - 2
    n = np.cross(p[tris[:, 1]] - p[tris[:, 0]], p[tris[:, 2]] - p[tris[:, 0]])
    facing = n @ (normal / np.linalg.norm(normal))
    assert (facing > -1e-9).all()  # none folded over (a straight corner may leave a sliver)
    assert 0.5 * np.abs(facing).sum() == pytest.approx(0.5 * np.linalg.norm(normal))


def test_prism_with_concave_caps_facing_y_reads_closed():
    teeth = _comb(4)[:, [0, 2, 1]]  # the comb in the x-z plane, caps facing -Y and +Y
    n = len(teeth)
    v = np.concatenate([teeth, teeth + [0.0, 0.2, 0.0]])
    polys = [list(range(n)), list(range(2 * n - 1, n - 1, -1))]
    polys += [[k, k + n, (k + 1) % n + n, (k + 1) % n] for k in range(n)]
    raw = read_mesh_bytes(MM.obj_text(v, polys).encode(), ".obj")
    solid = solid_mesh(raw)
    x, z = teeth[:, 0], teeth[:, 2]
    area = 0.5 * abs(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))
    assert solid.volume == pytest.approx(0.2 * area)
    assert manifold_volume(solid.vertices, solid.faces).volume() == pytest.approx(0.2 * area)


def test_too_much_ear_clipping_is_refused():
    p = _comb(1500)
    with pytest.raises(
        MeshFileError, match=r"1 concave polygon with up to 6,002 corners, too many to triangulate"
    ):
        base.triangulate(p, np.arange(len(p)), np.array([len(p)]))


def test_closed_gltf_bodies_touching_along_an_edge_load_closed():
    """Issue 17: two node instances of one cube share an edge (x = y = 1). Merged across the
    bodies, that edge has four faces and the scene was refused; each body is closed, so the
    scene loads as two closed shells, as trimesh loads it."""
    raw = read_mesh(MESHES / "cubes_touching_along_an_edge.glb")
    solid = solid_mesh(raw)
    assert len(solid.faces) == 24 and solid.volume == pytest.approx(16.0) and solid.changes == ()
    one_body = RawMesh(raw.vertices, raw.faces)  # what the reader gave before bodies existed
    with pytest.raises(MeshFileError, match="1 edge is shared by more than two faces"):
        solid_mesh(one_body)


def test_one_solid_split_over_two_gltf_nodes_still_loads():
    """Bodies are kept apart only when that helps: a closed cube whose two halves are two scene
    objects (open each, closed together) loads as one closed solid, as it did before bodies."""
    raw = read_mesh(MESHES / "cubes_touching_along_an_edge.glb")
    one = RawMesh(raw.vertices[:8], raw.faces[:12])
    halves = RawMesh(one.vertices, one.faces, bodies=np.repeat([0, 1], 6))
    solid = solid_mesh(halves)
    assert len(solid.faces) == 12 and solid.volume == pytest.approx(8.0)


# ---------------------------------------------------------------------------------- Collada

_BOX = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
_BOX_QUADS = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]


def _dae(points, primitive: str, unit: str = "1", matrix: str = "") -> bytes:
    """A one-geometry Collada file: `points` as float_array 'pa', `primitive` its one element."""
    pos = points if isinstance(points, str) else " ".join(f"{c:g}" for p in points for c in p)
    n = len(pos.split()) // 3
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit meter="{unit}"/></asset>
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="{3 * n}">{pos}</float_array>
<technique_common><accessor source="#pa" count="{n}" stride="3"><param name="X" type="float"/>
<param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
{primitive}
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node id="n">{matrix}<instance_geometry url="#g"/></node>
</visual_scene></library_visual_scenes><scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
""".encode()


def _polylist(polys, vcount: str | None = None) -> str:
    counts = vcount if vcount is not None else " ".join(str(len(p)) for p in polys)
    corners = " ".join(str(i) for p in polys for i in p)
    return (
        f'<polylist count="{len(polys)}"><input semantic="VERTEX" source="#v" offset="0"/>'
        f"<vcount>{counts}</vcount><p>{corners}</p></polylist>"
    )


def test_collada_polylist_is_fanned_as_pycollada_fans_it_and_concave_ones_are_ear_clipped():
    import collada

    data = _dae(_BOX, _polylist(_BOX_QUADS))
    raw = read_mesh_bytes(data, ".dae")
    fanned = collada.Collada(io.BytesIO(data)).geometries[0].primitives[0].triangleset()
    assert np.array_equal(raw.faces, np.asarray(fanned.vertex_index).reshape(-1, 3))
    assert solid_mesh(raw).volume == pytest.approx(1.0)
    comb = _comb(3)[:, [0, 2, 1]]  # caps facing -Y and +Y, not star-shaped from corner 0
    n = len(comb)
    polys = [list(range(n)), list(range(2 * n - 1, n - 1, -1))]
    polys += [[k, k + n, (k + 1) % n + n, (k + 1) % n] for k in range(n)]
    raw = read_mesh_bytes(_dae(np.concatenate([comb, comb + [0, 2, 0]]), _polylist(polys)), ".dae")
    x, z = comb[:, 0], comb[:, 2]
    assert solid_mesh(raw).volume == pytest.approx(abs(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1))))


@pytest.mark.parametrize(
    "data, message",
    [
        # once 24 GB of pycollada arrays (then killed), and a ValueError traceback
        (
            _dae(_BOX, _polylist(_BOX_QUADS, "1000000000 4 4 4 4 4")),
            "<vcount> adds up to 1,000,000,020 corners, but its <p> holds 24",
        ),
        (_dae(_BOX, _polylist(_BOX_QUADS, "-4 4 4 4 4 4")), "polygon 0 of a <polylist> has -4 corners"),
        (
            _dae(_BOX, _polylist([(0, 1), (3, 2, 4, 6, 7, 5)] + _BOX_QUADS[2:])),
            "polygon 0 of a <polylist> has 2 corners",
        ),
        (
            _dae(_BOX, _polylist([(0, 1, 3, 9)] + _BOX_QUADS[1:])),
            "(maxindex=9) for source 'p' (len=8) go beyond the limits",
        ),
        (
            _dae(_BOX, _polylist([(0, 1, 3, -1)] + _BOX_QUADS[1:])),
            "a polylist uses vertex -1, but the source has 8",
        ),
        # once an AttributeError traceback from inside pycollada
        (
            _dae(_BOX, _polylist(_BOX_QUADS)).replace(b'source="#p"/>', b'source="#zz"/>'),
            "an element refers to one it does not have",
        ),
        # pycollada reads a NaN as 0: once a silently misshapen box
        (
            _dae("nan 0 0 " + " ".join(f"{c:g}" for p in _BOX[1:] for c in p), _polylist(_BOX_QUADS)),
            "float_array 'pa' holds 'nan'",
        ),
        # float32 in pycollada: once "(inf, nan, nan)" after a RuntimeWarning on stderr
        (
            _dae("1e308 0 0 " + " ".join(f"{c:g}" for p in _BOX[1:] for c in p), _polylist(_BOX_QUADS)),
            "float_array 'pa' holds 1e+308; rigc reads coordinates up to 1e+30",
        ),
        (
            _dae(_BOX, _polylist(_BOX_QUADS), unit="0"),
            r"<unit meter> is 0; it must be a positive number",
        ),  # once read as 1
        (
            _dae(_BOX, _polylist(_BOX_QUADS), matrix="<matrix>1 0 0 nan 0 1 0 0 0 0 1 0 0 0 0 1</matrix>"),
            "a node's transform holds a value that is not a finite number",
        ),
    ],
)
def test_collada_refusals(data, message, recwarn):
    with pytest.raises(MeshFileError, match=re.escape(message) if "\\" not in message else message):
        read_mesh_bytes(data, ".dae")
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]
