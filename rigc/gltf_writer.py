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
import struct
from pathlib import Path

import numpy as np

from rigc import __version__
from rigc.arrays import column_bounds
from rigc.compiler import CompiledRig
from rigc.skeleton import pose_arrays, posed_local, rigid_inverse

FLOAT = 5126
UNSIGNED_BYTE = 5121
UNSIGNED_SHORT = 5123
ARRAY_BUFFER = 34962

# (x, y, z) -> (x, z, -y): a Z-up model turned Y-up (a -90 degree turn about X).
Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])

_GLB_MAGIC = 0x46546C67  # "glTF"
_CHUNK_JSON = 0x4E4F534A  # "JSON"
_CHUNK_BIN = 0x004E4942  # "BIN\0"


def axis_conversion(up_axis: str) -> np.ndarray:
    """The 3x3 rotation taking the spec's model axes to glTF's Y-up axes."""
    return Z_UP_TO_Y_UP.copy() if up_axis == "Z" else np.eye(3)


def convert_points(points: np.ndarray, up_axis: str, meters_per_unit: float) -> np.ndarray:
    """Model-space points (N, 3) -> glTF Y-up metres (float64)."""
    rc = axis_conversion(up_axis)
    return (np.asarray(points, dtype=np.float64) @ rc.T) * float(meters_per_unit)


def convert_transforms(m: np.ndarray, up_axis: str, meters_per_unit: float) -> np.ndarray:
    """Rigid (..., 4, 4) column-vector transforms M -> C M C^-1, still rigid (float64)."""
    rc = axis_conversion(up_axis)
    m = np.asarray(m, dtype=np.float64)
    out = np.zeros_like(m)
    out[..., :3, :3] = rc @ m[..., :3, :3] @ rc.T
    out[..., :3, 3] = (m[..., :3, 3] @ rc.T) * float(meters_per_unit)
    out[..., 3, 3] = 1.0
    return out


