"""glTF back end (rigc.backends.gltf) against the contract's "glTF (.glb)" section.

Every example is compiled to .glb (and .gltf), checked by the Khronos glTF-Validator (npm
`gltf-validator`, run offline under Node from tests/gltf_validator/) and read back with an
independent reader written here: accessors decoded from the raw buffer, column-major inverse
bind matrices, joint world transforms from the animation TRS through the node hierarchy. The
skinned vertices must equal rigc's own posed mesh, converted to glTF's Y-up metres.
"""

from __future__ import annotations

import base64
import functools
import json
import shutil
import subprocess
import textwrap
from pathlib import Path

import numpy as np
import pytest
from pygltflib import GLTF2
from support import run_rigc

from rigc.backends import write_outputs
from rigc.compiler import CompiledRig, compile_rig
from rigc.frontend import load_rig

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
VALIDATOR_DIR = Path(__file__).resolve().parent / "gltf_validator"
VALIDATOR_SCRIPT = VALIDATOR_DIR / "validate.js"
VALIDATOR_PACKAGE = VALIDATOR_DIR / "node_modules" / "gltf-validator" / "package.json"

UNSIGNED_BYTE, UNSIGNED_SHORT, UNSIGNED_INT, FLOAT = 5121, 5123, 5125, 5126
DTYPES = {
    5120: "i1",
    UNSIGNED_BYTE: "u1",
    5122: "<i2",
    UNSIGNED_SHORT: "<u2",
    UNSIGNED_INT: "<u4",
    FLOAT: "<f4",
}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
REL_TOL = 1e-5  # of the model's size (bounding-box diagonal, metres)


# --- the Khronos validator ----------------------------------------------------------------------


def _install_validator() -> None:
    """Install gltf-validator into tests/gltf_validator/node_modules once (fresh clones too).

    No skip: without the validator the contract's "no errors, no warnings" is unchecked, so a
    failed install fails every glTF test (once tried, not retried per test).
    """
    if VALIDATOR_PACKAGE.is_file():
        return
    if _INSTALL_ERROR:
        pytest.fail(_INSTALL_ERROR[0])
    try:
        _npm_install()
    except pytest.fail.Exception as exc:
        _INSTALL_ERROR.append(str(exc))
        raise


_INSTALL_ERROR: list[str] = []


def _npm_install() -> None:
    npm, node = shutil.which("npm"), shutil.which("node")
    if not npm or not node:
        pytest.fail(
            "the glTF tests need Node.js and npm (for the Khronos gltf-validator); neither is optional"
        )
    cmd = [npm, "install", "--no-audit", "--no-fund"]
    try:
        proc = subprocess.run(cmd, cwd=VALIDATOR_DIR, capture_output=True, text=True, timeout=600)
    except subprocess.TimeoutExpired:
        pytest.fail(f"`{' '.join(cmd)}` in {VALIDATOR_DIR} timed out (offline? no npm registry or cache?)")
    if proc.returncode != 0 or not VALIDATOR_PACKAGE.is_file():
        pytest.fail(
            f"could not install the Khronos glTF-Validator: `{' '.join(cmd)}` in {VALIDATOR_DIR} "
            f"exited {proc.returncode}; it needs the npm registry (or a warm npm cache).\n"
            f"{proc.stdout}\n{proc.stderr}"
        )


