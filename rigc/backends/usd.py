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

    The skeleton and the body are authored through a stage (UsdSkel's and UsdGeom's schema
    calls); the stage is then released before the per-part looks are copied in, so that the
    hundreds of new prims are not recomposed into a stage nobody reads (its change processing
    cost as much as authoring them). The subset family type, which UsdGeom would author on the
    body last, is written as the same attribute spec, last. Byte-identical output;
    100k bench centipede (200 parts): 29 -> 24 ms for the layer.
    """
    from pxr import Kind, Sdf, Usd, UsdGeom, UsdShade, UsdSkel

    rig = compiled.rig
    root_path = Sdf.Path(f"/{rig.name}")
    layer = Sdf.Layer.CreateAnonymous(".usda")
    stage = Usd.Stage.Open(layer)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z if rig.up_axis == "Z" else UsdGeom.Tokens.y)
    UsdGeom.SetStageMetersPerUnit(stage, rig.meters_per_unit)
    stage.SetStartTimeCode(0)
    stage.SetEndTimeCode(len(rig.poses))
    stage.SetTimeCodesPerSecond(24)
    stage.SetFramesPerSecond(24)
    layer.customLayerData = {
        "rigc:poses": {pose.name: k for k, pose in enumerate(rig.all_poses())},
        "rigc:version": __version__,
    }
    skel_root = UsdSkel.Root.Define(stage, root_path)
    Usd.ModelAPI(skel_root.GetPrim()).SetKind(Kind.Tokens.component)
    stage.SetDefaultPrim(skel_root.GetPrim())
    skeleton = _define_skeleton(stage, compiled, root_path.AppendChild("Skeleton"))
    body_path = _define_body(stage, compiled, root_path.AppendChild("Body"), skeleton.GetPath()).GetPath()
    looks_path = UsdGeom.Scope.Define(stage, root_path.AppendChild("Looks")).GetPath()
    UsdShade.MaterialBindingAPI.Apply(stage.GetPrimAtPath(body_path))
    del stage, skel_root, skeleton  # the layer lives on (`layer` holds it)
    _author_part_looks(layer, compiled, looks_path, body_path)
    # what UsdGeom.Subset.SetFamilyType(body, materialBind, partition) authors
    family = Sdf.AttributeSpec(
        layer.GetPrimAtPath(body_path),
        f"subsetFamily:{UsdShade.Tokens.materialBind}:familyType",
        Sdf.ValueTypeNames.Token,
        Sdf.VariabilityUniform,
        False,
    )
    family.default = UsdGeom.Tokens.partition
    return layer


def _define_skeleton(stage, compiled: CompiledRig, path):
    """The Skeleton (joints, bind and rest transforms, the spec's limits) and its Poses
    animation: time code 0 = rest, k = the k-th pose, as full local transforms O_i * S_i."""
    from pxr import Gf, Usd, UsdSkel, Vt

    rig, skel = compiled.rig, compiled.skeleton
    joints = Vt.TokenArray(rig.joint_paths())
    skeleton = UsdSkel.Skeleton.Define(stage, path)
    skel_binding = UsdSkel.BindingAPI.Apply(skeleton.GetPrim())
    skeleton.CreateJointsAttr(joints)
    skeleton.CreateBindTransformsAttr(_usd_matrices(skel.rest_world))
    skeleton.CreateRestTransformsAttr(_usd_matrices(skel.offsets))
    limits = {}
    for joint in rig.joints:
        record = joint.limits_record()
        limits[joint.name] = {k: Gf.Vec2d(*v) if isinstance(v, list) else v for k, v in record.items()}
    skeleton.GetPrim().SetCustomDataByKey("rigc:limits", limits)

    anim = UsdSkel.Animation.Define(stage, skeleton.GetPath().AppendChild("Poses"))
    anim.CreateJointsAttr(joints)
    t_attr = anim.CreateTranslationsAttr()
    r_attr = anim.CreateRotationsAttr()
    s_attr = anim.CreateScalesAttr()
    scales = Vt.Vec3hArray.FromNumpy(np.ones((len(rig.joints), 3), dtype=np.float16))
    for k, pose in enumerate(rig.all_poses()):
        local = posed_local(skel, *pose_arrays(pose))
        time = Usd.TimeCode(k)
        t_attr.Set(Vt.Vec3fArray.FromNumpy(local[:, :3, 3].astype(np.float32)), time)
        r_attr.Set(
            Vt.QuatfArray.FromNumpy(quaternions_from_matrices(local[:, :3, :3]).astype(np.float32)), time
        )
        s_attr.Set(scales, time)
    skel_binding.CreateAnimationSourceRel().SetTargets([anim.GetPath()])
    return skeleton


def _define_body(stage, compiled: CompiledRig, path, skeleton_path):
    """The one Mesh: rest points in skeleton space, no xformOps, per-face display colours and
    the joint binding (one influence of weight 1 per vertex when rigid)."""
    from pxr import Gf, UsdGeom, UsdSkel, Vt

    body = UsdGeom.Mesh.Define(stage, path)
    points = compiled.points.astype(np.float32)
    body.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(points))
    body.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(compiled.faces), 3, dtype=np.int32)))
    body.CreateFaceVertexIndicesAttr(
        Vt.IntArray.FromNumpy(np.ascontiguousarray(compiled.faces, dtype=np.int32).reshape(-1))
    )
    body.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    body.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
    body.CreateDoubleSidedAttr(False)
    lo, hi = column_bounds(points)
    body.CreateExtentAttr(Vt.Vec3fArray.FromNumpy(np.stack([lo, hi])))
    colors = np.array([p.color for p in compiled.rig.parts], dtype=np.float32)
    display = body.CreateDisplayColorPrimvar(UsdGeom.Tokens.uniform)
    # faces are sorted by part: each part's colour repeated over its run (a gather cost 3x)
    display.Set(Vt.Vec3fArray.FromNumpy(np.repeat(colors, np.diff(compiled.part_face_start), axis=0)))
    binding = UsdSkel.BindingAPI.Apply(body.GetPrim())
    binding.CreateSkeletonRel().SetTargets([skeleton_path])
    influences = compiled.influences  # elementSize 1 when rigid, up to 4 when smooth
    binding.CreateJointIndicesPrimvar(False, influences.width).Set(
        Vt.IntArray.FromNumpy(np.ascontiguousarray(influences.joints, dtype=np.int32).reshape(-1))
    )
    binding.CreateJointWeightsPrimvar(False, influences.width).Set(
        Vt.FloatArray.FromNumpy(np.ascontiguousarray(influences.weights, dtype=np.float32).reshape(-1))
    )
    binding.CreateGeomBindTransformAttr(Gf.Matrix4d(1.0))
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

    token, color3f, uniform = Sdf.ValueTypeNames.Token, Sdf.ValueTypeNames.Color3f, Sdf.VariabilityUniform
    bind_api = Sdf.TokenListOp.Create(prependedItems=["MaterialBindingAPI"])
    looks, body = layer.GetPrimAtPath(looks_path), layer.GetPrimAtPath(body_path)
    start = compiled.part_face_start.tolist()
    face_index = np.arange(len(compiled.faces), dtype=np.int32)
    for k, part in enumerate(compiled.rig.parts):
        if start[k + 1] == start[k]:
            continue  # wholly inside other parts: no faces, so no subset (a warning says so)
        material = _prim(looks, part.name, "Material")
        shader = _prim(material, "PreviewSurface", "Shader")
        Sdf.AttributeSpec(shader, "info:id", token, uniform).default = "UsdPreviewSurface"
        Sdf.AttributeSpec(shader, "inputs:diffuseColor", color3f).default = Gf.Vec3f(*part.color)
        Sdf.AttributeSpec(shader, "inputs:roughness", Sdf.ValueTypeNames.Float).default = 0.6
        Sdf.AttributeSpec(shader, "outputs:surface", token)
        surface = Sdf.AttributeSpec(material, "outputs:surface", token)
        surface.connectionPathList.explicitItems = [shader.path.AppendProperty("outputs:surface")]
        subset = _prim(body, part.name, "GeomSubset")
        subset.SetInfo("apiSchemas", bind_api)
        Sdf.AttributeSpec(subset, "elementType", token, uniform).default = "face"
        Sdf.AttributeSpec(subset, "familyName", token, uniform).default = "materialBind"
        indices = Sdf.AttributeSpec(subset, "indices", Sdf.ValueTypeNames.IntArray)
        indices.default = Vt.IntArray.FromNumpy(face_index[start[k] : start[k + 1]])
        binding = Sdf.RelationshipSpec(subset, "material:binding", custom=False)
        binding.targetPathList.explicitItems = [material.path]


def _prim(parent, name: str, type_name: str):
    """A `def` prim spec: specifier, then typeName (the order UsdStage.DefinePrim stores them)."""
    from pxr import Sdf

    spec = Sdf.PrimSpec(parent, name, Sdf.SpecifierDef)
    spec.typeName = type_name
    return spec


def write_usd(compiled: CompiledRig, out: Output, pose: str | None = None) -> None:
    """Write the asset; the format follows the extension (.usdz is packaged). Every pose is in
    the asset, so `pose` (which OBJ output uses) changes nothing here."""
    layer = build_layer(compiled)
    path = Path(out.temp)
    if path.suffix.lower() != ".usdz":
        if not layer.Export(str(path)):
            raise RuntimeError(f"USD could not write {path}")
        return
    import shutil  # start-up: only .usdz needs these (with bz2, lzma, random: ~7 ms)
    import tempfile

    from pxr import UsdUtils

    tmpdir = Path(tempfile.mkdtemp(prefix="rigc-usdz-"))
    try:
        inner = tmpdir / f"{compiled.rig.name}.usdc"
        layer.Export(str(inner))
        if not UsdUtils.CreateNewUsdzPackage(str(inner), str(path)):
            raise RuntimeError(f"USD could not package {path}")
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
