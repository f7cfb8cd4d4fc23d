"""`symmetry`, `repeat`, `mirror_poses` and `rigc expand` (contract: "Symmetry, repeats and
mirrored poses").

- Every symmetric example and test rig, written with `symmetry` (its right side dropped),
  compiles to the same USD, OBJ and glTF bytes as the fully written version (in the order
  `symmetry` generates); a hand-written side that is not the exact mirror is named by joint or
  part and key.
- Random rigs (every plane, bones in every direction, any roll, twins of centre joints): the
  posed mesh at a mirrored pose is the reflection of the posed mesh, within 1e-9 of the model
  size, and the twin's limits are the mirror image of the original's (checked against the
  compiled skeleton's own frames, not the expansion's arithmetic).
- Random chains: `repeat` compiles to the same bytes as the links written out by hand.
- `rigc expand` round-trips: its output compiles to the same bytes as the spec.
"""

from __future__ import annotations

import copy
import dataclasses
import os
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from rigc.commands.expand import to_yaml
from rigc.compiler import compile_rig
from rigc.diagnostics import SpecError
from rigc.frontend import load_expanded, load_rig
from rigc.geometry.skeleton import compute_skeleton, pose_skinning
from rigc.golden.fingerprint import model_size
from tests.support import run_rigc

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
RIGS = ROOT / "tests" / "specs" / "rigs"
OUTPUTS = (".usda", ".obj", ".glb")

# The symmetric rigs among the examples and test rigs: (spec, plane, name patterns).
SYMMETRIC = [
    (EXAMPLES / "quadruped.yaml", "x", {"*_l": "*_r"}),
    (RIGS / "heron.yaml", "x", {"*_l": "*_r", "wing_l_*": "wing_r_*", "toe_l_*": "toe_r_*"}),
    (RIGS / "spider.yaml", "x", {"femur_l*": "femur_r*", "tibia_l*": "tibia_r*", "tarsus_l*": "tarsus_r*"}),
    (RIGS / "crane.yaml", "x", {"outrigger_*l": "outrigger_*r"}),
]


def compile_bytes(spec: Path, folder: Path, *, root: Path | None = None) -> dict[str, bytes]:
    """`rigc compile` to USD, OBJ (with its .mtl) and glTF in a fresh process; the files' bytes."""
    folder.mkdir(parents=True)
    outs = [folder / f"x{ext}" for ext in OUTPUTS]
    args = ["compile", spec, "-q", *(a for f in outs for a in ("-o", f))]
    res = run_rigc(*args, *(("--root", root) if root else ()))
    assert res.returncode == 0, res.stderr
    return {f.name: f.read_bytes() for f in sorted(folder.iterdir())}


def assert_same_bytes(a: dict[str, bytes], b: dict[str, bytes]) -> None:
    assert a.keys() == b.keys()
    for name in a:
        assert a[name] == b[name], f"{name} differs"


def test_symmetric_biped_compiles_to_the_written_biped(tmp_path):
    written = ROOT / "tests" / "specs" / "written" / "biped.yaml"
    assert "symmetry" in (EXAMPLES / "biped.yaml").read_text()
    assert_same_bytes(
        compile_bytes(EXAMPLES / "biped.yaml", tmp_path / "sym"), compile_bytes(written, tmp_path / "written")
    )


# ---- any symmetric spec: its one-sided version ------------------------------------------------


def twin_name(name: str, names: dict[str, str]) -> str | None:
    for left, right in names.items():
        lp, ls = left.split("*")
        rp, rs = right.split("*")
        if name.startswith(lp) and name.endswith(ls) and len(name) >= len(lp) + len(ls):
            return rp + name[len(lp) : len(name) - len(ls)] + rs
    return None


def absolute_meshes(data: dict, folder: Path) -> None:
    for part in data["parts"]:
        mesh = part.get("mesh")
        if isinstance(mesh, dict):
            mesh["file"] = str((folder / mesh["file"]).resolve())


def one_sided(data: dict, plane: str, names: dict[str, str]) -> dict:
    """The spec with every joint that symmetry would generate (and its parts) left out."""
    out = copy.deepcopy(data)
    joints = [j["name"] for j in data["skeleton"]]
    twins = {t for n in joints if (t := twin_name(n, names)) in joints}
    out["skeleton"] = [j for j in data["skeleton"] if j["name"] not in twins]
    out["parts"] = [p for p in data["parts"] if p["bone"] not in twins]
    out["symmetry"] = {"plane": plane, "names": names}
    return out


