"""Writes every synthetic test mesh in this folder, and manifest.json describing each one.

Run: python make_meshes.py   (numpy only; deterministic: the same bytes every run)

manifest.json maps file name -> {"ok": true, "volume": V, "triangles": T, "flipped": bool, "weld": w}
or {"ok": false, "stage": "read"|"solid", "error": [substrings the message must contain], "weld": w}.
"Volume" is the exact volume of the generating shape's polyhedron (computed here in float64).
Third-party files (copied, not generated) are listed in README.md and in manifest.json with
"source".
"""

from __future__ import annotations

import base64
import json
import math
import struct
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
MANIFEST: dict = {}


# ----------------------------------------------------------------------------- shapes
def cube(size=2.0, centre=(0.0, 0.0, 0.0)):
    h = size / 2
    v = np.array(
        [[-h, -h, -h], [h, -h, -h], [h, h, -h], [-h, h, -h], [-h, -h, h], [h, -h, h], [h, h, h], [-h, h, h]]
    )
    v = v + np.asarray(centre)
    quads = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])
    return v, quads


def quads_to_tris(q):
    return np.concatenate([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])


def icosphere(subdiv=2, radius=1.0):
    t = (1 + 5**0.5) / 2
    v = np.array(
        [
            [-1, t, 0],
            [1, t, 0],
            [-1, -t, 0],
            [1, -t, 0],
            [0, -1, t],
            [0, 1, t],
            [0, -1, -t],
            [0, 1, -t],
            [t, 0, -1],
            [t, 0, 1],
            [-t, 0, -1],
            [-t, 0, 1],
        ],
        dtype=float,
    )
    f = np.array(
        [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ]
    )
    v /= np.array([_length(p) for p in v])[:, None]
    for _ in range(subdiv):
        verts = [tuple(p) for p in v]
        cache: dict = {}
        nf = []
        for a, b, c in f:
            ab, bc, ca = (_midpoint(verts, cache, x, y) for x, y in ((a, b), (b, c), (c, a)))
            nf += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        v, f = np.array(verts), np.array(nf)
    return v * radius, f


def _length(p) -> float:
    """|p| in plain IEEE operations in a fixed order: np.linalg.norm's last bits changed between
    numpy versions, and these files must come out byte-identical anywhere."""
    x, y, z = (float(c) for c in p)
    return math.sqrt(x * x + y * y + z * z)


def _midpoint(verts: list, cache: dict, a: int, b: int) -> int:
    """Index of the (new or cached) vertex halfway between a and b, pushed onto the sphere."""
    key = (min(a, b), max(a, b))
    if key not in cache:
        m = (np.array(verts[a]) + np.array(verts[b])) / 2
        m /= _length(m)
        cache[key] = len(verts)
        verts.append(tuple(m))
    return cache[key]


def torus(R=1.0, r=0.35, nu=24, nv=12):
    u = np.arange(nu) * 2 * np.pi / nu
    w = np.arange(nv) * 2 * np.pi / nv
    uu, ww = np.meshgrid(u, w, indexing="ij")
    v = np.stack(
        [(R + r * np.cos(ww)) * np.cos(uu), (R + r * np.cos(ww)) * np.sin(uu), r * np.sin(ww)], -1
    ).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = i * nv + j
    b = ((i + 1) % nu) * nv + j
    c = ((i + 1) % nu) * nv + (j + 1) % nv
    d = i * nv + (j + 1) % nv
    return v, np.stack([a, b, c, d], -1).reshape(-1, 4)


def l_prism():
    """An L-shaped prism: two concave hexagon caps and six quads. Volume 3 (3 unit squares x 1)."""
    l2 = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
    bottom = np.c_[l2, np.zeros(6)]
    top = np.c_[l2, np.ones(6)]
    v = np.concatenate([bottom, top])
    polys = [list(range(5, -1, -1)), list(range(6, 12))]  # bottom faces -z, top +z
    for k in range(6):
        n = (k + 1) % 6
        polys.append([k, n, n + 6, k + 6])
    return v, polys


