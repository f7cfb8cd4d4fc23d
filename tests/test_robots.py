"""Real robots: `rigc import urdf` on public robot descriptions (tests/robots/), compiled, posed
at random in-limit joint values (prismatic ones included), against yourdfpy's own forward
kinematics; the glTF of the poses through the Khronos validator; the robot-joint warnings.

The check of "every posed vertex on the URDF's FK of its link's geometry" is in two halves that
need no shared tessellation: at rest, every vertex of a primitive part lies on its URDF
primitive's surface, placed by yourdfpy's FK (so the importer placed the part right); posed,
every vertex is its rest position carried by yourdfpy's FK of its link, FK(q) * FK(0)^-1 (so
rigc's joint frames, limits and sliding axes pose it as the URDF does).
"""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from robot_support import ROBOTS, import_robot, link_of_joint, urdf_transforms, with_mimics
from support import run_rigc, usdskel_posed
from test_gltf import assert_clean, validate

from rigc.backends import write_outputs
from rigc.compiler import compile_rig
from rigc.frontend import load_rig
from rigc.golden.fingerprint import compare, fingerprint, model_size
from rigc.importers.urdf import description_stem, identifier
from rigc.model import Pose

REL_TOL = 1e-6  # of the model size


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp(request.param)
    spec, urdf, configs = import_robot(request.param, folder)
    compiled = compile_rig(load_rig(spec))
    return request.param, spec, urdf, configs, compiled


def _pose(rig, urdf, cfg: dict[str, float]) -> Pose:
    rot = [(0.0, 0.0, 0.0)] * len(rig.joints)
    slides = [(0.0, 0.0, 0.0)] * len(rig.joints)
    for name, value in with_mimics(urdf, cfg).items():
        i = rig.joint_index(identifier(name))
        if urdf.joint_map[name].type == "prismatic":
            slides[i] = (value, 0.0, 0.0)
        else:
            rot[i] = (math.degrees(value), 0.0, 0.0)
    return Pose("fk", tuple(rot), (0.0, 0.0, 0.0), 0, tuple(slides))


def test_posed_vertices_follow_the_urdf_forward_kinematics(robot):
    name, _spec, urdf, configs, compiled = robot
    rig = compiled.rig
    links = link_of_joint(urdf, rig)
    tol = REL_TOL * model_size(compiled)
    rest = np.asarray(compiled.points, dtype=np.float64)
    joint = compiled.joint_of_vertex
    fk0 = urdf_transforms(urdf, links, {})
    sliding = 0
    for k, cfg in enumerate(configs):
        fk = urdf_transforms(urdf, links, cfg)
        carry = fk @ np.linalg.inv(fk0)  # (J, 4, 4) per joint
        want = np.einsum("vij,vj->vi", carry[joint, :3, :3], rest) + carry[joint, :3, 3]
        for got in (compiled.posed_points(_pose(rig, urdf, cfg)), compiled.posed_points(f"random_{k}")):
            dev = np.linalg.norm(got - want, axis=1).max()
            assert dev <= tol, (
                f"{name} random_{k}: a posed vertex is {dev:.3g} from the URDF's FK (tol {tol:.3g})"
            )
        sliding += sum(urdf.joint_map[n].type == "prismatic" and abs(v) > 1e-3 for n, v in cfg.items())
    if name == "r2d2":
        assert sliding == len(configs), "every random r2d2 pose slides its gripper"


def _on_primitive(p: np.ndarray, geom) -> np.ndarray:
    """Distance of points (in the geometry's own frame) from the URDF primitive's surface."""
    if geom.box is not None:
        half = np.asarray(geom.box.size) / 2
        q = np.abs(p) - half
        outside = np.linalg.norm(np.maximum(q, 0), axis=1)
        return np.where(outside > 0, outside, -np.max(q, axis=1))  # both sides of the surface
    if geom.sphere is not None:
        return np.abs(np.linalg.norm(p, axis=1) - geom.sphere.radius)
    c = geom.cylinder
    radial, along = np.hypot(p[:, 0], p[:, 1]) - c.radius, np.abs(p[:, 2]) - c.length / 2
    return np.where(
        (radial <= 0) & (along <= 0),
        np.minimum(-radial, -along),
        np.hypot(np.maximum(radial, 0), np.maximum(along, 0)),
    )


def _mesh_vertices(urdf_path, item) -> np.ndarray:
    """The URDF mesh's vertices in the geometry's own frame (scaled), read by trimesh, which
    yourdfpy uses for its meshes: package:// paths here point at the robot's own copy."""
    import trimesh

    uri = item.geometry.mesh.filename
    rel = uri.split("://", 1)[1].split("/", 1)[1] if uri.startswith("package://") else uri
    mesh = trimesh.load(urdf_path.parent / rel, force="mesh")
    scale = 1.0 if item.geometry.mesh.scale is None else np.asarray(item.geometry.mesh.scale, dtype=float)
    return np.asarray(mesh.vertices, dtype=np.float64)[np.unique(mesh.faces)] * scale


def test_rest_parts_lie_on_the_urdf_geometry(robot):
    """Parts kept out of the union keep their own vertices: each lies on its URDF primitive's
    surface, or on the URDF mesh's own vertices (and every mesh vertex has a rigc vertex), placed
    by yourdfpy's FK at rest and the geometry's origin. A mesh the importer gave `repair: holes`
    keeps every vertex of the file (and adds its patches'); one given `repair: hull` has only
    vertices of the file."""
    from scipy.spatial import cKDTree

    name, spec, urdf, _configs, compiled = robot
    rig = compiled.rig
    _, geometry, _, _ = ROBOTS[name]
    tol = REL_TOL * model_size(compiled)
    index = {p.name: k for k, p in enumerate(rig.parts)}
    checked = 0
    for link in urdf.robot.links:
        items = link.visuals if geometry == "visual" else link.collisions
        base = identifier(link.name)
        for n, item in enumerate(items):
            k = index[base if n == 0 else f"{base}_{n}"]
            if rig.parts[k].union:
                continue  # unioned: its seam vertices are new (on the union's faces)
            faces = compiled.faces[compiled.part_faces(k)]
            world = np.asarray(compiled.points, dtype=np.float64)[np.unique(faces)]
            place = urdf_transforms(urdf, [link.name], {})[0] @ (
                np.eye(4) if item.origin is None else item.origin
            )
            local = (world - place[:3, 3]) @ place[:3, :3]
            if item.geometry.mesh is None:
                dev = _on_primitive(local, item.geometry).max()
            else:
                theirs = _mesh_vertices(spec.parent / f"{name}.urdf", item)
                repaired = rig.parts[k].mesh.repaired or ""
                # `repair: holes` keeps every vertex and adds patches; a hull keeps only some
                ours_on_theirs = cKDTree(theirs).query(local)[0].max()
                theirs_on_ours = cKDTree(local).query(theirs)[0].max()
                if repaired.startswith("holes"):
                    dev = theirs_on_ours
                elif repaired.startswith("hull"):
                    dev = ours_on_theirs
                else:
                    dev = max(ours_on_theirs, theirs_on_ours)
            assert dev <= tol, (
                f"{name}: part '{rig.parts[k].name}' is {dev:.3g} off its URDF {link.name} geometry"
            )
            checked += 1
    assert checked >= 5, f"{name}: only {checked} parts checked"