def write(data: dict, path: Path) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def mirror_mismatches(written: dict, expanded: dict) -> list[str]:
    """What the hand-written entries say that the generated twins do not: 'joint 'x' dof.z:
    written [..], mirror [..]' (joints by name, parts by bone and position on it)."""
    found = []
    by_name = {j["name"]: j for j in written["skeleton"]}
    for gen in expanded["skeleton"]:
        hand = by_name.get(gen["name"], {})
        for key in sorted(set(gen) | set(hand)):
            if key in ("dof",) and isinstance(gen.get(key), dict) and isinstance(hand.get(key), dict):
                for axis in sorted(set(gen[key]) | set(hand[key])):
                    if gen[key].get(axis) != hand[key].get(axis):
                        found.append(
                            f"joint '{gen['name']}' dof.{axis}: written {hand[key].get(axis)}, "
                            f"mirror {gen[key].get(axis)}"
                        )
            elif gen.get(key) != hand.get(key):
                found.append(f"joint '{gen['name']}' {key}: written {hand.get(key)}, mirror {gen.get(key)}")

    def on_bone(parts: list[dict]) -> dict[tuple[str, int], dict]:
        counts: dict[str, int] = {}
        out = {}
        for p in parts:
            n = counts[p["bone"]] = counts.get(p["bone"], -1) + 1
            out[(p["bone"], n)] = p
        return out

    hand_parts, gen_parts = on_bone(written["parts"]), on_bone(expanded["parts"])
    for key, gen in gen_parts.items():
        hand = hand_parts.get(key, {})
        for k in sorted(set(gen) | set(hand)):
            if gen.get(k) != hand.get(k):
                found.append(
                    f"part {key[1]} of bone '{key[0]}' {k}: written {hand.get(k)}, mirror {gen.get(k)}"
                )
    return found


@pytest.mark.parametrize("spec, plane, names", SYMMETRIC, ids=lambda v: v.stem if isinstance(v, Path) else "")
def test_written_symmetric_rigs_are_exact_mirrors(spec, plane, names, tmp_path):
    """Dropping the right side and adding `symmetry` gives back exactly the written right side,
    and the same bytes as the written spec in the generated order."""
    data = yaml.safe_load(spec.read_text())
    absolute_meshes(data, spec.parent)
    sym = write(one_sided(data, plane, names), tmp_path / "sym.yaml")
    expanded = load_expanded(sym, root=spec.parent)
    assert mirror_mismatches(data, expanded) == []
    # the hand-written entries, in the order symmetry generates them
    by_name = {j["name"]: j for j in data["skeleton"]}
    reordered = copy.deepcopy(data)
    reordered["skeleton"] = [by_name[j["name"]] for j in expanded["skeleton"]]
    hand_parts = {}
    for p in data["parts"]:
        hand_parts.setdefault(p["bone"], []).append(p)
    reordered["parts"] = [hand_parts[p["bone"]].pop(0) for p in expanded["parts"]]
    hand = write(reordered, tmp_path / "hand.yaml")
    assert_same_bytes(
        compile_bytes(sym, tmp_path / "a", root=spec.parent),
        compile_bytes(hand, tmp_path / "b", root=spec.parent),
    )


def test_a_side_that_is_not_the_mirror_is_named(tmp_path):
    data = yaml.safe_load((ROOT / "tests" / "specs" / "written" / "biped.yaml").read_text())
    wrong = copy.deepcopy(data)
    next(j for j in wrong["skeleton"] if j["name"] == "upper_arm_r")["dof"]["z"] = [
        -95,
        100,
    ]  # left's, unmirrored
    expanded = load_expanded(write(one_sided(data, "x", {"*_l": "*_r"}), tmp_path / "s.yaml"))
    assert mirror_mismatches(wrong, expanded) == [
        "joint 'upper_arm_r' dof.z: written [-95, 100], mirror [-100, 95]"
    ]


# ---- random symmetric rigs ---------------------------------------------------------------------

_NUM = st.floats(-1.0, 1.0, allow_nan=False).map(lambda v: round(v, 3) + 0.0)  # + 0.0: no -0.0
_ANGLE = st.floats(-180.0, 180.0, allow_nan=False).map(lambda v: round(v, 2) + 0.0)


def _unit_in_plane(draw, normal: int) -> list[float]:
    """A centre bone's direction: in the plane; the root's arc from +Y must keep it symmetric,
    so for plane y (which +Y crosses) only the model X and Z axes."""
    if normal == 1:
        return list(draw(st.sampled_from([(1, 0, 0), (-1, 0, 0), (0, 0, 1), (0, 0, -1)])))
    a = draw(st.floats(0, 2 * np.pi))
    v = [0.0, 0.0, 0.0]
    others = [k for k in range(3) if k != normal]
    v[others[0]], v[others[1]] = round(float(np.cos(a)), 6), round(float(np.sin(a)), 6)
    return v


@st.composite
def _limits(draw):
    if draw(st.booleans()):
        return None  # no dof: free
    dof = {}
    for axis in "xyz":
        if draw(st.integers(0, 3)) > 0:
            lo, hi = sorted([draw(_ANGLE), draw(_ANGLE)])
            dof[axis] = [lo, hi]
    return dof


