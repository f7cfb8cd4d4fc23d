"""glTF 2.0, binary (.glb) and JSON (.gltf): the scene flattened into one triangle mesh.

glTF is Y-up, metres; coordinates are returned as stored (after node transforms), no axis or
unit conversion. What is read: the default scene (`scene`, else the first scene, else every
root node; with no nodes at all, every mesh once, untransformed), node transforms (matrix or
TRS) composed down the hierarchy, meshes instanced by several nodes (each instance is its own
shell), EXT_mesh_gpu_instancing, default morph target weights, skins at their rest pose
(joint world matrix x inverse bind matrix, as viewers show them), triangle lists, strips and
fans, indexed or not, sparse accessors, KHR_mesh_quantization (integer / normalized positions).
A transform with a negative determinant (a mirror) reverses its triangles' winding so the
surface keeps facing outwards.

Only geometry: materials, textures, images, cameras, animations are ignored, and no other file
is opened: a buffer in an external file is refused (embed it or export .glb); data: URIs are
fine. Refused: Draco (KHR_draco_mesh_compression) and meshopt (EXT/KHR_meshopt_compression)
compression, glTF 1.0, required extensions rigc does not know.
"""

from __future__ import annotations

import base64
import binascii
import json
import struct
from urllib.parse import unquote_to_bytes

import numpy as np

from rigc.meshes import base
from rigc.meshes.measure import matmul

_COMPONENT = {5120: "i1", 5121: "u1", 5122: "i2", 5123: "u2", 5125: "u4", 5126: "f4"}
_NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_GLB_JSON = 0x4E4F534A
_GLB_BIN = 0x004E4942
_DRACO = "KHR_draco_mesh_compression"
_MESHOPT = ("EXT_meshopt_compression", "KHR_meshopt_compression")
# Required extensions that do not change geometry, or that this reader implements.
_HARMLESS_PREFIXES = ("KHR_materials_", "KHR_texture_", "EXT_texture_", "KHR_lights_", "EXT_lights_")
_HARMLESS = {
    "KHR_mesh_quantization",
    "EXT_mesh_gpu_instancing",
    "KHR_xmp_json_ld",
    "KHR_animation_pointer",
    "KHR_materials_variants",
    "MSFT_texture_dds",
    "EXT_meshopt_compression_fallback",
}
_MODES = {
    0: "points",
    1: "lines",
    2: "line loops",
    3: "line strips",
    4: "triangles",
    5: "triangle strips",
    6: "triangle fans",
}


def read_gltf(data: bytes) -> base.RawMesh:
    if not data:
        raise base.fail("the file is empty (0 bytes)", no_volume=True)
    if data[:4] == b"glTF":
        doc, binary = _glb(data)
    else:
        text = data[3:] if data.startswith(b"\xef\xbb\xbf") else data
        if not text.lstrip()[:1] == b"{":
            raise base.fail(
                f"the file is not a glTF file: it is neither glTF JSON nor binary glTF{base.looks_like(data, 'glTF')}"
            )
        doc, binary = _json(text, "file"), None
    return _Reader(doc, binary).mesh()


def _json(raw: bytes, where: str) -> dict:
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise base.fail(f"glTF JSON ({where}) is not valid UTF-8 text") from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise base.fail(
            f"glTF JSON is not valid: {exc.msg} at line {exc.lineno}, column {exc.colno}"
        ) from None
    except RecursionError:
        raise base.fail("glTF JSON is nested too deeply") from None
    if not isinstance(doc, dict):
        raise base.fail("glTF JSON is not an object")
    asset = doc.get("asset")
    if not isinstance(asset, dict):
        raise base.fail("the file is not a glTF file: its JSON has no 'asset' block")
    version = str(asset.get("version", ""))
    if version.startswith("1"):
        raise base.fail("the file is glTF 1.0; rigc reads glTF 2.0: re-export it as glTF 2.0")
    if not version.startswith("2"):
        raise base.fail(f"the file has glTF version {version!r}; rigc reads glTF 2.0")
    return doc