def test_glb_of_the_random_poses_is_valid(robot, tmp_path):
    """Translation channels that slide a joint (r2d2's gripper) pass the Khronos validator."""
    name, _spec, _urdf, _configs, compiled = robot
    glb = tmp_path / f"{name}.glb"
    write_outputs(compiled, [glb])
    (report,) = validate(glb)
    assert_clean(report)


def test_usd_validates_and_usdskel_poses_it_as_rigc_does(robot, tmp_path):
    """The stage passes usd-core's validators, and UsdSkel's own skinning of every random pose
    (the translations channel carrying the gripper's slide) equals rigc's posed mesh."""
    from pxr import Usd, UsdValidation

    name, _spec, _urdf, _configs, compiled = robot
    path = tmp_path / f"{name}.usda"
    write_outputs(compiled, [path])
    ctx = UsdValidation.ValidationContext(
        ["UsdCoreValidators", "UsdGeomValidators", "UsdSkelValidators", "UsdShadeValidators"], False
    )
    assert [e.GetErrorAsString() for e in ctx.Validate(Usd.Stage.Open(str(path)))] == []
    rig = compiled.rig
    tol = 1e-6 * model_size(compiled)
    for pose, pts in zip(rig.all_poses(), usdskel_posed(path, rig.name, len(rig.all_poses())), strict=True):
        np.testing.assert_allclose(pts, compiled.posed_points(pose), atol=tol, err_msg=f"{name} {pose.name}")


def test_a_sliding_change_is_caught_and_named(tmp_path):
    """r2d2's gripper slid 1 cm further: the fingerprint fails and names the joint and axis."""
    spec, urdf, configs = import_robot("r2d2", tmp_path)
    compiled = compile_rig(load_rig(spec))
    rig = compiled.rig
    cfg = dict(configs[0])
    golden = fingerprint(compiled, _pose(rig, urdf, cfg))
    assert golden["joints"]["gripper_extension"]["pose"]["tx"] == round(cfg["gripper_extension"], 9)
    cfg["gripper_extension"] += 0.01
    changes = compare(golden, fingerprint(compiled, _pose(rig, urdf, cfg)))
    assert not changes.ok
    assert any("joint 'gripper_extension' slid 0.01 model units along tx" in c for c in changes.causes), (
        changes.causes
    )


def test_import_cli_writes_a_spec_that_compiles(tmp_path):
    from robot_support import urdf_copy

    source = urdf_copy("r2d2", tmp_path)
    out = tmp_path / "r2d2.yaml"
    res = run_rigc("import", "urdf", source, "-o", out, "--package", f"urdf_tutorial={source.parent}")
    assert res.returncode == 0, res.stderr
    text = out.read_text()
    assert text.startswith("# rigc spec imported from URDF r2d2.urdf")
    assert "up_axis: Z" in text and "meters_per_unit: 1.0" in text
    assert "dof: {tx: [-0.38, 0]}" in text  # the prismatic gripper, metres
    assert "dof: {x: [-3600, 3600]}" in text  # continuous: ten turns each way
    assert "union: false" in text
    res = run_rigc("compile", out, "-o", tmp_path / "r2d2.usda")
    assert res.returncode == 0, res.stderr


def test_import_into_a_folder_without_the_meshes_says_which_root_compiles_it(tmp_path):
    """A spec written away from its meshes is refused by `rigc compile` as is (they lie outside
    its asset root): the import says so and names the --root that compiles it."""
    shutil.copytree(
        Path(__file__).resolve().parent / "robots" / "r2d2", tmp_path / "r2d2"
    )  # with its .dae fingers
    source = tmp_path / "r2d2" / "urdf" / "06-flexible.urdf"
    (tmp_path / "specs").mkdir()
    out = tmp_path / "specs" / "r2d2.yaml"
    res = run_rigc("import", "urdf", source, "-o", out, "--package", f"urdf_tutorial={tmp_path / 'r2d2'}")
    assert res.returncode == 0, res.stderr
    root = os.path.commonpath([out.parent.resolve(), (tmp_path / "r2d2" / "meshes").resolve()])
    assert f"{out}:1:1: warning: " in res.stderr and f"compile it with --root {root}," in res.stderr
    assert run_rigc("validate", out).returncode == 2
    assert run_rigc("validate", out, "--root", root).returncode == 0
    here = tmp_path / "r2d2.yaml"  # above the meshes' package: no warning
    res = run_rigc("import", "urdf", source, "-o", here, "--package", f"urdf_tutorial={tmp_path / 'r2d2'}")
    assert res.returncode == 0 and "--root" not in res.stderr


def test_import_cli_errors(tmp_path):
    from robot_support import urdf_copy

    source = urdf_copy("r2d2", tmp_path)
    res = run_rigc("import", "urdf", tmp_path / "nope.urdf")
    assert res.returncode == 2 and "nope.urdf: no such file" in res.stderr and "Traceback" not in res.stderr
    assert source.exists()
    full = tmp_path / "full.urdf"
    from robot_support import ROBOTS_DIR

    full.write_text((ROBOTS_DIR / "r2d2/urdf/06-flexible.urdf").read_text())
    res = run_rigc("import", "urdf", full, "-o", tmp_path / "full.yaml")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert (
        "mesh 'package://urdf_tutorial/meshes/l_finger.dae' is in package 'urdf_tutorial'; pass --package urdf_tutorial=DIR"
        in res.stderr
    )
    assert not (tmp_path / "full.yaml").exists()
    # the Collada fingers (read through pycollada since the mesh stage): the full r2d2 imports and compiles
    res = run_rigc(
        "import", "urdf", full, "-o", "full.yaml", "--package", f"urdf_tutorial={source.parent}", cwd=tmp_path
    )
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
    assert "l_finger.dae" in (tmp_path / "full.yaml").read_text()
    res = run_rigc("compile", "full.yaml", "--root", source.parent.parent, "-o", "full.usda", cwd=tmp_path)
    assert res.returncode == 0, res.stderr


