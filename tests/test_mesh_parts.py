"""Mesh parts in specs: every format compiles and keeps its volume, every defect is refused by
`rigc validate` exactly as by `rigc compile` (exit 2, the file and what is wrong), and
`validate` stays light (tests/test_meshes.py tests the readers themselves)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from support import run_rigc

from rigc.cli import main
from rigc.compiler import compile_rig
from rigc.frontend import load_rig
from rigc.geometry.quality import signed_volume
from rigc.meshes import formats
from rigc.meshes.solid import solid_mesh

ROOT = Path(__file__).resolve().parents[1]
MESHES = ROOT / "tests" / "meshes"
MANIFEST = json.loads((MESHES / "manifest.json").read_text())
GOOD = sorted(n for n, e in MANIFEST.items() if e["ok"])
# closed solids among the third-party files (trimesh's test models, tests/meshes/README.md)
THIRD_PARTY = [
    "tp_BoxInterleaved.glb",
    "tp_comments.off",
    "tp_cube.OBJ",
    "tp_cube.glb",
    "tp_cube_blender_uv.ply",
    "tp_fuze.ply",
    "tp_fuze_ascii.ply",
    "tp_negative_indices.obj",
    "tp_nested.glb",
    "tp_rabbit.obj",
    "tp_rgb_cube_with_primitives.gltf",
    "tp_simple_pole.glb",
    "tp_textured_tetrahedron.obj",
    "tp_two_objects_mixed_case_names.stl",
    "tp_unit_sphere.STL",
    "tp_whitespace.off",
]
# one file per kind of defect, with words its message must hold
DEFECTS = {
    "open_box.obj": ["is not closed", "4 boundary edges", "e.g. the edge from ("],
    "triangle_soup.stl": ["is not closed", "30 boundary edges"],
    "cube_cracked.obj": ["is not closed", "try `weld:"],
    "cubes_sharing_an_edge.obj": ["is not manifold", "shared by more than two faces"],
    "cube_with_a_two_sided_face.obj": ["is not manifold", "the same triangle wound both ways"],
    "box_every_defect.obj": ["is not closed", "also not manifold", "also not consistently wound"],
    "cube_one_face_reversed.obj": ["is not consistently wound"],
    "flat_tetrahedron.obj": ["encloses no volume"],
    "points_only.ply": ["points or lines only, no faces"],
    "lines_only.obj": ["points or lines only, no faces"],
    "empty.stl": ["the file is empty (0 bytes)"],
    "comments_only.obj": ["is empty", "no vertices and no faces"],
    "garbage.obj": ["is not an OBJ file", "line 1"],
    "binary_stl_named.obj": ["is not a text file", "binary STL"],
    "truncated_binary.stl": ["binary STL is truncated: header says 12 triangles, file holds 7"],
    "index_out_of_range.obj": ["line 9: face index 9 refers to vertex 9, but the file has 8 vertices"],
    "negative_index_too_far.obj": ["face index -9 refers 9 vertices back"],
    "external_buffer.gltf": ["separate file", "export as .glb"],
    "draco.glb": ["Draco"],
    "truncated_binary.ply": ["binary PLY is truncated"],
    "truncated.off": ["OFF file is truncated"],
}


def spec_with_mesh(tmp_path: Path, name: str, weld: float | None = None, space: str = "model") -> Path:
    """A one-part spec whose part is tests/meshes/<name> (copied next to the spec)."""
    (tmp_path / name).write_bytes((MESHES / name).read_bytes())
    weld_text = f", weld: {weld}" if weld else ""
    spec = tmp_path / "part.yaml"
    spec.write_text(
        "rigc: 1\nname: part\nskeleton:\n  - {name: root, at: [0, 0, 0], tail: [0, 1, 0]}\n"
        f"parts:\n  - {{name: prop, bone: root, mesh: {{file: {name}, space: {space}{weld_text}}}}}\n"
    )
    return spec


@pytest.mark.parametrize("name", GOOD + THIRD_PARTY)
def test_closed_files_of_every_format_compile_and_keep_their_volume(tmp_path, name):
    from manifold3d import Manifold, Mesh

    weld = MANIFEST.get(name, {}).get("weld")
    c = compile_rig(load_rig(spec_with_mesh(tmp_path, name, weld)))
    solid = solid_mesh(formats.read_mesh(MESHES / name), weld)
    own = Manifold(
        Mesh(vert_properties=solid.vertices.astype(np.float32), tri_verts=solid.faces.astype(np.uint32))
    ).volume()
    union = signed_volume(c.points.astype(np.float64), c.faces)
    assert union == pytest.approx(own, rel=1e-6)
    if MANIFEST.get(name, {}).get("volume") is not None:  # the generator's exact volume, where it knows it
        assert union == pytest.approx(MANIFEST[name]["volume"], rel=1e-5)


@pytest.mark.parametrize("name", sorted(DEFECTS))
def test_validate_refuses_every_defect_that_compile_refuses(tmp_path, capsys, name):
    spec = spec_with_mesh(tmp_path, name)
    assert main(["validate", str(spec)]) == 2
    validate_err = capsys.readouterr().err
    out = tmp_path / "out.usda"
    assert main(["compile", str(spec), "-o", str(out)]) == 2
    compile_err = capsys.readouterr().err
    assert validate_err == compile_err  # the same check, the same words
    (line,) = validate_err.splitlines()
    assert line.startswith(f"{spec}:6:") and f"error: part 'prop': mesh file '{name}': " in line
    for words in DEFECTS[name]:
        assert words in line, line
    assert "Error" not in line and "Traceback" not in line and not out.exists()


def test_a_crack_closed_by_the_suggested_weld_compiles(tmp_path, capsys):
    spec = spec_with_mesh(tmp_path, "cube_cracked.obj")
    assert main(["validate", str(spec)]) == 2
    weld = capsys.readouterr().err.split("try `weld: ")[1].split("`")[0]
    spec = spec_with_mesh(tmp_path, "cube_cracked.obj", weld=float(weld))
    assert main(["compile", str(spec), "-o", str(tmp_path / "x.obj"), "-q"]) == 0


def test_a_mesh_file_over_the_size_limit_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(formats, "MAX_FILE_BYTES", 1000)
    spec = spec_with_mesh(tmp_path, "icosphere_binary.stl")
    assert main(["validate", str(spec)]) == 2
    assert "rigc reads mesh files of up to 0 MiB" in capsys.readouterr().err


def test_an_inside_out_mesh_is_turned_with_a_warning(tmp_path, capsys):
    spec = spec_with_mesh(tmp_path, "cube_inside_out.obj")
    assert main(["validate", str(spec)]) == 0
    assert (
        "warning: part 'prop': mesh file 'cube_inside_out.obj' is wound inside out" in capsys.readouterr().err
    )


def _imported_by_validate(spec: Path) -> list[str]:
    code = (
        "import sys; from rigc.cli import main; rc = main(['validate', '-q', sys.argv[1]]); "
        "print(rc, sorted(m for m in ('pxr', 'manifold3d', 'OpenImageIO', 'trimesh', 'numpy', "
        "'collada', 'pymeshfix', 'rigc.meshes.load') if m in sys.modules))"
    )
    res = subprocess.run([sys.executable, "-c", code, str(spec)], capture_output=True, text=True, check=True)
    return res.stdout.split(maxsplit=1)


def test_validate_reads_meshes_without_pxr_or_manifold3d():
    assert _imported_by_validate(ROOT / "examples" / "obj_parts.yaml") == [
        "0",
        "['numpy', 'rigc.meshes.load']\n",
    ]


def test_validate_without_mesh_parts_loads_no_mesh_reader():
    assert _imported_by_validate(ROOT / "examples" / "biped.yaml") == ["0", "[]\n"]


@pytest.mark.parametrize("scale", [[-1, 1, 1], [1, -1.5, 1], [-1, -1, -2]])
def test_negative_scale_mirrors_a_mesh_part_with_faces_outward(tmp_path: Path, scale: list[float]):
    """A negative factor mirrors the part: the compiled solid is the reflection of the unmirrored
    one (same volume, positive signed volume), never an inside-out shell."""
    meshes = Path(__file__).resolve().parent.parent / "examples" / "meshes"

    def compiled(s: list[float]):
        spec = tmp_path / f"m{len(list(tmp_path.iterdir()))}.yaml"
        spec.write_text(
            "rigc: 1\nname: mirror\nskeleton:\n  - {name: a, tail: [0, 1, 0]}\n"
            f"parts:\n  - {{bone: a, mesh: {{file: {meshes / 'foot.obj'}}}, scale: {s}}}\n"
        )
        return compile_rig(load_rig(spec, root="/"))

    plain, mirrored = compiled([abs(v) for v in scale]), compiled(scale)
    flip = np.sign(np.array(scale, dtype=np.float64))
    assert signed_volume(mirrored.points, mirrored.faces) > 0
    assert signed_volume(mirrored.points, mirrored.faces) == pytest.approx(
        signed_volume(plain.points, plain.faces), rel=1e-6
    )
    want = np.unique(np.round(plain.points.astype(np.float64) * flip, 5), axis=0)
    assert np.array_equal(np.unique(np.round(mirrored.points.astype(np.float64), 5), axis=0), want)


# ---- hygiene, repair, the space hint, warnings once --------------------------------------------


def _spec(tmp_path: Path, parts: str, files: tuple[str, ...], poses: str = "") -> Path:
    for name in files:
        (tmp_path / name).write_bytes((MESHES / name).read_bytes())
    spec = tmp_path / "part.yaml"
    spec.write_text(
        "rigc: 1\nname: part\nskeleton:\n  - {name: root, at: [0, 0, 0], tail: [0, 1, 0]}\n"
        f"  - {{name: arm, parent: root, at: [3, 1, 0], tail: [1, 0, 0]}}\nparts:\n{parts}{poses}"
    )
    return spec


def test_repair_holes_and_hull_close_an_open_box_and_the_summary_says_so(tmp_path, capsys):
    spec = _spec(
        tmp_path,
        "  - {name: lid, bone: root, mesh: {file: open_box.obj, space: model, repair: holes}}\n"
        "  - {name: proxy, bone: arm, mesh: {file: open_box.obj, repair: hull}, at: [0.5, 0, 0]}\n",
        ("open_box.obj",),
    )
    c = compile_rig(load_rig(spec))
    for k in range(2):
        faces = c.faces[c.part_faces(k)]
        assert signed_volume(c.points.astype(np.float64), faces) == pytest.approx(8.0, rel=1e-6)
    assert main(["compile", str(spec), "-o", str(tmp_path / "x.usda")]) == 0
    summary = capsys.readouterr().err.splitlines()[-1]
    assert (
        ", repaired: lid (holes: filled 1 hole (4 boundary edges) with 2 new faces), "
        "proxy (hull: its convex hull, 12 faces instead of 10) -> "
    ) in summary


def test_an_open_mesh_names_repair_when_no_weld_closes_it(tmp_path, capsys):
    spec = _spec(
        tmp_path, "  - {name: lid, bone: root, mesh: {file: open_box.obj, space: model}}\n", ("open_box.obj",)
    )
    assert main(["validate", str(spec)]) == 2
    assert capsys.readouterr().err == (
        f"{spec}:7:42: error: part 'lid': mesh file 'open_box.obj': the mesh is not closed: it has 4 boundary "
        "edges (holes or cracks in the surface), e.g. the edge from (-1, -1, -1) to (-1, 1, -1); fill the holes "
        "with `repair: holes`, or use `repair: hull`\n"
    )


def test_every_defect_is_listed_at_once_with_an_example_each(tmp_path, capsys):
    spec = _spec(
        tmp_path,
        "  - {name: box, bone: root, mesh: {file: box_every_defect.obj}}\n",
        ("box_every_defect.obj",),
    )
    assert main(["validate", str(spec)]) == 2
    assert capsys.readouterr().err == (
        f"{spec}:7:42: error: part 'box': mesh file 'box_every_defect.obj': the mesh is not closed: it has 6 "
        "boundary edges (holes or cracks in the surface), e.g. the edge from (1, -1, 1) to (-1, -1, 1); fill the "
        "holes with `repair: holes`, or use `repair: hull`; it is also not manifold: 1 edge is shared by more "
        "than two faces, e.g. the edge from (1, -1, -1) to (-1, -1, -1); it is also not consistently wound: 3 "
        "edges join faces whose corners run the same way along it (some faces are flipped), e.g. the edge from "
        "(1, 1, -1) to (1, -1, -1); make the face normals consistent in your modelling tool\n"
    )


def test_a_crack_with_slivers_gets_a_weld_hint_that_closes_it(tmp_path, capsys):
    """The hint is tried, not guessed: compiling with it gives a closed cube, the collapsed
    slivers dropped with a warning that counts them."""
    spec = _spec(
        tmp_path,
        "  - {name: c, bone: root, mesh: {file: cube_slivers_weld.obj}}\n",
        ("cube_slivers_weld.obj",),
    )
    assert main(["validate", str(spec)]) == 2
    err = capsys.readouterr().err
    assert (
        "; try `weld: 2e-05`, which closes it (it merges 16 vertices and drops 2 faces that collapse); "
        in err
    )
    spec.write_text(
        spec.read_text().replace("file: cube_slivers_weld.obj", "file: cube_slivers_weld.obj, weld: 2e-05")
    )
    assert main(["validate", str(spec)]) == 0
    assert capsys.readouterr().err == (
        f"{spec}:7:40: warning: part 'c': mesh file 'cube_slivers_weld.obj': weld 2e-05 merged 16 vertices into "
        "others and dropped 2 faces that collapsed\n"
        f"{spec}: ok (2 joints, 1 parts, 0 poses)\n"
    )


def _box_obj(path: Path, lo, hi) -> None:
    v = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    faces = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    path.write_text(
        "".join(f"v {a} {b} {c}\n" for a, b, c in v) + "".join(f"f {a} {b} {c} {d}\n" for a, b, c, d in faces)
    )


HINT = (
    "looks like it is in model coordinates: its bounds hold bone '{}' where it is in model space, not "
    "where the bone frame puts it (from the origin along +Y); add `space: model` to the part's mesh"
)


def test_a_bone_space_mesh_in_model_coordinates_gets_a_hint(tmp_path, capsys):
    """A box exported around the arm bone in model space (head (3, 1, 0), tail (4, 1, 0)) but
    left in the default `space: bone` would sit 3 units off: the warning says to add
    `space: model`, and with it there is no warning."""
    _box_obj(tmp_path / "hand.obj", (2.9, 0.75, -0.25), (4.1, 1.25, 0.25))
    spec = _spec(tmp_path, "  - {name: hand, bone: arm, mesh: {file: hand.obj}}\n", ())
    assert main(["validate", str(spec)]) == 0
    assert capsys.readouterr().err.splitlines()[0] == (
        f"{spec}:7:42: warning: part 'hand': mesh file 'hand.obj' " + HINT.format("arm")
    )
    spec.write_text(spec.read_text().replace("file: hand.obj", "file: hand.obj, space: model"))
    assert main(["validate", str(spec)]) == 0
    assert "warning" not in capsys.readouterr().err


def test_a_model_space_mesh_on_a_bone_along_z_gets_the_hint_and_a_bone_frame_one_does_not(tmp_path, capsys):
    """The issue's glTF on a bone pointing +Z from the origin: in model coordinates it runs along
    +Z and holds the bone there, not along the bone frame's +Y; the same box along +Y (a real
    bone-frame mesh) gets no warning."""
    (tmp_path / "up.yaml").write_text(
        "rigc: 1\nname: up\nskeleton:\n  - {name: mast, at: [0, 0, 0], tail: [0, 0, 2]}\n"
        "parts:\n  - {name: pole, bone: mast, mesh: {file: pole.obj}}\n"
    )
    _box_obj(tmp_path / "pole.obj", (-0.1, -0.1, -0.1), (0.1, 0.1, 2.1))
    assert main(["validate", str(tmp_path / "up.yaml")]) == 0
    assert HINT.format("mast") in capsys.readouterr().err
    _box_obj(tmp_path / "pole.obj", (-0.1, -0.1, -0.1), (0.1, 2.1, 0.1))
    assert main(["validate", str(tmp_path / "up.yaml")]) == 0
    assert "warning" not in capsys.readouterr().err


@pytest.mark.parametrize(
    "command", [["render", "--all"], ["render", "--sheet"], ["check", "--update"], ["compile"]]
)
def test_mesh_warnings_are_printed_once_per_command_not_per_pose_or_view(tmp_path, command):
    spec = _spec(
        tmp_path,
        "  - {name: prop, bone: root, mesh: {file: degenerate_face.obj}}\n",
        ("degenerate_face.obj",),
        poses="poses:\n  up: {arm: {z: 30}}\n  down: {arm: {z: -30}}\n",
    )
    out = {
        "render": ["-o", tmp_path / ("r.png" if "--sheet" in command else "r")],
        "compile": ["-o", tmp_path / "x.glb"],
    }
    extra = out.get(command[0], ["--golden", tmp_path / "g", "--view", "front", "side"])
    res = run_rigc(*command, spec, *extra)
    assert res.returncode == 0, res.stderr
    assert res.stderr.count("dropped 1 face of zero area") == 1, res.stderr


def test_the_schema_offers_exactly_the_repairs_the_mesh_stage_has():
    from rigc.meshes.keys import REPAIRS

    schema = json.loads((ROOT / "schemas" / "rigc-1.schema.json").read_text())
    found = []

    def walk(node):
        if isinstance(node, dict):
            if "repair" in node.get("properties", {}):
                found.append(tuple(node["properties"]["repair"]["enum"]))
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(schema)
    assert found == [REPAIRS]


@pytest.mark.parametrize("far", [1e7, 1e6])
def test_a_part_too_small_for_float32_where_it_lies_is_an_error_at_its_line(tmp_path, far):
    """A 0.2 box at x = 1e7 (float32 values 1 apart there) once vanished in the union ("the union
    of all parts is empty", at line 1); at 1e6 it was crushed to a few float32 steps, silently."""

    def box_at(path: Path, offset: float) -> None:
        corners = [(x + offset, y, z) for x in (0, 0.2) for y in (0, 0.2) for z in (0, 0.2)]
        quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        path.write_text(
            "".join(f"v {x!r} {y} {z}\n" for x, y, z in corners)
            + "".join(f"f {a + 1} {b + 1} {c + 1} {d + 1}\n" for a, b, c, d in quads)
        )

    box_at(tmp_path / "far.obj", far)
    spec = tmp_path / "far.yaml"
    spec.write_text(
        "rigc: 1\nname: far\nskeleton:\n  - name: root\n    tail: [0, 1, 0]\nparts:\n"
        "  - name: box\n    bone: root\n    mesh: {file: far.obj, space: model}\n"
        "  - name: near\n    bone: root\n    capsule: {radius: 0.1}\n"
    )
    res = run_rigc("compile", spec, "-o", tmp_path / "far.usdc")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.startswith(
        f"{spec}:7:5: error: part 'box' is 0.2 across but lies {far:.3g} from the origin"
    )
    assert "move the model nearer the origin" in res.stderr and not (tmp_path / "far.usdc").exists()
    assert len(res.stderr.strip().splitlines()) == 1  # the capsule at the origin is fine
    spec.write_text(spec.read_text().replace("far.obj", "near.obj"))
    box_at(tmp_path / "near.obj", 1000.0)
    assert run_rigc("compile", spec, "-o", tmp_path / "near.usdc").returncode == 0


def test_a_nul_in_a_mesh_file_name_is_an_error_not_a_crash(tmp_path):
    spec = _spec(tmp_path, '  - {bone: root, mesh: {file: "a\\0b.obj"}}\n', ())
    res = run_rigc("validate", spec)
    assert res.returncode == 2 and "Traceback" not in res.stderr and "holds a NUL character" in res.stderr


@pytest.mark.parametrize(
    ("file_up", "spec_up", "said"),
    [
        ("Z_UP", "Z", None),  # a ROS robot's usual case: nothing to say
        ("Z_UP", "Y", "give it rotate: [-90, 0, 0]"),
        ("Y_UP", "Z", "give it rotate: [90, 0, 0]"),  # iCub's meshes in a Z-up URDF
        ("Y_UP", "Y", None),  # a DCC export's usual case
    ],
)
def test_a_collada_up_axis_is_said_once_and_only_where_it_is_not_the_specs(tmp_path, file_up, spec_up, said):
    """Romeo's compile printed "the file says Z_UP" 44 times, once per part, in a Z-up spec."""
    source = (MESHES / "real" / "franka_fer_visual_finger.dae").read_text()
    (tmp_path / "finger.dae").write_text(
        source.replace("<up_axis>Z_UP</up_axis>", f"<up_axis>{file_up}</up_axis>")
    )
    spec = tmp_path / "fingers.yaml"
    spec.write_text(
        f"rigc: 1\nname: fingers\nup_axis: {spec_up}\n"
        "skeleton:\n  - {name: a, tail: [0, 0.1, 0]}\n  - {name: b, parent: a, at: [0, 0.1, 0], tail: [0, 0.1, 0]}\n"
        "parts:\n  - {bone: a, mesh: {file: finger.dae}}\n  - {bone: b, mesh: {file: finger.dae}}\n"
    )
    res = run_rigc("validate", spec)
    assert res.returncode == 0, res.stderr
    notes = [line for line in res.stderr.splitlines() if "the file says" in line]
    if said is None:
        assert notes == []
    else:
        assert len(notes) == 1 and "fingers.yaml:8:" in notes[0] and notes[0].endswith(said), notes
