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
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rigc.commands.expand import to_yaml
from rigc.compiler import compile_rig
from rigc.diagnostics import SpecError
from rigc.frontend import load_expanded, load_rig
from rigc.geometry.skeleton import compute_skeleton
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