def test_open_cad_meshes_get_the_repair_that_closes_them(tmp_path):
    """The Pioneer 3-AT's visual STLs as shipped: the open ones and the top plate, which is
    closed but wound the wrong way in places, get `repair: holes` (MeshFix fills the holes and
    winds each shell consistently), each with a warning at its part's line; materials named by
    a later visual keep their colour; the spec compiles."""
    from robot_support import urdf_copy

    source = urdf_copy("p3at", tmp_path)
    out = tmp_path / "p3at.yaml"
    res = run_rigc(
        "import", "urdf", source, "-o", out, "--package", f"amr_robots_description={source.parent}"
    )
    assert res.returncode == 0, res.stderr
    lines = out.read_text().splitlines()
    repairs, colors, part = {}, {}, None
    for line in lines:
        if line.startswith("  - name: "):
            part = line.split(": ", 1)[1]
        elif line.startswith("    mesh: ") and "repair: " in line:
            repairs[part] = line.split("repair: ", 1)[1].split("}", 1)[0]
        elif line.startswith("    color: "):
            colors[part] = line.split(": ", 1)[1]
    wheels = {
        f"p3at_{e}_{s}_{kind}"
        for e in ("front", "back")
        for s in ("left", "right")
        for kind in ("axle", "hub", "wheel")
    }
    assert repairs == {p: "holes" for p in {"top_plate", "base_link", "front_sonar", "back_sonar", *wheels}}
    warned = [w for w in res.stderr.splitlines() if ": warning: " in w]
    assert len(warned) == len(repairs)
    for w in warned:
        path, line, column, rest = w.split(":", 3)
        assert path == str(out) and column == "5", w
        named = rest.split("link '", 1)[1].split("'", 1)[0]
        assert (
            f"repair: {repairs[named]}" in lines[int(line) - 1] and f"`repair: {repairs[named]}`" in rest
        ), w
    assert (
        "mesh 'package://amr_robots_description/meshes/p3at_meshes/top.stl' is not a closed solid (the mesh is not consistently wound"
        in res.stderr
    )
    assert len(colors) == 16 and {
        colors[f"p3at_{e}_{s}_hub"] for e in ("front", "back") for s in ("left", "right")
    } == {"[1, 0.811, 0.151]"}
    assert {colors[f"p3at_{e}_{s}_wheel"] for e in ("front", "back") for s in ("left", "right")} == {
        "[0.117, 0.117, 0.117]"
    }
    res = run_rigc("compile", out, "-o", tmp_path / "p3at.usdc")
    assert res.returncode == 0, res.stderr
    assert "repaired: base_link (holes: filled 1 hole" in res.stderr
    assert (
        "top_plate (holes: found no hole; wound its faces consistently (22 edges ran the same way"
        in res.stderr
    )


def _abb_link5(tmp_path) -> tuple[Path, Path]:
    """A one-link URDF of a real CAD export (ABB IRB 1600, link 5: 388 boundary edges, and
    scraps that enclose nothing once MeshFix cuts it apart) and where its spec goes."""
    from robot_support import ROBOTS_DIR

    shutil.copytree(ROBOTS_DIR / "abb_irb1600", tmp_path / "abb")
    urdf = tmp_path / "abb" / "link5.urdf"
    urdf.write_text(
        '<robot name="irb1600_link5"><link name="link_5"><visual><geometry>'
        '<mesh filename="package://abb_irb1600_support/meshes/irb1600/visual/link_5.stl"/>'
        "</geometry></visual></link></robot>"
    )
    return urdf, tmp_path / "abb" / "link5.yaml"


def test_hole_filling_closes_what_meshfix_leaves_and_drops_the_scraps(tmp_path):
    """MeshFix leaves link 5 open and in 38 shells, 37 of them two-sided scraps: rigc closes the
    loops left and drops the scraps, so the part keeps its shape (it went to its convex hull)."""
    urdf, out = _abb_link5(tmp_path)
    res = run_rigc("import", "urdf", urdf, "-o", out, "--package", f"abb_irb1600_support={urdf.parent}")
    assert res.returncode == 0, res.stderr
    assert "repair: holes}" in out.read_text()
    res = run_rigc("compile", out, "-o", tmp_path / "link5.usda")
    assert res.returncode == 0, res.stderr
    assert "repaired: link_5 (holes: filled 61 holes (388 boundary edges) with " in res.stderr
    assert "new faces and dropped 37 shells that enclosed no volume (two-sided scraps))" in res.stderr


def test_a_mesh_hole_filling_cannot_close_becomes_its_hull(tmp_path, monkeypatch):
    """When filling leaves the mesh open (here: rigc's closing of MeshFix's leftover loops
    switched off), the importer falls back to `repair: hull`, says so and why."""
    from rigc.importers import urdf as importer
    from rigc.meshes import repair

    monkeypatch.setattr(repair, "SMALL_LOOP_EDGES", 0)
    urdf, _ = _abb_link5(tmp_path)
    mesh = urdf.parent / "meshes" / "irb1600" / "visual" / "link_5.stl"
    how, note = importer._repair_for(mesh, "link_5.stl")
    assert how == "hull"
    assert note.startswith(
        "mesh 'link_5.stl' is not a closed solid (the mesh is not closed: it has 388 boundary edges) "
        "and filling its holes does not make it one (the mesh is not closed: it has"
    )
    assert "the spec uses its convex hull (`repair: hull`), which only approximates its shape" in note