def _glb(data: bytes):
    if len(data) < 20:
        raise base.fail(f"binary glTF is truncated: {base.plural(len(data), 'byte')}, the header alone is 20")
    _, version, length = struct.unpack_from("<4sII", data, 0)
    if version == 1:
        raise base.fail("the file is glTF 1.0 (binary); rigc reads glTF 2.0: re-export it as glTF 2.0")
    if version != 2:
        raise base.fail(f"the file has binary glTF version {version}; rigc reads glTF 2.0")
    if length > len(data):
        raise base.fail(f"binary glTF is truncated: header says {length:,} bytes, file holds {len(data):,}")
    doc = None
    binary = None
    offset = 12
    index = 0
    while offset + 8 <= length:
        clen, ctype = struct.unpack_from("<II", data, offset)
        body = offset + 8
        if body + clen > length:
            raise base.fail(
                f"binary glTF is truncated: chunk {index} needs {clen:,} bytes, file holds {length - body:,}"
            )
        chunk = data[body : body + clen]
        if index == 0:
            if ctype != _GLB_JSON:
                raise base.fail("binary glTF's first chunk is not its JSON")
            doc = _json(chunk.rstrip(b" \x00"), "chunk 0")
        elif ctype == _GLB_BIN and binary is None:
            binary = chunk
        padded = body + ((clen + 3) & ~3)
        if (
            padded != body + clen
            and not _chunk_at(data, padded, length)
            and _chunk_at(data, body + clen, length)
        ):
            padded = body + clen  # a writer that did not pad the chunk to 4 bytes
        offset = padded
        index += 1
    if doc is None:
        raise base.fail("binary glTF has no JSON chunk")
    return doc, binary


def _chunk_at(data: bytes, offset: int, length: int) -> bool:
    """Whether a JSON or BIN chunk header that fits the file starts at offset."""
    if offset + 8 > length:
        return False
    clen, ctype = struct.unpack_from("<II", data, offset)
    return ctype in (_GLB_JSON, _GLB_BIN) and offset + 8 + clen <= length


def _list(doc: dict, key: str, who: str = "glTF") -> list:
    value = doc.get(key, [])
    if not isinstance(value, list):
        raise base.fail(f"{who}'s '{key}' is {_js(value)}, not a list")
    return value


def _dict(obj: dict, key: str, who: str) -> dict:
    value = obj.get(key)
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise base.fail(f"{who}'s '{key}' is {_js(value)}, not an object")
    return value


def _int(obj: dict, key: str, default, who: str) -> int:
    value = obj.get(key, default)
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise base.fail(f"{who}'s '{key}' is {_js(value)}, not a count or index")
    return value


def _js(value) -> str:
    """A JSON value as the file would spell it, shortened."""
    try:
        text = json.dumps(value)
    except (TypeError, ValueError):
        text = "?"
    return text if len(text) <= 40 else text[:37] + "..."


