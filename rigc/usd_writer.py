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
from pathlib import Path

import numpy as np

from rigc import __version__
from rigc.arrays import column_bounds
from rigc.compiler import CompiledRig
from rigc.skeleton import pose_arrays, posed_local


def quaternions_from_matrices(r: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations -> (N, 4) unit quaternions as (x, y, z, w), w >= 0 (Shepperd)."""
    r = np.asarray(r, dtype=np.float64)
    m00, m11, m22 = r[:, 0, 0], r[:, 1, 1], r[:, 2, 2]
    trace = m00 + m11 + m22
    q = np.empty((len(r), 4))
    cases = np.stack([trace, m00, m11, m22], axis=1).argmax(axis=1)
    for case in range(4):
        sel = cases == case
        if not sel.any():
            continue
        m = r[sel]
        if case == 0:
            s = np.sqrt(1.0 + trace[sel]) * 2
            q[sel] = np.stack(
                [
                    (m[:, 2, 1] - m[:, 1, 2]) / s,
                    (m[:, 0, 2] - m[:, 2, 0]) / s,
                    (m[:, 1, 0] - m[:, 0, 1]) / s,
                    0.25 * s,
                ],
                axis=1,
            )
        elif case == 1:
            s = np.sqrt(1.0 + m[:, 0, 0] - m[:, 1, 1] - m[:, 2, 2]) * 2
            q[sel] = np.stack(
                [
                    0.25 * s,
                    (m[:, 0, 1] + m[:, 1, 0]) / s,
                    (m[:, 0, 2] + m[:, 2, 0]) / s,
                    (m[:, 2, 1] - m[:, 1, 2]) / s,
                ],
                axis=1,
            )
        elif case == 2:
            s = np.sqrt(1.0 + m[:, 1, 1] - m[:, 0, 0] - m[:, 2, 2]) * 2
            q[sel] = np.stack(
                [
                    (m[:, 0, 1] + m[:, 1, 0]) / s,
                    0.25 * s,
                    (m[:, 1, 2] + m[:, 2, 1]) / s,
                    (m[:, 0, 2] - m[:, 2, 0]) / s,
                ],
                axis=1,
            )
        else:
            s = np.sqrt(1.0 + m[:, 2, 2] - m[:, 0, 0] - m[:, 1, 1]) * 2
            q[sel] = np.stack(
                [
                    (m[:, 0, 2] + m[:, 2, 0]) / s,
                    (m[:, 1, 2] + m[:, 2, 1]) / s,
                    0.25 * s,
                    (m[:, 1, 0] - m[:, 0, 1]) / s,
                ],
                axis=1,
            )
    q *= np.where(q[:, 3:4] < 0, -1.0, 1.0)
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _usd_matrices(m: np.ndarray):
    from pxr import Vt

    return Vt.Matrix4dArray.FromNumpy(np.ascontiguousarray(np.swapaxes(m, -1, -2)))


def build_stage(compiled: CompiledRig):
    """The whole asset as an in-memory stage."""
    from pxr import Gf, Kind, Sdf, Usd, UsdGeom, UsdShade, UsdSkel, Vt

    rig, skel = compiled.rig, compiled.skeleton
    root_path = Sdf.Path(f"/{rig.name}")
    stage = Usd.Stage.CreateInMemory()
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z if rig.up_axis == "Z" else UsdGeom.Tokens.y)
    UsdGeom.SetStageMetersPerUnit(stage, rig.meters_per_unit)
    stage.SetStartTimeCode(0)
    stage.SetEndTimeCode(len(rig.poses))
    stage.SetTimeCodesPerSecond(24)
    stage.SetFramesPerSecond(24)
    layer = stage.GetRootLayer()
    layer.customLayerData = {
        "rigc:poses": {pose.name: k for k, pose in enumerate(rig.all_poses())},
        "rigc:version": __version__,
    }

    skel_root = UsdSkel.Root.Define(stage, root_path)
    Usd.ModelAPI(skel_root.GetPrim()).SetKind(Kind.Tokens.component)
    stage.SetDefaultPrim(skel_root.GetPrim())

    joint_paths = rig.joint_paths()
    joints = Vt.TokenArray(joint_paths)
    skeleton = UsdSkel.Skeleton.Define(stage, root_path.AppendChild("Skeleton"))
    skel_binding = UsdSkel.BindingAPI.Apply(skeleton.GetPrim())
    skeleton.CreateJointsAttr(joints)
    skeleton.CreateBindTransformsAttr(_usd_matrices(skel.rest_world))
    skeleton.CreateRestTransformsAttr(_usd_matrices(skel.offsets))
    limits = {}
    for j in rig.joints:
        entry = {"roll": float(j.roll), "free": not j.dof_given}
        for axis, lim in zip("xyz", j.limits, strict=True):
            entry[axis] = Gf.Vec2d(*lim) if lim is not None else "locked"
        limits[j.name] = entry
    skeleton.GetPrim().SetCustomDataByKey("rigc:limits", limits)

    anim = UsdSkel.Animation.Define(stage, skeleton.GetPath().AppendChild("Poses"))
    anim.CreateJointsAttr(joints)
    t_attr = anim.CreateTranslationsAttr()
    r_attr = anim.CreateRotationsAttr()
    s_attr = anim.CreateScalesAttr()
    scales = Vt.Vec3hArray.FromNumpy(np.ones((len(rig.joints), 3), dtype=np.float16))
    for k, pose in enumerate(rig.all_poses()):
        local = posed_local(skel, *pose_arrays(rig, pose))
        time = Usd.TimeCode(k)
        t_attr.Set(Vt.Vec3fArray.FromNumpy(local[:, :3, 3].astype(np.float32)), time)
        r_attr.Set(
            Vt.QuatfArray.FromNumpy(quaternions_from_matrices(local[:, :3, :3]).astype(np.float32)), time
        )
        s_attr.Set(scales, time)
    skel_binding.CreateAnimationSourceRel().SetTargets([anim.GetPath()])

    body = UsdGeom.Mesh.Define(stage, root_path.AppendChild("Body"))
    points = compiled.points.astype(np.float32)
    body.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(points))
    body.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(compiled.faces), 3, dtype=np.int32)))
    body.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(compiled.faces.reshape(-1).astype(np.int32)))
    body.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    body.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
    body.CreateDoubleSidedAttr(False)
    lo, hi = column_bounds(points)
    body.CreateExtentAttr(Vt.Vec3fArray.FromNumpy(np.stack([lo, hi])))
    colors = np.array([p.color for p in rig.parts], dtype=np.float32)
    display = body.CreateDisplayColorPrimvar(UsdGeom.Tokens.uniform)
    display.Set(Vt.Vec3fArray.FromNumpy(colors[compiled.face_part]))
    binding = UsdSkel.BindingAPI.Apply(body.GetPrim())
    binding.CreateSkeletonRel().SetTargets([skeleton.GetPath()])
    binding.CreateJointIndicesPrimvar(False, 1).Set(
        Vt.IntArray.FromNumpy(compiled.joint_of_vertex.astype(np.int32))
    )
    binding.CreateJointWeightsPrimvar(False, 1).Set(
        Vt.FloatArray.FromNumpy(np.ones(len(points), dtype=np.float32))
    )
    binding.CreateGeomBindTransformAttr(Gf.Matrix4d(1.0))

    looks = UsdGeom.Scope.Define(stage, root_path.AppendChild("Looks"))
    UsdShade.MaterialBindingAPI.Apply(body.GetPrim())
    face_order = np.argsort(compiled.face_part, kind="stable")
    bounds = np.searchsorted(compiled.face_part[face_order], np.arange(len(rig.parts) + 1))
    _author_part_looks(stage.GetRootLayer(), compiled, looks.GetPath(), body.GetPath(), face_order, bounds)
    UsdGeom.Subset.SetFamilyType(body, UsdShade.Tokens.materialBind, UsdGeom.Tokens.partition)
    return stage


def _look_templates():
    """An anonymous layer holding one part's Material (with its shader) at /Material and its
    GeomSubset at /Subset, to be copied per part."""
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


def _author_part_looks(layer, compiled: CompiledRig, looks_path, body_path, face_order, bounds) -> None:
    """Per part: a UsdPreviewSurface material under Looks and a GeomSubset under Body bound to it.

    Each is a copy of a template spec (`Sdf.CopySpec`, which also re-targets the material's
    connection to its own shader), in one change block: the same scene description that
    UsdShade's and UsdGeom's schema calls make, ~4x cheaper for hundreds of parts.
    """
    from pxr import Gf, Sdf, Vt

    templates = _look_templates()
    material_template, subset_template = Sdf.Path("/Material"), Sdf.Path("/Subset")
    with Sdf.ChangeBlock():
        for k, part in enumerate(compiled.rig.parts):
            faces = face_order[bounds[k] : bounds[k + 1]]
            if len(faces) == 0:
                continue  # wholly inside other parts: no faces, so no subset (a warning says so)
            material_path = looks_path.AppendChild(part.name)
            Sdf.CopySpec(templates, material_template, layer, material_path)
            color = material_path.AppendChild("PreviewSurface").AppendProperty("inputs:diffuseColor")
            layer.GetAttributeAtPath(color).default = Gf.Vec3f(*part.color)
            subset_path = body_path.AppendChild(part.name)
            Sdf.CopySpec(templates, subset_template, layer, subset_path)
            layer.GetAttributeAtPath(subset_path.AppendProperty("indices")).default = Vt.IntArray.FromNumpy(
                faces.astype(np.int32)
            )
            binding = layer.GetRelationshipAtPath(subset_path.AppendProperty("material:binding"))
            binding.targetPathList.explicitItems = [material_path]


def write_usd(compiled: CompiledRig, path: Path) -> None:
    """Write the asset; the format follows the extension of `path` (.usdz is packaged)."""
    stage = build_stage(compiled)
    path = Path(path)
    if path.suffix.lower() != ".usdz":
        if not stage.GetRootLayer().Export(str(path)):
            raise RuntimeError(f"USD could not write {path}")
        return
    from pxr import UsdUtils

    tmpdir = Path(tempfile.mkdtemp(prefix="rigc-usdz-"))
    try:
        inner = tmpdir / f"{compiled.rig.name}.usdc"
        stage.GetRootLayer().Export(str(inner))
        if not UsdUtils.CreateNewUsdzPackage(str(inner), str(path)):
            raise RuntimeError(f"USD could not package {path}")
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