def volume(v, tris):
    a, b, c = v[tris[:, 0]], v[tris[:, 1]], v[tris[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6)


def fan(polys):
    out = []
    for p in polys:
        for k in range(1, len(p) - 1):
            out.append([p[0], p[k], p[k + 1]])
    return np.array(out)


# ----------------------------------------------------------------------------- writers
def num(x):
    return repr(float(x))


def obj_text(v, polys, vline="v {} {} {}", face_fmt="{}", header="", extra_v="", sep="\n"):
    lines = [header] if header else []
    for p in v:
        lines.append(vline.format(*map(num, p)) + extra_v)
    for f in polys:
        lines.append("f " + " ".join(face_fmt.format(i + 1) for i in f))
    return sep.join(lines) + sep


def stl_ascii(v, tris, name="part"):
    out = [f"solid {name}"]
    for t in tris:
        a, b, c = v[t]
        n = np.cross(b - a, c - a)
        n = n / (np.linalg.norm(n) or 1)
        out.append(f"  facet normal {n[0]:e} {n[1]:e} {n[2]:e}")
        out.append("    outer loop")
        for p in (a, b, c):
            out.append(f"      vertex {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}")
        out.append("    endloop")
        out.append("  endfacet")
    out.append(f"endsolid {name}")
    return ("\n".join(out) + "\n").encode()


def stl_binary(v, tris, header=b"rigc test mesh"):
    rec = np.zeros(len(tris), dtype=[("n", "<f4", (3,)), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["v"] = v[tris].astype(np.float32)
    return header.ljust(80, b" ")[:80] + struct.pack("<I", len(tris)) + rec.tobytes()


def ply_bytes(
    v, polys, fmt="ascii", vtype="float", ctype="uchar", itype="int", name="vertex_indices", extra=True
):
    bo = {"binary_little_endian": "<", "binary_big_endian": ">", "ascii": "<"}[fmt]
    np_t = {
        "float": "f4",
        "double": "f8",
        "int": "i4",
        "uchar": "u1",
        "ushort": "u2",
        "uint": "u4",
        "short": "i2",
        "char": "i1",
    }
    head = ["ply", f"format {fmt} 1.0", "comment made by make_meshes.py", "obj_info synthetic"]
    head += [f"element vertex {len(v)}", f"property {vtype} x", f"property {vtype} y", f"property {vtype} z"]
    if extra:
        head += ["property float nx", "property uchar red"]
    head += [f"element face {len(polys)}", f"property list {ctype} {itype} {name}"]
    if extra:
        head += ["property list uchar float texcoord", "property uchar flags"]
        head += ["element edge 2", "property int vertex1", "property int vertex2"]
    head.append("end_header")
    out = ("\n".join(head) + "\n").encode()
    if fmt == "ascii":
        rows = []
        for p in v:
            rows.append(" ".join(num(c) for c in p) + (" 0.5 200" if extra else ""))
        for f in polys:
            row = f"{len(f)} " + " ".join(str(i) for i in f)
            if extra:
                row += " 2 0.25 0.75 7"
            rows.append(row)
        if extra:
            rows += ["0 1", "1 2"]
        return out + ("\n".join(rows) + "\n").encode()
    body = bytearray()
    vt = np.dtype(bo + np_t[vtype])
    for p in v:
        body += np.asarray(p, dtype=vt).tobytes()
        if extra:
            body += np.asarray(0.5, dtype=bo + "f4").tobytes() + bytes([200])
    for f in polys:
        body += np.asarray(len(f), dtype=bo + np_t[ctype]).tobytes()
        body += np.asarray(f, dtype=bo + np_t[itype]).tobytes()
        if extra:
            body += bytes([2]) + np.asarray([0.25, 0.75], dtype=bo + "f4").tobytes() + bytes([7])
    if extra:
        body += np.asarray([0, 1, 1, 2], dtype=bo + "i4").tobytes()
    return out + bytes(body)


def off_text(v, polys, keyword="OFF", comments=True, colours=False, edges=True):
    out = []
    if comments:
        out += ["# an OFF file with comments", ""]
    out.append(keyword)
    if comments:
        out.append("# counts follow")
    out.append(f"{len(v)} {len(polys)}" + (" 0" if edges else ""))
    for p in v:
        line = " ".join(num(c) for c in p)
        if colours:
            line += " 0.5 0.5 0.5 1.0"
        out.append(line + ("  # a vertex" if comments else ""))
    if comments:
        out.append("")
        out.append("# faces")
    for f in polys:
        line = f"{len(f)} " + " ".join(map(str, f))
        if colours:
            line += " 255 0 0"
        out.append(line)
    return ("\n".join(out) + "\n").encode()


class GltfBuilder:
    """A tiny glTF 2.0 writer: one binary buffer, accessors appended as needed."""

    def __init__(self):
        self.bin = bytearray()
        self.doc = {
            "asset": {"version": "2.0", "generator": "rigc make_meshes.py"},
            "buffers": [],
            "bufferViews": [],
            "accessors": [],
            "meshes": [],
            "nodes": [],
            "scenes": [],
            "scene": 0,
        }

    def view(self, data: bytes, stride=None):
        while len(self.bin) % 4:
            self.bin += b"\0"
        bv = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride:
            bv["byteStride"] = stride
        self.bin += data
        self.doc["bufferViews"].append(bv)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, arr, ctype, atype, view=None, offset=0, count=None, **extra):
        if view is None:
            view = self.view(arr.tobytes())
        acc = {
            "bufferView": view,
            "componentType": ctype,
            "count": int(count if count is not None else len(arr)),
            "type": atype,
        }
        if offset:
            acc["byteOffset"] = offset
        if atype == "VEC3" and arr is not None and ctype == 5126:
            acc["min"] = arr.min(0).tolist()
            acc["max"] = arr.max(0).tolist()
        acc.update(extra)
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def mesh(self, prims, name=None):
        m = {"primitives": prims}
        if name:
            m["name"] = name
        self.doc["meshes"].append(m)
        return len(self.doc["meshes"]) - 1

    def node(self, **kw):
        self.doc["nodes"].append(kw)
        return len(self.doc["nodes"]) - 1

    def glb(self):
        b = bytes(self.bin) + b"\0" * (-len(self.bin) % 4)
        self.doc["buffers"] = [{"byteLength": len(b)}]
        js = json.dumps(self.doc, separators=(",", ":")).encode()
        js += b" " * (-len(js) % 4)
        total = 12 + 8 + len(js) + 8 + len(b)
        return (
            struct.pack("<4sII", b"glTF", 2, total)
            + struct.pack("<II", len(js), 0x4E4F534A)
            + js
            + struct.pack("<II", len(b), 0x004E4942)
            + b
        )

    def gltf(self, uri=None):
        b = bytes(self.bin)
        buf = {"byteLength": len(b)}
        buf["uri"] = uri if uri else "data:application/octet-stream;base64," + base64.b64encode(b).decode()
        self.doc["buffers"] = [buf]
        return json.dumps(self.doc, indent=1).encode()


def trs_matrix(t=(0, 0, 0), q=(0, 0, 0, 1), s=(1, 1, 1)):
    x, y, z, w = q
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    m = np.eye(4)
    m[:3, :3] = r * np.asarray(s)[None, :]
    m[:3, 3] = t
    return m


def _single_mesh_glb(v, tris, gltf=False):
    g = GltfBuilder()
    pos = g.accessor(v.astype(np.float32), 5126, "VEC3")
    idx = g.accessor(tris.astype(np.uint16).ravel(), 5123, "SCALAR")
    g.mesh([{"attributes": {"POSITION": pos}, "indices": idx}])
    g.doc["nodes"] = [{"mesh": 0}]
    g.doc["scenes"] = [{"nodes": [0]}]
    return g.gltf() if gltf else g.glb()


def cube_with_own_corners(cv, cq, rng, offset: float) -> bytes:
    """An OBJ cube whose faces each have their own corners, each moved by up to `offset`."""
    lines, k = [], 0
    for q in cq:
        for i in q:
            lines.append("v " + " ".join(num(c) for c in cv[i] + rng.uniform(-offset, offset, 3)))
        lines.append(f"f {k + 1} {k + 2} {k + 3} {k + 4}")
        k += 4
    return ("\n".join(lines) + "\n").encode()


# ----------------------------------------------------------------------------- defect classes
def defect_classes(cv, cq, ct, cvol, rng):
    """One file per class of defect the hygiene fixes or the solid check lists (the messages they
    give are asserted in tests/test_meshes.py)."""
    # open only by float noise: every face has its own corners, off by up to 1e-11 (the noise
    # level of this 3.46-wide cube is 3.46e-9)
    good(
        "cube_open_by_float_noise.obj",
        cube_with_own_corners(cv, cq, rng, 1e-11),
        None,
        12,
        approx_volume=cvol,
        changes=["merged 16 vertices closer than 3.46e-09 (float noise: 1e-9 of the mesh's size) to another"],
    )
    # slivers a weld collapses: the cracked cube (corners off by up to 1e-5) with a strip of two
    # thin triangles along one edge, between the two faces' copies of its corners
    v = [cv[i] + rng.uniform(-1e-5, 1e-5, 3) for q in cq for i in q]
    polys = [[4 * f, 4 * f + 1, 4 * f + 2, 4 * f + 3] for f in range(6)]
    # face 0 is (0 3 2 1), face 2 is (0 1 5 4): their copies of corners 0 and 1
    a0, a1, b0, b1 = 0, 3, 8, 9
    slivers = [[a0, b0, a1], [a1, b0, b1]]
    good(
        "cube_slivers_weld.obj",
        obj_text(np.array(v), polys + slivers).encode(),
        None,
        12,
        approx_volume=cvol,
        weld=1e-4,
        changes=["weld 0.0001 merged 16 vertices into others and dropped 2 faces that collapsed"],
    )
    # zero-area faces (a repeated corner; three corners on a line in a T-junction) and a
    # duplicated face: the cube's triangles, the edge (0, 1) of its face (0 1 5 4) split at its
    # midpoint 8 on that side only, and the zero-area sliver (0, 1, 8) that closes the T
    tv = np.concatenate([cv, [(cv[0] + cv[1]) / 2]])
    tris = [list(t) for t in ct]
    side = [t for t in tris if sorted(t) == sorted([0, 1, 5]) or (0 in t and 1 in t and 5 in t)]
    assert len(side) == 1, side
    tris.remove(side[0])
    a, b, c = side[0]  # runs 0 -> 1 -> 5
    tris += [[0, 8, c], [8, 1, c], [0, 1, 8], [0, 0, 3], list(ct[3])]
    good(
        "cube_zero_area_and_duplicated.obj",
        obj_text(tv, tris).encode(),
        cvol,
        14,
        changes=[
            "dropped 2 faces of zero area (a repeated corner, or three corners on a line); "
            "split 1 face across them to keep the surface closed",
            "dropped 1 duplicated face (the same triangle twice)",
        ],
    )
    # holes: the open box again, for `repair: holes` and `repair: hull` (tests/test_mesh_parts.py)
    # every defect at once: a box with its top missing, one side face flipped, and a fin (a
    # triangle hung on an edge: three faces there)
    fin_v = np.concatenate([cv, [[0.0, -1.0, -3.0]]])
    polys = [list(cq[0]), list(cq[2]), list(cq[3][::-1]), list(cq[4]), list(cq[5]), [0, 1, 8]]
    bad(
        "box_every_defect.obj",
        obj_text(fin_v, polys).encode(),
        "solid",
        "is not closed",
        "it is also not manifold",
        "it is also not consistently wound",
    )
    # Collada: a cube in millimetres placed by a node's translation, and a mirrored instance
    good("cube_mm_nodes.dae", dae_cubes(cv * 1000.0, ct), 2 * cvol, 24, centre=[0.0, 0.0, 0.0])
    # closed bodies touching along an edge: two nodes place one cube twice, sharing the edge x=1, y=1
    g = GltfBuilder()
    pos = g.accessor(cv.astype(np.float32), 5126, "VEC3")
    idx = g.accessor(ct.astype(np.uint16).ravel(), 5123, "SCALAR")
    g.mesh([{"attributes": {"POSITION": pos}, "indices": idx}])
    g.doc["nodes"] = [{"mesh": 0}, {"mesh": 0, "translation": [2.0, 2.0, 0.0]}]
    g.doc["scenes"] = [{"nodes": [0, 1]}]
    good("cubes_touching_along_an_edge.glb", g.glb(), 2 * cvol, 24, f32=True)


def dae_cubes(v, tris) -> bytes:
    """A Collada file in millimetres (<unit meter="0.001">): one cube geometry instanced by two
    nodes, one moved 3000 mm along +X, one mirrored in X and moved -3000 mm (a negative scale)."""
    floats = " ".join(repr(float(c)) for c in v.ravel())
    idx = " ".join(str(int(i)) for i in tris.ravel())
    node = '<node id="{0}" name="{0}">{1}<instance_geometry url="#cube"/></node>'
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="millimeter" meter="0.001"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="cube" name="cube"><mesh>
      <source id="cube-pos"><float_array id="cube-pos-array" count="{v.size}">{floats}</float_array>
        <technique_common><accessor source="#cube-pos-array" count="{len(v)}" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="cube-vtx"><input semantic="POSITION" source="#cube-pos"/></vertices>
      <triangles count="{len(tris)}"><input semantic="VERTEX" source="#cube-vtx" offset="0"/><p>{idx}</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="scene">
    {node.format("right", "<translate>3000 0 0</translate>")}
    {node.format("left", "<translate>-3000 0 0</translate><scale>-1 1 1</scale>")}
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
""".encode()


# ----------------------------------------------------------------------------- cases
def good(name, data, vol, tris, flipped=False, weld=None, **extra):
    (HERE / name).write_bytes(data)
    MANIFEST[name] = {
        "ok": True,
        "volume": vol,
        "triangles": int(tris),
        "flipped": flipped,
        "weld": weld,
        **extra,
    }


def bad(name, data, stage, *words, weld=None):
    (HERE / name).write_bytes(data)
    MANIFEST[name] = {"ok": False, "stage": stage, "error": list(words), "weld": weld}


def main():
    for old in HERE.iterdir():
        if (
            old.is_file()
            and old.name not in ("make_meshes.py", "README.md")
            and not old.name.startswith(("tp_", "LICENSE"))
        ):
            old.unlink()
    cv, cq = cube()
    ct = quads_to_tris(cq)
    cvol = volume(cv, ct)  # 8
    iv, it = icosphere(2)
    ivol = volume(iv, it)
    tv, tq = torus()
    tt = quads_to_tris(tq)
    tvol = volume(tv, tt)
    lv, lp = l_prism()

    # --- OBJ
    hdr = "# exported by hand\nmtllib missing_materials.mtl\no Cube\ng body\nusemtl red\ns 1"
    vt = "\n".join(f"vt {u} {w}" for u, w in [(0, 0), (1, 0), (1, 1), (0, 1)])
    vn = "\n".join(f"vn {a} {b} {c}" for a, b, c in np.eye(3).tolist() + (-np.eye(3)).tolist())
    faces = "\n".join(
        "f " + " ".join(f"{i + 1}/{k + 1}/{(n % 6) + 1}" for k, i in enumerate(q)) for n, q in enumerate(cq)
    )
    text = (
        hdr
        + "\n"
        + "\n".join(f"v {num(a)} {num(b)} {num(c)}" for a, b, c in cv)
        + "\n"
        + vt
        + "\n"
        + vn
        + "\n"
        + faces
        + "\n"
    )
    good("cube_quads_vt_vn.obj", text.encode(), cvol, 12)
    good("icosphere.obj", obj_text(iv, it).encode(), ivol, len(it))
    good("torus_quads.obj", obj_text(tv, tq).encode(), tvol, len(tt))
    good("l_prism_concave_ngons.obj", obj_text(lv, lp).encode(), 3.0, 8 + 12)
    # negative (relative) indices, each face right after its own vertices
    lines = []
    for q in cq:
        for i in q:
            lines.append("v " + " ".join(num(c) for c in cv[i]))
        lines.append("f -4 -3 -2 -1")
    good("cube_negative_indices.obj", ("\n".join(lines) + "\n").encode(), cvol, 12)
    good("cube_v_vn.obj", obj_text(cv, cq, face_fmt="{}//1", header="vn 0 0 1").encode(), cvol, 12)
    mixed = obj_text(cv, cq).replace("f 1 4 3 2", "f 1/1/1 4//1 3/1 -7")
    good("cube_mixed_corner_forms.obj", mixed.encode(), cvol, 12)
    good(
        "cube_crlf_bom_no_final_newline.obj",
        b"\xef\xbb\xbf" + obj_text(cv, cq, header=hdr, sep="\r\n").encode()[:-2],
        cvol,
        12,
    )
    cont = (
        obj_text(cv, cq).replace("f 1 4 3 2", "f 1 4 \\\n3 2").replace("v 1.0 1.0 1.0", "v 1.0 \\\n1.0 1.0")
    )
    good("cube_line_continuation.obj", cont.encode(), cvol, 12)
    ind = "\n".join(
        "   " + ln + "   # trailing comment" if ln.startswith(("v", "f")) else ln
        for ln in obj_text(cv, cq, header="# indented").split("\n")
    )
    good("cube_indented_inline_comments.obj", ind.encode(), cvol, 12)
    good("cube_vertex_colours.obj", obj_text(cv, cq, extra_v=" 0.8 0.1 0.1").encode(), cvol, 12)
    good("cube_vertex_w.obj", obj_text(cv, cq, extra_v=" 1.0").encode(), cvol, 12)
    good(
        "cube_tabs_and_blank_lines.obj",
        obj_text(cv, cq).replace(" ", "\t").replace("\n", "\n\n").encode(),
        cvol,
        12,
    )
    good("cube_inside_out.obj", obj_text(cv, [q[::-1] for q in cq]).encode(), cvol, 12, flipped=True)
    # a cavity: outer cube outward, inner cube inward (a hollow box) -> volume 8 - 1
    iv2, iq2 = cube(1.0)
    both_v = np.concatenate([cv, iv2])
    both = [list(q) for q in cq] + [list(q[::-1] + 8) for q in iq2]
    good("hollow_cube_cavity.obj", obj_text(both_v, both).encode(), cvol - 1.0, 24)
    # inner shell wound outward too: two overlapping solids (stacked primitives), not a cavity
    both_out = [list(q) for q in cq] + [list(q + 8) for q in iq2]
    good("nested_cubes_both_outward.obj", obj_text(both_v, both_out).encode(), cvol + 1.0, 24)
    # both inside out: the whole mesh is turned
    both_in = [list(q[::-1]) for q in cq] + [list(q + 8) for q in iq2]
    good("hollow_cube_inside_out.obj", obj_text(both_v, both_in).encode(), cvol - 1.0, 24, flipped=True)
    # two separate cubes, one inside out
    fv, fq = cube(1.0, (5, 0, 0))
    sep_v = np.concatenate([cv, fv])
    sep_p = [list(q) for q in cq] + [list(q[::-1] + 8) for q in fq]
    good("two_cubes_one_inside_out.obj", obj_text(sep_v, sep_p).encode(), cvol + 1.0, 24, flipped=True)
    # a cube whose faces each have their own vertices, offset by up to 2e-5: needs a weld
    rng = np.random.default_rng(7)
    cracked = cube_with_own_corners(cv, cq, rng, 1e-5)
    bad("cube_cracked.obj", cracked, "solid", "is not closed", "boundary edge", "try `weld:")
    (HERE / "cube_cracked_welded.obj").write_bytes(cracked)
    MANIFEST["cube_cracked_welded.obj"] = {
        "ok": True,
        "volume": None,
        "approx_volume": cvol,
        "triangles": 12,
        "flipped": False,
        "weld": 1e-4,
        "changes": ["weld 0.0001 merged 16 vertices into others"],
    }
    # bad OBJ
    open_box = obj_text(cv, cq[:5]).encode()
    bad("open_box.obj", open_box, "solid", "is not closed", "4 boundary edges", "(")
    soup_v = rng.uniform(-1, 1, (30, 3))
    bad(
        "triangle_soup.obj",
        obj_text(soup_v, np.arange(30).reshape(10, 3)).encode(),
        "solid",
        "is not closed",
        "30 boundary edges",
    )
    bad("points_only.obj", obj_text(cv, []).encode(), "read", "points or lines only, no faces")
    bad(
        "lines_only.obj",
        (obj_text(cv, []) + "l 1 2 3 4 1\n").encode(),
        "read",
        "points or lines only, no faces",
    )
    bad("empty.obj", b"", "read", "is empty")
    bad("comments_only.obj", b"# nothing here\n\n# at all\n", "read", "is empty", "no vertices and no faces")
    bad(
        "garbage.obj",
        b"Dear reviewer,\nthis is not a mesh.\n",
        "read",
        "is not an OBJ file",
        "line 1",
        "'Dear'",
    )
    bad("binary_stl_named.obj", stl_binary(cv, ct), "read", "is not a text file", "binary STL")
    bad(
        "index_out_of_range.obj",
        obj_text(cv, cq).replace("f 1 4 3 2", "f 1 4 3 9").encode(),
        "read",
        "line 9: face index 9 refers to vertex 9, but the file has 8 vertices",
    )
    bad(
        "negative_index_too_far.obj",
        obj_text(cv, cq).replace("f 1 4 3 2", "f 1 4 3 -9").encode(),
        "read",
        "line 9: face index -9 refers 9 vertices back, but only 8 vertices come before this line",
    )
    bad(
        "zero_index.obj",
        obj_text(cv, cq).replace("f 1 4 3 2", "f 0 4 3 2").encode(),
        "read",
        "line 9: face index 0 is not valid",
    )
    bad(
        "bad_number.obj",
        obj_text(cv, cq).replace("v 1.0 1.0 1.0", "v 1.0 1,0 1.0").encode(),
        "read",
        "line 7: '1,0' is not a number",
    )
    bad(
        "short_vertex.obj",
        obj_text(cv, cq).replace("v 1.0 1.0 1.0", "v 1.0 1.0").encode(),
        "read",
        "line 7: a vertex needs 3 coordinates",
    )
    bad(
        "two_corner_face.obj",
        obj_text(cv, cq).replace("f 1 4 3 2", "f 1 4").encode(),
        "read",
        "line 9: a face needs at least 3 vertices, found 2",
    )
    bad(
        "nan_vertex.obj",
        obj_text(cv, cq).replace("v 1.0 1.0 1.0", "v 1.0 nan 1.0").encode(),
        "read",
        "line 7",
        "not a finite number",
    )
    bad("utf16.obj", obj_text(cv, cq).encode("utf-16"), "read", "UTF-16")
    bad(
        "cube_one_face_reversed.obj",
        obj_text(cv, [cq[0][::-1]] + list(cq[1:])).encode(),
        "solid",
        "is not consistently wound",
        "4 edges",
    )
    sv, sq = cube(2.0, (2, 2, 0))
    shared = np.concatenate([cv, sv])
    sq2 = sq + 8
    # make the second cube use the first cube's vertices 2 (1,1,-1) and 6 (1,1,1) for its corner
    # vertices at the same place: (1,1,-1) is sv[0]; (1,1,1) is sv[4]
    sq2[sq2 == 8] = 2
    sq2[sq2 == 12] = 6
    bad(
        "cubes_sharing_an_edge.obj",
        obj_text(shared, [list(q) for q in cq] + [list(q) for q in sq2]).encode(),
        "solid",
        "is not manifold",
        "shared by more than two faces",
        "(1, 1, -1)",
    )
    good(
        "cube_duplicated_face.obj",
        obj_text(cv, list(cq) + [cq[0]]).encode(),
        cvol,
        12,
        changes=["dropped 2 duplicated faces (the same triangle twice)"],
    )
    bad(
        "cube_with_a_two_sided_face.obj",
        obj_text(cv, list(ct) + [ct[0][::-1]]).encode(),
        "solid",
        "is not manifold",
        "the same triangle wound both ways",
    )
    flat_v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.2, 0.2, 0]], dtype=float)  # a squashed tetrahedron
    bad(
        "flat_tetrahedron.obj",
        obj_text(flat_v, [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]).encode(),
        "solid",
        "encloses no volume",
    )
    bad(
        "double_sided_triangle.obj",
        obj_text(flat_v[:3], [[0, 1, 2], [2, 1, 0]]).encode(),
        "solid",
        "encloses no volume",
    )
    good(
        "degenerate_face.obj",
        (obj_text(cv, list(cq)) + "f 1 1 2\n").encode(),
        cvol,
        12,
        changes=["dropped 1 face of zero area (a repeated corner, or three corners on a line)"],
    )
    defect_classes(cv, cq, ct, cvol, np.random.default_rng(22))  # its own stream: the other files stay

    # --- STL
    good("icosphere_ascii.stl", stl_ascii(iv, it), ivol, len(it), f32=False)
    good("icosphere_binary.stl", stl_binary(iv, it), ivol, len(it), f32=True)
    good(
        "icosphere_binary_solid_header.stl",
        stl_binary(iv, it, b"solid icosphere exported by a CAD tool"),
        ivol,
        len(it),
        f32=True,
    )
    good(
        "two_solids_ascii_uppercase.STL",
        stl_ascii(cv, ct, "a").replace(b"vertex", b"VERTEX") + stl_ascii(cv + 5, ct, "b"),
        2 * cvol,
        24,
    )
    good(
        "cube_binary_zero_count.stl",
        stl_binary(cv, ct)[:80] + b"\0\0\0\0" + stl_binary(cv, ct)[84:],
        cvol,
        12,
        f32=True,
    )
    full = stl_binary(cv, ct)
    bad(
        "truncated_binary.stl",
        full[: 84 + 50 * 7 + 20],
        "read",
        "binary STL is truncated: header says 12 triangles, file holds 7",
    )
    bad(
        "truncated_binary_solid_header.stl",
        stl_binary(cv, ct, b"solid cube")[:-30],
        "read",
        "binary STL is truncated: header says 12 triangles, file holds 11",
    )
    asc = stl_ascii(cv, ct)
    cut = asc[: asc.rfind(b"vertex")]
    bad("truncated_ascii.stl", cut, "read", "ASCII STL is truncated", "2 vertices")
    bad("empty.stl", b"", "read", "is empty")
    bad("empty_binary.stl", b"\0" * 80 + b"\0\0\0\0", "read", "is empty", "0 triangles")
    bad("empty_ascii.stl", b"solid empty\nendsolid empty\n", "read", "is empty", "no facets")
    bad("garbage.stl", bytes(range(256)) * 3, "read", "is not a valid STL file")
    bad(
        "text_not_stl.stl",
        b"hello, this is a text file\nwith two lines\n",
        "read",
        "is not an STL file",
        "'solid'",
    )
    bad("open_box.stl", stl_binary(cv, ct[:10]), "solid", "is not closed", "boundary edges")
    bad(
        "bad_number_ascii.stl",
        asc.replace(b"vertex 1 1 1", b"vertex 1 1 x1", 1),
        "read",
        "is not a number",
        "'x1'",
    )

    # --- PLY
    tpolys = tq.tolist()
    good("torus_ascii.ply", ply_bytes(tv, tpolys, "ascii"), tvol, len(tt))
    good(
        "torus_binary_le.ply",
        ply_bytes(tv, tpolys, "binary_little_endian", vtype="double", ctype="uchar", itype="uint"),
        tvol,
        len(tt),
    )
    good(
        "torus_binary_be.ply",
        ply_bytes(
            tv, tpolys, "binary_big_endian", vtype="float", ctype="ushort", itype="short", name="vertex_index"
        ),
        tvol,
        len(tt),
        f32=True,
    )
    mixed_polys = []
    for n, q in enumerate(tpolys):
        if n % 3 == 0:
            mixed_polys += [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
        else:
            mixed_polys.append(q)
    good(
        "torus_mixed_tris_quads_binary.ply",
        ply_bytes(tv, mixed_polys, "binary_little_endian", vtype="double"),
        tvol,
        len(tt),
    )
    good(
        "torus_mixed_tris_quads_binary_plain.ply",
        ply_bytes(tv, mixed_polys, "binary_big_endian", vtype="double", ctype="uint", extra=False),
        tvol,
        len(tt),
    )
    good(
        "torus_mixed_uchar_plain.ply",
        ply_bytes(tv, mixed_polys, "binary_little_endian", vtype="float", extra=False),
        tvol,
        len(tt),
        f32=True,
    )
    good(
        "icosphere_binary_plain.ply",
        ply_bytes(iv, it.tolist(), "binary_little_endian", vtype="double", extra=False),
        ivol,
        len(it),
    )
    good("cube_crlf_ascii.ply", ply_bytes(cv, cq.tolist(), "ascii").replace(b"\n", b"\r\n"), cvol, 12)
    # tristrips: each cube face as a 4-vertex strip (a, b, d, c)
    strips = [[q[0], q[1], q[3], q[2]] for q in cq.tolist()]
    head = (
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
        "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
    )
    body = "\n".join(" ".join(num(c) for c in p) for p in cv) + "\n"
    flat = []
    for s in strips:
        flat += s + [-1]
    body += f"{len(flat) - 1} " + " ".join(map(str, flat[:-1])) + "\n"
    good("cube_tristrips.ply", (head + body).encode(), cvol, 12)
    bt = ply_bytes(tv, tpolys, "binary_little_endian", vtype="double")
    bad("truncated_binary.ply", bt[:-400], "read", "binary PLY is truncated", "288 faces")
    bad(
        "points_only.ply",
        ply_bytes(cv, [], "ascii", extra=False)
        .replace(b"element face 0\n", b"")
        .replace(b"property list uchar int vertex_indices\n", b""),
        "read",
        "points or lines only, no faces",
    )
    bad("no_end_header.ply", b"ply\nformat ascii 1.0\nelement vertex 3\n", "read", "no 'end_header'")
    bad("not_ply.ply", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "read", "is not a PLY file", "OFF")
    bad(
        "index_out_of_range.ply",
        ply_bytes(cv, [[0, 3, 2, 9]] + cq.tolist()[1:], "ascii", extra=False),
        "read",
        "uses vertex index 9",
        "8 vertices",
    )
    bad("open_box.ply", ply_bytes(cv, cq.tolist()[:5], "binary_little_endian"), "solid", "is not closed")
    bad("empty.ply", b"", "read", "is empty")

    # --- OFF
    good("cube_comments.off", off_text(cv, cq.tolist()), cvol, 12)
    good(
        "cube_colours_no_edge_count.off",
        off_text(cv, cq.tolist(), keyword="COFF", colours=True, edges=False, comments=False),
        cvol,
        12,
    )
    good(
        "icosphere_counts_on_keyword_line.off",
        off_text(iv, it.tolist(), comments=False).replace(b"OFF\n", b"OFF ", 1),
        ivol,
        len(it),
    )
    wrapped = (
        b"OFF\n8 6 0\n"
        + " ".join(num(c) for c in cv.ravel()).encode()
        + b"\n"
        + b" ".join(f"4 {' '.join(map(str, q))}".encode() for q in cq)
        + b"\n"
    )
    good("cube_wrapped_stream.off", wrapped, cvol, 12)
    good("l_prism_concave.off", off_text(lv, lp, comments=False), 3.0, 20)
    bad(
        "truncated.off",
        off_text(cv, cq.tolist(), comments=False)[:-30],
        "read",
        "OFF file is truncated",
        "6 faces",
    )
    bad("points_only.off", b"OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "read", "points or lines only, no faces")
    bad("garbage.off", b"not an off file at all\n", "read", "is not an OFF file")
    bad("binary.off", b"OFF BINARY\n\0\0\0\x08", "read", "binary OFF")
    bad("open_box.off", off_text(cv, cq.tolist()[:5]), "solid", "is not closed")

    # --- glTF: nested transforms, instancing, mirroring, strips, non-indexed, sparse
    g = GltfBuilder()
    pos = g.accessor(iv.astype(np.float32), 5126, "VEC3")
    idx = g.accessor(it.astype(np.uint16).ravel(), 5123, "SCALAR")
    sphere = g.mesh([{"attributes": {"POSITION": pos}, "indices": idx, "mode": 4}], name="sphere")
    # cube as two primitives: a non-indexed triangle list for 5 faces, a strip for the 6th
    soup = cv[ct[[0, 1, 2, 3, 4, 6, 7, 8, 9, 10]]].reshape(-1, 3).astype(np.float32)  # quads 0-4
    p_soup = g.accessor(soup, 5126, "VEC3")
    q = cq[5]
    strip_pos = cv[[q[0], q[1], q[3], q[2]]].astype(np.float32)
    p_strip = g.accessor(strip_pos, 5126, "VEC3")
    box = g.mesh(
        [{"attributes": {"POSITION": p_soup}}, {"attributes": {"POSITION": p_strip}, "mode": 5}], name="box"
    )
    # sparse: a sphere whose accessor starts as the unit sphere and moves vertex 0 back to where it is
    sp_idx = g.view(np.array([0, 5], dtype=np.uint16).tobytes())
    sp_val = g.view(iv[[0, 5]].astype(np.float32).tobytes())
    base = iv.astype(np.float32).copy()
    base[[0, 5]] = 0.0
    p_sparse = g.accessor(
        base,
        5126,
        "VEC3",
        sparse={
            "count": 2,
            "indices": {"bufferView": sp_idx, "componentType": 5123},
            "values": {"bufferView": sp_val},
        },
    )
    sparse_mesh = g.mesh([{"attributes": {"POSITION": p_sparse}, "indices": idx}], name="sparse sphere")
    # hierarchy: root (T + R) > child (matrix: scale 0.5) > grandchild (sphere)
    #            root > mirror (scale -1 in x, translated) > sphere again (instanced)
    #            a box at the scene root with TRS; the sparse sphere far away
    q45 = (0.0, float(np.sin(np.pi / 8)), 0.0, float(np.cos(np.pi / 8)))
    m_child = trs_matrix(s=(0.5, 0.5, 0.5), t=(0, 1, 0))
    grand = g.node(mesh=sphere, translation=[1.0, 0.0, 0.0])
    child = g.node(matrix=m_child.T.ravel().tolist(), children=[grand])
    mirror_leaf = g.node(mesh=sphere)
    mirror = g.node(scale=[-1.0, 1.0, 1.0], translation=[-4.0, 0.0, 0.0], children=[mirror_leaf])
    root = g.node(translation=[0.0, 0.0, 3.0], rotation=list(q45), children=[child, mirror], name="root")
    boxn = g.node(mesh=box, translation=[10.0, 0, 0], scale=[1.0, 2.0, 3.0])
    sparsen = g.node(mesh=sparse_mesh, translation=[0.0, -10.0, 0.0])
    unused = g.node(mesh=box, translation=[100.0, 0, 0])  # in no scene: not read
    g.doc["scenes"] = [{"nodes": [unused]}, {"nodes": [root, boxn, sparsen]}]
    g.doc["scene"] = 1
    world_grand = trs_matrix(t=(0, 0, 3), q=q45) @ m_child @ trs_matrix(t=(1, 0, 0))
    ivol32 = volume(iv.astype(np.float32).astype(float), it)
    vol = ivol32 * abs(np.linalg.det(world_grand[:3, :3])) + ivol32 * 1.0 + cvol * 6.0 + ivol32
    good("scene_nested_instanced.glb", g.glb(), vol, 2 * len(it) + 12 + len(it), f32=True, shells=4)
    good(
        "scene_nested_instanced_data_uri.gltf", g.gltf(), vol, 2 * len(it) + 12 + len(it), f32=True, shells=4
    )
    bad(
        "external_buffer.gltf",
        g.gltf(uri="scene.bin"),
        "read",
        "separate file",
        "'scene.bin'",
        "embed",
        ".glb",
    )
    # Draco required
    d = GltfBuilder()
    dp = d.accessor(iv.astype(np.float32), 5126, "VEC3")
    d.mesh(
        [
            {
                "attributes": {"POSITION": dp},
                "extensions": {
                    "KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}
                },
            }
        ]
    )
    d.doc["nodes"] = [{"mesh": 0}]
    d.doc["scenes"] = [{"nodes": [0]}]
    d.doc["extensionsUsed"] = ["KHR_draco_mesh_compression"]
    d.doc["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    bad("draco.glb", d.glb(), "read", "Draco", "export it without Draco compression")
    del d.doc["extensionsRequired"]
    bad("draco_not_required.glb", d.glb(), "read", "Draco")
    m = GltfBuilder()
    mp = m.accessor(iv.astype(np.float32), 5126, "VEC3")
    m.doc["bufferViews"][0]["extensions"] = {
        "EXT_meshopt_compression": {
            "buffer": 0,
            "byteLength": 10,
            "byteStride": 12,
            "count": 1,
            "mode": "ATTRIBUTES",
        }
    }
    m.mesh([{"attributes": {"POSITION": mp}}])
    m.doc["nodes"] = [{"mesh": 0}]
    m.doc["scenes"] = [{"nodes": [0]}]
    bad("meshopt.glb", m.glb(), "read", "meshopt")
    pts = GltfBuilder()
    pp = pts.accessor(iv.astype(np.float32), 5126, "VEC3")
    pts.mesh([{"attributes": {"POSITION": pp}, "mode": 0}, {"attributes": {"POSITION": pp}, "mode": 1}])
    pts.doc["nodes"] = [{"mesh": 0}]
    pts.doc["scenes"] = [{"nodes": [0]}]
    bad("points_and_lines.glb", pts.glb(), "read", "points or lines only, no faces")
    bad("truncated.glb", g.glb()[:-100], "read", "binary glTF is truncated")
    bad("gltf1.gltf", b'{"asset": {"version": "1.0"}, "meshes": {}}', "read", "glTF 1.0")
    bad("not_json.gltf", b'{"asset": {"version": "2.0"},, }', "read", "JSON is not valid", "line 1")
    bad(
        "empty_scene.gltf",
        b'{"asset": {"version": "2.0"}, "scenes": [{"nodes": []}], "scene": 0}',
        "read",
        "is empty",
        "no meshes",
    )
    # skinned: a cube whose joint sits at (0, 5, 0) with an identity inverse bind matrix: at rest
    # the skin moves the cube up by 5 (the skinned node's own transform is ignored, per the spec)
    s = GltfBuilder()
    spos = s.accessor(cv.astype(np.float32), 5126, "VEC3")
    sidx = s.accessor(ct.astype(np.uint8).ravel(), 5121, "SCALAR")
    joints = s.accessor(np.zeros((8, 4), np.uint8), 5121, "VEC4")
    wts = s.accessor(np.tile(np.array([1, 0, 0, 0], np.float32), (8, 1)), 5126, "VEC4")
    s.mesh([{"attributes": {"POSITION": spos, "JOINTS_0": joints, "WEIGHTS_0": wts}, "indices": sidx}])
    s.doc["nodes"] = [
        {"mesh": 0, "skin": 0, "translation": [100, 0, 0]},
        {"translation": [0, 5, 0], "name": "bone"},
    ]
    s.doc["skins"] = [{"joints": [1]}]
    s.doc["scenes"] = [{"nodes": [0, 1]}]
    good("skinned_cube.glb", s.glb(), cvol, 12, f32=True, centre=[0, 5, 0])

    # --- the same refusals in every format: triangle soup, open box, garbage, empty
    soup_t = np.arange(30).reshape(10, 3)
    bad("triangle_soup.stl", stl_binary(soup_v, soup_t), "solid", "is not closed", "30 boundary edges")
    bad(
        "triangle_soup.ply",
        ply_bytes(soup_v, soup_t.tolist(), "binary_little_endian", vtype="double", extra=False),
        "solid",
        "is not closed",
        "30 boundary edges",
    )
    bad(
        "triangle_soup.off",
        off_text(soup_v, soup_t.tolist(), comments=False),
        "solid",
        "is not closed",
        "30 boundary edges",
    )
    bad("triangle_soup.glb", _single_mesh_glb(soup_v, soup_t), "solid", "is not closed", "30 boundary edges")
    bad(
        "open_box.glb",
        _single_mesh_glb(cv, ct[[0, 1, 2, 3, 4, 6, 7, 8, 9, 10]]),
        "solid",
        "is not closed",
        "4 boundary edges",
    )
    bad(
        "open_box.gltf",
        _single_mesh_glb(cv, ct[[0, 1, 2, 3, 4, 6, 7, 8, 9, 10]], gltf=True),
        "solid",
        "is not closed",
    )
    bad("garbage.ply", bytes(rng.integers(0, 256, 700, dtype=np.uint8)), "read", "is not a PLY file")
    bad("garbage.glb", bytes(rng.integers(0, 256, 700, dtype=np.uint8)), "read", "is not a glTF file")
    bad("garbage.gltf", b"<html><body>404 Not Found</body></html>\n", "read", "is not a glTF file")
    for ext in ("off", "glb", "gltf", "dae"):
        bad(f"empty.{ext}", b"", "read", "is empty")
    bad("garbage.dae", b"<COLLADA><library_geometries>", "read", "is not a valid Collada file")
    bad("not_xml.dae", stl_ascii(cv, ct), "read", "is not a Collada file: it is not XML", "ASCII STL")

    (HERE / "manifest.json").write_text(json.dumps(MANIFEST, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
