"""Smooth skinning near seams (issue 14), on smooth variants of the examples.

Each of the biped, quadruped and snake is compiled twice: as shipped (rigid) and with
`skinning: smooth` on the rig. Checked: the posed-mesh quality measures summed over each
example's poses (intersecting pairs and bad-area share no higher than rigid, stretched or
inverted triangles at most half of rigid, zero of each on every snake pose); vertices outside
every band pose exactly as rigid; the refined mesh is closed, manifold, outward-wound, sorted by
part; the weights are valid; the outputs are byte-identical across processes; UsdSkel's own
skinning and the Khronos glTF validator and reader agree with rigc's posing.
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np
import pytest
import trimesh
from support import assert_same_bytes_in_two_processes, run_rigc, usdskel_posed
from test_gltf import assert_clean, check_skinning, check_structure, load
from test_gltf import validate as validate_gltf

from rigc.backends import write_outputs
from rigc.compiler import CompiledRig, compile_rig
from rigc.frontend import load_rig
from rigc.geometry.quality import defect_summary, signed_volume
from rigc.geometry.skeleton import pose_skinning
from rigc.geometry.skinning import Influences, apply_skinning, skin_points, vertex_linear
from rigc.golden.fingerprint import model_size

ROOT = Path(__file__).resolve().parent.parent
NAMES = ("biped", "quadruped", "snake")


@functools.cache
def compiled(name: str, skinning: str) -> CompiledRig:
    rig = load_rig(ROOT / "examples" / f"{name}.yaml")
    return compile_rig(dataclasses.replace(rig, skinning=skinning))


@functools.cache
def quality(name: str, skinning: str) -> dict[str, dict]:
    c = compiled(name, skinning)
    out = {}
    for pose in c.rig.all_poses():
        t = pose_skinning(c.skeleton, pose)
        out[pose.name] = defect_summary(
            c.points, c.posed_points(pose), c.faces, vertex_linear(t, c.influences)
        )
    return out


def smooth_spec_file(tmp_path: Path, name: str) -> Path:
    """The example's spec with `skinning: smooth` added at the top level."""
    path = tmp_path / f"{name}_smooth.yaml"
    path.write_text((ROOT / "examples" / f"{name}.yaml").read_text() + "\nskinning: smooth\n")
    return path


@pytest.mark.parametrize("name", NAMES)
def test_smooth_beats_rigid_summed_over_poses(name):
    rigid, smooth = quality(name, "rigid"), quality(name, "smooth")

    def total(q, key):
        return sum(row[key] for row in q.values())

    assert total(smooth, "intersecting_pairs") <= total(rigid, "intersecting_pairs")
    assert total(smooth, "bad_area_share") <= total(rigid, "bad_area_share")
    assert total(smooth, "stretched_or_inverted") <= 0.5 * total(rigid, "stretched_or_inverted")
    if name == "snake":
        for pose, row in smooth.items():
            assert (row["stretched_or_inverted"], row["intersecting_pairs"], row["bad_area_share"]) == (
                0,
                0,
                0.0,
            ), pose


@pytest.mark.parametrize("name", NAMES)
def test_outside_the_bands_vertices_pose_as_rigid(name):
    """Vertices with one influence move exactly by their rigid joint's T; and every vertex
    farther than its bands' widths from every seam vertex of its bone has one influence."""
    c = compiled(name, "smooth")
    single = c.influences.weights[:, 0] == 1.0
    own = (
        c.influences.joints[:, 0] == c.joint_of_vertex
    )  # (inside a band a vertex may follow the other joint)
    tol = 1e-9 * model_size(c)
    for pose in c.rig.all_poses():
        t = pose_skinning(c.skeleton, pose)
        rigid = apply_skinning(t, c.influences.joints[:, 0], c.points)
        assert np.abs(c.posed_points(pose)[single] - rigid[single]).max() <= tol, pose.name
    seam, band = _seam_vertices(c)
    far = np.ones(len(c.points), dtype=bool)
    for lo in range(0, len(seam), 256):
        d = np.linalg.norm(c.points[:, None, :] - c.points[None, seam[lo : lo + 256], :], axis=2)
        far &= (d > band[None, lo : lo + 256]).all(axis=1)
    assert far.any() and (single & own)[far].all()


def _seam_vertices(c: CompiledRig) -> tuple[np.ndarray, np.ndarray]:
    """(seam vertices, the widest band of the joints meeting there)."""
    bone = np.array([p.bone for p in c.rig.parts])[c.face_part]
    lo = np.full(len(c.points), 1 << 30)
    hi = np.full(len(c.points), -1)
    np.minimum.at(lo, c.faces.reshape(-1), np.repeat(bone, 3))
    np.maximum.at(hi, c.faces.reshape(-1), np.repeat(bone, 3))
    seam = np.flatnonzero(lo != hi)
    width = np.nan_to_num(c.band_width, nan=0.0)
    return seam, np.maximum(width[lo[seam]], width[hi[seam]])


