"""glTF 2.0 back end (.glb, and .gltf with the buffer embedded as a data URI).

Layout (the contract's "glTF (.glb)" section):

- scene 0 = [Body, <root joint>]: the skinned mesh node at the scene root with no transform, and
  the joint hierarchy (root joint node at the scene root, children below it).
- One skin: `joints` are the joint nodes in rigc's parents-first order, `skeleton` = the root
  joint node, inverse bind matrices = inverse rest world transforms (MAT4, column-major).
- One mesh with one primitive per part (parts with no triangles are skipped), each with its own
  material (baseColorFactor = the part colour, metallic 0, roughness 0.6). Vertices are split
  per triangle so flat NORMALs are exact; each split vertex copies its welded vertex's joint:
  JOINTS_0 = [j, 0, 0, 0] (unsigned byte, or unsigned short past joint index 255), WEIGHTS_0 =
  [1, 0, 0, 0]. Triangles keep their compiled order within a part.
- One animation per pose, `rest` first and then the spec's poses in order, each keying every
  joint's translation, rotation and scale with a single keyframe at time 0 (full local
  transforms O_i * S_i, so switching clips never leaves a joint where the previous one put it).

glTF is Y-up and in metres, so everything goes through C = (Z-up -> Y-up: (x, y, z) ->
(x, z, -y)) times meters_per_unit: points p' = C p, transforms M' = C M C^-1. For rigid M that
is rotation R_c R R_c^T and translation s R_c t, so joint matrices stay rigid (the unit scale
lands in the translations only).

All binary data is numpy, packed once into one 4-byte-aligned little-endian blob; Python loops
run over parts and joints, never over vertices. The output is byte-for-byte deterministic.
"""

from __future__ import annotations

import base64
import functools
from pathlib import Path

import numpy as np

from rigc import __version__
from rigc.backends.output import Output
from rigc.compiler import CompiledRig
from rigc.diagnostics import Diagnostic, SpecError
from rigc.geometry.skeleton import pose_arrays, posed_local
from rigc.geometry.transforms import column_bounds, matmul, rigid_inverse, to_y_up, unit_quaternions_f32
from rigc.meshes.measure import unit_normals

FLOAT = 5126
UNSIGNED_BYTE = 5121
UNSIGNED_SHORT = 5123
ARRAY_BUFFER = 34962

MAX_JOINTS = 65536  # JOINTS_0 as unsigned short: joint indices 0..65535


def convert_points(points: np.ndarray, up_axis: str, meters_per_unit: float) -> np.ndarray:
    """Model-space points (N, 3) -> glTF Y-up metres (float64)."""
    rc = to_y_up(up_axis)
    return matmul(points, rc.T) * float(meters_per_unit)


def convert_transforms(m: np.ndarray, up_axis: str, meters_per_unit: float) -> np.ndarray:
    """Rigid (..., 4, 4) column-vector transforms M -> C M C^-1, still rigid (float64)."""
    rc = to_y_up(up_axis)
    m = np.asarray(m, dtype=np.float64)
    out = np.zeros_like(m)
    out[..., :3, :3] = matmul(matmul(rc, m[..., :3, :3]), rc.T)
    out[..., :3, 3] = matmul(m[..., :3, 3], rc.T) * float(meters_per_unit)
    out[..., 3, 3] = 1.0
    return out


class _Blob:
    """Binary chunks appended as buffer views, joined once; every view starts 4-byte aligned;
    and the accessors into those views."""

    def __init__(self) -> None:
        self.chunks: list[bytes | memoryview] = []
        self.size = 0
        self.views: list = []
        self.accessors: list = []

    def add(
        self,
        array: np.ndarray,
        *,
        target: int | None = None,
        stride: int | None = None,
        name: str | None = None,
    ) -> int:
        from pygltflib import BufferView

        data = memoryview(np.ascontiguousarray(array).reshape(-1).view(np.uint8))
        self.views.append(
            BufferView(
                buffer=0,
                byteOffset=self.size,
                byteLength=len(data),
                byteStride=stride,
                target=target,
                name=name,
            )
        )
        self.chunks.append(data)
        self.size += len(data)
        pad = -self.size % 4
        if pad:
            self.chunks.append(b"\0" * pad)
            self.size += pad
        return len(self.views) - 1

    def accessor(
        self, view: int, component: int, count: int, kind: str, offset: int = 0, lo=None, hi=None
    ) -> int:
        from pygltflib import Accessor

        self.accessors.append(
            Accessor(
                bufferView=view,
                byteOffset=offset,
                componentType=component,
                count=count,
                type=kind,
                min=lo,
                max=hi,
            )
        )
        return len(self.accessors) - 1

    def bytes(self) -> bytes:
        return b"".join(self.chunks)


