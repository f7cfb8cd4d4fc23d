"""The compiled mesh and its USD/OBJ outputs, for every example and for random rigs."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from support import RIGC, assert_same_bytes_in_two_processes, bench_gen, run_rigc, usdskel_posed

from rigc.backends import write_outputs
from rigc.backends.obj import shortest_digits, vertex_lines
from rigc.compiler import compile_rig
from rigc.frontend import load_rig
from rigc.geometry.parts import build_part_solids
from rigc.golden.fingerprint import model_size
from rigc.meshes.formats import read_mesh

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))


@pytest.fixture(scope="module", params=EXAMPLES, ids=lambda p: p.stem)
def compiled(request):
    return compile_rig(load_rig(request.param))


def union_volume(rig) -> float:
    """The volume of manifold3d's own (double precision) union of the rig's part solids."""
    from manifold3d import Manifold, OpType

    from rigc.geometry.skeleton import compute_skeleton

    return Manifold.batch_boolean(build_part_solids(rig, compute_skeleton(rig)), OpType.Add).volume()


def assert_closed_manifold(
    points: np.ndarray, faces: np.ndarray, exact_volume: float, slivers_allowed: bool = False
) -> None:
    """Closed, consistently and outward wound, accepted by manifold3d, and the union itself:
    its volume is that of manifold3d's double-precision union (no triangle dropped or moved)."""
    from manifold3d import Error, Manifold, Mesh

    mesh = trimesh.Trimesh(points, faces, process=False)
    assert mesh.is_watertight, "mesh has boundary or non-manifold edges"
    assert mesh.is_winding_consistent, "mesh winding is inconsistent"
    assert mesh.volume > 0, "mesh is wound inside out"
    assert abs(mesh.volume - exact_volume) <= 1e-6 * exact_volume, (mesh.volume, exact_volume)
    # manifold3d must accept it. (Not compared by volume: importing a float32 mesh, manifold3d
    # simplifies at 1e-6 of its size and can move real geometry, elalish/manifold#1744.)
    solid = Manifold(Mesh(vert_properties=np.array(points, np.float32), tri_verts=np.array(faces, np.uint32)))
    assert solid.status() == Error.NoError
    if not slivers_allowed:
        heights = 2 * mesh.area_faces / mesh.edges_unique_length[mesh.faces_unique_edges].max(axis=1)
        assert heights.min() > 1e-11 * np.linalg.norm(mesh.extents), "a zero-area (degenerate) triangle"


def expected_binding(c) -> np.ndarray:
    """The seam rule, written out per vertex (a slow, independent reference)."""
    joints = c.rig.joints
    depth = c.skeleton.depth
    bone_of_face = np.array([c.rig.parts[p].bone for p in c.face_part])
    candidates: list[set[int]] = [set() for _ in range(len(c.points))]
    for f, tri in enumerate(c.faces):
        for v in tri:
            candidates[v].add(int(bone_of_face[f]))
    return np.array([min(cands, key=lambda j: (depth[j], joints[j].spec_index)) for cands in candidates])


def test_examples_exist():
    names = {p.stem for p in EXAMPLES}
    assert {"snake", "biped", "quadruped", "robot_arm", "obj_parts"} <= names


def test_mesh_is_closed_manifold(compiled):
    assert_closed_manifold(compiled.points, compiled.faces, union_volume(compiled.rig))


def test_every_vertex_bound_once_by_seam_rule(compiled):
    assert compiled.joint_of_vertex.shape == (len(compiled.points),)
    assert compiled.joint_of_vertex.min() >= 0 and compiled.joint_of_vertex.max() < len(compiled.rig.joints)
    np.testing.assert_array_equal(compiled.joint_of_vertex, expected_binding(compiled))


def test_every_triangle_has_a_part(compiled):
    assert compiled.face_part.shape == (len(compiled.faces),)
    assert set(np.unique(compiled.face_part)) <= set(range(len(compiled.rig.parts)))


