"""UsdSkel back end (.usda, .usdc, .usd, .usdz), laid out exactly as the contract says.

/<name>                 SkelRoot, kind component
/<name>/Skeleton        Skeleton + SkelBindingAPI: joints, bindTransforms (world), restTransforms
/<name>/Skeleton/Poses  SkelAnimation: time code 0 = rest, k = k-th pose (full local transforms)
/<name>/Body            Mesh + SkelBindingAPI: rest points, rigid jointIndices / jointWeights
/<name>/Body/<part>     GeomSubset (materialBind, partition) bound to /<name>/Looks/<part>
Arrays go to Vt straight from numpy; rigc's matrices are column-vector, USD's row-vector, hence
the transposes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rigc import __version__
from rigc.backends.output import Output
from rigc.compiler import CompiledRig
from rigc.geometry.skeleton import pose_arrays, posed_local
from rigc.geometry.transforms import column_bounds, quaternions_from_matrices


def _usd_matrices(m: np.ndarray):
    from pxr import Vt

    return Vt.Matrix4dArray.FromNumpy(np.ascontiguousarray(np.swapaxes(m, -1, -2)))


def build_layer(compiled: CompiledRig):
    """The whole asset as an anonymous layer (prims authored in the order the layout lists).

    Authored as Sdf specs, in the very order (spec by spec, field by field) in which UsdSkel's,
    UsdGeom's and UsdShade's schema calls on a stage stored them: .usdc writes fields in the
    order they are stored, and the bytes are unchanged (every example, test and bench rig). No
    stage: a stage's first schema call loads the schema registry (every plugin's
    generatedSchema, ~9 ms of a biped compile's start), and its change processing cost as much
    as the authoring (100k bench centipede, 200 parts: 29 -> 24 ms when the looks left it).
    """
    from pxr import Sdf

    rig = compiled.rig
    layer = Sdf.Layer.CreateAnonymous(".usda")
    root_spec = layer.pseudoRoot
    # what UsdGeom.SetStageUpAxis, SetStageMetersPerUnit and the stage's time code setters store
    root_spec.SetInfo("upAxis", "Z" if rig.up_axis == "Z" else "Y")
    root_spec.SetInfo("metersPerUnit", float(rig.meters_per_unit))
    layer.startTimeCode = 0.0
    layer.endTimeCode = float(len(rig.poses))
    layer.timeCodesPerSecond = 24.0
    layer.framesPerSecond = 24.0
    layer.customLayerData = {
        "rigc:poses": {pose.name: k for k, pose in enumerate(rig.all_poses())},
        "rigc:version": __version__,
    }
    skel_root = _prim(root_spec, rig.name, "SkelRoot")
    skel_root.SetInfo("kind", "component")
    layer.defaultPrim = rig.name
    skeleton = _define_skeleton(layer, compiled, skel_root)
    body = _define_body(compiled, skel_root, skeleton.path)
    looks = _prim(skel_root, "Looks", "Scope")
    body.SetInfo(
        "apiSchemas", Sdf.TokenListOp.Create(prependedItems=["SkelBindingAPI", "MaterialBindingAPI"])
    )
    _author_part_looks(layer, compiled, looks.path, body.path)
    # what UsdGeom.Subset.SetFamilyType(body, materialBind, partition) authors, last
    _attribute(body, "subsetFamily:materialBind:familyType", "Token", "partition", uniform=True)
    return layer


def _attribute(prim, name: str, type_name: str, default=None, uniform: bool = False, **info):
    """An attribute spec as a schema's Create...Attr makes it: the spec, then `info` (a
    primvar's interpolation, elementSize) in order, then the default if there is one."""
    from pxr import Sdf

    variability = Sdf.VariabilityUniform if uniform else Sdf.VariabilityVarying
    spec = Sdf.AttributeSpec(prim, name, getattr(Sdf.ValueTypeNames, type_name), variability)
    for key, value in info.items():
        spec.SetInfo(key, value)
    if default is not None:
        spec.default = default
    return spec


def _relationship(prim, name: str, target):
    """A relationship spec with one explicit target (what CreateXRel().SetTargets([t]) stores)."""
    from pxr import Sdf

    spec = Sdf.RelationshipSpec(prim, name, custom=False)
    spec.targetPathList.explicitItems = [target]
    return spec


