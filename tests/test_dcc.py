"""DCC round trip: compiled assets imported into real Blender (the `bpy` module from PyPI).

Marker `dcc`, excluded from `make test`; `make test-dcc` builds `.venv-dcc` (bpy pins its own
numpy and Python 3.11, so it cannot share the main venv) and runs `pytest -m dcc`.

Each example is compiled here (main venv), then `tests/dcc/blender_probe.py` runs under
`.venv-dcc/bin/python`, imports the file into an empty Blender scene and dumps bones, vertex
groups and the evaluated (armature-deformed) vertices per frame / per action. Checked:
  1. the armature's bones are exactly the joints (by name);
  2. every vertex is in the vertex groups of its influences, with their weights (rigid: one
     group, weight 1, named after its joint; smooth rigs: up to 4);
  3. USD: Blender's vertices at frame k equal UsdSkel's own skinning (usd-core) at time code k,
     and rigc's posed mesh; glTF: for every pose's action, Blender's vertices equal rigc's posed
     mesh;
within 1e-4 of the model's size, in Blender's frame: Blender turns Y-up into Z-up (+90 degrees
about X) and scales to metres (metersPerUnit).

Expected deviations are float32 noise (about 1e-7 of the size), except glTF rigs with bones
within about 6 degrees of Blender's -Y axis (a Y-up model's +Z, i.e. bones pointing forward):
Blender's vec_roll_to_mat3_normalized switches to a truncated series there, so those bones' rest
matrices are off by up to a few 1e-5 (the quadruped's pelvis: 2.45e-5), inherited by every
child. The USD importer keeps the stage's Y-up axes in armature space, so it does not hit this.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from support import usdskel_posed

from rigc.backends import write_outputs
from rigc.compiler import CompiledRig, compile_rig
from rigc.frontend import load_rig
from rigc.golden.fingerprint import model_size

pytestmark = pytest.mark.dcc

ROOT = Path(__file__).resolve().parents[1]
DCC_PYTHON = ROOT / ".venv-dcc" / "bin" / "python"
PROBE = ROOT / "tests" / "dcc" / "blender_probe.py"
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
SMOOTH = [p for p in EXAMPLES if p.stem in ("biped", "quadruped", "snake")]  # with skinning: smooth
REL_TOL = 1e-4  # of the model's size (rest bounding-box diagonal)
SMOOTH_REL_TOL = 1e-5  # smooth rigs through USD: float32 noise only
# glTF: Blender's bone rolls near -Y carry up to a few 1e-5 (see above) whatever the weights
SMOOTH_GLTF_REL_TOL = 1e-5
PROBE_TIMEOUT = 300

# Y-up model axes -> Blender's Z-up world: +90 degrees about X, (x, y, z) -> (x, -z, y).
Y_UP_TO_BLENDER = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])


def to_blender(points: np.ndarray, rig) -> np.ndarray:
    """Model space (model units, the spec's up axis) -> Blender world (metres, Z up)."""
    p = np.asarray(points, dtype=np.float64) * rig.meters_per_unit
    return p @ Y_UP_TO_BLENDER.T if rig.up_axis == "Y" else p


@functools.cache
def compiled_example(path: Path, skinning: str | None = None) -> CompiledRig:
    """The example as shipped, or with the rig's `skinning` set (its smooth variant)."""
    rig = load_rig(path)
    return compile_rig(rig if skinning is None else dataclasses.replace(rig, skinning=skinning))


def dcc_python() -> Path:
    if not DCC_PYTHON.exists():
        pytest.fail(
            f"{DCC_PYTHON.relative_to(ROOT)} not found: run `make test-dcc` "
            "(it creates .venv-dcc with bpy and runs these tests)",
            pytrace=False,
        )
    return DCC_PYTHON


def run_probe(kind: str, asset: Path, out: Path) -> dict[str, np.ndarray]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    cmd = [str(dcc_python()), str(PROBE), f"--{kind}", str(asset), "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=PROBE_TIMEOUT, env=env, cwd=ROOT)
    if proc.returncode != 0 or not out.exists():
        pytest.fail(
            f"blender_probe failed ({proc.returncode}) on {asset.name}:\n"
            f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}",
            pytrace=False,
        )
    with np.load(out) as data:
        return {k: data[k] for k in data.files}


def match_by_position(
    query: np.ndarray, ref: np.ndarray, tol: float, query_key: np.ndarray | None = None, ref_key=None
) -> np.ndarray:
    """For each query point, the index of the reference point within `tol` (nearest); -1 if none.
    With keys (the joint of each point), a reference point with the query's key wins: separate
    shells (`union: false` parts of two bones) may hold vertices at the very same position."""
    order = np.argsort(ref[:, 0], kind="stable")
    xs = ref[order, 0]
    lo = np.searchsorted(xs, query[:, 0] - tol, side="left")
    hi = np.searchsorted(xs, query[:, 0] + tol, side="right")
    result = np.full(len(query), -1, dtype=np.int64)
    for i in range(len(query)):
        if lo[i] == hi[i]:
            continue
        cand = order[lo[i] : hi[i]]
        if query_key is not None:
            same = cand[ref_key[cand] == query_key[i]]
            cand = same if len(same) else cand
        d = np.linalg.norm(ref[cand] - query[i], axis=1)
        k = int(d.argmin())
        if d[k] <= tol:
            result[i] = cand[k]
    return result


def vertex_map(
    blender_rest: np.ndarray, rigc_rest: np.ndarray, tol: float, keys: tuple | None = None
) -> tuple[np.ndarray, str]:
    """Blender vertex -> rigc vertex: by index if Blender kept the order, else by position (and
    `keys` = (Blender's joint per vertex, rigc's), where positions repeat)."""
    if blender_rest.shape == rigc_rest.shape:
        dev = np.abs(blender_rest - rigc_rest).max()
        if dev <= tol:
            return np.arange(len(rigc_rest)), "index"
    mapping = match_by_position(blender_rest, rigc_rest, tol, *(keys or (None, None)))
    missing = np.flatnonzero(mapping < 0)
    assert len(missing) == 0, (
        f"{len(missing)} of Blender's {len(blender_rest)} rest vertices match no rigc vertex "
        f"within {tol:.3g} (first: {blender_rest[missing[0]]})"
    )
    uncovered = np.setdiff1d(np.arange(len(rigc_rest)), mapping)
    assert len(uncovered) == 0, f"{len(uncovered)} rigc vertices have no Blender vertex"
    return mapping, "position"


def check_bones_and_groups(data: dict, compiled: CompiledRig, tol: float) -> np.ndarray:
    """Checks (1) and (2); returns the Blender -> rigc vertex map."""
    rig = compiled.rig
    joints = [j.name for j in rig.joints]
    bones = [str(b) for b in data["bone_names"]]
    assert sorted(bones) == sorted(joints), (
        f"bones != joints: extra {sorted(set(bones) - set(joints))}, "
        f"missing {sorted(set(joints) - set(bones))}, {len(bones)} bones for {len(joints)} joints"
    )

    counts = data["group_counts"]
    group_names = np.array([str(g) for g in data["group_names"]])
    joint_names = np.array(joints)
    keys = None
    if (counts == 1).all():  # rigid: each Blender vertex's one group names its joint
        keys = (group_names[data["group_index"]], joint_names[compiled.joint_of_vertex])
    mapping, how = vertex_map(data["rest_points"], to_blender(compiled.points, rig), tol, keys)
    want_j, want_w = compiled.influences.joints[mapping], compiled.influences.weights[mapping]
    want_counts = (want_w > 0).sum(axis=1)
    bad = np.flatnonzero(counts != want_counts)
    assert len(bad) == 0, (
        f"{len(bad)} vertices are in another number of vertex groups than they have influences "
        f"(e.g. vertex {bad[0]} in {counts[bad[0]]}, rigc has {want_counts[bad[0]]})"
    )
    # memberships per vertex, as (group name, weight) sorted by name, against rigc's influences
    got_names = group_names[data["group_index"]]
    vertex = np.repeat(np.arange(len(counts)), counts)
    order = np.lexsort((got_names, vertex))
    used = want_w > 0
    want_names = joint_names[want_j][used]
    want_vertex = np.repeat(np.arange(len(counts)), want_counts)
    want_order = np.lexsort((want_names, want_vertex))
    wrong = np.flatnonzero(got_names[order] != want_names[want_order])
    assert len(wrong) == 0, (
        f"{len(wrong)} vertex-group memberships (vertices matched by {how}) name other joints than rigc's, e.g. "
        f"Blender vertex {vertex[order][wrong[0]]} in '{got_names[order][wrong[0]]}', rigc says "
        f"'{want_names[want_order][wrong[0]]}'"
    )
    dev = np.abs(data["group_weight"][order] - want_w[used][want_order].astype(np.float64)).max(initial=0.0)
    assert dev <= 1e-6, f"vertex-group weights differ from rigc's by up to {dev:.3g}"
    return mapping


def blender_import(compiled: CompiledRig, tmp_path: Path, ext: str) -> tuple[dict, float, np.ndarray, Path]:
    """Write the asset, import it into Blender: (the probe's data, the model size in metres,
    Blender's vertex of each rigc vertex, the asset), bones and vertex groups already checked."""
    dcc_python()
    asset = tmp_path / f"{compiled.rig.name}{ext}"
    write_outputs(compiled, [asset])
    data = run_probe("usd" if ext.startswith(".usd") else "glb", asset, tmp_path / "result.npz")
    size = model_size(compiled) * compiled.rig.meters_per_unit  # Blender turns axes: the diagonal stays
    return data, size, check_bones_and_groups(data, compiled, REL_TOL * size), asset


def _ids(paths: list[Path]) -> list[str]:
    return [p.stem for p in paths]


# (spec, the rig's skinning or None as shipped): every example, and the smooth variants
CASES = [(spec, None) for spec in EXAMPLES] + [(spec, "smooth") for spec in SMOOTH]


@pytest.mark.parametrize("fmt", ["usd", "gltf"])
@pytest.mark.parametrize("spec, skinning", CASES, ids=[f"{p.stem}-{k or 'shipped'}" for p, k in CASES])
def test_blender_import(fmt: str, spec: Path, skinning: str | None, tmp_path: Path, record_property) -> None:
    """Blender's USD or glTF import of the asset poses like rigc in every pose; for a smooth rig
    the vertex groups carry the weights and Blender's linear blend equals rigc's."""
    tol = {"usd": SMOOTH_REL_TOL, "gltf": SMOOTH_GLTF_REL_TOL}[fmt] if skinning else REL_TOL
    check = check_usd_import if fmt == "usd" else check_gltf_import
    check(compiled_example(spec, skinning), tmp_path, record_property, tol)


def check_usd_import(compiled: CompiledRig, tmp_path: Path, record_property, rel_tol: float) -> None:
    spec, rig = compiled.rig.spec_path, compiled.rig
    data, size, mapping, usd = blender_import(compiled, tmp_path, ".usda")
    tol = rel_tol * size

    poses = rig.all_poses()
    frames = [int(f) for f in data["frames"]]
    assert frames[: len(poses)] == list(range(len(poses))), (
        f"Blender's frame range {data['frame_range']} does not cover time codes 0..{len(poses) - 1}"
    )
    reference = usdskel_posed(usd, rig.name, len(poses))
    report = []
    for k, pose in enumerate(poses):
        blender = data["posed_points"][k]
        want = to_blender(reference[k], rig)[mapping]
        dev = float(np.linalg.norm(blender - want, axis=1).max())
        ours = to_blender(compiled.posed_points(pose), rig)[mapping]
        dev_rigc = float(np.linalg.norm(blender - ours, axis=1).max())
        report.append((pose.name, k, dev, dev_rigc))
    record_property("max_deviation", {name: dev / size for name, _, dev, _ in report})
    print(
        f"\n{spec.stem} (usd): size {size:.4g} m; relative max deviation per pose: "
        + ", ".join(f"{n}@{k} {d / size:.2e} (vs rigc {r / size:.2e})" for n, k, d, r in report)
    )
    bad = [(n, k, d, r) for n, k, d, r in report if d > tol]
    assert not bad, "Blender's posed mesh differs from UsdSkel's skinning: " + "; ".join(
        f"pose '{n}' (frame {k}): max {d:.3g} m = {d / size:.2e} of size (vs rigc's posed mesh {r:.3g} m)"
        for n, k, d, r in bad
    )
    # Blender and UsdSkel agree even on broken assets (unauthored scales, quaternions stored
    # w-first): both then show the same wrong pose. rigc's own posed mesh catches those here.
    bad = [(n, k, r) for n, k, _, r in report if r > tol]
    assert not bad, "Blender agrees with UsdSkel, but not with rigc's posed mesh: " + "; ".join(
        f"pose '{n}' (frame {k}): max {r:.3g} m = {r / size:.2e} of size" for n, k, r in bad
    )


def check_gltf_import(compiled: CompiledRig, tmp_path: Path, record_property, rel_tol: float) -> None:
    spec, rig = compiled.rig.spec_path, compiled.rig
    data, size, mapping, _ = blender_import(compiled, tmp_path, ".glb")
    tol = rel_tol * size

    labels = [str(a) for a in data["labels"]]
    report = []
    for pose in rig.all_poses():
        hits = [i for i, a in enumerate(labels) if a == pose.name]
        hits = hits or [i for i, a in enumerate(labels) if a.startswith(pose.name + "_")]
        assert len(hits) == 1, f"no single Blender action for pose '{pose.name}'; actions: {labels}"
        blender = data["posed_points"][hits[0]]
        want = to_blender(compiled.posed_points(pose), rig)[mapping]
        dev = float(np.linalg.norm(blender - want, axis=1).max())
        report.append((pose.name, labels[hits[0]], dev))
    record_property("max_deviation", {name: dev / size for name, _, dev in report})
    print(
        f"\n{spec.stem} (glb): size {size:.4g} m; relative max deviation per pose: "
        + ", ".join(f"{n} {d / size:.2e}" for n, _, d in report)
    )
    bad = [(n, a, d) for n, a, d in report if d > tol]
    assert not bad, "Blender's posed mesh differs from rigc's: " + "; ".join(
        f"pose '{n}' (action '{a}'): max {d:.3g} m = {d / size:.2e} of size" for n, a, d in bad
    )


# ---- real robots (tests/robots/, imported by `rigc import urdf`) ----------------------------------


@functools.cache
def compiled_robot(name: str, folder: str) -> CompiledRig:
    from robot_support import import_robot

    spec, _urdf, _configs = import_robot(name, Path(folder))
    return compile_rig(load_rig(spec))


@pytest.mark.parametrize("name", ["r2d2", "a1", "ur5", "panda", "p3at"])
def test_blender_usd_import_robot(name: str, tmp_path: Path, record_property) -> None:
    """A robot's random in-limit poses (r2d2's prismatic gripper slides in every one)."""
    check_usd_import(compiled_robot(name, str(tmp_path)), tmp_path, record_property, REL_TOL)


@pytest.mark.parametrize("name", ["r2d2", "a1", "ur5", "panda", "p3at"])
def test_blender_gltf_import_robot(name: str, tmp_path: Path, record_property) -> None:
    check_gltf_import(compiled_robot(name, str(tmp_path)), tmp_path, record_property, REL_TOL)