def test_usd_validators_and_skinning(compiled, tmp_path):
    from pxr import Usd, UsdGeom, UsdShade, UsdSkel, UsdValidation

    path = tmp_path / "asset.usda"
    write_outputs(compiled, [path])
    stage = Usd.Stage.Open(str(path))
    ctx = UsdValidation.ValidationContext(
        ["UsdCoreValidators", "UsdGeomValidators", "UsdSkelValidators", "UsdShadeValidators"], False
    )
    errors = [e.GetErrorAsString() for e in ctx.Validate(stage)]
    assert errors == []

    rig = compiled.rig
    assert stage.GetDefaultPrim().GetName() == rig.name
    assert UsdGeom.GetStageUpAxis(stage) == rig.up_axis
    assert stage.GetEndTimeCode() == len(rig.poses) and stage.GetStartTimeCode() == 0
    assert stage.GetTimeCodesPerSecond() == 24 and stage.GetFramesPerSecond() == 24
    assert UsdGeom.GetStageMetersPerUnit(stage) == rig.meters_per_unit
    assert Usd.ModelAPI(stage.GetDefaultPrim()).GetKind() == "component"
    assert stage.GetDefaultPrim().IsA(UsdSkel.Root)
    # the layer is authored as Sdf specs: the schemas must still see their API schemas applied
    body_prim, skel_prim = (stage.GetPrimAtPath(f"/{rig.name}/{n}") for n in ("Body", "Skeleton"))
    assert body_prim.HasAPI(UsdSkel.BindingAPI) and body_prim.HasAPI(UsdShade.MaterialBindingAPI)
    assert skel_prim.HasAPI(UsdSkel.BindingAPI) and skel_prim.IsA(UsdSkel.Skeleton)
    limits = skel_prim.GetCustomDataByKey("rigc:limits")
    assert set(limits) == {j.name for j in rig.joints}
    anim = UsdSkel.Animation(stage.GetPrimAtPath(f"/{rig.name}/Skeleton/Poses"))
    assert anim.GetTranslationsAttr().GetTimeSamples() == list(range(len(rig.all_poses())))
    family = UsdGeom.Subset.GetFamilyType(UsdGeom.Imageable(body_prim), "materialBind")
    assert family == UsdGeom.Tokens.partition
    assert dict(stage.GetRootLayer().customLayerData["rigc:poses"]) == {
        p.name: k for k, p in enumerate(rig.all_poses())
    }
    skel = UsdSkel.Skeleton(stage.GetPrimAtPath(f"/{rig.name}/Skeleton"))
    assert list(skel.GetJointsAttr().Get()) == rig.joint_paths()
    assert UsdSkel.Topology(skel.GetJointsAttr().Get()).Validate()[0]
    body = stage.GetPrimAtPath(f"/{rig.name}/Body")
    binding = UsdSkel.BindingAPI(body)
    indices = binding.GetJointIndicesPrimvar()
    weights = binding.GetJointWeightsPrimvar()
    assert indices.GetInterpolation() == "vertex" and indices.GetElementSize() == 1
    np.testing.assert_array_equal(np.array(indices.Get()), compiled.joint_of_vertex)
    np.testing.assert_array_equal(np.array(weights.Get()), np.ones(len(compiled.points)))
    subsets = UsdGeom.Subset.GetAllGeomSubsets(UsdGeom.Imageable(body))
    assert {s.GetPrim().GetName() for s in subsets} == {
        rig.parts[k].name for k in np.unique(compiled.face_part)
    }

    tol = 1e-5 * model_size(compiled)
    for pose, pts in zip(rig.all_poses(), usdskel_posed(path, rig.name, len(rig.all_poses())), strict=True):
        np.testing.assert_allclose(pts, compiled.posed_points(pose), atol=tol, err_msg=f"pose {pose.name}")


