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

import shutil
import tempfile
from functools import cache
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


@cache
def _look_templates():
    """An anonymous layer holding one part's Material (with its shader) at /Material and its
    GeomSubset at /Subset, to be copied per part (made once per process: only read)."""
    from pxr import Gf, Sdf

    layer = Sdf.Layer.CreateAnonymous()
    token, uniform = Sdf.ValueTypeNames.Token, Sdf.VariabilityUniform

    def prim(path: str, type_name: str):
        spec = Sdf.CreatePrimInLayer(layer, path)
        spec.specifier = Sdf.SpecifierDef
        spec.typeName = type_name
        return spec

    material = prim("/Material", "Material")
    shader = prim("/Material/PreviewSurface", "Shader")
    Sdf.AttributeSpec(shader, "info:id", token, uniform).default = "UsdPreviewSurface"
    Sdf.AttributeSpec(shader, "inputs:diffuseColor", Sdf.ValueTypeNames.Color3f).default = Gf.Vec3f(1.0)
    Sdf.AttributeSpec(shader, "inputs:roughness", Sdf.ValueTypeNames.Float).default = 0.6
    Sdf.AttributeSpec(shader, "outputs:surface", token)
    surface = Sdf.AttributeSpec(material, "outputs:surface", token)
    surface.connectionPathList.explicitItems = [Sdf.Path("/Material/PreviewSurface.outputs:surface")]
    subset = prim("/Subset", "GeomSubset")
    subset.SetInfo("apiSchemas", Sdf.TokenListOp.Create(prependedItems=["MaterialBindingAPI"]))
    Sdf.AttributeSpec(subset, "elementType", token, uniform).default = "face"
    Sdf.AttributeSpec(subset, "familyName", token, uniform).default = "materialBind"
    Sdf.AttributeSpec(subset, "indices", Sdf.ValueTypeNames.IntArray)
    Sdf.RelationshipSpec(subset, "material:binding", custom=False)
    return layer


def _author_part_looks(layer, compiled: CompiledRig, looks_path, body_path) -> None:
    """Per part: a UsdPreviewSurface material under Looks and a GeomSubset under Body bound to it.

    Each is a copy of a template spec (`Sdf.CopySpec`, which also re-targets the material's
    connection to its own shader): the same scene description that UsdShade's and UsdGeom's
    schema calls make, ~4x cheaper for hundreds of parts. The layer has no stage by now, so no
    change block either (one cost 6% here, batching notices nobody listens to); the subsets'
    indices are slices of one arange (faces are sorted by part).
    """
    from pxr import Gf, Sdf, Vt

    templates = _look_templates()
    material_template, subset_template = Sdf.Path("/Material"), Sdf.Path("/Subset")
    start = compiled.part_face_start.tolist()
    face_index = np.arange(len(compiled.faces), dtype=np.int32)
    for k, part in enumerate(compiled.rig.parts):
        if start[k + 1] == start[k]:
            continue  # wholly inside other parts: no faces, so no subset (a warning says so)
        material_path = looks_path.AppendChild(part.name)
        Sdf.CopySpec(templates, material_template, layer, material_path)
        color = material_path.AppendChild("PreviewSurface").AppendProperty("inputs:diffuseColor")
        layer.GetAttributeAtPath(color).default = Gf.Vec3f(*part.color)
        subset_path = body_path.AppendChild(part.name)
        Sdf.CopySpec(templates, subset_template, layer, subset_path)
        layer.GetAttributeAtPath(subset_path.AppendProperty("indices")).default = Vt.IntArray.FromNumpy(
            face_index[start[k] : start[k + 1]]
        )
        binding = layer.GetRelationshipAtPath(subset_path.AppendProperty("material:binding"))
        binding.targetPathList.explicitItems = [material_path]


def write_usd(compiled: CompiledRig, out: Output, pose: str | None = None) -> None:
    """Write the asset; the format follows the extension (.usdz is packaged). Every pose is in
    the asset, so `pose` (which OBJ output uses) changes nothing here."""
    layer = build_layer(compiled)
    path = Path(out.temp)
    if path.suffix.lower() != ".usdz":
        if not layer.Export(str(path)):
            raise RuntimeError(f"USD could not write {path}")
        return
    from pxr import UsdUtils

    tmpdir = Path(tempfile.mkdtemp(prefix="rigc-usdz-"))
    try:
        inner = tmpdir / f"{compiled.rig.name}.usdc"
        layer.Export(str(inner))
        if not UsdUtils.CreateNewUsdzPackage(str(inner), str(path)):
            raise RuntimeError(f"USD could not package {path}")
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