def _define_skeleton(layer, compiled: CompiledRig, skel_root):
    """The Skeleton (joints, bind and rest transforms, the spec's limits) and its Poses
    animation: time code 0 = rest, k = the k-th pose, as full local transforms O_i * S_i."""
    from pxr import Gf, Sdf, Vt

    rig, skel = compiled.rig, compiled.skeleton
    joints = Vt.TokenArray(rig.joint_paths())
    skeleton = _prim(skel_root, "Skeleton", "Skeleton")
    skeleton.SetInfo("apiSchemas", Sdf.TokenListOp.Create(prependedItems=["SkelBindingAPI"]))
    _attribute(skeleton, "joints", "TokenArray", joints, uniform=True)
    _attribute(skeleton, "bindTransforms", "Matrix4dArray", _usd_matrices(skel.rest_world), uniform=True)
    _attribute(skeleton, "restTransforms", "Matrix4dArray", _usd_matrices(skel.offsets), uniform=True)
    limits = {}
    for joint in rig.joints:
        record = joint.limits_record()
        limits[joint.name] = {k: Gf.Vec2d(*v) if isinstance(v, list) else v for k, v in record.items()}
    skeleton.SetInfo("customData", {"rigc": {"limits": limits}})  # SetCustomDataByKey("rigc:limits") nests

    anim = _prim(skeleton, "Poses", "SkelAnimation")
    _attribute(anim, "joints", "TokenArray", joints, uniform=True)
    paths = [
        _attribute(anim, name, type_name).path
        for name, type_name in (
            ("translations", "Float3Array"),
            ("rotations", "QuatfArray"),
            ("scales", "Half3Array"),
        )
    ]
    scales = Vt.Vec3hArray.FromNumpy(np.ones((len(rig.joints), 3), dtype=np.float16))
    for k, pose in enumerate(rig.all_poses()):
        local = posed_local(skel, *pose_arrays(pose))
        rotations = quaternions_from_matrices(local[:, :3, :3]).astype(np.float32)
        layer.SetTimeSample(paths[0], k, Vt.Vec3fArray.FromNumpy(local[:, :3, 3].astype(np.float32)))
        layer.SetTimeSample(paths[1], k, Vt.QuatfArray.FromNumpy(rotations))
        layer.SetTimeSample(paths[2], k, scales)
    _relationship(skeleton, "skel:animationSource", anim.path)
    return skeleton


def _define_body(compiled: CompiledRig, skel_root, skeleton_path):
    """The one Mesh: rest points in skeleton space, no xformOps, per-face display colours and
    the joint binding (one influence of weight 1 per vertex when rigid)."""
    from pxr import Gf, Sdf, Vt

    body = _prim(skel_root, "Body", "Mesh")
    points = compiled.points.astype(np.float32)
    _attribute(body, "points", "Point3fArray", Vt.Vec3fArray.FromNumpy(points))
    counts = Vt.IntArray.FromNumpy(np.full(len(compiled.faces), 3, dtype=np.int32))
    _attribute(body, "faceVertexCounts", "IntArray", counts)
    indices = Vt.IntArray.FromNumpy(np.ascontiguousarray(compiled.faces, dtype=np.int32).reshape(-1))
    _attribute(body, "faceVertexIndices", "IntArray", indices)
    _attribute(body, "subdivisionScheme", "Token", "none", uniform=True)
    _attribute(body, "orientation", "Token", "rightHanded", uniform=True)
    _attribute(body, "doubleSided", "Bool", False, uniform=True)
    lo, hi = column_bounds(points)
    _attribute(body, "extent", "Float3Array", Vt.Vec3fArray.FromNumpy(np.stack([lo, hi])))
    colors = np.array([p.color for p in compiled.rig.parts], dtype=np.float32)
    # faces are sorted by part: each part's colour repeated over its run (a gather cost 3x)
    display = Vt.Vec3fArray.FromNumpy(np.repeat(colors, np.diff(compiled.part_face_start), axis=0))
    _attribute(body, "primvars:displayColor", "Color3fArray", display, interpolation="uniform")
    body.SetInfo("apiSchemas", Sdf.TokenListOp.Create(prependedItems=["SkelBindingAPI"]))
    _relationship(body, "skel:skeleton", skeleton_path)
    influences = compiled.influences  # elementSize 1 when rigid, up to 4 when smooth
    joint_indices = Vt.IntArray.FromNumpy(np.ascontiguousarray(influences.joints, dtype=np.int32).reshape(-1))
    weights = Vt.FloatArray.FromNumpy(np.ascontiguousarray(influences.weights, dtype=np.float32).reshape(-1))
    vertex = {"interpolation": "vertex", "elementSize": influences.width}
    _attribute(body, "primvars:skel:jointIndices", "IntArray", joint_indices, **vertex)
    _attribute(body, "primvars:skel:jointWeights", "FloatArray", weights, **vertex)
    _attribute(body, "primvars:skel:geomBindTransform", "Matrix4d", Gf.Matrix4d(1.0))
    return body