def test_obj_output_groups_and_pose(compiled, tmp_path):
    obj = tmp_path / "asset.obj"
    pose = compiled.rig.poses[0].name
    write_outputs(compiled, [obj], pose=pose)
    text = obj.read_text()
    verts = np.array([line.split()[1:] for line in text.splitlines() if line.startswith("v ")], float)
    posed = compiled.posed_points(pose).astype(np.float32)  # float64 posed: written as float32
    assert np.array_equal(verts.astype(np.float32), posed), "lossless, posed too"
    groups = [line.split()[1] for line in text.splitlines() if line.startswith("g ")]
    assert groups == [p.name for k, p in enumerate(compiled.rig.parts) if (compiled.face_part == k).any()]
    assert sum(line.startswith("f ") for line in text.splitlines()) == len(compiled.faces)
    mtl = (tmp_path / "asset.mtl").read_text()
    assert all(f"newmtl {p.name}" in mtl for p in compiled.rig.parts)


@pytest.mark.parametrize(
    "spec", [p for p in EXAMPLES if p.stem in ("biped", "obj_parts")], ids=lambda p: p.stem
)
def test_byte_identical_across_processes(spec, tmp_path):
    assert_same_bytes_in_two_processes(spec, tmp_path, (".usda", ".usdc", ".obj"))


def test_usdc_of_a_large_rig_identical_across_processes(tmp_path):
    """A .usdc stores each spec's fields in the order they were authored; the looks once came
    from `Sdf.CopySpec`, whose field order varies between processes, and the 100k bench
    centipede's .usdc then differed in about a third of the runs (its text never did)."""
    spec, _ = bench_gen().write_size("100k", tmp_path / "spec")
    assert_same_bytes_in_two_processes(spec, tmp_path, (".usdc",), processes=4)


def test_compile_cli_summary_and_default_output(tmp_path):
    spec = ROOT / "examples" / "snake.yaml"
    res = run_rigc("compile", str(spec), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "snake.usda").is_file()
    assert "joints" in res.stderr and "triangles" in res.stderr and "snake.usda" in res.stderr
    quiet = run_rigc("compile", str(spec), "-q", cwd=tmp_path)
    assert quiet.returncode == 0 and quiet.stderr == ""


def test_failed_compile_leaves_no_output(tmp_path):
    good = tmp_path / "out.usda"
    good.write_text("stale")
    bad = tmp_path / "bad.yaml"
    bad.write_text("rigc: 1\nname: x\nskeleton:\n  - name: a\nparts:\n  - bone: b\n    sphere: {radius: 1}\n")
    res = run_rigc("compile", str(bad), "-o", str(good))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert not good.exists()
    assert list(tmp_path.iterdir()) == [bad]


def test_bad_output_extension_is_usage_error(tmp_path):
    res = run_rigc("compile", str(ROOT / "examples" / "snake.yaml"), "-o", str(tmp_path / "x.fbx"))
    assert res.returncode == 2 and "unknown extension" in res.stderr and "Traceback" not in res.stderr