@st.composite
def _part(draw, bone: str):
    shape = draw(st.sampled_from(["capsule", "box", "sphere", "cylinder", "mesh"]))
    part: dict = {"bone": bone}
    if shape == "box":
        part["box"] = {"size": [draw(st.floats(0.05, 0.2).map(lambda v: round(v, 3))) for _ in range(3)]}
    elif shape == "mesh":
        part["mesh"] = {"file": "wedge.obj"}
    else:
        part[shape] = {"radius": draw(st.floats(0.03, 0.1).map(lambda v: round(v, 3)))}
        part["segments"] = draw(st.integers(3, 12))
    if draw(st.booleans()):
        part["at"] = [round(0.2 * draw(_NUM), 3) for _ in range(3)]
    if draw(st.booleans()):
        part["rotate"] = [draw(_ANGLE) for _ in range(3)]
    if draw(st.booleans()):
        part["scale"] = [
            draw(st.sampled_from([-1, 1])) * draw(st.floats(0.5, 1.5).map(lambda v: round(v, 2)))
            for _ in range(3)
        ]
    return part


@st.composite
def symmetric_rigs(draw):
    """A centre chain in the plane (rolls in quarter turns), 1-2 side chains of 1-3 bones in any
    direction with any roll, hanging from centre joints, kept 2.5 units from the plane."""
    plane = draw(st.sampled_from("xyz"))
    normal = "xyz".index(plane)
    skeleton = [
        {
            "name": "c0",
            "at": [0, 0, 0],
            "tail": _unit_in_plane(draw, normal),
            "roll": draw(st.sampled_from([0, 90, 180, -90])),
        }
    ]
    for k in range(1, draw(st.integers(1, 3))):
        d = _unit_in_plane(draw, normal) if normal != 1 else [0.0, 0.0, 0.0]
        if normal == 1:
            a = draw(st.floats(0, 2 * np.pi))
            d = [round(float(np.cos(a)), 6), 0.0, round(float(np.sin(a)), 6)]
        skeleton.append(
            {
                "name": f"c{k}",
                "parent": f"c{k - 1}",
                "at": skeleton[-1]["tail"],
                "tail": d,
                "roll": draw(st.sampled_from([0, 90, 180, -90])),
                # a centre joint's limits are their own mirror image: [-a, a]
                "dof": {a: [-v, v] for a in "xyz" if (v := abs(draw(_ANGLE))) > 0 and draw(st.booleans())},
            }
        )
    parts = [{"bone": j["name"], "sphere": {"radius": 0.1}, "segments": 8} for j in skeleton]
    for c in range(draw(st.integers(1, 2))):
        parent = draw(st.sampled_from([j["name"] for j in skeleton]))
        for k in range(draw(st.integers(1, 3))):
            name = f"s{c}{k}_l"
            if k == 0:
                at = [draw(_NUM) for _ in range(3)]
                at[normal] = round(2.5 + abs(draw(_NUM)), 3)
            else:
                at = [round(0.5 * v, 3) for v in (draw(_NUM), draw(_NUM), draw(_NUM))]
                if max(map(abs, at)) < 0.05:
                    at[0] = 0.3
            joint = {"name": name, "parent": parent, "at": at, "roll": draw(_ANGLE)}
            if draw(st.booleans()):
                tail = [round(0.5 * draw(_NUM), 3) for _ in range(3)]
                joint["tail"] = tail if max(map(abs, tail)) >= 0.05 else [0, 0.3, 0]
            dof = draw(_limits())
            if draw(st.booleans()):  # a sliding axis too (robot joints): translation along a local axis
                lo = round(-abs(draw(_NUM)) * 0.2, 3) + 0.0  # never -0.0
                dof = {**(dof or {}), draw(st.sampled_from(["tx", "ty", "tz"])): [lo, round(lo + 0.25, 3)]}
            if dof is not None:
                joint["dof"] = dof
            skeleton.append(joint)
            parts.extend(draw(_part(name)) for _ in range(draw(st.integers(1, 2))))
            parent = name
    return plane, skeleton, parts


def _random_pose(draw_value, skeleton: list[dict]) -> dict:
    pose = {}
    for j in skeleton:
        dof = j.get("dof", {a: [-180, 180] for a in "xyz"})
        pose[j["name"]] = {a: draw_value(dof[a]) for a in ("x", "y", "z", "tx", "ty", "tz") if a in dof}
    pose["c0"]["translate"] = [0.3, -0.2, 0.1]
    return pose


WEDGE = EXAMPLES / "meshes" / "foot.obj"  # a wedge: no mirror symmetry of its own