def _base_and_tool(
    robot: str, tool_visuals: str, names: tuple[str, str, str] = ("base", "tool", "flange")
) -> str:
    """A two-link URDF: a box base, a tool link with `tool_visuals`, a revolute joint 0.3 up."""
    base, tool, joint = names
    return f"""<robot name="{robot}">
  <link name="{base}"><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual></link>
  <link name="{tool}">{tool_visuals}</link>
  <joint name="{joint}" type="revolute"><parent link="{base}"/><child link="{tool}"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""


def test_primitives_without_volume_are_left_out_with_a_warning(tmp_path):
    """A zero-size box (how descriptions mark an end-effector frame) is not a part: the spec
    would not compile with it; the rest imports."""
    urdf = tmp_path / "marked.urdf"
    urdf.write_text(
        _base_and_tool(
            "marked",
            '<visual><geometry><box size="0 0 0"/></geometry></visual>'
            '<visual><geometry><cylinder radius="0.02" length="0"/></geometry></visual>',
        )
    )
    out = tmp_path / "marked.yaml"
    res = run_rigc("import", "urdf", urdf, "-o", out)
    assert res.returncode == 0, res.stderr
    assert (
        f"{urdf}:0:0: warning: link 'tool': its visual box has size [0, 0, 0], no volume; left out of the spec"
        in res.stderr
    )
    assert "link 'tool': its visual cylinder has radius 0.02, length 0, no volume" in res.stderr
    text = out.read_text()
    assert "name: tool" not in text.split("parts:", 1)[1] and "box: {size: [0.2, 0.2, 0.1]}" in text
    assert run_rigc("compile", out, "-o", tmp_path / "marked.usda").returncode == 0
    # Atlas's collision geometry is all zero-radius spheres: nothing to import, and it says so
    hollow = tmp_path / "hollow.urdf"
    hollow.write_text(urdf.read_text().replace('<box size="0.2 0.2 0.1"/>', '<sphere radius="0"/>'))
    res = run_rigc("import", "urdf", hollow, "-o", tmp_path / "hollow.yaml")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert (
        "all 3 visual shapes of its links have no volume (e.g. link 'base': its visual sphere has "
        "radius 0, no volume); try --geometry collision" in res.stderr
    )


def test_meshes_without_volume_are_left_out_and_unreadable_ones_refused(tmp_path):
    """A mesh that no repair makes a solid because it holds no volume (a flat plate, only
    lines, an empty file) is left out like a zero-size primitive, with a warning; a file that
    is no mesh at all (a corrupt STL) refuses the robot, naming the URDF, the link and the file."""
    (tmp_path / "plate.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n")
    (tmp_path / "wire.obj").write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    (tmp_path / "empty.stl").write_bytes(b"")
    (tmp_path / "corrupt.stl").write_bytes(b"solid x\n" + bytes(range(256)))
    body = _base_and_tool("plated", '<visual><geometry><mesh filename="MESH"/></geometry></visual>')
    for mesh, why in (
        ("plate.obj", "the mesh encloses no volume: it is flat"),
        ("wire.obj", "the mesh has no faces of any area"),
        ("empty.stl", "the file is empty"),
    ):
        urdf = tmp_path / f"{mesh}.urdf"
        urdf.write_text(body.replace("MESH", mesh))
        out = tmp_path / f"{mesh}.yaml"
        res = run_rigc("import", "urdf", urdf, "-o", out)
        assert res.returncode == 0, res.stderr
        assert (
            f"warning: link 'tool': its visual mesh '{mesh}' has no volume ({why}); left out of the spec"
            in res.stderr
        )
        assert "mesh:" not in out.read_text()
        assert run_rigc("compile", out, "-o", tmp_path / f"{mesh}.usda").returncode == 0
    urdf = tmp_path / "corrupt.urdf"
    urdf.write_text(body.replace("MESH", "corrupt.stl"))
    res = run_rigc("import", "urdf", urdf, "-o", tmp_path / "corrupt.yaml")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith(
        f"error: {urdf}: link 'tool': mesh 'corrupt.stl': the file is not a valid STL file"
    )
    assert not (tmp_path / "corrupt.yaml").exists()


def test_names_yaml_reads_as_other_values_and_zero_scaled_meshes(tmp_path):
    """A robot named `null` with a link named `true` (valid identifiers, but YAML's booleans
    and null when written plain) imports to a spec that compiles with those names; a mesh
    scaled by 0 on an axis is left out like a zero-size box."""
    (tmp_path / "cube.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
        "f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n"
    )
    urdf = tmp_path / "keywords.urdf"
    urdf.write_text(
        _base_and_tool(
            "null",
            '<visual><geometry><mesh filename="cube.obj" scale="0.1 0.1 0.1"/></geometry></visual>'
            '<visual><geometry><mesh filename="cube.obj" scale="0.1 0 0.1"/></geometry></visual>',
            names=("false", "true", "True"),
        )
    )
    out = tmp_path / "keywords.yaml"
    res = run_rigc("import", "urdf", urdf, "-o", out)
    assert res.returncode == 0, res.stderr
    assert (
        "link 'true': its visual mesh 'cube.obj' has scale [0.1, 0, 0.1], no volume; left out" in res.stderr
    )
    rig = load_rig(out)
    assert rig.name == "null" and [j.name for j in rig.joints] == ["false", "True"]
    assert [(p.name, rig.joints[p.bone].name) for p in rig.parts] == [("false", "false"), ("true", "True")]
    assert run_rigc("compile", out, "-o", tmp_path / "keywords.usda").returncode == 0


def test_urdf_xml_that_ros_reads_and_xml_does_not(tmp_path):
    """Fetch's URDF uses `<sensor:camera>` without declaring `sensor` (urdfdom ignores
    namespaces; lxml refuses the file): the import declares it, says so, and goes on. A URDF
    saved with its xacro macros not run has no links: the error says why. Joints in a loop
    leave no root: said so, not '0 root links ()'."""
    urdf = tmp_path / "fetchlike.urdf"
    urdf.write_text(
        MINI.replace("</robot>", '<gazebo reference="base"><sensor:camera name="c"/></gazebo></robot>')
    )
    out = tmp_path / "fetchlike.yaml"
    res = run_rigc("import", "urdf", urdf, "-o", out)
    assert res.returncode == 0, res.stderr
    assert (
        f"{urdf}:0:0: warning: it uses the XML namespace prefix sensor without declaring it (ROS's parser "
        "ignores namespaces, XML does not); read as if declared" in res.stderr
    )
    assert run_rigc("compile", out, "-o", tmp_path / "fetchlike.usda").returncode == 0
    unexpanded = tmp_path / "unexpanded.urdf"
    unexpanded.write_text(
        '<robot name="v" xmlns:xacro="http://ros.org/wiki/xacro"><xacro:make_pelvis/><xacro:make_legs/></robot>'
    )
    assert _refused(unexpanded) == (
        f"error: {unexpanded}: URDF robot 'v' defines no links; it still holds 2 xacro elements "
        "(e.g. <xacro:make_pelvis>), which URDF ignores: import the .xacro it was made from"
    )
    loop = tmp_path / "loop.urdf"
    loop.write_text(
        '<robot name="o"><link name="a"/><link name="b"/>'
        '<joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>'
        '<joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>'
    )
    assert "URDF robot 'o': every link is some joint's child (its joints form a loop)" in _refused(loop)
    # Drake's models hang from a `world` they never declare: the fixed frame, as Drake takes it
    hung = tmp_path / "hung.urdf"
    hung.write_text(
        _base_and_tool("hung", '<visual><geometry><sphere radius="0.05"/></geometry></visual>').replace(
            "</robot>",
            '<joint name="to_world" type="fixed"><parent link="world"/><child link="base"/>'
            '<origin xyz="0 0 1"/></joint></robot>',
        )
    )
    res = run_rigc("import", "urdf", hung, "-o", tmp_path / "hung.yaml")
    assert res.returncode == 0, res.stderr
    assert (
        "warning: a joint hangs from link 'world', which the file does not define: taken as the fixed world frame"
        in res.stderr
    )
    rig = load_rig(tmp_path / "hung.yaml")
    assert rig.joints[0].name == "world" and [j.name for j in rig.joints[1:]] == ["flange"]
    c = compile_rig(rig)
    assert c.points[:, 2].min() == pytest.approx(1.0 - 0.05)  # the base box sits 1 up, its bottom at 0.95


def _refused(description: Path) -> str:
    """`rigc import urdf DESCRIPTION`'s one-line error, asserting exit 2, no traceback and no spec."""
    out = description.with_name(description.name.split(".")[0] + ".yaml")
    res = run_rigc("import", "urdf", description, "-o", out)
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    assert not out.exists()
    (line,) = res.stderr.strip().splitlines()
    return line