def _floats(values: np.ndarray) -> list[float]:
    """float32 numbers as exact Python floats (so JSON min/max match the stored data)."""
    return [float(v) for v in np.asarray(values, dtype=np.float32).ravel()]


def check_joint_count(compiled: CompiledRig) -> None:
    """JOINTS_0 holds unsigned shorts at most: a rig past that cannot be glTF (a user limit,
    reported at the first joint past it, not a crash)."""
    rig = compiled.rig
    if len(rig.joints) <= MAX_JOINTS:
        return
    first_over = min(rig.joints[MAX_JOINTS:], key=lambda j: j.spec_index)
    raise SpecError(
        [
            Diagnostic.error(
                rig.display_path,
                first_over.line,
                first_over.column,
                "gltf-joints",
                f"glTF holds at most {MAX_JOINTS} joints per skin and '{rig.name}' has {len(rig.joints)}; "
                "write USD (.usdc) or OBJ for this rig, or split it",
            )
        ]
    )


def build_gltf(compiled: CompiledRig):
    """The asset as (pygltflib.GLTF2 with one buffer of byteLength N, the N-byte blob)."""
    from pygltflib import Asset, Buffer, Mesh, Scene, Skin

    check_joint_count(compiled)
    rig = compiled.rig
    blob = _Blob()
    materials, primitives = _mesh_primitives(blob, compiled)
    rest_world = convert_transforms(compiled.skeleton.rest_world, rig.up_axis, rig.meters_per_unit)
    ibm = np.swapaxes(rigid_inverse(rest_world), 1, 2).astype("<f4")  # column-major storage
    ibm_accessor = blob.accessor(blob.add(ibm, name="inverseBindMatrices"), FLOAT, len(rig.joints), "MAT4")
    translations, rotations = _pose_trs(compiled)
    nodes, root_node = _nodes(compiled, translations[0], rotations[0])
    animations = _animations(blob, compiled, translations, rotations)
    data = blob.bytes()
    gltf = _fast_gltf2()(
        asset=Asset(generator=f"rigc {__version__}", version="2.0"),
        scene=0,
        scenes=[Scene(name=rig.name, nodes=[0, root_node])],
        nodes=nodes,
        meshes=[Mesh(name="Body", primitives=primitives)],
        materials=materials,
        skins=[
            Skin(
                name="Skeleton",
                inverseBindMatrices=ibm_accessor,
                skeleton=root_node,
                joints=_joint_nodes(rig),
            )
        ],
        animations=animations,
        accessors=blob.accessors,
        bufferViews=blob.views,
        buffers=[Buffer(byteLength=len(data))],
    )
    return gltf, data


def _joint_nodes(rig) -> list[int]:
    """The node of each joint: node 0 is the mesh, joints follow in parents-first order."""
    return [1 + i for i in range(len(rig.joints))]


def _mesh_primitives(blob: _Blob, compiled: CompiledRig) -> tuple[list, list]:
    """(materials, primitives): one primitive per part with triangles, over vertex streams split
    per triangle corner (flat normals exact), each corner with its welded vertex's joint."""
    from pygltflib import Attributes, Material, PbrMetallicRoughness, Primitive

    rig = compiled.rig
    corners = compiled.faces.reshape(-1)  # sorted by part: each part's corners are one range
    positions = convert_points(compiled.points, rig.up_axis, rig.meters_per_unit).astype("<f4")[corners]
    normals = np.repeat(unit_normals(positions.astype(np.float64).reshape(-1, 3, 3)).astype("<f4"), 3, axis=0)
    joint_type = UNSIGNED_BYTE if len(rig.joints) <= 256 else UNSIGNED_SHORT
    joints = np.zeros((len(positions), 4), dtype="u1" if joint_type == UNSIGNED_BYTE else "<u2")
    influences = compiled.influences  # rigid: [j, 0, 0, 0] with [1, 0, 0, 0]
    joints[:, : influences.width] = influences.joints[corners]
    weights = np.zeros((len(positions), 4), dtype="<f4")
    weights[:, : influences.width] = influences.weights[corners]
    v_pos = blob.add(positions, target=ARRAY_BUFFER, stride=12, name="POSITION")
    v_nrm = blob.add(normals, target=ARRAY_BUFFER, stride=12, name="NORMAL")
    v_jnt = blob.add(joints, target=ARRAY_BUFFER, stride=joints.itemsize * 4, name="JOINTS_0")
    v_wgt = blob.add(weights, target=ARRAY_BUFFER, stride=16, name="WEIGHTS_0")
    materials: list = []
    primitives: list = []
    for k, part in enumerate(rig.parts):
        faces = compiled.part_faces(k)
        first, count = faces.start * 3, (faces.stop - faces.start) * 3
        if count == 0:
            continue  # wholly inside other parts: no triangles, no primitive (a warning says so)
        bounds = map(_floats, column_bounds(positions[first : first + count]))
        attrs = Attributes(
            POSITION=blob.accessor(v_pos, FLOAT, count, "VEC3", first * 12, *bounds),
            NORMAL=blob.accessor(v_nrm, FLOAT, count, "VEC3", first * 12),
            JOINTS_0=blob.accessor(v_jnt, joint_type, count, "VEC4", first * joints.itemsize * 4),
            WEIGHTS_0=blob.accessor(v_wgt, FLOAT, count, "VEC4", first * 16),
        )
        color = [*(min(max(float(c), 0.0), 1.0) for c in part.color), 1.0]
        pbr = PbrMetallicRoughness(baseColorFactor=color, metallicFactor=0.0, roughnessFactor=0.6)
        materials.append(Material(name=part.name, pbrMetallicRoughness=pbr))
        primitives.append(Primitive(attributes=attrs, material=len(materials) - 1))
    return materials, primitives