def unit_quaternions_f32(r: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations -> (N, 4) float32 (x, y, z, w), normalized in float32."""
    from rigc.usd_writer import quaternions_from_matrices

    q = quaternions_from_matrices(r).astype(np.float32)
    norm = np.sqrt(np.sum(q * q, axis=1, dtype=np.float32, keepdims=True), dtype=np.float32)
    return (q / norm).astype(np.float32)


def flat_normals(tri: np.ndarray) -> np.ndarray:
    """(F, 3, 3) triangle corners -> (F, 3) unit normals (float64); degenerate faces get +Y."""
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1)
    ok = length > 1e-30
    out = np.zeros_like(n)
    out[:, 1] = 1.0
    out[ok] = n[ok] / length[ok, None]
    return out


class _Blob:
    """Binary chunks appended as buffer views, joined once; every view starts 4-byte aligned."""

    def __init__(self) -> None:
        self.chunks: list[bytes | memoryview] = []
        self.size = 0
        self.views: list = []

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

    def bytes(self) -> bytes:
        return b"".join(self.chunks)


def _floats(values: np.ndarray) -> list[float]:
    """float32 numbers as exact Python floats (so JSON min/max match the stored data)."""
    return [float(v) for v in np.asarray(values, dtype=np.float32).ravel()]


def joint_limits(joint) -> dict:
    """The spec's rotation limits of a joint, as USD's Skeleton customData holds them: degrees
    [min, max] per axis of rigc's bone frame (the spec's, not converted to glTF's Y-up) or
    "locked", its roll, and whether the spec left it free (no dof given)."""
    entry: dict = {"roll": float(joint.roll), "free": not joint.dof_given}
    for axis, lim in zip("xyz", joint.limits, strict=True):
        entry[axis] = [float(lim[0]), float(lim[1])] if lim is not None else "locked"
    return entry


def build_gltf(compiled: CompiledRig):
    """The asset as (pygltflib.GLTF2 with one buffer of byteLength N, the N-byte blob)."""
    from pygltflib import (
        GLTF2,
        Accessor,
        Animation,
        AnimationChannel,
        AnimationChannelTarget,
        AnimationSampler,
        Asset,
        Attributes,
        Buffer,
        Material,
        Mesh,
        Node,
        PbrMetallicRoughness,
        Primitive,
        Scene,
        Skin,
    )

    rig, skel = compiled.rig, compiled.skeleton
    up, mpu = rig.up_axis, rig.meters_per_unit
    n_joints = len(rig.joints)
    if n_joints > 65536:
        raise ValueError(f"glTF JOINTS_0 holds at most 65536 joints; '{rig.name}' has {n_joints}")
    blob = _Blob()
    accessors: list = []

    def accessor(view: int, component: int, count: int, kind: str, offset: int = 0, lo=None, hi=None) -> int:
        accessors.append(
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
        return len(accessors) - 1

    # Mesh: triangles grouped by part (stable, so compiled order holds within a part), split.
    order = np.argsort(compiled.face_part, kind="stable")
    bounds = np.searchsorted(compiled.face_part[order], np.arange(len(rig.parts) + 1))
    corners = compiled.faces[order].reshape(-1)
    welded = convert_points(compiled.points, up, mpu).astype("<f4")
    positions = welded[corners]
    normals = flat_normals(positions.astype(np.float64).reshape(-1, 3, 3))
    normals = np.repeat(normals.astype("<f4"), 3, axis=0)
    n_vertices = len(positions)
    joint_type = UNSIGNED_BYTE if n_joints <= 256 else UNSIGNED_SHORT
    joints = np.zeros((n_vertices, 4), dtype="u1" if joint_type == UNSIGNED_BYTE else "<u2")
    joints[:, 0] = compiled.joint_of_vertex[corners]
    weights = np.zeros((n_vertices, 4), dtype="<f4")
    weights[:, 0] = 1.0

    v_pos = blob.add(positions, target=ARRAY_BUFFER, stride=12, name="POSITION")
    v_nrm = blob.add(normals, target=ARRAY_BUFFER, stride=12, name="NORMAL")
    v_jnt = blob.add(joints, target=ARRAY_BUFFER, stride=joints.itemsize * 4, name="JOINTS_0")
    v_wgt = blob.add(weights, target=ARRAY_BUFFER, stride=16, name="WEIGHTS_0")

    materials: list = []
    primitives: list = []
    for k, part in enumerate(rig.parts):
        first, count = int(bounds[k]) * 3, int(bounds[k + 1] - bounds[k]) * 3
        if count == 0:
            continue  # wholly inside other parts: no triangles, no primitive (a warning says so)
        chunk = positions[first : first + count]
        attrs = Attributes(
            POSITION=accessor(
                v_pos,
                FLOAT,
                count,
                "VEC3",
                first * 12,
                *map(_floats, column_bounds(chunk)),
            ),
            NORMAL=accessor(v_nrm, FLOAT, count, "VEC3", first * 12),
            JOINTS_0=accessor(v_jnt, joint_type, count, "VEC4", first * joints.itemsize * 4),
            WEIGHTS_0=accessor(v_wgt, FLOAT, count, "VEC4", first * 16),
        )
        color = [*(min(max(float(c), 0.0), 1.0) for c in part.color), 1.0]
        pbr = PbrMetallicRoughness(baseColorFactor=color, metallicFactor=0.0, roughnessFactor=0.6)
        materials.append(Material(name=part.name, pbrMetallicRoughness=pbr))
        primitives.append(Primitive(attributes=attrs, material=len(materials) - 1))

    # Skeleton: joint nodes 1..J (node 0 is the mesh), rest local TRS; inverse bind matrices.
    rest_world = convert_transforms(skel.rest_world, up, mpu)
    ibm = np.swapaxes(rigid_inverse(rest_world), 1, 2).astype("<f4")  # column-major storage
    ibm_accessor = accessor(blob.add(ibm, name="inverseBindMatrices"), FLOAT, n_joints, "MAT4")

    poses = rig.all_poses()
    local = np.stack([convert_transforms(posed_local(skel, *pose_arrays(rig, p)), up, mpu) for p in poses])
    translations = local[:, :, :3, 3].astype("<f4")  # (P, J, 3)
    rotations = unit_quaternions_f32(local[:, :, :3, :3].reshape(-1, 3, 3)).reshape(len(poses), n_joints, 4)

    node_of_joint = [1 + i for i in range(n_joints)]
    children: list[list[int]] = [[] for _ in range(n_joints)]
    for i, joint in enumerate(rig.joints):
        if joint.parent >= 0:
            children[joint.parent].append(node_of_joint[i])
    nodes = [Node(name="Body", mesh=0, skin=0)]
    for i, joint in enumerate(rig.joints):  # rest = poses[0]
        nodes.append(
            Node(
                name=joint.name,
                translation=_floats(translations[0, i]),
                rotation=_floats(rotations[0, i]),
                children=children[i],
                extras={"rigc:limits": joint_limits(joint)},
            )
        )
    root_node = node_of_joint[int(np.flatnonzero(skel.parents < 0)[0])]

    # Animations: one keyframe at t = 0; output values deduplicated into one view of floats.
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
    for k in range(len(poses)):
        keys = []
        for i in range(n_joints):
            keys.append((node_of_joint[i], "translation", value_slot("translation", translations[k, i])))
            keys.append((node_of_joint[i], "rotation", value_slot("rotation", rotations[k, i])))
            keys.append((node_of_joint[i], "scale", value_slot("scale", ones)))
        keyed.append(keys)
    offsets = np.concatenate([[0], np.cumsum(sizes)]) * 4
    anim_view = blob.add(np.concatenate(values).astype("<f4"), name="animation")
    time_accessor = accessor(anim_view, FLOAT, 1, "SCALAR", 0, [0.0], [0.0])
    kinds = {1: "SCALAR", 3: "VEC3", 4: "VEC4"}
    slot_accessor = {
        slot: accessor(anim_view, FLOAT, 1, kinds[sizes[slot]], int(offsets[slot]))
        for slot in sorted(seen.values())
    }

    animations = []
    for pose, keys in zip(poses, keyed, strict=True):
        samplers, channels = [], []
        for node, path, slot in keys:
            channels.append(
                AnimationChannel(sampler=len(samplers), target=AnimationChannelTarget(node=node, path=path))
            )
            samplers.append(
                AnimationSampler(input=time_accessor, output=slot_accessor[slot], interpolation="STEP")
            )
        animations.append(Animation(name=pose.name, samplers=samplers, channels=channels))

    data = blob.bytes()
    gltf = GLTF2(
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
                joints=node_of_joint,
            )
        ],
        animations=animations,
        accessors=accessors,
        bufferViews=blob.views,
        buffers=[Buffer(byteLength=len(data))],
    )
    return gltf, data


def glb_bytes(gltf, data: bytes) -> bytes:
    """A GLB container: 12-byte header, JSON chunk (space-padded), BIN chunk (zero-padded)."""
    text = gltf.gltf_to_json(separators=(",", ":"), indent=None).encode("utf-8")
    text += b" " * (-len(text) % 4)
    data = data + b"\0" * (-len(data) % 4)
    total = 12 + 8 + len(text) + 8 + len(data)
    header = struct.pack("<III", _GLB_MAGIC, 2, total)
    return b"".join(
        [
            header,
            struct.pack("<II", len(text), _CHUNK_JSON),
            text,
            struct.pack("<II", len(data), _CHUNK_BIN),
            data,
        ]
    )


def write_gltf(compiled: CompiledRig, path: Path) -> None:
    """Write a .glb (binary container) or a .gltf (JSON, buffer as a base64 data URI)."""
    path = Path(path)
    gltf, data = build_gltf(compiled)
    if path.suffix.lower() == ".gltf":
        gltf.buffers[0].uri = "data:application/octet-stream;base64," + base64.b64encode(data).decode("ascii")
        path.write_text(gltf.gltf_to_json() + "\n", encoding="utf-8")
    else:
        path.write_bytes(glb_bytes(gltf, data))