def test_rest_outside_limits_warned_on_a_quadruped(tmp_path):
    """The A1's calves' limits exclude 0: the compile says so, once per calf, naming the limit."""
    spec, _urdf, _configs = import_robot("a1", tmp_path)
    res = run_rigc("compile", spec, "-o", tmp_path / "a1.usda")
    assert res.returncode == 0, res.stderr
    warned = [line for line in res.stderr.splitlines() if "the rest pose (0) is outside" in line]
    assert [w.split("warning: ")[1] for w in warned] == [
        f"joint '{leg}_calf_joint': the rest pose (0) is outside its x limit [-154.5, -52.5] degrees"
        for leg in ("FR", "FL", "RR", "RL")
    ]


def test_welded_links_warned_on_a_7_axis_arm(tmp_path):
    """The Panda's zero configuration puts its hand (on joint 7) inside link 5, two joints up:
    compiled without `union: false`, the compile names both parts; joint 4's limits exclude 0.
    As imported (overlap check on), those parts are kept apart and nothing is welded."""
    spec, _urdf, _configs = import_robot("panda", tmp_path, check_overlaps=False)
    res = run_rigc("compile", spec, "-o", tmp_path / "panda.usda")
    assert res.returncode == 0, res.stderr
    assert (
        "warning: joint 'panda_joint4': the rest pose (0) is outside its x limit [-176.001, -3.99925] degrees"
        in res.stderr
    )
    overlaps = [
        line.split("warning: ")[1] for line in res.stderr.splitlines() if "not parent and child" in line
    ]
    assert any(
        line.startswith(
            "part 'panda_hand' (bone 'panda_joint7') overlaps part 'panda_link5' (bone 'panda_joint5') at rest"
        )
        for line in overlaps
    ), overlaps
    assert all(line.endswith("give one of them 'union: false'") for line in overlaps)
    (tmp_path / "checked").mkdir()
    imported, _, _ = import_robot("panda", tmp_path / "checked")
    assert "    union: false  # overlaps another link at rest" in imported.read_text()
    res = run_rigc("compile", imported, "-o", tmp_path / "checked.usda")
    assert res.returncode == 0 and "not parent and child" not in res.stderr, res.stderr


GRIPPER_IN_FOREARM = """\
rigc: 1
name: arm
up_axis: Z
skeleton:
  - {name: base, tail: [0, 0, 0.3]}
  - {name: forearm, parent: base, at: [0, 0, 0.3], tail: [0, 0, 0.4], dof: {x: [-90, 90]}}
  - {name: wrist, parent: forearm, at: [0, 0, 0.4], tail: [0, 0, 0.1], dof: {x: [-90, 90]}}
  - {name: gripper, parent: wrist, at: [0, 0, 0], tail: [0, 0, 0.1], dof: {ty: [0, 0.04]}}
parts:
  - {name: base_link, bone: base, cylinder: {radius: 0.1}}
  - {name: forearm_link, bone: forearm, cylinder: {radius: 0.06}}
  - {name: wrist_link, bone: wrist, sphere: {radius: 0.05}}
  - {name: finger, bone: gripper, box: {size: [0.16, 0.2, 0.02]}, at: [0, -0.02, 0]}
"""


def test_welded_non_adjacent_parts_are_warned_and_union_false_silences_it(tmp_path):
    """A gripper reaching back into the forearm (not its parent): the warning names both parts
    and suggests `union: false`; with it, the finger is its own shell bound to the gripper."""
    spec = tmp_path / "arm.yaml"
    spec.write_text(GRIPPER_IN_FOREARM)
    res = run_rigc("compile", spec, "-o", tmp_path / "arm.usda")
    assert res.returncode == 0, res.stderr
    overlaps = [line for line in res.stderr.splitlines() if "not parent and child" in line]
    assert len(overlaps) == 1, res.stderr
    assert (
        "warning: part 'finger' (bone 'gripper') overlaps part 'forearm_link' (bone 'forearm') at rest"
        in overlaps[0]
    )
    assert overlaps[0].endswith("give one of them 'union: false'")
    spec.write_text(GRIPPER_IN_FOREARM.replace("at: [0, -0.02, 0]}", "at: [0, -0.02, 0], union: false}"))
    res = run_rigc("compile", spec, "-o", tmp_path / "arm.usda")
    assert res.returncode == 0 and "not parent and child" not in res.stderr and "finger" not in res.stderr
    compiled = compile_rig(load_rig(spec))
    finger = compiled.rig.parts.index(next(p for p in compiled.rig.parts if p.name == "finger"))
    own = np.unique(compiled.faces[compiled.part_faces(finger)])
    assert len(own) == 8, "the box keeps its 8 corners: not cut by the union"
    assert (compiled.joint_of_vertex[own] == compiled.rig.joint_index("gripper")).all()
    others = np.unique(np.delete(compiled.faces, compiled.part_faces(finger), axis=0))
    assert not np.intersect1d(own, others).size, "its own shell: no vertex shared with another part"