def test_outputs_the_file_system_will_not_take_are_one_line_usage_errors(tmp_path):
    """Each of these once ended in a traceback and exit 1 (or a rename that found nothing and
    took an existing output with it): now exit 2 with one line naming the output, before any work."""
    snake = ROOT / "examples" / "snake.yaml"
    (tmp_path / "dir.usda").mkdir()
    (tmp_path / "file").write_text("")
    cases = [
        (("-o", "a.usda", "-o", "./a.usda"), "output 'a.usda' is given twice; name each output once"),
        (
            ("-o", "a.obj", "-o", "a.OBJ"),
            "outputs 'a.obj' and 'a.OBJ' both write 'a.mtl'; name each output once",
        ),
        (("-o", "dir.usda"), "output 'dir.usda' is a folder; name a file"),
        (("-o", "file/x.usda"), "output folder 'file' is not a folder"),
        (("--depfile", "nowhere/x.d"), "--depfile folder 'nowhere' does not exist; create it first"),
    ]
    for args, message in cases:
        res = run_rigc("compile", snake, *args, cwd=tmp_path)
        assert res.returncode == 2 and res.stderr == f"error: rigc compile: {message}\n", (args, res.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dir.usda", "file"]  # nothing written
    golden = tmp_path / "golden"
    assert run_rigc("check", snake, "--golden", golden, "--update", "-q").returncode == 0
    res = run_rigc("check", snake, "--golden", golden, "--junit", tmp_path / "nowhere" / "j.xml")
    assert res.returncode == 2 and res.stderr.endswith(
        "--junit folder '" + str(tmp_path / "nowhere") + "' does not exist; create it first\n"
    )
    bent = tmp_path / "bent.yaml"
    bent.write_text(snake.read_text().replace("seg01: {z: 30, x: -4}", "seg01: {z: 40, x: -4}"))
    res = run_rigc("check", bent, "--golden", golden, "--report", tmp_path / "file")
    assert (
        res.returncode == 2
        and f"cannot make the folder {tmp_path / 'file'}: a file of that name is there" in res.stderr
    )
    assert "Traceback" not in res.stderr


@pytest.mark.skipif(
    not hasattr(os, "geteuid") or os.geteuid() != 0 or shutil.which("setpriv") is None,
    reason="needs root and setpriv to run as another user",
)
def test_a_read_only_folder_is_a_usage_error_for_every_writer():
    import tempfile

    with tempfile.TemporaryDirectory(prefix="rigc-ro-") as top:  # (pytest's tmp folders are root's alone)
        top = Path(top)
        top.chmod(0o755)
        snake = top / "snake.yaml"
        snake.write_text((ROOT / "examples" / "snake.yaml").read_text())
        locked = top / "locked"
        locked.mkdir(mode=0o555)
        locked.chmod(0o555)
        nobody = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", *RIGC]
        for args, message in [
            (
                ("compile", snake, "-o", locked / "x.usda"),
                f"error: rigc compile: output folder '{locked}' is not writable",
            ),
            (("compile", snake), "error: rigc compile: output folder '.' is not writable"),  # ./snake.usda
            (
                ("render", snake, "-o", locked / "x.png"),
                f"error: cannot write {locked / 'x.png'}: could not create the file",
            ),
        ]:
            res = subprocess.run([*nobody, *map(str, args)], capture_output=True, text=True, cwd=locked)
            assert res.returncode == 2 and res.stderr.startswith(message), (args, res.stderr)
        assert list(locked.iterdir()) == []


def test_usdz_is_byte_identical_at_any_time_and_in_any_time_zone(tmp_path):
    """The package's zip entry took the inner file's modification time: two compiles a second
    apart differed in bytes 11 and 80010."""
    snake = ROOT / "examples" / "snake.yaml"
    assert run_rigc("compile", snake, "-q", "-o", tmp_path / "a.usdz").returncode == 0
    time.sleep(2.1)  # zip times have a resolution of 2 s
    env = {**os.environ, "TZ": "America/New_York"}
    assert run_rigc("compile", snake, "-q", "-o", tmp_path / "b.usdz", env=env).returncode == 0
    assert (tmp_path / "a.usdz").read_bytes() == (tmp_path / "b.usdz").read_bytes()


def test_unknown_pose_is_usage_error(tmp_path):
    res = run_rigc(
        "compile", str(ROOT / "examples" / "snake.yaml"), "--pose", "nope", "-o", str(tmp_path / "x.obj")
    )
    assert res.returncode == 2 and "no pose 'nope'" in res.stderr


def write_spec(tmp_path: Path, spec: dict, name: str = "spec.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


FLOATING = """\
rigc: 1
name: w
skeleton:
  - {name: a, tail: [0, 1, 0]}
  - {name: b, parent: a, at: [0, 1, 0]}
parts:
  - {bone: a, name: body, capsule: {radius: 0.3}}
  - {bone: b, name: cap, sphere: {radius: 0.3}}
  - {bone: a, name: core, sphere: {radius: 0.1}, at: [0, 0.5, 0]}
  - {bone: b, name: moon, sphere: {radius: 0.1}, at: [3, 0, 0]}
"""


def test_floating_and_hidden_parts_warn(tmp_path):
    path = tmp_path / "spec.yaml"
    path.write_text(FLOATING)
    res = run_rigc("compile", str(path), "-o", str(tmp_path / "w.usda"))
    assert res.returncode == 0, res.stderr
    lines = [line for line in res.stderr.splitlines() if ": warning: " in line]
    assert len(lines) == 2, lines
    assert lines[0].startswith(f"{path}:9:5: warning: part 'core' lies wholly inside"), lines
    assert lines[1].startswith(f"{path}:10:5: warning: part 'moon' touches no other part"), lines


def test_obj_part_open_mesh_is_clear_error(tmp_path):
    (tmp_path / "open.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\n")
    spec = {
        "rigc": 1,
        "name": "o",
        "skeleton": [{"name": "a"}],
        "parts": [{"bone": "a", "mesh": {"file": "open.obj"}}],
    }
    path = write_spec(tmp_path, spec)
    res = run_rigc("compile", str(path), "-o", str(tmp_path / "o.usda"))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "open.obj" in res.stderr and "3 boundary edges" in res.stderr
    assert not (tmp_path / "o.usda").exists()


def test_obj_part_textured_and_quads(tmp_path):
    """A textured OBJ (mtllib naming an image) must load geometry only, never need Pillow."""
    (tmp_path / "cube.mtl").write_text("newmtl skin\nmap_Kd skin.png\n")
    cube = "mtllib cube.mtl\nusemtl skin\n"
    cube += "".join(f"v {x} {y} {z}\n" for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5))
    cube += "vt 0 0\n"
    quads = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    cube += "".join("f " + " ".join(f"{i}/1" for i in q) + "\n" for q in quads)
    (tmp_path / "cube.obj").write_text(cube)
    spec = {
        "rigc": 1,
        "name": "c",
        "skeleton": [{"name": "a"}],
        "parts": [{"bone": "a", "mesh": {"file": "cube.obj"}}],
    }
    c = compile_rig(load_rig(write_spec(tmp_path, spec)))
    assert len(c.faces) == 12
    assert_closed_manifold(c.points, c.faces, union_volume(c.rig))
    assert abs(trimesh.Trimesh(c.points, c.faces, process=False).volume - 1.0) < 1e-6


def test_every_written_obj_reads_back_to_the_compiled_vertices_exactly(compiled, tmp_path):
    """Lossless OBJ: read back by rigc's own OBJ reader (float64, as most tools parse) and
    rounded to float32, the file gives the compiled points bit for bit, and the faces index them
    (one vertex per compiled vertex: nothing merged or split by the text)."""
    obj = tmp_path / "rest.obj"
    write_outputs(compiled, [obj])
    raw = read_mesh(obj)
    assert raw.vertices.astype(np.float32).tobytes() == np.ascontiguousarray(compiled.points).tobytes()
    assert np.array_equal(raw.faces, compiled.faces)


def test_obj_numbers_are_the_shortest_text_of_each_float32():
    """Each coordinate's text is the shortest that reads back exactly: checked against trying
    every digit count one value at a time (the slow definition), on values of every kind."""
    rng = np.random.default_rng(5)
    x = np.concatenate(
        [
            rng.normal(size=3000) * 10.0 ** rng.integers(-8, 6, 3000),
            [0.0, -0.0, 0.1, 0.5, 1 / 3, 1e-30, -2.5e7, 123456.79, 0.30000001, 3.4e38],
        ]
    ).astype(np.float32)
    digits = shortest_digits(x)
    for value, d in zip(x.tolist(), digits.tolist(), strict=True):
        want = next(k for k in range(1, 10) if np.float32(float(f"%.{k}g" % value)) == np.float32(value))
        assert d == want, (value, d, want)
    text = vertex_lines(x[:3000].reshape(-1, 3))
    back = np.array([line.split()[1:] for line in text.splitlines()], dtype=np.float64).astype(np.float32)
    assert back.tobytes() == x[:3000].reshape(-1, 3).tobytes()
    assert vertex_lines(np.array([[0.1, 0.5, 1 / 3]], np.float32)) == "v 0.1 0.5 0.33333334\n"


def test_shortest_digits_by_arithmetic_agree_with_text_where_it_is_hardest():
    """The integer route (magnitudes 1e-8 .. 1e16) against formatting and parsing every value:
    the floats on both sides of each power of ten (where log10 misses), exact halves (where
    rounding ties go to even), whole binades of integers and halves, the ends of the range."""
    tens = np.float32(10.0) ** np.arange(-12, 19, dtype=np.float32)
    edges = np.concatenate([np.nextafter(tens, np.float32(0)), tens, np.nextafter(tens, np.float32(np.inf))])
    rng = np.random.default_rng(11)
    halves = np.float32(2.0**22) + np.arange(0, 2**22, 97, dtype=np.float32) / 2  # n + 0.5 up to 2^23
    integers = np.float32(2.0**23) + rng.integers(0, 2**24, 40_000).astype(np.float32)
    decimals = (rng.integers(-(10**7), 10**7, 40_000) / 10.0 ** rng.integers(0, 12, 40_000)).astype(
        np.float32
    )
    x = np.concatenate([edges, -edges, halves, integers, decimals, np.float32([1e-8, 9.9999994e-9, 1e16, 0])])
    expected = np.full(len(x), 9)
    for d in range(9, 0, -1):  # the text route, every count on every value
        text = (f"%.{d}g " * len(x)) % tuple(x.astype(np.float64).tolist())
        back = np.fromstring(text, dtype=np.float64, sep=" ").astype(np.float32) == x
        expected[back] = d
    assert np.array_equal(shortest_digits(x), expected)


# --- property test: random rigs ------------------------------------------------------------

shapes = st.sampled_from(["capsule", "cylinder", "box", "sphere"])
coord = st.floats(-0.6, 0.6, allow_nan=False).map(lambda v: round(v, 3))


@st.composite
def random_rigs(draw):
    n = draw(st.integers(1, 7))
    joints = [{"name": "j0", "at": [0, 0, 0], "tail": [0, 1, 0]}]
    for i in range(1, n):
        parent = draw(st.integers(0, i - 1))
        offset = [draw(coord), draw(st.floats(0.3, 1.0).map(lambda v: round(v, 3))), draw(coord)]
        joints.append({"name": f"j{i}", "parent": f"j{parent}", "at": offset})
    parts = []
    for i in range(n):
        for _ in range(draw(st.integers(1, 2))):
            shape = draw(shapes)
            size = draw(st.floats(0.08, 0.5).map(lambda v: round(v, 3)))
            body = (
                {"box": {"size": [size * 2, size * 3, size]}} if shape == "box" else {shape: {"radius": size}}
            )
            part = {"bone": f"j{i}", **body, "segments": draw(st.sampled_from([8, 12, 16]))}
            if draw(st.booleans()):
                part["rotate"] = [draw(st.integers(-90, 90)) for _ in range(3)]
            parts.append(part)
    return {"rigc": 1, "name": "random", "skeleton": joints, "parts": parts}


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(spec=random_rigs())
def test_random_rigs_union_is_closed_and_bound(spec, tmp_path_factory):
    path = write_spec(tmp_path_factory.mktemp("rig"), spec)
    rig = load_rig(path)
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(60)  # "nothing hangs": one random rig must compile well within a minute
    try:
        c = compile_rig(rig)
        from rigc.geometry.skeleton import compute_skeleton

        volumes = [s.volume() for s in build_part_solids(rig, compute_skeleton(rig))]
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    # parts meeting almost flush may keep near-zero-area triangles, and must say so
    near_flush = any(w.code == "part-near-flush" for w in c.warnings)
    assert_closed_manifold(c.points, c.faces, union_volume(rig), slivers_allowed=near_flush)
    np.testing.assert_array_equal(c.joint_of_vertex, expected_binding(c))
    volume = trimesh.Trimesh(c.points, c.faces, process=False).volume
    eps = 1e-4 * max(volumes)
    assert max(volumes) - eps <= volume <= sum(volumes) + eps


@pytest.mark.parametrize("ext", [".usd", ".usdc", ".usdz"])
def test_other_usd_formats_open_and_validate(ext, tmp_path):
    from pxr import Usd, UsdValidation

    compiled = compile_rig(load_rig(ROOT / "examples" / "robot_arm.yaml"))
    path = tmp_path / f"arm{ext}"
    write_outputs(compiled, [path])
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporaries left behind
    if ext in (".usd", ".usdc"):
        assert path.read_bytes()[:8] == b"PXR-USDC"  # crate, USD's default for .usd
    stage = Usd.Stage.Open(str(path))
    assert stage.GetDefaultPrim().GetName() == "robot_arm"
    body = stage.GetPrimAtPath("/robot_arm/Body")
    assert len(body.GetAttribute("points").Get()) == len(compiled.points)
    ctx = UsdValidation.ValidationContext(
        ["UsdCoreValidators", "UsdGeomValidators", "UsdSkelValidators", "UsdShadeValidators"], False
    )
    assert [e.GetErrorAsString() for e in ctx.Validate(stage)] == []


def test_progress_line_only_on_a_terminal(monkeypatch, capsys):
    import io

    from rigc.ci.batch import Progress

    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    tty = Tty()
    monkeypatch.setattr(sys, "stderr", tty)
    p = Progress(3, quiet=False)
    p.done = 1
    p.update("biped.yaml")
    p.finish()
    assert "[1/3] biped.yaml" in tty.getvalue()
    pipe = io.StringIO()
    monkeypatch.setattr(sys, "stderr", pipe)
    for quiet in (False, True):
        q = Progress(3, quiet=quiet)
        q.update("biped.yaml")
        q.finish()
    quiet_tty = Tty()
    monkeypatch.setattr(sys, "stderr", quiet_tty)
    Progress(3, quiet=True).update("x")
    assert pipe.getvalue() == "" and quiet_tty.getvalue() == ""


def test_flush_parts_leave_no_degenerate_triangles(tmp_path):
    """A box side flush with a capsule's tangent: manifold3d's float32 output held zero-area
    slivers here until rigc rebuilt it; the mesh must come out clean."""
    spec = "rigc: 1\nname: flush\nskeleton:\n  - {name: j0, tail: [0, 1, 0]}\nparts:\n  - {bone: j0, box: {size: [0.5, 0.75, 0.25]}, segments: 8}\n  - {bone: j0, capsule: {radius: 0.25}, segments: 8}\n"
    path = tmp_path / "flush.yaml"
    path.write_text(spec)
    c = compile_rig(load_rig(path))
    assert_closed_manifold(c.points, c.faces, union_volume(c.rig))
    assert set(np.unique(c.face_part)) == {0, 1}


def test_same_rig_twice_in_one_process_gives_identical_arrays():
    """Batch compiles run many specs in one process; manifold3d's original ids keep growing
    there, and the output must not depend on them."""
    rig = load_rig(ROOT / "examples" / "quadruped.yaml")
    a, b = compile_rig(rig), compile_rig(rig)
    for name in ("points", "faces", "face_part", "joint_of_vertex"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_nearly_flush_parts_keep_their_volume_and_warn(tmp_path):
    """Two cylinders end to end whose ends miss by ~1e-12 (lengths given to 12 digits): the
    exact union has genuine near-zero-area triangles, and manifold3d's own clean-up of them
    removed 0.4% of the volume. rigc must keep the union's volume and say which parts."""
    from manifold3d import Manifold, OpType

    spec = """rigc: 1
name: near_flush
skeleton:
  - {name: j0, at: [0, 0, 0], tail: [0, 1, 0]}
  - {name: j1, parent: j0, at: [0.0, 1.0, 0.0]}
  - {name: j2, parent: j0, at: [0.0, 1.0, 0.0]}
  - {name: j3, parent: j2, at: [0.0, 1.0, 0.25]}
parts:
  - {bone: j0, capsule: {radius: 0.5}, segments: 8}
  - {bone: j1, capsule: {radius: 0.5}, segments: 8}
  - {bone: j2, cylinder: {radius: 0.5, length: 1.0307764064}, segments: 8}
  - {bone: j2, capsule: {radius: 0.25}, segments: 8}
  - {bone: j3, cylinder: {radius: 0.5, length: 0.515388203202}, segments: 8}
"""
    path = tmp_path / "near_flush.yaml"
    path.write_text(spec)
    rig = load_rig(path)
    c = compile_rig(rig)
    from rigc.geometry.skeleton import compute_skeleton

    exact = Manifold.batch_boolean(build_part_solids(rig, compute_skeleton(rig)), OpType.Add).volume()
    mesh = trimesh.Trimesh(c.points, c.faces, process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert abs(mesh.volume - exact) <= 1e-6 * exact
    near = [w for w in c.warnings if w.code == "part-near-flush"]
    assert near, c.warnings
    assert all(9 <= w.line <= 13 for w in near)  # each names a part's line in the spec
    np.testing.assert_array_equal(c.joint_of_vertex, expected_binding(c))


def test_a_failed_compile_removes_the_default_output(tmp_path: Path):
    """`rigc compile spec.yaml` (no -o) after a failed edit must not leave the old ./<name>.usda
    behind, as the -o path never did."""
    spec = tmp_path / "snake.yaml"
    good = (ROOT / "examples" / "snake.yaml").read_text()
    spec.write_text(good)
    assert run_rigc("compile", spec, "-q", cwd=tmp_path).returncode == 0
    default = tmp_path / "snake.usda"
    assert default.is_file()
    spec.write_text(good.replace("radius: 0.055", "radius: -0.055", 1))
    res = run_rigc("compile", spec, cwd=tmp_path)
    assert res.returncode == 2 and "must be positive" in res.stderr, res.stderr
    assert not default.exists()
    spec.write_text(good)
    assert run_rigc("compile", spec, "-q", cwd=tmp_path).returncode == 0
    res = run_rigc("compile", spec, "--pose", "nosuchpose", cwd=tmp_path)
    assert res.returncode == 2 and "no pose 'nosuchpose'" in res.stderr
    assert not default.exists()


@pytest.mark.parametrize("skinning", ["rigid", "smooth"])
def test_the_bytes_do_not_depend_on_the_cpus_blas_kernel(tmp_path, skinning):
    """OpenBLAS picks its kernel for the CPU (this machine's fuses multiply-adds; a CPU without
    FMA gets Sandybridge's), and numpy's `@` used it: the biped's bind transforms and the
    quadruped's union came out different in their last bits on another CPU. rigc's products are
    its own now (rigc.meshes.measure.matmul), so forcing the other kernel changes no byte."""
    outputs = []
    for kernel in ("", "Sandybridge"):
        env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_CORETYPE"}
        if kernel:
            env["OPENBLAS_CORETYPE"] = kernel
        folder = tmp_path / (kernel or "native")
        folder.mkdir()
        for name in ("biped", "quadruped"):
            spec = folder / f"{name}.yaml"
            spec.write_text(f"skinning: {skinning}\n" + (ROOT / "examples" / f"{name}.yaml").read_text())
            outs = [folder / f"{name}{ext}" for ext in (".usda", ".obj", ".glb")]
            args = [sys.executable, "-m", "rigc", "compile", str(spec), "-q"]
            res = subprocess.run([*args, *(f"-o{o}" for o in outs)], capture_output=True, text=True, env=env)
            assert res.returncode == 0, res.stderr
            outputs.append({o.name: o.read_bytes() for o in outs})
    assert outputs[:2] == outputs[2:]


def test_a_rig_so_far_from_the_origin_that_float32_loses_it_is_warned(tmp_path):
    """At 2,000 times its size from the origin a rig's float32 outputs keep its vertices only to
    1e-4 of its size (every client measured 1e-4 to 7e-4 off); nearer, nothing is said."""
    for translate, warned in ((100.0, False), (3000.0, True)):
        spec = tmp_path / f"far{translate:g}.yaml"
        spec.write_text(
            "rigc: 1\nname: far\nskeleton:\n  - {name: root, tail: [0, 1, 0]}\n"
            "parts:\n  - {bone: root, capsule: {radius: 0.2}}\n"
            f"poses:\n  away: {{root: {{translate: [{translate}, 0, 0]}}}}\n"
        )
        res = run_rigc("compile", spec, "-o", tmp_path / f"far{translate:g}.usda")
        assert res.returncode == 0, res.stderr
        said = [line for line in res.stderr.splitlines() if "from the origin" in line]
        assert bool(said) == warned, res.stderr
        if warned:
            assert said[0].startswith(
                f"{spec}:8:1: warning: the rig lies up to 3001 from the origin in pose 'away'"
            )