def _pose_trs(compiled: CompiledRig) -> tuple[np.ndarray, np.ndarray]:
    """(translations (P, J, 3), rotations (P, J, 4) x, y, z, w) float32 of every pose's local
    transforms O_i * S_i, rest first, in glTF axes and metres."""
    rig, skel = compiled.rig, compiled.skeleton
    poses = rig.all_poses()
    local = np.stack(
        [
            convert_transforms(posed_local(skel, *pose_arrays(p)), rig.up_axis, rig.meters_per_unit)
            for p in poses
        ]
    )
    translations = local[:, :, :3, 3].astype("<f4")
    rotations = unit_quaternions_f32(local[:, :, :3, :3].reshape(-1, 3, 3)).reshape(
        len(poses), len(rig.joints), 4
    )
    return translations, rotations


def _nodes(compiled: CompiledRig, rest_t: np.ndarray, rest_r: np.ndarray) -> tuple[list, int]:
    """(nodes, root joint node): the mesh node, then one node per joint at its rest local TRS
    carrying the spec's limits in extras (as USD's customData does)."""
    from pygltflib import Node

    rig = compiled.rig
    node_of_joint = _joint_nodes(rig)
    children: list[list[int]] = [[] for _ in rig.joints]
    for i, joint in enumerate(rig.joints):
        if joint.parent >= 0:
            children[joint.parent].append(node_of_joint[i])
    nodes = [Node(name="Body", mesh=0, skin=0)]
    for i, joint in enumerate(rig.joints):
        nodes.append(
            Node(
                name=joint.name,
                translation=_floats(rest_t[i]),
                rotation=_floats(rest_r[i]),
                children=children[i],
                extras={"rigc:limits": joint.limits_record()},
            )
        )
    return nodes, node_of_joint[int(np.flatnonzero(compiled.skeleton.parents < 0)[0])]


def _animations(blob: _Blob, compiled: CompiledRig, translations: np.ndarray, rotations: np.ndarray) -> list:
    """One animation per pose (rest first), keying every joint's TRS with one STEP keyframe at
    t = 0; equal output values share one accessor in one view of floats."""
    from pygltflib import Animation, AnimationChannel, AnimationChannelTarget, AnimationSampler

    rig = compiled.rig
    node_of_joint = _joint_nodes(rig)
    values: list[np.ndarray] = [np.zeros(1, dtype="<f4")]  # the shared time input [0]
    sizes = [1]
    seen: dict[tuple[str, bytes], int] = {}

    def value_slot(path: str, value: np.ndarray) -> int:
        key = (path, value.tobytes())
        if key not in seen:
            seen[key] = len(values)
            values.append(value)
            sizes.append(len(value))
        return seen[key]

    ones = np.ones(3, dtype="<f4")
    keyed: list[list[tuple[int, str, int]]] = []  # per pose: (node, path, slot)
    for k in range(len(translations)):
        keys = []
        for i, node in enumerate(node_of_joint):
            keys.append((node, "translation", value_slot("translation", translations[k, i])))
            keys.append((node, "rotation", value_slot("rotation", rotations[k, i])))
            keys.append((node, "scale", value_slot("scale", ones)))
        keyed.append(keys)
    offsets = np.concatenate([[0], np.cumsum(sizes)]) * 4
    anim_view = blob.add(np.concatenate(values).astype("<f4"), name="animation")
    time_accessor = blob.accessor(anim_view, FLOAT, 1, "SCALAR", 0, [0.0], [0.0])
    kinds = {1: "SCALAR", 3: "VEC3", 4: "VEC4"}
    slot_accessor = {
        slot: blob.accessor(anim_view, FLOAT, 1, kinds[sizes[slot]], int(offsets[slot]))
        for slot in sorted(seen.values())
    }
    animations = []
    for pose, keys in zip(rig.all_poses(), keyed, strict=True):
        channels = [
            AnimationChannel(sampler=n, target=AnimationChannelTarget(node=node, path=path))
            for n, (node, path, _) in enumerate(keys)
        ]
        samplers = [
            AnimationSampler(input=time_accessor, output=slot_accessor[slot], interpolation="STEP")
            for _, _, slot in keys
        ]
        animations.append(Animation(name=pose.name, samplers=samplers, channels=channels))
    return animations