def _nearest(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each row of a: (index of the nearest row of b, its distance); chunked brute force."""
    idx = np.empty(len(a), dtype=np.int64)
    dist = np.empty(len(a))
    for s in range(0, len(a), 256):
        d = np.linalg.norm(a[s : s + 256, None, :] - b[None, :, :], axis=2)
        idx[s : s + 256] = d.argmin(1)
        dist[s : s + 256] = d.min(1)
    return idx, dist


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large]
)
@given(rig=symmetric_rigs(), data=st.data())
def test_random_twins_pose_as_mirror_images(rig, data, tmp_path_factory):
    plane, skeleton, parts = rig
    normal = "xyz".index(plane)

    def value(lim):
        inside = (
            st.floats(lim[0], lim[1]).map(lambda v: round(v, 3) + 0.0).filter(lambda v: lim[0] <= v <= lim[1])
        )
        return data.draw(st.one_of(st.sampled_from(lim), inside) if lim[0] < lim[1] else st.just(lim[0]))

    pose = _random_pose(value, skeleton)
    spec = {
        "rigc": 1,
        "name": "sym",
        "symmetry": {"plane": plane, "names": {"*_l": "*_r"}},
        "skeleton": skeleton,
        "parts": parts,
        "poses": {"a": pose},
        "mirror_poses": {"b": "a"},
    }
    folder = tmp_path_factory.mktemp("sym")
    (folder / "wedge.obj").write_bytes(WEDGE.read_bytes())
    path = write(spec, folder / "s.yaml")
    c = compile_rig(load_rig(path))
    rig_model, skel = c.rig, compute_skeleton(c.rig)
    m = np.eye(3)
    m[normal, normal] = -1.0
    size = model_size(c)
    twin = {
        j.name: (
            j.name[:-2] + "_r"
            if j.name.endswith("_l")
            else j.name[:-2] + "_l"
            if j.name.endswith("_r")
            else j.name
        )
        for j in rig_model.joints
    }
    # the twins' limits are the mirror image, by the compiled frames' own reflection D
    for i, j in enumerate(rig_model.joints):
        if not j.name.endswith("_l"):
            continue
        k = rig_model.joint_index(twin[j.name])
        d = skel.rest_world[i][:3, :3].T @ m @ skel.rest_world[k][:3, :3]
        assert np.allclose(d, np.diag(np.round(np.diag(d))), atol=1e-9), f"{j.name}: twin frame is not M F D"
        sigma = np.linalg.det(d) * np.round(np.diag(d))
        for a, lim, tlim in zip("xyz", j.limits, rig_model.joints[k].limits, strict=True):
            expected = None if lim is None else (lim if sigma["xyz".index(a)] > 0 else (-lim[1], -lim[0]))
            assert tlim == expected, f"{j.name} {a}: twin limit {tlim}, mirror of {lim} is {expected}"
        # a slide along local a moves by D's own sign (no det: a translation is a vector)
        for a, lim, tlim in zip(("tx", "ty", "tz"), j.slides, rig_model.joints[k].slides, strict=True):
            sign = np.round(np.diag(d))[("tx", "ty", "tz").index(a)]
            expected = None if lim is None else (lim if sign > 0 else (-lim[1], -lim[0]))
            assert tlim == expected, f"{j.name} {a}: twin slide {tlim}, mirror of {lim} is {expected}"
    # every joint moves in the mirrored pose as the reflection of its twin's move in the pose
    twin_index = np.array([rig_model.joint_index(twin[j.name]) for j in rig_model.joints])
    reflect = np.diag([*np.diag(m), 1.0])
    moves_a = pose_skinning(skel, rig_model.pose("a"))
    moves_b = pose_skinning(skel, rig_model.pose("b"))
    err = np.abs(moves_b[twin_index] - reflect @ moves_a @ reflect).max()
    assert err <= 1e-9 * max(size, 1.0), f"a twin's move is not the mirror of its joint's: {err:.2e}"
    # the rest mesh is its own mirror image, and so the posed meshes are
    rest = c.points.astype(np.float64)
    pair, dist = _nearest(rest @ m, rest)
    matched = dist <= 1e-9 * size
    # Where two parts of one side meet with exactly coincident faces (equal capsules end to end,
    # two boxes flush, a sphere on a capsule's cap of its radius), manifold3d breaks the tie by
    # a symbolic perturbation that is not mirror-symmetric: there the other side is the same
    # surface, but triangulated differently or with the faces owned by the other part
    # (docs/spec.md says so). Elsewhere a vertex's mirror is a vertex with the twin parts'
    # triangles around it, which the seam rule must bind to the twin joint.
    parts_at = _parts_at_vertices(c)
    part_twin = _part_twins(c.rig, twin_index)
    same_parts = np.array(
        [ok and {part_twin[q] for q in parts_at[i]} == parts_at[pair[i]] for i, ok in enumerate(matched)]
    )
    bound_alike = c.joint_of_vertex[pair] == twin_index[c.joint_of_vertex]
    assert bound_alike[same_parts].all(), (
        "a mirrored vertex with the twin parts around it binds to another joint"
    )
    a, b = c.posed_points("a"), c.posed_points("b")
    err = np.linalg.norm(a[same_parts] @ m - b[pair[same_parts]], axis=1).max()
    assert err <= 1e-9 * size, f"posed mirror differs by {err / size:.2e} of the size"
    if same_parts.all():
        event("mirror image vertex for vertex")
    else:
        event("mirror image as a surface (coincident faces)")
        _assert_same_solid(c, m)
    expand_round_trip(path)


def _parts_at_vertices(c) -> list[set[int]]:
    """For every vertex, the parts whose triangles have it as a corner."""
    at: list[set[int]] = [set() for _ in range(len(c.points))]
    for vertex, part in zip(c.faces.reshape(-1).tolist(), np.repeat(c.face_part, 3).tolist(), strict=True):
        at[vertex].add(part)
    return at


def _part_twins(rig, twin_index: np.ndarray) -> list[int]:
    """Each part's twin: the k-th part on a bone's twin for the bone's k-th part (twins keep the
    order), itself on a centre bone."""
    on_bone: dict[int, list[int]] = {}
    for k, part in enumerate(rig.parts):
        on_bone.setdefault(part.bone, []).append(k)
    return [on_bone[int(twin_index[p.bone])][on_bone[p.bone].index(k)] for k, p in enumerate(rig.parts)]


def _assert_same_solid(c, m: np.ndarray) -> None:
    """The mesh and its reflection enclose the same solid: their symmetric difference has no
    volume, by manifold3d's exact booleans."""
    import manifold3d

    def solid(points: np.ndarray, faces: np.ndarray):
        shape = manifold3d.Manifold(manifold3d.Mesh(points.astype(np.float32), faces.astype(np.uint32)))
        assert shape.status() == manifold3d.Error.NoError, shape.status()
        return shape

    rest = c.points.astype(np.float64)
    mesh = solid(rest, c.faces)
    mirrored = solid(rest @ m, c.faces[:, ::-1])  # a reflection turns faces inward: swap corners
    volume = mesh.volume()
    apart = (mesh - mirrored).volume() + (mirrored - mesh).volume()
    assert apart <= 1e-6 * volume, (
        f"the mesh and its mirror image differ by {apart / volume:.2e} of the volume"
    )