MINI = """<?xml version="1.0"?>
<robot name="mini-bot">
  <link name="1base"><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual></link>
  <link name="arm"><visual><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.03" length="0.4"/></geometry></visual></link>
  <link name="twin"><visual><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.03" length="0.4"/></geometry></visual></link>
  <joint name="joint-1" type="revolute">
    <parent link="1base"/><child link="arm"/><origin xyz="0.3 0 0.05" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/><limit lower="-10" upper="10" effort="1" velocity="1"/>
  </joint>
  <joint name="joint-2" type="revolute">
    <parent link="1base"/><child link="twin"/><origin xyz="-0.3 0 0.05"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="joint-1" multiplier="-2" offset="0.5"/>
  </joint>
</robot>
"""


def test_importer_names_limits_and_mimic(tmp_path):
    """The contract's renaming, a multi-turn revolute range (+-10 rad = +-573 degrees), a 90
    degree pitch in a joint origin, and a mimic joint imported as its own joint with a comment."""
    source = tmp_path / "mini.urdf"
    source.write_text(MINI)
    res = run_rigc("import", "urdf", source, "-o", tmp_path / "mini.yaml")
    assert res.returncode == 0, res.stderr
    text = (tmp_path / "mini.yaml").read_text()
    assert "name: mini_bot" in text and "- name: _1base" in text and "- name: joint_1" in text
    assert "dof: {x: [-572.9577951308232, 572.9577951308232]}" in text
    assert "# mimics 'joint-1' in the URDF (value = -2 * q + 0.5); set both in a pose" in text
    rig = load_rig(tmp_path / "mini.yaml")
    assert [p.name for p in rig.parts] == ["_1base", "arm", "twin"]
    # the arm turns about the URDF axis (0 1 0 in its pitched frame = model +Y): the rig's +X
    skel = compile_rig(rig).skeleton
    np.testing.assert_allclose(skel.rest_world[rig.joint_index("joint_1"), :3, 0], [0, 1, 0], atol=1e-12)


def test_importer_refuses_planar_joints(tmp_path):
    source = tmp_path / "planar.urdf"
    source.write_text(
        MINI.replace(
            'type="revolute">\n    <parent link="1base"/><child link="twin"/>',
            'type="planar">\n    <parent link="1base"/><child link="twin"/>',
        )
    )
    res = run_rigc("import", "urdf", source, "-o", tmp_path / "planar.yaml")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert (
        "joint 'joint-2' is planar; rigc imports revolute, continuous, prismatic and fixed joints"
        in res.stderr
    )


def test_importer_names_a_nameless_robot_and_refuses_a_fragment_and_other_xml(tmp_path):
    """xacro output without a robot name imports under the file's stem (with a warning); a
    gripper meant to hang on another robot's link, and SDF, are refused with what to do."""
    nameless = tmp_path / "arm_only.urdf"
    nameless.write_text(MINI.replace('<robot name="', '<robot nick="', 1))
    res = run_rigc("import", "urdf", nameless, "-o", tmp_path / "arm_only.yaml")
    assert res.returncode == 0, res.stderr
    assert f"{nameless}:0:0: warning: its <robot> has no name; the spec names it 'arm_only'" in res.stderr
    assert "\nname: arm_only\n" in (tmp_path / "arm_only.yaml").read_text()
    fragment = tmp_path / "gripper.urdf"
    fragment.write_text(
        '<robot name="gripper"><link name="base"/>'
        '<joint name="mount" type="fixed"><parent link="left_hand"/><child link="base"/></joint></robot>'
    )
    res = run_rigc("import", "urdf", fragment, "-o", tmp_path / "gripper.yaml")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert (
        f"error: {fragment}: URDF robot 'gripper': joint 'mount' names parent link 'left_hand', which the file does not define"
        in res.stderr
    )
    assert not (tmp_path / "gripper.yaml").exists()
    sdf = tmp_path / "model.urdf"
    sdf.write_text('<sdf version="1.6"><model name="m"/></sdf>')
    res = run_rigc("import", "urdf", sdf)
    assert res.returncode == 2 and "its root element is <sdf>, not <robot>" in res.stderr


def test_a_frame_a_hair_off_gimbal_lock_imports(tmp_path):
    """Kinova Movo's collision frames come out 1.8e-9 rad short of 90 degrees of pitch, where
    scipy's Euler angles drop the third angle (1.8e-9 off, over the importer's 1e-9): the
    importer's own decomposition rebuilds the rotation, and the part sits where the URDF puts it."""
    from scipy.spatial.transform import Rotation

    urdf = tmp_path / "tilted.urdf"
    rpy = (0.0, math.pi / 2 - 1.8e-9, math.pi / 2)  # scipy's angles: 1.8e-9 off
    urdf.write_text(
        '<robot name="tilted"><link name="base"><visual>'
        f'<origin rpy="{rpy[0]!r} {rpy[1]!r} {rpy[2]!r}"/>'
        '<geometry><box size="0.4 0.2 0.1"/></geometry></visual></link></robot>'
    )
    out = tmp_path / "tilted.yaml"
    res = run_rigc("import", "urdf", urdf, "-o", out)
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
    rotate = next(line for line in out.read_text().splitlines() if line.startswith("    rotate: "))
    angles = [float(v) for v in rotate.split("[", 1)[1].rstrip("]").split(",")]
    urdf_rotation = (
        Rotation.from_euler("XYZ", [0, 0, 0]).as_matrix() @ Rotation.from_euler("xyz", rpy).as_matrix()
    )
    spec_rotation = Rotation.from_euler("xyz", angles, degrees=True).as_matrix()
    assert np.abs(spec_rotation - urdf_rotation).max() < 1e-12
    assert run_rigc("compile", out, "-o", tmp_path / "tilted.usda").returncode == 0