def _quat_matrix(q, who: str = "a node") -> np.ndarray:
    x, y, z, w = q
    n = x * x + y * y + z * z + w * w
    if not n > 0:
        raise base.fail(f"{who}'s rotation quaternion is zero")
    s = 2.0 / n
    return np.array(
        [
            [1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
            [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
            [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)],
        ]
    )


def _trs(t, r, s, who: str = "a node") -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = _quat_matrix(r, who) * np.asarray(s, dtype=np.float64)[None, :]
    m[:3, 3] = t
    return m


class _Reader:
    def __init__(self, doc: dict, binary: bytes | None):
        self.doc = doc
        self.binary = binary
        self.buffers: dict[int, bytes] = {}
        self.accessors = _list(doc, "accessors")
        self.views = _list(doc, "bufferViews")
        self.meshes = _list(doc, "meshes")
        self.nodes = _list(doc, "nodes")
        self.notes: list[str] = []
        self.skipped_modes: dict[str, int] = {}
        required = _list(doc, "extensionsRequired")
        for ext in required:
            ext = str(ext)
            if ext == _DRACO:
                raise base.fail(
                    "the file is Draco-compressed (KHR_draco_mesh_compression), which rigc cannot decode: "
                    "export it without Draco compression"
                )
            if ext in _MESHOPT:
                raise base.fail(
                    f"the file is meshopt-compressed ({ext}), which rigc cannot decode: export it without compression"
                )
            if ext not in _HARMLESS and not ext.startswith(_HARMLESS_PREFIXES):
                raise base.fail(f"the file requires the glTF extension {ext}, which rigc cannot read")

    # ---------------------------------------------------------------- data access
    def _item(self, items: list, i, what: str, who: str) -> dict:
        if not isinstance(i, int) or isinstance(i, bool) or not 0 <= i < len(items):
            raise base.fail(
                f"{who} refers to {what} {_js(i)}, but the file has {base.plural(len(items), what)}"
            )
        item = items[i]
        if not isinstance(item, dict):
            raise base.fail(f"glTF {what} {i} is not an object")
        return item

    def buffer(self, i: int, who: str) -> bytes:
        buf = self._item(_list(self.doc, "buffers"), i, "buffer", who)
        if i in self.buffers:
            return self.buffers[i]
        uri = buf.get("uri")
        if uri is None:
            if i != 0 or self.binary is None:
                if any(k in _dict(buf, "extensions", f"buffer {i}") for k in _MESHOPT):
                    raise base.fail(
                        "the file is meshopt-compressed, which rigc cannot decode: export it without compression"
                    )
                raise base.fail(f"buffer {i} has no data (no uri and no binary chunk)")
            data = self.binary
        elif not isinstance(uri, str):
            raise base.fail(f"buffer {i}'s uri is not text")
        elif uri.startswith("data:"):
            head, sep, payload = uri.partition(",")
            if not sep:
                raise base.fail(f"buffer {i}'s data URI has no ',' before its data")
            if head.endswith(";base64"):
                try:
                    data = base64.b64decode(payload, validate=True)
                except (binascii.Error, ValueError):
                    raise base.fail(f"buffer {i}'s data URI is not valid base64") from None
            else:
                data = unquote_to_bytes(payload)
        else:
            raise base.fail(
                f"buffer {i} is stored in a separate file ({uri!r}); rigc reads only self-contained "
                "glTF: embed the buffers in the .gltf (data URIs) or export as .glb"
            )
        length = buf.get("byteLength")
        if isinstance(length, int) and len(data) < length:
            raise base.fail(f"buffer {i} holds {len(data):,} bytes, but its byteLength says {length:,}")
        self.buffers[i] = data
        return data

    def accessor(self, i, who: str, types: tuple[str, ...]) -> np.ndarray:
        """(count, ncomp) array of accessor i, converted to float64 (or int64 for integer
        accessors that are not normalized)."""
        acc = self._item(self.accessors, i, "accessor", who)
        name = f"accessor {i}"
        atype = acc.get("type")
        ctype = acc.get("componentType")
        if not isinstance(atype, str) or atype not in types:
            raise base.fail(f"{name} ({who}) has type {_js(atype)}, expected {' or '.join(types)}")
        if not isinstance(ctype, int) or ctype not in _COMPONENT:
            raise base.fail(f"{name} ({who}) has unknown componentType {_js(ctype)}")
        count = _int(acc, "count", None, name)
        if count > 3 * base.MAX_TRIANGLES + base.MAX_VERTICES:
            raise base.fail(
                f"{name} ({who}) has {count:,} elements; rigc reads meshes of up to {base.MAX_TRIANGLES:,} triangles"
            )
        ncomp = _NCOMP[atype]
        dtype = np.dtype("<" + _COMPONENT[ctype])
        if acc.get("bufferView") is not None:
            vi = acc["bufferView"]
            view = self._item(self.views, vi, "bufferView", name)
            ext = _dict(view, "extensions", f"bufferView {vi}")
            for key in _MESHOPT:
                if key in ext:
                    raise base.fail(
                        f"the file is meshopt-compressed ({key}), which rigc cannot decode: export it without compression"
                    )
            data = self.buffer(view.get("buffer"), f"bufferView {vi}")
            v_off = _int(view, "byteOffset", 0, f"bufferView {vi}")
            v_len = _int(view, "byteLength", None, f"bufferView {vi}")
            a_off = _int(acc, "byteOffset", 0, name)
            elem = dtype.itemsize * ncomp
            stride = _int(view, "byteStride", 0, f"bufferView {vi}") or elem
            if stride < elem:
                raise base.fail(
                    f"bufferView {vi}'s byteStride {stride} is smaller than its elements ({elem} bytes)"
                )
            need = a_off + (stride * (count - 1) + elem if count else 0)
            if need > v_len or v_off + v_len > len(data):
                raise base.fail(f"{name} ({who}) reads past the end of its buffer")
            if count:
                arr = np.ndarray(
                    (count, ncomp),
                    dtype=dtype,
                    buffer=data,
                    offset=v_off + a_off,
                    strides=(stride, dtype.itemsize),
                )
            else:
                arr = np.zeros((0, ncomp), dtype=dtype)
        else:
            # No bufferView: zeros, with the sparse values (if any) written over them. The file
            # holds nothing for the zeros, so a tiny file could ask for millions (47 s, 5 GB
            # before "no faces of any area"): beyond ZERO_FILLED elements, each sparse value
            # vouches for at most 16 of them.
            sparse_values = acc["sparse"].get("count") if isinstance(acc.get("sparse"), dict) else 0
            sparse_values = sparse_values if isinstance(sparse_values, int) else 0
            if count > max(ZERO_FILLED, 16 * sparse_values):
                raise base.fail(
                    f"{name} ({who}) has {count:,} elements but no bufferView: the file gives values for "
                    f"{sparse_values:,} of them (sparse) and the rest would all be 0; export the data itself"
                )
            arr = np.zeros((count, ncomp), dtype=dtype)
        sparse = acc.get("sparse")
        if sparse is not None and count:
            arr = self._sparse(np.array(arr), sparse, name, ncomp, dtype)
        if dtype.kind == "f":
            with np.errstate(invalid="ignore"):  # signalling NaNs: reported by base.finish()
                out = arr.astype(np.float64)
        elif acc.get("normalized"):
            top = float(np.iinfo(dtype).max)
            out = np.maximum(arr.astype(np.float64) / top, -1.0)
        else:
            out = arr.astype(np.int64)
        return out

    def _sparse(self, arr, sparse, name, ncomp, dtype):
        if not isinstance(sparse, dict):
            raise base.fail(f"{name}'s sparse block is not an object")
        n = _int(sparse, "count", None, f"{name}'s sparse block")
        ind = _dict(sparse, "indices", f"{name}'s sparse block")
        val = _dict(sparse, "values", f"{name}'s sparse block")
        if n < 1 or "bufferView" not in ind or "bufferView" not in val:
            raise base.fail(f"{name}'s sparse block is incomplete")
        ctype = ind.get("componentType")
        itype = _COMPONENT.get(ctype) if isinstance(ctype, int) else None
        if itype not in ("u1", "u2", "u4"):
            raise base.fail(f"{name}'s sparse indices have an invalid componentType")
        idx = self._raw_view(ind, n, np.dtype("<" + itype), 1, name).reshape(-1).astype(np.int64)
        values = self._raw_view(val, n, dtype, ncomp, name)
        if (idx >= len(arr)).any():
            raise base.fail(f"{name}'s sparse indices point past its {base.plural(len(arr), 'element')}")
        arr[idx] = values
        return arr

    def _raw_view(self, ref, n, dtype, ncomp, name):
        vi = ref["bufferView"]
        view = self._item(self.views, vi, "bufferView", name)
        data = self.buffer(view.get("buffer"), f"bufferView {vi}")
        off = _int(view, "byteOffset", 0, f"bufferView {vi}") + _int(
            ref, "byteOffset", 0, f"{name}'s sparse block"
        )
        size = n * ncomp * dtype.itemsize
        if off + size > len(data) or size > _int(view, "byteLength", None, f"bufferView {vi}"):
            raise base.fail(f"{name}'s sparse data reads past the end of its buffer")
        return np.frombuffer(data, dtype=dtype, count=n * ncomp, offset=off).reshape(n, ncomp)

    # ---------------------------------------------------------------- scene
    def local(self, i: int) -> np.ndarray:
        node = self.nodes[i]
        if "matrix" in node:
            m = np.asarray(node["matrix"], dtype=np.float64) if _numbers(node["matrix"], 16) else None
            if m is None:
                raise base.fail(f"node {i}'s matrix is not 16 numbers")
            m = m.reshape(4, 4).T  # column-major
        else:
            t = node.get("translation", [0, 0, 0])
            r = node.get("rotation", [0, 0, 0, 1])
            s = node.get("scale", [1, 1, 1])
            if not (_numbers(t, 3) and _numbers(r, 4) and _numbers(s, 3)):
                raise base.fail(f"node {i}'s translation, rotation or scale is not a list of numbers")
            with np.errstate(over="ignore", invalid="ignore"):
                m = _trs(t, r, s, f"node {i}")
        if not np.isfinite(m).all():
            raise base.fail(f"node {i}'s transform has a value that is not a finite number")
        return m

    def world_matrices(self) -> tuple[list, list]:
        """World matrix of every node, and the root nodes (those without a parent)."""
        n = len(self.nodes)
        parent = [-1] * n
        for i in range(n):
            node = self._item(self.nodes, i, "node", "the node list")
            for c in _list(node, "children", f"node {i}"):
                self._item(self.nodes, c, "node", f"node {i}")
                if parent[c] != -1 or c == i:
                    raise base.fail(
                        f"glTF node hierarchy is not a tree: node {c} has two parents or is its own child"
                    )
                parent[c] = i
        world: list = [None] * n
        roots = [i for i in range(n) if parent[i] == -1]
        stack = [(r, np.eye(4)) for r in reversed(roots)]
        while stack:
            i, above = stack.pop()
            world[i] = matmul(above, self.local(i))
            for c in reversed(self.nodes[i].get("children", [])):
                stack.append((c, world[i]))
        if any(w is None for w in world):
            raise base.fail("glTF node hierarchy has a cycle (a node is its own ancestor)")
        return world, roots

    def scene_nodes(self, roots: list) -> list[int]:
        scenes = _list(self.doc, "scenes")
        if scenes:
            s = self.doc.get("scene", 0)
            scene = self._item(scenes, s, "scene", "the file's default scene")
            top = _list(scene, "nodes", f"scene {s}")
            root_set = set(roots)
            for t in top:
                self._item(self.nodes, t, "node", f"scene {s}")
                if t not in root_set:
                    raise base.fail(f"scene {s} lists node {t}, which is the child of another node")
        else:
            top = roots
        out = []
        stack = list(reversed(top))
        while stack:
            i = stack.pop()
            out.append(i)
            stack.extend(reversed(self.nodes[i].get("children", [])))
        return out

    # ---------------------------------------------------------------- geometry
    def primitive(self, m: int, p: int, prim: dict, weights) -> tuple | None:
        """(positions (n,3), triangles (t,3), skin data) of one primitive, None if not triangles."""
        who = f"mesh {m}{_name(self.meshes[m])} primitive {p}"
        mode = prim.get("mode", 4)
        if not isinstance(mode, int) or mode not in _MODES:
            raise base.fail(f"{who} has unknown mode {_js(mode)}")
        if mode < 4:
            self.skipped_modes[_MODES[mode]] = self.skipped_modes.get(_MODES[mode], 0) + 1
            return None
        if _DRACO in _dict(prim, "extensions", who):
            raise base.fail(
                f"{who} is Draco-compressed (KHR_draco_mesh_compression), which rigc cannot decode: "
                "export it without Draco compression"
            )
        attrs = prim.get("attributes")
        if not isinstance(attrs, dict) or "POSITION" not in attrs:
            raise base.fail(f"{who} has no POSITION attribute")
        pos = self.accessor(attrs["POSITION"], f"{who} POSITION", ("VEC3",)).astype(np.float64)
        _finite(pos, f"{who} POSITION")
        targets = _list(prim, "targets", who)
        if weights is not None:
            for t, target in enumerate(targets):
                w = weights[t] if t < len(weights) else 0.0
                if not isinstance(target, dict):
                    raise base.fail(f"{who}'s morph target {t} is not an object")
                if w and "POSITION" in target:
                    delta = self.accessor(target["POSITION"], f"{who} morph target {t}", ("VEC3",))
                    if len(delta) != len(pos):
                        raise base.fail(f"{who}'s morph target {t} does not have one position per vertex")
                    _finite(delta, f"{who} morph target {t}")
                    pos = pos + w * delta
        n = len(pos)
        if prim.get("indices") is not None:
            idx = self.accessor(prim["indices"], f"{who} indices", ("SCALAR",))
            if idx.dtype.kind == "f":
                raise base.fail(f"{who}'s indices are not integers")
            idx = idx.reshape(-1)
            if len(idx) and (idx.max() >= n or idx.min() < 0):
                raise base.fail(
                    f"{who} uses vertex index {int(idx.max()):,}, but it has {base.plural(n, 'vertex', 'vertices')}"
                )
        else:
            idx = np.arange(n, dtype=np.int64)
        if mode == 4:
            if len(idx) % 3:
                raise base.fail(f"{who} has {len(idx):,} triangle corners, not a multiple of 3")
            tris = idx.reshape(-1, 3)
        elif mode == 5:
            i = np.arange(max(len(idx) - 2, 0))
            odd = (i % 2) == 1
            tris = np.stack(
                [idx[i], idx[np.where(odd, i + 2, i + 1)], idx[np.where(odd, i + 1, i + 2)]], axis=1
            )
            keep = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
            tris = tris[keep]
        else:
            i = np.arange(max(len(idx) - 2, 0))
            tris = np.stack([idx[i + 1], idx[i + 2], np.full(len(i), idx[0] if len(idx) else 0)], axis=1)
        skin = None
        if "JOINTS_0" in attrs and "WEIGHTS_0" in attrs:
            joints = [self.accessor(attrs["JOINTS_0"], f"{who} JOINTS_0", ("VEC4",))]
            wts = [self.accessor(attrs["WEIGHTS_0"], f"{who} WEIGHTS_0", ("VEC4",)).astype(np.float64)]
            if "JOINTS_1" in attrs and "WEIGHTS_1" in attrs:
                joints.append(self.accessor(attrs["JOINTS_1"], f"{who} JOINTS_1", ("VEC4",)))
                wts.append(
                    self.accessor(attrs["WEIGHTS_1"], f"{who} WEIGHTS_1", ("VEC4",)).astype(np.float64)
                )
            if any(j.dtype.kind == "f" for j in joints):
                raise base.fail(f"{who}'s JOINTS are not integers")
            skin = (np.concatenate(joints, axis=1), np.concatenate(wts, axis=1))
            if len(skin[0]) != n or len(skin[1]) != n:
                raise base.fail(f"{who}'s JOINTS/WEIGHTS do not have one entry per vertex")
        return pos, tris.astype(np.int64), skin

    def skin_matrices(self, s: int, world: list, who: str) -> np.ndarray:
        skin = self._item(_list(self.doc, "skins"), s, "skin", who)
        joints = _list(skin, "joints", f"skin {s}")
        if not joints:
            raise base.fail(f"skin {s} has no joints")
        mats = []
        for j in joints:
            self._item(self.nodes, j, "node", f"skin {s}")
            mats.append(world[j])
        mats = np.array(mats)
        if skin.get("inverseBindMatrices") is not None:
            ibm = self.accessor(skin["inverseBindMatrices"], f"skin {s} inverseBindMatrices", ("MAT4",))
            if len(ibm) < len(joints):
                raise base.fail(f"skin {s} has fewer inverse bind matrices than joints")
            ibm = ibm[: len(joints)].reshape(-1, 4, 4).transpose(0, 2, 1)
            mats = matmul(mats, ibm)
        return mats

    def mesh(self):
        with np.errstate(invalid="ignore", over="ignore"):  # non-finite results: base.finish() reports them
            return self._mesh()

    def _mesh(self):
        uses = self._mesh_uses()
        plan = self._plan(uses)
        verts, faces, bodies = [], [], []
        offset = 0
        for (pos, tris, skin_attr), mats, skin, who, use in plan:
            if len(pos) and np.abs(pos).max() > base.MAX_COORDINATE:
                raise base.fail(
                    f"{who} POSITION has a coordinate of {np.abs(pos).max():g}; rigc reads coordinates up to {base.MAX_COORDINATE:g} in size"
                )
            placed = [_skinned_at_rest(pos, tris, skin_attr, skin, who)] if skin is not None else []
            for mat in mats if skin is None else []:
                v = matmul(pos, mat[:3, :3].T) + mat[:3, 3]
                _finite(v, f"{who}, placed by its node transforms,")
                placed.append((v, tris[:, ::-1] if np.linalg.det(mat[:3, :3]) < 0 else tris))
            for k, (v, t) in enumerate(placed):  # a body per node instance of a mesh
                verts.append(v)
                faces.append(t + offset)
                bodies.append(np.full((len(t), 2), (use, k)))
                offset += len(v)
        for mode, k in sorted(self.skipped_modes.items()):
            self.notes.append(f"{base.plural(k, 'primitive')} of {mode} ignored (not surfaces)")
        return base.finish(
            np.concatenate(verts),
            np.concatenate(faces),
            self.notes,
            where_vertex=lambda i: f"vertex {i:,} (after node transforms)",
            bodies=np.unique(np.concatenate(bodies), axis=0, return_inverse=True)[1].reshape(-1),
        )

    def _mesh_uses(self) -> list:
        """(mesh index, world matrices or None if skinned, morph weights, skin matrices) for
        every node of the scene that shows a mesh (or every mesh once, when there are no nodes)."""
        world, roots = self.world_matrices()
        uses = []
        for i in self.scene_nodes(roots) if self.nodes else []:
            node = self.nodes[i]
            if node.get("mesh") is None:
                continue
            m = node["mesh"]
            mesh = self._item(self.meshes, m, "mesh", f"node {i}")
            weights = node.get("weights", mesh.get("weights"))
            if weights is None:
                weights = mesh.get("weights")
            if weights is not None and not _numbers(weights, None):
                raise base.fail(f"node {i}'s morph weights are not numbers")
            if node.get("skin") is not None:
                uses.append((m, None, weights, self.skin_matrices(node["skin"], world, f"node {i}")))
                continue
            mats = [world[i]]
            inst = _dict(node, "extensions", f"node {i}").get("EXT_mesh_gpu_instancing")
            if inst is not None:
                if not isinstance(inst, dict):
                    raise base.fail(f"node {i}'s EXT_mesh_gpu_instancing is not an object")
                mats = list(matmul(world[i], self.instances(inst, f"node {i}")))
            uses.append((m, mats, weights, None))
        if not self.nodes:
            for m in range(len(self.meshes)):
                mesh = self._item(self.meshes, m, "mesh", "the mesh list")
                w = mesh.get("weights")
                if w is not None and not _numbers(w, None):
                    raise base.fail(f"mesh {m}'s morph weights are not numbers")
                uses.append((m, [np.eye(4)], w, None))
            if uses:
                self.notes.append("the file has no nodes: every mesh read once, untransformed")
        if not uses:
            if self.meshes:
                raise base.fail("the file has meshes, but its scene shows none of them")
            raise base.fail("the file is empty: it has no meshes", no_volume=True)
        return uses

    def _plan(self, uses: list) -> list:
        """((positions, triangles, skin attributes), matrices, skin, name, use) per primitive to place;
        each distinct (mesh, primitive, weights) decoded once; the counts checked as they grow."""
        cache: dict = {}
        total_v = total_t = 0
        plan = []
        for use, (m, mats, weights, skin) in enumerate(uses):
            mesh = self._item(self.meshes, m, "mesh", "a node")
            prims = mesh.get("primitives")
            if not isinstance(prims, list):
                raise base.fail(f"mesh {m} has no primitives list")
            key_w = tuple(weights) if weights is not None else None
            for p, prim in enumerate(prims):
                if not isinstance(prim, dict):
                    raise base.fail(f"mesh {m} primitive {p} is not an object")
                key = (m, p, key_w)
                if key not in cache:
                    cache[key] = self.primitive(m, p, prim, weights)
                got = cache[key]
                if got is None or len(got[1]) == 0:
                    continue
                copies = 1 if mats is None else len(mats)
                total_v += copies * len(got[0])
                total_t += copies * len(got[1])
                base.check_counts(total_v, total_t)
                plan.append((got, mats, skin, f"mesh {m}{_name(mesh)} primitive {p}", use))
        if not plan:
            if self.skipped_modes:
                raise base.fail("the file has points or lines only, no faces")
            raise base.fail("the file is empty: its meshes have no triangles", no_volume=True)
        return plan

    def instances(self, ext: dict, who: str) -> np.ndarray:
        attrs = _dict(ext, "attributes", f"{who}'s EXT_mesh_gpu_instancing")
        arrays = {}
        n = None
        for key, kind in (("TRANSLATION", "VEC3"), ("ROTATION", "VEC4"), ("SCALE", "VEC3")):
            if key in attrs:
                arrays[key] = self.accessor(attrs[key], f"{who} instance {key}", (kind,)).astype(np.float64)
                if n is not None and len(arrays[key]) != n:
                    raise base.fail(f"{who}'s instance attributes have different counts")
                n = len(arrays[key])
        if not n:
            raise base.fail(f"{who}'s EXT_mesh_gpu_instancing has no instances")
        if n > base.MAX_VERTICES // 3:  # each instance adds at least one triangle's 3 vertices
            raise base.fail(
                f"{who} has {n:,} instances; rigc reads meshes of up to {base.MAX_VERTICES:,} vertices"
            )
        t = arrays.get("TRANSLATION", np.zeros((n, 3)))
        r = arrays.get("ROTATION", np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)))
        s = arrays.get("SCALE", np.ones((n, 3)))
        return _trs_many(t, r, s)