@pytest.mark.parametrize("name", NAMES)
def test_refined_mesh_is_closed_sorted_and_keeps_the_surface(name):
    rigid, c = compiled(name, "rigid"), compiled(name, "smooth")
    mesh = trimesh.Trimesh(c.points, c.faces, process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    v_rigid = signed_volume(rigid.points.astype(np.float64), rigid.faces)
    assert abs(signed_volume(c.points.astype(np.float64), c.faces) - v_rigid) <= 1e-6 * v_rigid
    assert np.all(np.diff(c.face_part) >= 0)
    assert c.part_face_start[-1] == len(c.faces)
    for k in range(len(c.rig.parts)):
        assert np.all(c.face_part[c.part_faces(k)] == k)
    area = 0.5 * np.linalg.norm(
        np.cross(*(c.points[c.faces[:, i]] - c.points[c.faces[:, 0]] for i in (1, 2))), axis=1
    )
    assert area.min() > 1e-12 * model_size(c) ** 2, "a zero-area (degenerate) triangle"


@pytest.mark.parametrize("name", NAMES)
def test_weights_are_valid(name):
    c = compiled(name, "smooth")
    w, j = c.influences.weights, c.influences.joints
    assert 2 <= c.influences.width <= 4 and w.dtype == np.float32 and j.dtype == np.int32
    assert np.abs(w.sum(axis=1, dtype=np.float64) - 1.0).max() <= 1e-6
    assert np.all(np.diff(w, axis=1) <= 0), "heaviest first"
    used = w > 0
    assert np.all(j[~used] == 0)
    assert np.all(j >= 0) and np.all(j < len(c.rig.joints))
    assert c.blended_vertices > 0


def test_byte_identical_across_processes(tmp_path):
    spec = smooth_spec_file(tmp_path, "biped")
    assert_same_bytes_in_two_processes(spec, tmp_path, (".usda", ".usdc", ".obj", ".glb"))


@pytest.mark.parametrize("name", NAMES)
def test_usd_validators_and_usdskel_skinning(name, tmp_path):
    from pxr import Usd, UsdSkel, UsdValidation

    c = compiled(name, "smooth")
    path = tmp_path / "asset.usda"
    write_outputs(c, [path])
    stage = Usd.Stage.Open(str(path))
    ctx = UsdValidation.ValidationContext(
        ["UsdCoreValidators", "UsdGeomValidators", "UsdSkelValidators", "UsdShadeValidators"], False
    )
    assert [e.GetErrorAsString() for e in ctx.Validate(stage)] == []
    body = stage.GetPrimAtPath(f"/{c.rig.name}/Body")
    binding = UsdSkel.BindingAPI(body)
    assert binding.GetJointIndicesPrimvar().GetElementSize() == c.influences.width
    np.testing.assert_array_equal(
        np.array(binding.GetJointWeightsPrimvar().Get()), c.influences.weights.reshape(-1)
    )
    tol = 1e-5 * model_size(c)
    poses = c.rig.all_poses()
    for pose, pts in zip(poses, usdskel_posed(path, c.rig.name, len(poses)), strict=True):
        np.testing.assert_allclose(pts, c.posed_points(pose), atol=tol, err_msg=f"pose {pose.name}")


@pytest.mark.parametrize("name", NAMES)
def test_gltf_validator_and_skinning(name, tmp_path):
    c = compiled(name, "smooth")
    glb = tmp_path / f"{name}.glb"
    write_outputs(c, [glb])
    (report,) = validate_gltf(glb)
    assert_clean(report)
    gltf, blob = load(glb)
    check_structure(gltf, c)
    check_skinning(gltf, blob, c)


def test_obj_pose_and_render_go_through_the_blend(tmp_path):
    from rigc.render.scene import RigScene

    c = compiled("snake", "smooth")
    obj = tmp_path / "snake.obj"
    write_outputs(c, [obj], pose="coil")
    verts = np.array(
        [line.split()[1:] for line in obj.read_text().splitlines() if line.startswith("v ")], float
    )
    np.testing.assert_allclose(verts, c.posed_points("coil"), atol=2e-6 * model_size(c))
    scene = RigScene.from_compiled(c)
    np.testing.assert_array_equal(scene.posed[scene.pose_names.index("coil")], c.posed_points("coil"))
    image = scene.render("coil", size=64)
    assert image.shape == (64, 64, 3) and image.std() > 0


def test_info_and_compile_summary_name_the_smooth_joints(tmp_path):
    spec = smooth_spec_file(tmp_path, "snake")
    text = run_rigc("info", spec, check=True).stdout
    assert "skinning: smooth at 11 joints" in text and "vertices blend" in text and "smooth (band " in text
    import json

    info = json.loads(run_rigc("info", spec, "--json", check=True).stdout)
    c = compiled("snake", "smooth")
    assert info["smooth"]["blended_vertices"] == c.blended_vertices
    assert info["smooth"]["joints"] == [j.name for j in c.rig.joints]
    assert {j["skinning"] for j in info["joints"]} == {"smooth"}
    rigid = json.loads(run_rigc("info", ROOT / "examples" / "snake.yaml", "--json", check=True).stdout)
    assert rigid["smooth"] is None and rigid["skinning"] == "rigid"
    res = run_rigc("compile", spec, "-o", tmp_path / "s.usda")
    assert res.returncode == 0, res.stderr
    assert (
        f"smooth: 11 joints (seg00, seg01, seg02, seg03, ...), {c.blended_vertices} of {len(c.points)} vertices blend"
        in res.stderr
    )


def test_warnings_for_unused_blend_and_twisting_smooth_joints(tmp_path):
    spec = tmp_path / "w.yaml"
    spec.write_text(
        "rigc: 1\nname: w\nskeleton:\n"
        "  - {name: a, tail: [0, 1, 0]}\n"
        "  - {name: b, parent: a, at: [0, 1, 0], blend: 0.1, dof: {x: [-90, 90]}}\n"
        "  - {name: c, parent: b, at: [0, 1, 0], skinning: smooth, dof: {x: [-90, 90], y: [-90, 90]}}\n"
        "parts:\n  - {bone: a, capsule: {radius: 0.2}}\n  - {bone: b, capsule: {radius: 0.2}}\n"
        "  - {bone: c, capsule: {radius: 0.2}}\n"
    )
    res = run_rigc("validate", str(spec))
    assert res.returncode == 0, res.stderr
    lines = [line for line in res.stderr.splitlines() if ": warning: " in line]
    assert len(lines) == 2, res.stderr
    assert lines[0].startswith(f"{spec}:5:") and "joint 'b' sets blend, but its seams are rigid" in lines[0]
    assert (
        lines[1].startswith(f"{spec}:6:")
        and "candy wrapper" in lines[1]
        and "90 degrees of twist" in lines[1]
    )


def test_a_joint_can_stay_rigid_in_a_smooth_rig():
    rig = load_rig(ROOT / "examples" / "snake.yaml")
    joints = tuple(dataclasses.replace(j, skinning="rigid") if j.name == "seg05" else j for j in rig.joints)
    c = compile_rig(dataclasses.replace(rig, skinning="smooth", joints=joints))
    seg04, seg05 = rig.joint_index("seg04"), rig.joint_index("seg05")
    assert not np.isfinite(c.band_width[seg05]) and np.isfinite(c.band_width[seg04])
    mixed = np.isin(c.influences.joints, [seg04, seg05]).sum(axis=1) == 2
    assert not (mixed & (c.influences.weights[:, 1] > 0)).any(), "seg04 and seg05 do not blend"


def test_a_box_parent_keeps_its_flat_faces_when_a_short_child_bends():
    """A short finger capsule at a palm box's corner: the band does not fit on the finger, and
    used to spill onto the box, denting its corner (4% of the size in `bend`). A band spills only
    onto a round parent: every vertex of the box poses exactly as rigid, and no pose is worse
    than rigid on any measure."""
    spec = ROOT / "tests" / "specs" / "smooth" / "palm_corner_finger.yaml"
    rig = load_rig(spec)
    smooth, rigid = compile_rig(rig), compile_rig(dataclasses.replace(rig, skinning="rigid"))
    assert smooth.blended_vertices > 0
    box = np.unique(smooth.faces[smooth.part_faces(0)])
    tol = 1e-9 * model_size(smooth)
    as_rigid = Influences.rigid(smooth.joint_of_vertex)
    for pose in rig.all_poses():
        want = skin_points(pose_skinning(smooth.skeleton, pose), as_rigid, smooth.points)
        dent = np.linalg.norm(smooth.posed_points(pose)[box] - want[box], axis=1).max()
        assert dent <= tol, f"pose '{pose.name}': the box moved {dent:.3g} off rigid"
        measures = []
        for c in (rigid, smooth):
            t = pose_skinning(c.skeleton, pose)
            summary = defect_summary(c.points, c.posed_points(pose), c.faces, vertex_linear(t, c.influences))
            measures.append(
                [summary[k] for k in ("stretched_or_inverted", "intersecting_pairs", "bad_area_share")]
            )
        assert all(s <= r for r, s in zip(*measures, strict=True)), (pose.name, measures)


# ---- found by a review of smooth rigs unlike the examples (each once a fault) -------------------


def _chain_with_blend(tmp_path: Path, blend: float) -> Path:
    joints = "".join(
        f"  - {{name: j{i}, parent: j{i - 1}, at: [0, 0.2, 0], tail: [0, 0.2, 0], blend: {blend}, "
        "dof: {x: [-90, 90], z: [-90, 90]}}\n"
        for i in range(1, 5)
    )
    spec = tmp_path / f"chain_{blend}.yaml"
    spec.write_text(
        "rigc: 1\nname: chain\nskinning: smooth\nskeleton:\n"
        "  - {name: j0, at: [0, 0, 0], tail: [0, 0.2, 0], dof: {x: [-90, 90], z: [-90, 90]}}\n"
        + joints
        + "parts:\n"
        + "".join(f"  - {{bone: j{i}, capsule: {{radius: 0.05}}}}\n" for i in range(5))
        + "poses:\n  bend: {j1: {x: 45}, j2: {x: 45}, j3: {x: 45}, j4: {x: 45}}\n"
    )
    return spec


def test_a_tiny_blend_is_widened_with_a_warning_instead_of_refining_without_end(tmp_path):
    """The refinement split edges down to a quarter of the band: blend 1e-4 made 570k triangles,
    1e-6 ran out of memory. A given blend is at least a tenth of its parts' thickness."""
    floor = compile_rig(load_rig(_chain_with_blend(tmp_path, 0.0045)))  # just above the floor
    for blend in (1e-4, 1e-9):
        c = compile_rig(load_rig(_chain_with_blend(tmp_path, blend)))
        assert len(c.faces) <= 2 * len(floor.faces), (blend, len(c.faces), len(floor.faces))
        said = [w for w in c.warnings if w.code == "blend-too-thin"]
        assert [w.message.split("'")[1] for w in said] == ["j1", "j2", "j3", "j4"]
        assert "the band is 0.004421 wide" in said[0].message
    assert not [w for w in floor.warnings if w.code == "blend-too-thin"]


def test_a_limb_meeting_two_ancestors_parts_at_one_place_still_blends(tmp_path):
    """The arm's seams with the chest's part and the clavicle's shared their junction's vertices
    and each cut the other's span to 0: band 0, the shoulder rigid whatever the arm's blend."""
    spec = tmp_path / "shoulder.yaml"
    spec.write_text(
        "rigc: 1\nname: shoulder\nskinning: smooth\nskeleton:\n"
        "  - {name: chest, at: [0, 1, 0], tail: [0, 0.5, 0], dof: {x: [-30, 30]}}\n"
        "  - {name: clav, parent: chest, at: [0.15, 0.4, 0], tail: [0.1, 0, 0], dof: {z: [-20, 20]}}\n"
        "  - {name: arm, parent: clav, blend: 0.1, at: [0.1, 0, 0], tail: [0.35, 0, 0], dof: {x: [-90, 90], z: [-90, 90]}}\n"
        "  - {name: fore, parent: arm, at: [0.35, 0, 0], tail: [0.3, 0, 0], dof: {z: [0, 120]}}\n"
        "parts:\n  - {bone: chest, box: {size: [0.4, 0.5, 0.25]}}\n"
        "  - {bone: clav, sphere: {radius: 0.07}, at: [0.08, 0, 0]}\n"
        "  - {bone: arm, capsule: {radius: 0.06}}\n  - {bone: fore, capsule: {radius: 0.05}}\n"
        "poses:\n  fwd: {arm: {x: -80}}\n"
    )
    c = compile_rig(load_rig(spec))
    arm = c.rig.joint_index("arm")
    assert c.band_width[arm] == pytest.approx(0.1)
    joints, weights = c.influences.joints, c.influences.weights
    assert ((joints == arm) & (weights > 0.01) & (weights < 0.99)).any(axis=1).sum() > 50


def test_a_capsule_whose_side_is_not_plain_strips_keeps_its_shape_and_compiles(tmp_path):
    """400 segments: the hull split one side quad across a vertex off its rings, the extra rows
    made it not manifold and the union failed (exit 70). Now that part keeps its tessellation."""
    spec = tmp_path / "fine.yaml"
    spec.write_text(
        "rigc: 1\nname: fine\nskinning: smooth\nskeleton:\n  - {name: a, tail: [0, 0.3, 0]}\n"
        "  - {name: b, parent: a, at: [0, 0.3, 0], tail: [0, 0.3, 0], dof: {x: [-10, 10]}}\n"
        "parts:\n  - {bone: a, capsule: {radius: 0.05}, segments: 400}\n"
        "  - {bone: b, capsule: {radius: 0.05}, segments: 400}\n"
    )
    res = run_rigc("compile", spec, "-o", tmp_path / "fine.usda")
    assert res.returncode == 0, res.stderr
    assert "vertices blend" in res.stderr