_FIELDS: dict[type, tuple[str, ...]] = {}  # a pygltflib dataclass's field names, in order
_SCALARS = (int, float, str, bool, type(None))


def _asdict(value):
    """pygltflib's `gltf_asdict` (dataclasses to dicts, field by field in order; Attributes as
    a copy of their __dict__): the same result, with each class's fields looked up once and
    plain values not deep-copied."""
    kind = type(value)
    if kind in _SCALARS:
        return value  # what deepcopy returns for these
    if kind is list:
        return [_asdict(v) for v in value]
    if kind is dict:  # every object's `extensions` and `extras`
        return {_asdict(k): _asdict(v) for k, v in value.items()}
    names = _FIELDS.get(kind)
    if names is not None:
        return {name: _asdict(getattr(value, name)) for name in names}
    import copy
    import dataclasses

    from pygltflib import Attributes

    if kind is Attributes:
        return copy.deepcopy(value.__dict__)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        _FIELDS[kind] = tuple(f.name for f in dataclasses.fields(value))
        return _asdict(value)
    if isinstance(value, tuple) and hasattr(value, "_fields"):
        return kind(*[_asdict(v) for v in value])
    if isinstance(value, (list, tuple)):
        return kind(_asdict(v) for v in value)
    if isinstance(value, dict):
        return kind((_asdict(k), _asdict(v)) for k, v in value.items())
    return copy.deepcopy(value)


def gltf_dict(gltf) -> dict:
    """The JSON object of a pygltflib GLTF2: `delete_empty_keys(gltf_asdict(gltf))` (its own
    cleaning, so the same keys are dropped), the same dict. Why: pygltflib's generic walk (a
    deepcopy of every value, dataclass fields looked up object by object) was most of a .glb
    write: the 100k bench centipede (2.5k accessors, 8k other objects) 68 -> 25 ms for the
    dict, 190 -> 100 ms for the write (tested byte for byte against pygltflib's writers)."""
    from pygltflib import delete_empty_keys

    return delete_empty_keys(_asdict(gltf))


def _json_text(gltf, separators: tuple[str, str] | None = None, indent: str | None = "  ") -> str:
    """pygltflib's `gltf_to_json` from `gltf_dict`: the same json.dumps options, the same text."""
    import json

    data = gltf_dict(gltf)
    return json.dumps(data, skipkeys=True, allow_nan=False, indent=indent, separators=separators)


@functools.cache
def _fast_gltf2() -> type:
    """pygltflib's GLTF2 with its JSON from `gltf_dict`: `gltf_to_json`, which its .glb packing
    (`save_to_bytes`) calls too, is the one method it changes."""
    from pygltflib import GLTF2

    class FastGLTF2(GLTF2):
        gltf_to_json = _json_text

    return FastGLTF2


def write_gltf(compiled: CompiledRig, out: Output, pose: str | None = None) -> None:
    """Write a .glb (binary container) or a .gltf (JSON, buffer as a base64 data URI). Every
    pose is an animation, so `pose` (which OBJ output uses) changes nothing here."""
    path = Path(out.temp)
    gltf, data = build_gltf(compiled)
    if path.suffix.lower() == ".gltf":
        gltf.buffers[0].uri = "data:application/octet-stream;base64," + base64.b64encode(data).decode("ascii")
        path.write_text(gltf.gltf_to_json() + "\n", encoding="utf-8")
    else:
        gltf.set_binary_blob(data)  # pygltflib packs the GLB container: header, JSON, BIN chunks
        path.write_bytes(b"".join(gltf.save_to_bytes()))