def validate(*paths: Path) -> list[dict]:
    """The validator's JSON report for each file."""
    _install_validator()
    proc = subprocess.run(
        ["node", str(VALIDATOR_SCRIPT), *map(str, paths)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, f"gltf-validator did not run: {proc.stderr}"
    reports = [json.loads(line) for line in proc.stdout.splitlines() if line.strip()]
    assert len(reports) == len(paths)
    return reports


def assert_clean(report: dict) -> None:
    issues = report["issues"]
    messages = "\n".join(
        f"  [{m['severity']}] {m['code']} at {m.get('pointer', '')}: {m['message']}"
        for m in issues["messages"]
    )
    counts = ", ".join(f"{issues[f'num{k}']} {k.lower()}" for k in ("Errors", "Warnings", "Infos", "Hints"))
    summary = f"{report['uri']}: {counts}\n{messages}"
    print(summary)  # infos and hints are allowed; shown with -s or on failure
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, summary
    assert not issues["truncated"]


# --- an independent reader ------------------------------------------------------------------------


def load(path: Path) -> tuple[GLTF2, bytes]:
    gltf = GLTF2.load(str(path))
    if path.suffix == ".glb":
        return gltf, gltf.binary_blob()
    uri = gltf.buffers[0].uri
    prefix = "data:application/octet-stream;base64,"
    assert uri.startswith(prefix)
    return gltf, base64.b64decode(uri[len(prefix) :])


def read_accessor(gltf: GLTF2, blob: bytes, index: int) -> np.ndarray:
    """(count, width) array of an accessor, honouring byteOffset and byteStride."""
    acc = gltf.accessors[index]
    view = gltf.bufferViews[acc.bufferView]
    dtype = np.dtype(DTYPES[acc.componentType])
    width = WIDTH[acc.type]
    stride = view.byteStride or dtype.itemsize * width
    start = (view.byteOffset or 0) + (acc.byteOffset or 0)
    assert (acc.count - 1) * stride + dtype.itemsize * width <= view.byteLength - (acc.byteOffset or 0)
    arr = np.ndarray(
        (acc.count, width), dtype=dtype, buffer=blob, offset=start, strides=(stride, dtype.itemsize)
    )
    return arr.copy()


def quat_matrix(q: np.ndarray) -> np.ndarray:
    """(x, y, z, w) -> 3x3 rotation (column vectors)."""
    x, y, z, w = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def trs_matrix(t, r, s) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = quat_matrix(r if r is not None else [0, 0, 0, 1]) @ np.diag(s if s is not None else [1, 1, 1])
    m[:3, 3] = t if t is not None else [0, 0, 0]
    return m


def world_matrices(gltf: GLTF2, local: dict[int, np.ndarray]) -> dict[int, np.ndarray]:
    """World transforms of every node reachable from the default scene."""
    world: dict[int, np.ndarray] = {}
    stack = [(n, np.eye(4)) for n in gltf.scenes[gltf.scene].nodes]
    while stack:
        n, parent = stack.pop()
        world[n] = parent @ local[n]
        stack.extend((c, world[n]) for c in gltf.nodes[n].children)
    return world


def rest_locals(gltf: GLTF2) -> dict[int, np.ndarray]:
    out = {}
    for i, node in enumerate(gltf.nodes):
        assert node.matrix is None
        out[i] = trs_matrix(node.translation, node.rotation, node.scale)
    return out


def animation_locals(gltf: GLTF2, blob: bytes, anim) -> dict[int, np.ndarray]:
    """Node-local transforms at time 0 of an animation (nodes it does not key keep their rest)."""
    trs: dict[int, dict[str, np.ndarray]] = {}
    for ch in anim.channels:
        sampler = anim.samplers[ch.sampler]
        times = read_accessor(gltf, blob, sampler.input)[:, 0]
        assert times[0] == 0.0
        trs.setdefault(ch.target.node, {})[ch.target.path] = read_accessor(gltf, blob, sampler.output)[
            0
        ].astype(np.float64)
    out = rest_locals(gltf)
    for node, v in trs.items():
        out[node] = trs_matrix(v.get("translation"), v.get("rotation"), v.get("scale"))
    return out, trs


def skin_vertices(
    positions: np.ndarray, joints: np.ndarray, weights: np.ndarray, joint_matrices: np.ndarray
) -> np.ndarray:
    """Linear blend skinning with all four influences (what a glTF viewer does)."""
    p = np.concatenate([positions.astype(np.float64), np.ones((len(positions), 1))], axis=1)
    out = np.zeros((len(p), 4))
    for k in range(4):
        m = joint_matrices[joints[:, k]]
        out += weights[:, k, None].astype(np.float64) * np.einsum("nij,nj->ni", m, p)
    return out[:, :3]


def to_gltf_axes(points: np.ndarray, up_axis: str, meters_per_unit: float) -> np.ndarray:
    """rigc model space -> glTF: Z-up (x, y, z) becomes Y-up (x, z, -y); units to metres."""
    p = np.asarray(points, dtype=np.float64)
    if up_axis == "Z":
        p = np.stack([p[:, 0], p[:, 2], -p[:, 1]], axis=1)
    return p * meters_per_unit


# --- fixtures -----------------------------------------------------------------------------------


@functools.cache
def compiled_example(path: Path) -> CompiledRig:
    return compile_rig(load_rig(path))


def compile_text(tmp_path: Path, name: str, text: str) -> CompiledRig:
    spec = tmp_path / f"{name}.yaml"
    spec.write_text(textwrap.dedent(text))
    return compile_rig(load_rig(spec))


def chain_spec(n: int) -> str:
    """A chain of n joints up +Y with a capsule on every 10th bone and on the last one."""
    lines = ["rigc: 1", f"name: chain{n}", "skeleton:", "  - name: j0", "    at: [0, 0, 0]"]
    for i in range(1, n):
        lines += [f"  - name: j{i}", f"    parent: j{i - 1}", "    at: [0, 0.05, 0]"]
    lines += ["parts:"]
    for i in sorted({*range(0, n, 10), n - 1}):
        lines += [f"  - bone: j{i}", "    capsule: {radius: 0.02}", "    segments: 8"]
    lines += ["poses:", "  curl:"]
    lines += [f"    j{i}: {{z: 1.0, x: 0.5}}" for i in range(1, n)]
    return "\n".join(lines) + "\n"


# --- checks shared by the tests -----------------------------------------------------------------


def check_structure(gltf: GLTF2, compiled: CompiledRig) -> None:
    rig = compiled.rig
    assert gltf.asset.version == "2.0"
    assert gltf.asset.generator.startswith("rigc ")
    assert len(gltf.skins) == 1 and len(gltf.meshes) == 1
    skin = gltf.skins[0]
    scene = gltf.scenes[gltf.scene].nodes
    mesh_nodes = [i for i, n in enumerate(gltf.nodes) if n.mesh is not None]
    assert len(mesh_nodes) == 1
    body = gltf.nodes[mesh_nodes[0]]
    assert mesh_nodes[0] in scene, "the skinned mesh node sits at the scene root"
    assert (
        body.skin == 0
        and body.translation is None
        and body.rotation is None
        and body.scale is None
        and body.matrix is None
    )
    assert [gltf.nodes[j].name for j in skin.joints] == [j.name for j in rig.joints]
    root = skin.joints[[i for i, j in enumerate(rig.joints) if j.parent < 0][0]]
    assert skin.skeleton == root and root in scene
    for i in range(len(rig.joints)):  # the node hierarchy is the skeleton's
        kids = {gltf.nodes[c].name for c in gltf.nodes[skin.joints[i]].children}
        assert kids == {j.name for j in rig.joints if j.parent == i}
        node = gltf.nodes[skin.joints[i]]
        assert node.scale in (None, [1.0, 1.0, 1.0])
        q = np.array(node.rotation, dtype=np.float32)
        assert abs(float(np.linalg.norm(q)) - 1.0) < 1e-6
    assert [a.name for a in gltf.animations] == ["rest", *(p.name for p in rig.poses)]
    for anim in gltf.animations:
        keyed = {(c.target.node, c.target.path) for c in anim.channels}
        assert keyed == {(j, p) for j in skin.joints for p in ("translation", "rotation", "scale")}
    prims = gltf.meshes[0].primitives
    names = [gltf.materials[p.material].name for p in prims]
    assert names == [p.name for k, p in enumerate(rig.parts) if np.any(compiled.face_part == k)]
    for prim in prims:
        mat = gltf.materials[prim.material]
        part = next(p for p in rig.parts if p.name == mat.name)
        np.testing.assert_allclose(mat.pbrMetallicRoughness.baseColorFactor, [*part.color, 1.0], atol=1e-12)
        assert mat.pbrMetallicRoughness.metallicFactor == 0.0
        want = UNSIGNED_BYTE if len(rig.joints) <= 256 else UNSIGNED_SHORT
        assert gltf.accessors[prim.attributes.JOINTS_0].componentType == want
        assert gltf.accessors[prim.attributes.WEIGHTS_0].componentType == FLOAT


def check_skinning(gltf: GLTF2, blob: bytes, compiled: CompiledRig) -> float:
    """Skin every primitive in every animation; compare with rigc. Returns the worst error."""
    rig = compiled.rig
    skin = gltf.skins[0]
    ibm_flat = read_accessor(gltf, blob, skin.inverseBindMatrices)
    ibm = ibm_flat.reshape(-1, 4, 4).transpose(0, 2, 1).astype(np.float64)  # column-major storage
    np.testing.assert_array_equal(ibm[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (len(ibm), 1)))
    rest_points = to_gltf_axes(compiled.points, rig.up_axis, rig.meters_per_unit)
    size = float(np.linalg.norm(rest_points.max(0) - rest_points.min(0)))
    tol = REL_TOL * size

    # the bind pose is the node hierarchy's rest pose: IBM^-1 = rest world of each joint
    rest_world = world_matrices(gltf, rest_locals(gltf))
    for i, j in enumerate(skin.joints):
        np.testing.assert_allclose(rest_world[j] @ ibm[i], np.eye(4), atol=1e-5)

    part_index = {p.name: k for k, p in enumerate(rig.parts)}
    prims = []
    for prim in gltf.meshes[0].primitives:
        a = prim.attributes
        k = part_index[gltf.materials[prim.material].name]
        corners = compiled.faces[compiled.face_part == k].reshape(-1)  # compiled order within a part
        pos = read_accessor(gltf, blob, a.POSITION)
        joints = read_accessor(gltf, blob, a.JOINTS_0)
        weights = read_accessor(gltf, blob, a.WEIGHTS_0)
        normals = read_accessor(gltf, blob, a.NORMAL)
        assert prim.indices is None and len(pos) == len(corners)
        width = compiled.influences.width  # rigid: [j, 0, 0, 0] and [1, 0, 0, 0]
        want_joints = np.zeros((len(corners), 4), dtype=np.int64)
        want_joints[:, :width] = compiled.influences.joints[corners]
        want_weights = np.zeros((len(corners), 4), dtype=np.float32)
        want_weights[:, :width] = compiled.influences.weights[corners]
        np.testing.assert_array_equal(joints, want_joints)
        np.testing.assert_array_equal(weights, want_weights)
        np.testing.assert_allclose(pos, rest_points[corners], atol=tol)
        acc = gltf.accessors[a.POSITION]
        assert acc.min == [float(v) for v in pos.min(0)] and acc.max == [float(v) for v in pos.max(0)]
        tri = pos.astype(np.float64).reshape(-1, 3, 3)
        cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        good = np.linalg.norm(cross, axis=1) > 1e-12 * size * size
        flat = cross[good] / np.linalg.norm(cross[good], axis=1, keepdims=True)
        np.testing.assert_allclose(
            normals.reshape(-1, 3, 3)[good], np.repeat(flat[:, None], 3, axis=1), atol=1e-4
        )
        prims.append((corners, pos, joints, weights))

    worst = 0.0
    for anim in gltf.animations:
        local, trs = animation_locals(gltf, blob, anim)
        for values in trs.values():
            np.testing.assert_allclose(values["scale"], [1.0, 1.0, 1.0])
            assert abs(np.linalg.norm(values["rotation"]) - 1.0) < 1e-6
        world = world_matrices(gltf, local)
        joint_matrices = np.stack([world[j] for j in skin.joints]) @ ibm
        expected = to_gltf_axes(compiled.posed_points(anim.name), rig.up_axis, rig.meters_per_unit)
        for corners, pos, joints, weights in prims:
            got = skin_vertices(pos, joints, weights, joint_matrices)
            err = float(np.abs(got - expected[corners]).max())
            assert err <= tol, (
                f"pose {anim.name}: skinned glTF differs from rigc by {err:.3g} m (tolerance {tol:.3g})"
            )
            worst = max(worst, err)
    return worst


# --- tests ---------------------------------------------------------------------------------------


def test_examples_exist():
    assert EXAMPLES, "no examples/*.yaml"


@pytest.mark.parametrize("spec", EXAMPLES, ids=lambda p: p.stem)
def test_example_glb(spec: Path, tmp_path: Path):
    compiled = compiled_example(spec)
    glb, gltf_file = tmp_path / f"{spec.stem}.glb", tmp_path / f"{spec.stem}.gltf"
    write_outputs(compiled, [glb])
    write_outputs(compiled, [gltf_file])
    for report in validate(glb, gltf_file):
        assert_clean(report)
    gltf, blob = load(glb)
    check_structure(gltf, compiled)
    # the spec's limits travel with the joints, as in the USD asset's customData
    by_name = {node.name: node for node in gltf.nodes}
    for joint in compiled.rig.joints:
        extras = by_name[joint.name].extras["rigc:limits"]
        assert extras["roll"] == joint.roll and extras["free"] == (not joint.dof_given)
        for axis, lim in zip("xyz", joint.limits, strict=True):
            assert extras[axis] == (list(lim) if lim is not None else "locked")
    check_skinning(gltf, blob, compiled)
    # the .gltf is the same asset with its buffer as a data URI
    text_gltf, text_blob = load(gltf_file)
    assert text_blob == blob[: len(text_blob)] and len(blob) - len(text_blob) < 4
    a, b = json.loads(text_gltf.gltf_to_json()), json.loads(gltf.gltf_to_json())
    a["buffers"][0].pop("uri")
    assert a == b


@pytest.mark.parametrize("spec", EXAMPLES, ids=lambda p: p.stem)
def test_deterministic_bytes(spec: Path, tmp_path: Path):
    first, second, fresh = tmp_path / "a.glb", tmp_path / "b.glb", tmp_path / "c.glb"
    write_outputs(compiled_example(spec), [first])
    write_outputs(compiled_example(spec), [second])
    write_outputs(compile_rig(load_rig(spec)), [fresh])  # compiled again from scratch
    assert first.read_bytes() == second.read_bytes() == fresh.read_bytes()
    write_outputs(compiled_example(spec), [tmp_path / "a.gltf"])
    write_outputs(compiled_example(spec), [tmp_path / "b.gltf"])
    assert (tmp_path / "a.gltf").read_bytes() == (tmp_path / "b.gltf").read_bytes()


def test_zup_centimetres_become_yup_metres(tmp_path: Path):
    spec = ROOT / "examples" / "zup_cm.yaml"
    compiled = compiled_example(spec)
    rig = compiled.rig
    assert rig.up_axis == "Z" and rig.meters_per_unit != 1.0
    out = tmp_path / "zup.glb"
    write_outputs(compiled, [out])
    assert_clean(validate(out)[0])
    gltf, blob = load(out)
    s = rig.meters_per_unit
    for prim in gltf.meshes[0].primitives:
        k = next(i for i, p in enumerate(rig.parts) if p.name == gltf.materials[prim.material].name)
        x, y, z = compiled.points[compiled.faces[compiled.face_part == k].reshape(-1)].astype(np.float64).T
        want = np.stack([x, z, -y], axis=1) * s  # model +Z (up) -> glTF +Y, centimetres -> metres
        np.testing.assert_allclose(
            read_accessor(gltf, blob, prim.attributes.POSITION), want, rtol=1e-6, atol=1e-7
        )
    # joint matrices stay rigid: the unit scale is in the translations, not in the rotations
    root = gltf.nodes[gltf.skins[0].skeleton]
    head = compiled.skeleton.heads[0]
    np.testing.assert_allclose(
        root.translation, [head[0] * s, head[2] * s, -head[1] * s], rtol=1e-6, atol=1e-7
    )
    ibm = read_accessor(gltf, blob, gltf.skins[0].inverseBindMatrices).reshape(-1, 4, 4).transpose(0, 2, 1)
    rot = ibm[:, :3, :3].astype(np.float64)
    np.testing.assert_allclose(rot @ rot.transpose(0, 2, 1), np.tile(np.eye(3), (len(rot), 1, 1)), atol=1e-6)
    check_skinning(gltf, blob, compiled)


def test_joints_unsigned_short_past_255_joints(tmp_path: Path):
    compiled = compile_text(tmp_path, "chain300", chain_spec(300))
    assert len(compiled.rig.joints) == 300 and compiled.joint_of_vertex.max() > 255
    out = tmp_path / "chain300.glb"
    write_outputs(compiled, [out])
    assert_clean(validate(out)[0])
    gltf, blob = load(out)
    check_structure(gltf, compiled)
    types = {gltf.accessors[p.attributes.JOINTS_0].componentType for p in gltf.meshes[0].primitives}
    assert types == {UNSIGNED_SHORT}
    check_skinning(gltf, blob, compiled)


def test_joints_unsigned_byte_up_to_256_joints(tmp_path: Path):
    compiled = compile_text(tmp_path, "chain256", chain_spec(256))
    out = tmp_path / "chain256.glb"
    write_outputs(compiled, [out])
    gltf, _ = load(out)
    assert {gltf.accessors[p.attributes.JOINTS_0].componentType for p in gltf.meshes[0].primitives} == {
        UNSIGNED_BYTE
    }
    assert_clean(validate(out)[0])


def test_cli_compile_glb(tmp_path: Path):
    spec = ROOT / "examples" / "snake.yaml"
    glb, gltf_file = tmp_path / "x.glb", tmp_path / "x.gltf"
    proc = run_rigc("compile", str(spec), "-o", str(glb), "-o", str(gltf_file), cwd=tmp_path, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "rigc: snake:" in proc.stderr and "triangles ->" in proc.stderr and str(glb) in proc.stderr, (
        proc.stderr
    )
    assert glb.read_bytes()[:4] == b"glTF"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.glb", "x.gltf"]  # no temporaries left
    for report in validate(glb, gltf_file):
        assert_clean(report)
    gltf, blob = load(glb)
    check_skinning(gltf, blob, compiled_example(spec))