def _author_part_looks(layer, compiled: CompiledRig, looks_path, body_path) -> None:
    """Per part: a UsdPreviewSurface material under Looks and a GeomSubset under Body bound to it.

    Authored as Sdf specs, field by field in a fixed order: the same scene description that
    UsdShade's and UsdGeom's schema calls make, ~4x cheaper for hundreds of parts. Not by
    `Sdf.CopySpec` of a template (as before): it copies a spec's fields in an order that varies
    from process to process (pointer order of their tokens), and .usdc writes fields in the
    order they are stored, so a large rig's .usdc bytes differed between runs while its text
    did not. The layer has no stage by now, so no change block either (one cost 6% here,
    batching notices nobody listens to); the subsets' indices are slices of one arange (faces
    are sorted by part).
    """
    from pxr import Gf, Sdf, Vt

    names = Sdf.ValueTypeNames
    token, color3f, real, int_array = names.Token, names.Color3f, names.Float, names.IntArray
    uniform, define = Sdf.VariabilityUniform, Sdf.SpecifierDef
    prim_spec, attribute_spec, relationship_spec = Sdf.PrimSpec, Sdf.AttributeSpec, Sdf.RelationshipSpec
    bind_api = Sdf.TokenListOp.Create(prependedItems=["MaterialBindingAPI"])
    looks, body = layer.GetPrimAtPath(looks_path), layer.GetPrimAtPath(body_path)
    start = compiled.part_face_start.tolist()
    face_index = np.arange(len(compiled.faces), dtype=np.int32)
    for k, part in enumerate(compiled.rig.parts):
        if start[k + 1] == start[k]:
            continue  # wholly inside other parts: no faces, so no subset (a warning says so)
        material = prim_spec(looks, part.name, define, "Material")
        shader = prim_spec(material, "PreviewSurface", define, "Shader")
        attribute_spec(shader, "info:id", token, uniform).default = "UsdPreviewSurface"
        attribute_spec(shader, "inputs:diffuseColor", color3f).default = Gf.Vec3f(*part.color)
        attribute_spec(shader, "inputs:roughness", real).default = 0.6
        output = attribute_spec(shader, "outputs:surface", token)
        surface = attribute_spec(material, "outputs:surface", token)
        surface.connectionPathList.explicitItems = [output.path]
        subset = prim_spec(body, part.name, define, "GeomSubset")
        subset.SetInfo("apiSchemas", bind_api)
        attribute_spec(subset, "elementType", token, uniform).default = "face"
        attribute_spec(subset, "familyName", token, uniform).default = "materialBind"
        attribute_spec(subset, "indices", int_array).default = Vt.IntArray.FromNumpy(
            face_index[start[k] : start[k + 1]]
        )
        binding = relationship_spec(subset, "material:binding", custom=False)
        binding.targetPathList.explicitItems = [material.path]


def _prim(parent, name: str, type_name: str):
    """A `def` prim spec: specifier, then typeName (the order UsdStage.DefinePrim stores them;
    the constructor sets them in that order, one call instead of two)."""
    from pxr import Sdf

    return Sdf.PrimSpec(parent, name, Sdf.SpecifierDef, type_name)


def _export(layer, path: Path) -> None:
    """layer.Export, a file system's refusal (a full disk) an OSError naming the file (so the
    command says `cannot write X: ...`, exit 2) rather than a Tf.ErrorException (a traceback)."""
    from pxr import Tf

    try:
        ok = layer.Export(str(path))
    except Tf.ErrorException as exc:
        import re

        said = re.findall(r": '([^']+)'", str(exc))
        raise OSError(None, said[0] if said else "USD could not write the file", str(path)) from None
    if not ok:
        raise OSError(None, "USD could not write the file", str(path))


PACKAGE_NAME_CHARS = 100  # a .usdz's inner layer is named after the rig up to this length


def _package_name(name: str) -> str:
    """The inner layer's file name: the rig's name, or for a name too long for a file system
    (USD's safe-output temporary adds to it; 249 letters failed) its start and a digest."""
    if len(name) <= PACKAGE_NAME_CHARS:
        return name
    import hashlib

    return f"{name[:80]}_{hashlib.sha256(name.encode()).hexdigest()[:12]}"


def write_usd(compiled: CompiledRig, out: Output, pose: str | None = None) -> None:
    """Write the asset; the format follows the extension (.usdz is packaged). Every pose is in
    the asset, so `pose` (which OBJ output uses) changes nothing here."""
    layer = build_layer(compiled)
    path = Path(out.temp)
    if path.suffix.lower() != ".usdz":
        _export(layer, path)
        return
    import os
    import shutil  # start-up: only .usdz needs these (with bz2, lzma, random: ~7 ms)
    import tempfile
    import time

    from pxr import UsdUtils

    tmpdir = Path(tempfile.mkdtemp(prefix="rigc-usdz-"))
    try:
        inner = tmpdir / f"{_package_name(compiled.rig.name)}.usdc"
        _export(layer, inner)
        # the package's zip entry takes the file's modification time: a fixed one (the zip
        # format's first date, local time as zip stores it) keeps the .usdz byte for byte the same
        epoch = time.mktime((1980, 1, 1, 0, 0, 0, 0, 0, -1))
        os.utime(inner, (epoch, epoch))
        if not UsdUtils.CreateNewUsdzPackage(str(inner), str(path)):
            raise RuntimeError(f"USD could not package {path}")
        import zipfile

        if not zipfile.is_zipfile(path):  # a full disk: USD says True and leaves a cut-off zip
            raise OSError(None, "the package was cut short (is the disk full?)", str(path))
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