ZERO_FILLED = 1 << 16  # elements an accessor without a bufferView may have beyond its sparse ones


def _trs_many(t: np.ndarray, r: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(n, 4, 4) matrices T * R * S from per-instance translations, quaternions (x, y, z, w)
    and scales."""
    x, y, z, w = r.T
    norm = x * x + y * y + z * z + w * w
    if not (norm > 0).all() or not np.isfinite(r).all():
        raise base.fail("an instance rotation quaternion is zero or not finite")
    k = 2.0 / norm
    rot = np.empty((len(r), 3, 3))
    rot[:, 0, 0] = 1 - k * (y * y + z * z)
    rot[:, 0, 1] = k * (x * y - z * w)
    rot[:, 0, 2] = k * (x * z + y * w)
    rot[:, 1, 0] = k * (x * y + z * w)
    rot[:, 1, 1] = 1 - k * (x * x + z * z)
    rot[:, 1, 2] = k * (y * z - x * w)
    rot[:, 2, 0] = k * (x * z - y * w)
    rot[:, 2, 1] = k * (y * z + x * w)
    rot[:, 2, 2] = 1 - k * (x * x + y * y)
    out = np.zeros((len(r), 4, 4))
    out[:, :3, :3] = rot * s[:, None, :]
    out[:, :3, 3] = t
    out[:, 3, 3] = 1.0
    return out


def _finite(values: np.ndarray, who: str) -> None:
    bad = ~np.isfinite(values).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise base.fail(
            f"{who} has a value that is not a finite number (vertex {k:,}: {', '.join(f'{c:g}' for c in values[k])})"
        )


def _numbers(value, n) -> bool:
    return (
        isinstance(value, list)
        and (n is None or len(value) == n)
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)
    )


def _name(item) -> str:
    name = item.get("name") if isinstance(item, dict) else None
    return f" ({name!r})" if isinstance(name, str) and name else ""


def _skinned_at_rest(pos, tris, skin_attr, skin, who: str) -> tuple[np.ndarray, np.ndarray]:
    """A skinned primitive placed at its rest pose: sum of weight x joint world x inverse bind."""
    if skin_attr is None:
        raise base.fail(f"{who} is skinned but has no JOINTS_0/WEIGHTS_0")
    joints, wts = skin_attr
    if joints.max(initial=0) >= len(skin) or joints.min(initial=0) < 0:
        raise base.fail(
            f"{who} uses joint {int(joints.max())}, but its skin has {base.plural(len(skin), 'joint')}"
        )
    blend = np.einsum("vk,vkij->vij", wts, skin[joints])
    v = np.einsum("vij,vj->vi", blend[:, :3, :3], pos) + blend[:, :3, 3]
    flip = np.linalg.det(blend[tris[:, 0], :3, :3]) < 0
    _finite(v, f"{who}, skinned at rest,")
    return v, np.where(flip[:, None], tris[:, ::-1], tris)


FORMAT = base.Format(
    {
        ".glb": "Binary glTF 2.0. glTF is Y-up and in metres; rigc applies the node transforms and "
        "nothing else (no axis or unit conversion): model units are metres if the rig's are.",
        ".gltf": "glTF 2.0 JSON; buffers must be embedded (data: URIs): a separate .bin is refused. "
        "Y-up, metres, as for .glb.",
    },
    read_gltf,
)