def same_compile(a, b) -> None:
    """Two compiled rigs are the same rig: model (but where each entry was written) and mesh."""

    def plain(entries):
        return [dataclasses.replace(e, line=0, column=0) for e in entries]

    assert plain(a.rig.joints) == plain(b.rig.joints)
    assert [dataclasses.replace(p, line=0, column=0, file=None) for p in a.rig.parts] == [
        dataclasses.replace(p, line=0, column=0, file=None) for p in b.rig.parts
    ]
    assert [dataclasses.replace(p, line=0) for p in a.rig.poses] == [
        dataclasses.replace(p, line=0) for p in b.rig.poses
    ]
    for field in ("points", "faces", "face_part", "joint_of_vertex"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field


def expand_round_trip(path: Path):
    """The spec and its `rigc expand` output compile to the same rig (in this process)."""
    out = path.with_name(path.stem + "_expanded.yaml")
    out.write_text(to_yaml(load_expanded(path)))
    same_compile(compile_rig(load_rig(path)), compile_rig(load_rig(out)))


# ---- repeat ------------------------------------------------------------------------------------


@st.composite
def repeated_chains(draw):
    count = draw(st.integers(1, 6))
    scale = draw(st.sampled_from([1, 0.9, 0.75, 1.1]))
    at = [round(0.4 * draw(_NUM), 3) for _ in range(3)]
    if max(map(abs, at)) < 0.05:
        at = [0, 0.3, 0]
    chain = {"name": "tail", "parent": "root", "at": at, "roll": draw(_ANGLE)}
    if draw(st.booleans()):
        chain["tail"] = [round(0.4 * draw(_NUM), 3) + 0.5 for _ in range(3)]
    if (dof := draw(_limits())) is not None:
        chain["dof"] = dof
    parts = [draw(_part("tail")) for _ in range(draw(st.integers(1, 2)))]
    if draw(st.booleans()):
        parts[0]["name"] = "scale_plate"
    return count, scale, chain, parts


def _times(v, f):
    return v if f == 1 else ([c * f for c in v] if isinstance(v, list) else v * f)


def written_out(count, scale, chain, parts) -> tuple[list[dict], list[dict]]:
    """The links and their parts as an author writes them by hand (the contract's rule; each
    written part becomes one part per link, in place)."""
    joints, out_parts = [], []
    for i in range(count):
        f = scale**i
        link = {**copy.deepcopy(chain), "name": f"tail_{i}"}
        if i > 0:
            link["parent"] = f"tail_{i - 1}"
            link["at"] = _times(chain["at"], f)
            if "tail" in chain:
                link["tail"] = _times(chain["tail"], f)
        joints.append(link)
    for p in parts:
        for i in range(count):
            f = scale**i
            q = {**copy.deepcopy(p), "bone": f"tail_{i}"}
            if "name" in q:
                q["name"] = f"{q['name']}_{i}"
            for shape in ("capsule", "cylinder", "sphere", "box"):
                for key in ("radius", "size"):
                    if key in q.get(shape, {}):
                        q[shape][key] = _times(q[shape][key], f)
            if "at" in q:
                q["at"] = _times(q["at"], f)
            if "mesh" in q:
                q["scale"] = _times(q.get("scale", 1), f)
            out_parts.append(q)
    return joints, out_parts


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(chain=repeated_chains(), data=st.data())
def test_repeat_is_the_chain_written_out(chain, data, tmp_path_factory):
    count, scale, joint, parts = chain
    folder = tmp_path_factory.mktemp("rep")
    (folder / "wedge.obj").write_bytes(WEDGE.read_bytes())
    root = {"name": "root", "at": [0, 0, 0], "tail": [0, 0.2, 0]}
    tip = {"name": "tip", "parent": "tail", "at": [0.1, 0.1, 0]}
    dof = joint.get("dof", {a: [-180, 180] for a in "xyz"})
    whole = {a: lim[0] for a, lim in dof.items()}
    one = {a: lim[1] for a, lim in dof.items()}
    base = {"rigc": 1, "name": "rep", "parts": [{"bone": "root", "sphere": {"radius": 0.1}}]}
    spec = {
        **base,
        "skeleton": [root, {**joint, "repeat": {"count": count, "scale": scale}}, tip],
        "parts": [*base["parts"], *parts],
        "poses": {"p": {"tail": whole, f"tail_{count - 1}": one}},
    }
    links, link_parts = written_out(count, scale, joint, parts)
    hand = {
        **base,
        "skeleton": [root, *links, {**tip, "parent": f"tail_{count - 1}"}],
        "parts": [*base["parts"], *link_parts],
        "poses": {"p": {**{f"tail_{i}": whole for i in range(count - 1)}, f"tail_{count - 1}": one}},
    }
    a, b = write(spec, folder / "rep.yaml"), write(hand, folder / "hand.yaml")
    try:
        ca = compile_rig(load_rig(a))
    except SpecError as exc:  # a random chain may be invalid: then the written-out one says the same
        with pytest.raises(SpecError) as hand_exc:
            load_rig(b)
        assert [d.code for d in exc.diagnostics][:1] == [d.code for d in hand_exc.value.diagnostics][:1]
        return
    same_compile(ca, compile_rig(load_rig(b)))
    generated = [j.generated_from for j in ca.rig.joints if j.name.startswith("tail_")]
    assert [(g.link, g.scale) for g in generated] == [(i, scale) for i in range(count)]
    expand_round_trip(a)


# ---- rigc expand and the model's record of generated entries -----------------------------------


@pytest.mark.parametrize("name", ["biped", "lizard", "obj_parts"])
def test_expand_output_compiles_to_the_same_bytes(name, tmp_path):
    spec = EXAMPLES / f"{name}.yaml"
    res = run_rigc("expand", spec)
    assert res.returncode == 0, res.stderr
    for word in ("symmetry", "repeat", "mirror_poses"):
        assert word not in res.stdout.split("\n", 1)[1]  # the first line is a comment naming the spec
    folder = tmp_path / "expanded"
    folder.mkdir()
    (folder / "meshes").mkdir()
    for mesh in (EXAMPLES / "meshes").iterdir():
        (folder / "meshes" / mesh.name).write_bytes(mesh.read_bytes())
    out = folder / f"{name}.yaml"
    out.write_text(res.stdout)
    assert run_rigc("validate", out).returncode == 0
    assert_same_bytes(compile_bytes(spec, tmp_path / "a"), compile_bytes(out, tmp_path / "b"))
    assert run_rigc("expand", spec).stdout == res.stdout  # stable
    # however the spec's path is spelt: its header names the file, not the path as typed
    relative = os.path.relpath(spec)
    assert run_rigc("expand", relative).stdout == run_rigc("expand", f"./{relative}").stdout == res.stdout


def test_generated_joints_and_parts_know_their_written_entry():
    rig = load_rig(EXAMPLES / "biped.yaml")
    written = [j["name"] for j in yaml.safe_load((EXAMPLES / "biped.yaml").read_text())["skeleton"]]
    thigh_r = rig.joints[rig.joint_index("thigh_r")]
    g = thigh_r.generated_from
    assert g is not None and written[g.written] == "thigh_l"
    assert (g.how, g.plane, g.signs) == ("twin of 'thigh_l' by symmetry", "x", (1, -1, -1))
    assert rig.joints[rig.joint_index("thigh_l")].generated_from is None
    assert (
        thigh_r.line == rig.joints[rig.joint_index("thigh_l")].line
    )  # diagnostics point at the written entry
    parts = [p for p in rig.parts if p.generated_from is not None]
    assert len(parts) == 8 and all(rig.joints[p.bone].name.endswith("_r") for p in parts)
    lizard = load_rig(EXAMPLES / "lizard.yaml")
    links = [j for j in lizard.joints if j.name.startswith("tail_")]
    assert [j.generated_from.how for j in links[:2]] == [
        "link 0 of 'tail' by repeat",
        "link 1 of 'tail' by repeat",
    ]
    assert lizard.pose("walk_right").rotations[lizard.joint_index("upper_arm_r")] == (0.0, 0.0, -35.0)
    assert lizard.pose("walk_right").rotations[lizard.joint_index("chest")] == (0.0, -12.0, 0.0)


def test_plain_specs_skip_the_expansion(monkeypatch):
    import rigc.frontend as frontend

    def boom(ctx):
        raise AssertionError("a plain spec went through the expansion pass")

    monkeypatch.setattr(frontend, "expand_spec", boom)
    load_rig(EXAMPLES / "quadruped.yaml")


# ---- what hand-written specs did to the expansion (each found by a review, each once a fault) ---

HEAD = "rigc: 1\nname: t\n{sym}skeleton:\n  - {{name: hips, at: [0, 1, 0], tail: [0, 0.2, 0]}}\n"
SYM = 'symmetry: {names: {"*_l": "*_r"}}\n'


def _validate(tmp_path: Path, text: str):
    spec = tmp_path / "spec.yaml"
    spec.write_text(text)
    return run_rigc("validate", spec, cwd=tmp_path, timeout=60)


@pytest.mark.parametrize(
    "body, said",
    [
        (  # a repeated joint whose `name` is misspelt: KeyError
            "  - {nmae: tail, parent: hips, at: [0, 0, -0.1], repeat: 3}\nparts:\n  - {bone: hips, sphere: {radius: 0.1}}\n",
            "5:6: error: unknown key 'nmae' in joint #2; did you mean 'name'?",
        ),
        (  # a mirrored cylinder's segments not an integer: TypeError
            "  - {name: arm_l, parent: hips, at: [0.1, 0.1, 0], tail: [0.3, 0, 0]}\nparts:\n"
            '  - {bone: hips, sphere: {radius: 0.1}}\n  - {bone: arm_l, cylinder: {radius: 0.05}, segments: "16"}\n',
            "segments: expected an integer",
        ),
        (  # scale ** count overflows: OverflowError
            "  - {name: tail, parent: hips, at: [0, 0, -0.1], repeat: {count: 2000, scale: 1.5}}\nparts:\n"
            "  - {bone: hips, sphere: {radius: 0.1}}\n",
            "repeat's scale 1.5 to the power 1999 (its last link) is not a finite size",
        ),
        (  # a billion links: walked before the limit was said (minutes)
            "  - {name: tail, parent: hips, at: [0, 0, -0.1], repeat: 1000000000}\nparts:\n"
            "  - {bone: hips, sphere: {radius: 0.1}}\n",
            "repeat makes the skeleton 1000000001 joints",
        ),
        (  # a chain's name written twice: accepted, the part went to the chain
            "  - {name: tail, parent: hips, at: [0, 0, -0.1], repeat: 3}\n  - {name: tail, parent: hips, at: [0, 0.1, 0.1]}\n"
            "parts:\n  - {bone: hips, sphere: {radius: 0.1}}\n",
            "6:12: error: joint name 'tail' is already used on line 5",
        ),
    ],
    ids=["nameless-repeat", "segments-string", "scale-overflow", "huge-repeat", "chain-name-twice"],
)
def test_malformed_expansions_are_refused_at_their_line(tmp_path, body, said):
    sym = SYM if "arm_l" in body else ""
    res = _validate(tmp_path, HEAD.format(sym=sym) + body)
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    assert said in res.stderr


def test_joints_and_parts_on_one_link_of_a_mirrored_chain_are_mirrored(tmp_path):
    text = HEAD.format(sym=SYM) + (
        "  - {name: arm_l, parent: hips, at: [0.1, 0.1, 0], tail: [0.1, 0, 0], repeat: 3}\n"
        "  - {name: thumb_l, parent: arm_l_1, at: [0.05, 0, 0.02], tail: [0, 0, 0.05]}\n"
        "parts:\n  - {bone: hips, capsule: {radius: 0.1}}\n  - {bone: arm_l, capsule: {radius: 0.03}}\n"
        "  - {bone: arm_l_2, sphere: {radius: 0.04}, name: fist_l}\n"
    )
    spec = tmp_path / "spec.yaml"
    spec.write_text(text)
    rig = load_rig(spec)
    thumb_r = rig.joints[rig.joint_index("thumb_r")]
    assert rig.joints[thumb_r.parent].name == "arm_r_1"
    fist_r = next(p for p in rig.parts if p.name == "fist_r")
    assert rig.joints[fist_r.bone].name == "arm_r_2"
    points = compile_rig(rig).points.astype(np.float64)
    mirrored = points * [-1.0, 1.0, 1.0]
    gaps = np.min(np.linalg.norm(points[:, None, :] - mirrored[None, :, :], axis=2), axis=1)
    assert gaps.max() < 1e-6


def test_a_twin_of_a_joint_in_the_plane_is_warned_about(tmp_path):
    """Its twin lies on it: a part in the plane hides its twin (a mirrored pose moved the hidden
    one); a part off the plane is a true twin (a cheek), so a warning, not an error."""
    body = (
        "  - {name: mid_l, parent: hips, at: [0, 0, 0.1], tail: [0, 0, 0.3]}\n"
        "parts:\n  - {bone: hips, capsule: {radius: 0.1}}\n  - {bone: mid_l, capsule: {radius: 0.05}}\n"
    )
    res = _validate(tmp_path, HEAD.format(sym=SYM) + body)
    assert res.returncode == 0 and "6:12: warning: joint 'mid_l' lies in the symmetry plane x" in res.stderr


@pytest.mark.parametrize(
    "joint",
    [
        '{name: arm_l, parent: hips, at: "oops", tail: [0.3, 0, 0]}',
        "{name: arm_l, parent: hips, at: [0.1, 0.1, 0], tail: [0.3, 'a', 0]}",
    ],
)
def test_a_wrong_type_in_a_mirrored_skeleton_is_an_error_not_a_crash(tmp_path, joint):
    """The expansion's context lost the schema's record of errors in the skeleton, so its
    joints were built from wrong-typed values (ValueError, exit 70)."""
    res = _validate(
        tmp_path, HEAD.format(sym=SYM) + f"  - {joint}\nparts:\n  - {{bone: hips, sphere: {{radius: 0.1}}}}\n"
    )
    assert res.returncode == 2 and "Traceback" not in res.stderr and "expected" in res.stderr


def test_a_written_joint_named_like_a_link_past_the_chain_is_not_a_link(tmp_path):
    body = (
        "  - {name: finger_l, parent: hips, at: [0.1, 0, 0], tail: [0.1, 0, 0], repeat: 2}\n"
        "  - {name: finger_l_5, parent: hips, at: [0, 0.1, 0], tail: [0, 0.1, 0]}\n"
        "  - {name: nail_l, parent: finger_l_5, at: [0.05, 0.1, 0], tail: [0.05, 0, 0]}\n"
        "parts:\n  - {bone: hips, sphere: {radius: 0.1}}\n  - {bone: finger_l_5, sphere: {radius: 0.03}}\n"
    )
    res = _validate(tmp_path, HEAD.format(sym=SYM) + body)
    assert res.returncode == 0, res.stderr  # it said: nail_r: parent 'finger_r_5' is not a joint
    rig = load_rig(tmp_path / "spec.yaml")
    assert rig.joints[rig.joints[rig.joint_index("nail_r")].parent].name == "finger_l_5"
    assert [rig.joints[p.bone].name for p in rig.parts].count("finger_l_5") == 1  # no twin part


def test_a_chain_name_written_twice_does_not_hide_the_specs_other_errors(tmp_path):
    body = (
        "  - {name: tail, parent: hips, at: [0, 0, -0.1], repeat: 3}\n  - {name: tail, parent: hips, at: [0, 0.1, 0.1]}\n"
        "parts:\n  - {bone: rooot, sphere: {radius: 0.1}}\nposes:\n  p: {nope: {x: 1}}\n"
    )
    res = _validate(tmp_path, HEAD.format(sym="") + body)
    assert res.returncode == 2 and "joint name 'tail' is already used" in res.stderr
    assert "bone 'rooot' is not a joint" in res.stderr and "'nope' is not a joint" in res.stderr


def test_an_explicit_frame_away_from_the_mirrored_joints_is_allowed(tmp_path):
    arm = "  - {name: arm_l, parent: hips, at: [0.1, 0.1, 0], tail: [0.3, 0, 0]}\n"
    framed = "  - {{name: {n}, parent: hips, at: [0, 0.3, 0], tail: [0, 0.2, 0], frame: {{x: [1, 0, 0], y: [0, 1, 0]}}}}\n"
    parts = "parts:\n  - {bone: hips, capsule: {radius: 0.1}}\n"
    res = _validate(tmp_path, HEAD.format(sym=SYM) + arm + framed.format(n="head") + parts)
    assert res.returncode == 0, res.stderr
    under = arm.replace("parent: hips", "parent: neck")
    res = _validate(tmp_path, HEAD.format(sym=SYM) + framed.format(n="neck") + under + parts)
    assert res.returncode == 2 and "joint 'neck': symmetry does not mirror an explicit `frame`" in res.stderr


def test_messages_count_and_name_as_the_file_does(tmp_path):
    body = (
        "  - {name: tail, parent: hips, at: [0, 0, -0.1], repeat: 4}\nparts:\n  - {bone: tail, capsule: {radius: 0.03}}\n"
        "  - {bone: hipz, capsule: {radius: 0.1}}\n  - {bone: tails, capsule: {radius: 0.1}}\n"
    )
    res = _validate(tmp_path, HEAD.format(sym="") + body)
    assert "part #2: bone 'hipz' is not a joint; did you mean 'hips'?" in res.stderr
    assert "part #3: bone 'tails' is not a joint; did you mean 'tail'?" in res.stderr


def test_a_zero_length_bone_is_said_beside_an_error_elsewhere(tmp_path):
    text = HEAD.format(sym="").replace("tail: [0, 0.2, 0]", "tail: [0, 0, 0]")
    res = _validate(tmp_path, text + 'parts:\n  - {bone: hips, capsule: {radius: 0.1}, colour: "#ff0000"}\n')
    assert res.returncode == 2 and "has zero length" in res.stderr and "unknown key 'colour'" in res.stderr


def test_a_repeat_mapping_without_count_says_so_in_rigcs_words(tmp_path):
    body = "  - {name: tail, parent: hips, at: [0, 0, -0.1], repeat: {scale: 0.9}}\nparts:\n  - {bone: hips, sphere: {radius: 0.1}}\n"
    res = _validate(tmp_path, HEAD.format(sym="") + body)
    assert res.returncode == 2 and "joint 'tail' repeat: missing required key 'count'" in res.stderr
    assert "is a required property" not in res.stderr