def test_import_cli_expands_xacro(tmp_path):
    """Franka's own panda.urdf.xacro (upstream franka_ros): expanded with the package given by
    --package and the hand asked for by --xacro-arg; the spec names both and compiles. Without
    the package, an unknown macro or a plain URDF given an arg: exit 2 with what to do."""
    from robot_support import ROBOTS_DIR

    home = tmp_path / "franka_description"
    shutil.copytree(ROBOTS_DIR / "panda", home)
    xacro = home / "robots" / "panda" / "panda.urdf.xacro"
    res = run_rigc(
        "import", "urdf", xacro, "--geometry", "collision", "--package", f"franka_description={home}",
        "--xacro-arg", "hand=true", cwd=tmp_path,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    text = (tmp_path / "panda.yaml").read_text()  # named after the description, not panda.urdf
    assert text.startswith(
        "# rigc spec imported from URDF panda.urdf.xacro, xacro arg hand=true (robot 'panda', collision geometry)"
    )
    assert "name: panda_finger_joint1" in text and "name: panda_joint7" in text
    assert run_rigc("compile", "panda.yaml", "-o", "panda.usda", cwd=tmp_path).returncode == 0
    res = run_rigc("import", "urdf", xacro, "-o", tmp_path / "nopkg.yaml")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert (
        "xacro could not expand it: it asks for $(find franka_description); pass --package franka_description=DIR"
        in res.stderr
    )
    bad = tmp_path / "bad.urdf.xacro"
    bad.write_text('<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r"><xacro:gripper/></robot>')
    res = run_rigc("import", "urdf", bad, "-o", tmp_path / "bad.yaml")
    assert (
        res.returncode == 2 and "xacro could not expand it: unknown macro name: xacro:gripper" in res.stderr
    )
    plain = ROBOTS_DIR / "panda" / "urdf" / "panda_arm_hand.urdf"
    res = run_rigc("import", "urdf", plain, "--xacro-arg", "hand=true", "-o", tmp_path / "plain.yaml")
    assert res.returncode == 2 and "--xacro-arg is for .xacro files" in res.stderr
    assert not any((tmp_path / n).exists() for n in ("nopkg.yaml", "bad.yaml", "plain.yaml"))


def test_import_xacro_args_and_packages_as_a_user_types_them(tmp_path):
    """xacro's own NAME:=VALUE works like NAME=VALUE; an arg the description does not declare
    is an error naming the args it does (xacro would silently use the default); a relative
    --package folder means the same for $(find) as for package:// (from where rigc runs); a
    package missing deep inside a property a macro evaluates is named plainly; a newline in an
    arg cannot leave the spec's first-line comment."""
    from robot_support import ROBOTS_DIR

    shutil.copytree(ROBOTS_DIR / "panda", tmp_path / "franka_description")
    xacro = Path("franka_description") / "robots" / "panda" / "panda.urdf.xacro"
    common = (
        "import",
        "urdf",
        xacro,
        "--geometry",
        "collision",
        "--package",
        "franka_description=franka_description",
    )
    res = run_rigc(*common, "--xacro-arg", "hand:=true", "-o", "colon.yaml", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "name: panda_finger_joint1" in (tmp_path / "colon.yaml").read_text()
    res = run_rigc(*common, "--xacro-arg", "hnad=true", "-o", "typo.yaml", cwd=tmp_path)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert (
        "--xacro-arg hnad: the description declares no such arg (its args: arm_id, gazebo, hand,"
        in res.stderr
    )
    res = run_rigc(
        *common,
        "--xacro-arg",
        "hand=true",
        "--xacro-arg",
        "arm_id=pa\nname: x",
        "-o",
        "nl.yaml",
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    first, second = (tmp_path / "nl.yaml").read_text().splitlines()[:2]
    assert "xacro arg arm_id=pa\\x0aname: x" in first and second == "rigc: 1"
    nested = tmp_path / "nested.urdf.xacro"
    nested.write_text(
        '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r">'
        '<xacro:property name="p" value="$(find nopkg)"/>'
        '<xacro:macro name="m" params="q:=${p}"><link name="base"/></xacro:macro><xacro:m/></robot>'
    )
    assert _refused(nested).endswith(
        "xacro could not expand it: it asks for $(find nopkg); pass --package nopkg=DIR (the package's folder)"
    )
    assert not (tmp_path / "typo.yaml").exists()


def test_description_stem_keeps_the_name_dots():
    for name, stem in (
        ("panda.urdf.xacro", "panda"),
        ("panda.xacro", "panda"),
        ("robot.v2.xacro", "robot.v2"),
        ("robot.v2.urdf", "robot.v2"),
        ("robot.v2.URDF.xacro", "robot.v2"),
    ):
        assert description_stem(Path(name)) == stem, name


def test_a_limit_without_lower_or_upper_takes_urdfs_default_and_renames_are_said(tmp_path):
    """URDF's lower and upper are optional (0 by default): such a joint imports, with a warning;
    a joint whose name is taken (by the root link) or not an identifier is renamed with one."""
    urdf = tmp_path / "lim.urdf"
    urdf.write_text(
        '<?xml version="1.0"?>\n<robot name="lim">\n'
        '  <link name="base"><visual><geometry><box size="0.2 0.2 0.2"/></geometry></visual></link>\n'
        '  <link name="a"><visual><origin xyz="0 0 0.3"/><geometry><box size="0.1 0.1 0.3"/></geometry></visual></link>\n'
        '  <link name="b"><visual><origin xyz="0 0 0.3"/><geometry><box size="0.1 0.1 0.3"/></geometry></visual></link>\n'
        '  <joint name="base" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.1"/>'
        '<axis xyz="0 1 0"/><limit effort="1" velocity="1" upper="1"/></joint>\n'
        '  <joint name="k\u00fc" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0 0 0.5"/>'
        '<axis xyz="0 1 0"/><limit effort="1" velocity="1"/></joint>\n</robot>\n'
    )
    res = run_rigc("import", "urdf", urdf, "-o", tmp_path / "lim.yaml")
    assert res.returncode == 0, res.stderr
    assert "joint 'base': its <limit> has no lower; URDF's default 0 is used" in res.stderr
    assert "its <limit> has no lower and upper; URDF's default 0 is used" in res.stderr
    assert "URDF joint 'base' is 'base_1' in the spec (its name is taken by the root link" in res.stderr
    assert "URDF joint 'k\u00fc' is 'k_' in the spec (a rigc name is letters, digits and _)" in res.stderr
    rig = load_rig(tmp_path / "lim.yaml")
    assert rig.joints[rig.joint_index("base_1")].limits[0] == (0.0, pytest.approx(57.29577951308232))
    assert rig.joints[rig.joint_index("k_")].slides[0] == (0.0, 0.0)
    urdf.write_text(urdf.read_text().replace('<limit effort="1" velocity="1"/>', ""))
    res = run_rigc("import", "urdf", urdf, "-o", tmp_path / "lim.yaml")
    assert res.returncode == 2 and "prismatic joint 'k\u00fc' has no <limit> (URDF requires one" in res.stderr


def test_import_leaves_no_probe_file_and_refuses_a_missing_folder_up_front(tmp_path):
    """The overlap probe was a tmp*.yaml written into the output folder (a traceback in a
    read-only one); it is compiled from the text now."""
    source = tmp_path / "mini.urdf"
    source.write_text(MINI)
    out = tmp_path / "out"
    out.mkdir()
    res = run_rigc("import", "urdf", source, "-o", out / "mini.yaml")
    assert res.returncode == 0, res.stderr
    assert sorted(p.name for p in out.iterdir()) == ["mini.yaml"]
    res = run_rigc("import", "urdf", source, "-o", tmp_path / "nowhere" / "mini.yaml")
    assert (
        res.returncode == 2
        and "does not exist; create it first" in res.stderr
        and "Traceback" not in res.stderr
    )


def test_a_package_uri_with_an_empty_host_names_its_package_by_the_first_folder(tmp_path):
    """Talos (example-robot-data) writes package:///talos_data/meshes/...: read as
    package://talos_data/meshes/..., as Pinocchio does (was: 'is in package ''; pass --package
    =DIR', advice the option itself refuses)."""
    from robot_support import ROBOTS_DIR

    shutil.copytree(ROBOTS_DIR / "abb_irb1600", tmp_path / "abb")
    mesh = "meshes/irb1600/visual/link_5.stl"
    urdf = tmp_path / "abb" / "slashes.urdf"
    tool = f'<visual><geometry><mesh filename="package:///abb_support/{mesh}"/></geometry></visual>'
    urdf.write_text(_base_and_tool("slashes", tool))
    out = tmp_path / "abb" / "slashes.yaml"
    res = run_rigc("import", "urdf", urdf, "-o", out, "--package", f"abb_support={urdf.parent}")
    assert res.returncode == 0, res.stderr
    assert f'file: "{mesh}"' in out.read_text()


@pytest.mark.parametrize("kind", ["link", "joint"])
def test_a_link_or_joint_defined_twice_is_refused(tmp_path, kind):
    """Two <link name="tool"> became two parts on one joint, silently (ROS refuses the file)."""
    text = _base_and_tool("twice", '<visual><geometry><sphere radius="0.05"/></geometry></visual>')
    if kind == "link":
        text = text.replace(
            "</robot>",
            '<link name="tool"><visual><geometry><box size="1 1 1"/></geometry></visual></link></robot>',
        )
    else:
        text = text.replace(
            "</robot>",
            '<link name="tip"/><joint name="flange" type="fixed"><parent link="tool"/><child link="tip"/></joint></robot>',
        )
    urdf = tmp_path / "twice.urdf"
    urdf.write_text(text)
    res = run_rigc("import", "urdf", urdf, "-o", tmp_path / "twice.yaml")
    name = "tool" if kind == "link" else "flange"
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert f"{kind} '{name}' is defined more than once; give each {kind} its own name" in res.stderr
    assert not (tmp_path / "twice.yaml").exists()


def test_an_axis_not_of_unit_length_and_a_mimic_of_no_joint_are_said(tmp_path):
    """yourdfpy slides a prismatic joint by q * axis, KDL and rigc by q along the unit axis: a
    pose author must know which (7 mm apart at 0.02 for axis 0 1 1). Alex's hands mimic joints
    the file does not have: the comment named them, nothing warned."""
    text = _base_and_tool("axes", '<visual><geometry><sphere radius="0.05"/></geometry></visual>')
    text = text.replace('type="revolute"', 'type="prismatic"').replace(
        '<axis xyz="0 0 1"/>', '<axis xyz="0 1 1"/>'
    )
    text = text.replace("</joint>", '<mimic joint="index_q1" multiplier="1"/></joint>')
    urdf = tmp_path / "axes.urdf"
    urdf.write_text(text)
    res = run_rigc("import", "urdf", urdf, "-o", tmp_path / "axes.yaml")
    assert res.returncode == 0, res.stderr
    assert (
        "URDF joint 'flange': its axis [0, 1, 1] is not of unit length (1.4142135623730951); rigc uses it "
        "normalised, so a pose value is the joint's angle or distance along the unit axis" in res.stderr
    )
    assert "URDF joint 'flange' mimics 'index_q1', which the robot does not have" in res.stderr


def test_a_floating_joint_from_an_empty_world_link_becomes_the_root(tmp_path):
    """Unitree's G1 files (for MuJoCo), Drake's exports: `world` -> floating -> pelvis. That joint is
    what rigc's root is: the pelvis becomes the root where the joint's origin puts it, free to turn;
    a floating joint anywhere else is refused with what to do."""
    body = '<visual><geometry><box size="0.3 0.2 0.1"/></geometry></visual>'
    thigh = '<visual><geometry><sphere radius="0.05"/></geometry></visual>'
    urdf = tmp_path / "floater.urdf"
    urdf.write_text(
        '<robot name="floater"><link name="world"/>'
        '<joint name="base" type="floating"><parent link="world"/><child link="pelvis"/>'
        '<origin xyz="0 0 0.8"/></joint>'
        f'<link name="pelvis">{body}</link><link name="thigh">{thigh}</link>'
        '<joint name="hip" type="revolute"><parent link="pelvis"/><child link="thigh"/><origin xyz="0 0.1 -0.05"/>'
        '<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    out = tmp_path / "floater.yaml"
    res = run_rigc("import", "urdf", urdf, "-o", out)
    assert res.returncode == 0, res.stderr
    assert (
        "URDF joint 'base' is floating from link 'world', which holds nothing: link 'pelvis' is the spec's root"
        in res.stderr
    )
    rig = load_rig(out)
    assert [j.name for j in rig.joints] == ["pelvis", "hip"]
    assert rig.heads[0] == pytest.approx((0, 0, 0.8)) and rig.heads[1] == pytest.approx((0, 0.1, 0.75))
    assert rig.joints[0].limits_record()["x"] == [-180, 180]
    # below a link with geometry it is not the root: refused, saying what would do
    urdf.write_text(urdf.read_text().replace('<link name="world"/>', f'<link name="world">{thigh}</link>'))
    res = run_rigc("import", "urdf", urdf, "-o", out)
    assert (
        res.returncode == 2
        and "a floating joint is what rigc's root is: make its child the URDF's root link" in res.stderr
    )
